"""The semidefinite traffic bound: hand-worked optima, brute force, and its place in `sla allocate`.

The bound of :func:`sla_sea.allocator.sdp.safe_bound` must hold for ANY
multipliers (that is what makes an inexact SCS answer a proof), so the property
test feeds it random ones and compares with the least traffic over every
partition within the load bound, enumerated by brute force.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import replace
from pathlib import Path as FsPath

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from sla_sea.allocator import AllocationOptions, AllocationResult
from sla_sea.allocator.bounds import traffic_bound
from sla_sea.allocator.progress import Progress
from sla_sea.allocator.sdp import SdpInstance, instance, safe_bound, whole_bound
from sla_sea.allocator.sdp_solve import sdp_duals, solve_sdp, violated_triangles
from sla_sea.allocator.solve import allocate_with
from sla_sea.cli.allocate import _bounds
from sla_sea.diagnostics import LoadError
from sla_sea.loader import load_sla
from sla_sea.loading.allocation_file import load_options_text

ROOT = FsPath(__file__).resolve().parent.parent
RR = ROOT / "examples/rrosace/model.yaml"


def graph(
    n: int, edges: list[tuple[int, int]], loads: list[float], bound: float, k: int
) -> SdpInstance:
    w = [[0] * n for _ in range(n)]
    for a, b in edges:
        if a != b:
            w[a][b] += 1
            w[b][a] += 1
    return SdpInstance(tuple(tuple(r) for r in w), tuple(loads), bound, k)


def brute_force(inst: SdpInstance) -> int | None:
    """The least traffic over every assignment to ``k`` blocks within the load bound."""
    n, k = len(inst.loads), inst.processors
    blocks = np.array(list(itertools.product(range(k), repeat=n)))
    loads = np.array(inst.loads)
    heaviest = np.max([(blocks == b) @ loads for b in range(k)], axis=0)
    ok = heaviest <= inst.load_bound
    if not ok.any():
        return None
    cut = np.zeros(len(blocks), dtype=int)
    for i in range(n):
        for j in range(i + 1, n):
            if inst.weights[i][j]:
                cut += inst.weights[i][j] * (blocks[:, i] != blocks[:, j])
    return int(cut[ok].min())


TRIANGLE = graph(3, [(0, 1), (1, 2), (2, 0)], [1.0, 1.0, 1.0], 2.0, 2)
CYCLE4 = graph(4, [(0, 1), (1, 2), (2, 3), (3, 0)], [1.0] * 4, 2.0, 2)


class TestHandWorked:
    """The two cases of the ``sdp.py`` docstring: SDP values 1.5 and 2, optima 2 and 2."""

    def test_brute_force_agrees_with_the_hand_optima(self) -> None:
        assert brute_force(TRIANGLE) == 2
        assert brute_force(CYCLE4) == 2

    def test_triangle_bound_is_three_halves_rounded_up_to_the_optimum(self) -> None:
        got = solve_sdp(TRIANGLE)
        assert got is not None
        assert 1.49 <= got.raw <= 1.5 + 1e-9
        assert got.value == 2.0

    def test_four_cycle_bound_is_the_optimum(self) -> None:
        got = solve_sdp(CYCLE4)
        assert got is not None
        assert 1.99 <= got.raw <= 2.0 + 1e-9
        assert got.value == 2.0

    def test_zero_multipliers_give_the_spectral_bound_only(self) -> None:
        """mu = lam = 0: A = -W/2, 1'A1 = -4 and lambda_min = -1 on the 4-cycle.

        The bound is 4 + (-4 + 4 * 1 * (-1)) / 2 = 0: valid (<= 2) but weak.
        """
        value = safe_bound(CYCLE4, [0.0] * 4, [0.0] * 4)
        assert value == pytest.approx(0.0, abs=1e-6)

    def test_broken_triangle_is_found(self) -> None:
        """Y_ab = Y_bc = 1, Y_ac = 0 breaks Y_ab + Y_bc - Y_ac <= 1 by 1 (b in the middle)."""
        y = np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 1.0], [0.0, 1.0, 1.0]])
        assert violated_triangles(y, 10).tolist() == [[0, 1, 2]]
        assert violated_triangles(np.eye(3), 10).tolist() == []

    def test_whole_bound_rounds_up_but_not_past_a_whole_number(self) -> None:
        assert whole_bound(1.5) == 2.0
        assert whole_bound(2.0000000001) == 2.0
        assert whole_bound(-3.0) == 0.0


@st.composite
def systems(draw: st.DrawFn) -> SdpInstance:
    n = draw(st.integers(6, 9))
    k = draw(st.integers(2, 3))
    pairs = [(a, b) for a in range(n) for b in range(a + 1, n)]
    edges = draw(st.lists(st.sampled_from(pairs), min_size=1, max_size=3 * n))
    loads = draw(st.lists(st.integers(0, 4).map(float), min_size=n, max_size=n))
    slack = draw(st.sampled_from([1.0, 1.2, 1.5]))
    bound = max(*loads, slack * sum(loads) / k, 1.0)
    return graph(n, edges, loads, bound, k)


def multipliers(draw: st.DrawFn, n: int) -> tuple[list[float], list[float], np.ndarray]:
    num = st.floats(-5.0, 5.0, allow_nan=False)
    mu = draw(st.lists(num, min_size=n, max_size=n))
    lam = draw(st.lists(num, min_size=n, max_size=n))
    nn = np.array(draw(st.lists(num, min_size=n * n, max_size=n * n))).reshape(n, n)
    return mu, lam, nn


@given(st.data())
@settings(max_examples=30, deadline=None)
def test_any_multipliers_give_a_valid_bound(data: st.DataObject) -> None:
    """Garbage multipliers: never above the brute-force least traffic."""
    inst = data.draw(systems())
    best = brute_force(inst)
    assume(best is not None)  # no partition within the load bound: nothing to bound
    assert best is not None
    n = len(inst.loads)
    mu, lam, nn = multipliers(data.draw, n)
    assert safe_bound(inst, mu, lam, nn) <= best + 1e-9
    assert safe_bound(inst, mu, lam) <= best + 1e-9
    triple = st.lists(st.integers(0, n - 1), min_size=3, max_size=3, unique=True)
    rows = data.draw(st.lists(triple, min_size=1, max_size=10))
    tri = data.draw(st.lists(st.floats(-3.0, 3.0), min_size=len(rows), max_size=len(rows)))
    assert safe_bound(inst, mu, lam, nn, np.array(rows), tri) <= best + 1e-9


@pytest.mark.slow
@given(st.data())
@settings(max_examples=25, deadline=None)
def test_scs_duals_and_perturbed_duals_give_valid_bounds(data: st.DataObject) -> None:
    """SCS's multipliers (with and without Y >= 0), as given and perturbed."""
    inst = data.draw(systems())
    best = brute_force(inst)
    assume(best is not None)
    assert best is not None
    for nonneg in (True, False):
        duals = sdp_duals(inst, nonneg=nonneg)
        assert duals is not None
        assert whole_bound(duals.bound(inst)) <= best
        got = solve_sdp(inst, nonneg=nonneg)  # with the triangle rounds
        assert got is not None
        assert got.value <= best
        noise = data.draw(st.floats(0.01, 2.0))
        n = len(inst.loads)
        rng = np.random.default_rng(data.draw(st.integers(0, 2**31)))
        mu = np.asarray(duals.mu) + noise * rng.standard_normal(n)
        lam = np.asarray(duals.lam) + noise * rng.standard_normal(n)
        assert safe_bound(inst, mu, lam, duals.nonneg) <= best + 1e-9


def test_instance_counts_the_dataflows_between_two_models() -> None:
    """R-ROSACE: 59 dataflows between different models (the allocator's summary says so)."""
    inst = instance(load_sla(str(RR)), 4, 0.25)
    assert inst.total == 59
    assert inst.load_bound == pytest.approx(0.25)


@pytest.fixture(scope="module")
def rrosace_traffic() -> AllocationResult:
    """Traffic on at most 4 processors under load 0.25: optimum 7 (docs/allocation.md)."""
    opts = AllocationOptions(processors=4, objective="traffic", load_bound=0.25)
    return allocate_with(load_sla(str(RR)), opts)


class TestInAllocate:
    def test_rrosace_bound_meets_the_optimum(self, rrosace_traffic: AllocationResult) -> None:
        r = rrosace_traffic
        assert r.objective_value == 7
        assert r.details["sdp_bound"] == 7.0
        assert r.details["bound"] >= 7.0
        assert r.details["solver_bound"] is not None

    def test_output_shows_both_bounds(self, rrosace_traffic: AllocationResult) -> None:
        (line,) = _bounds(rrosace_traffic)
        own = rrosace_traffic.details["solver_bound"]
        want = f"bounds: solver {own:.4g} (with the tie-break terms), semidefinite 7 ("
        assert line.startswith(want)

    def test_runs_only_when_asked_and_useful(self) -> None:
        sla = load_sla(str(RR))
        base = AllocationOptions(processors=4, objective="traffic", load_bound=0.25)
        assert traffic_bound(sla, replace(base, sdp_bound="off"), 4, None) is None
        assert traffic_bound(sla, replace(base, objective="balance"), 4, None) is None
        # `auto` without a load bound: one processor cuts nothing, nothing to prove.
        assert traffic_bound(sla, replace(base, load_bound=None), 4, None) is None


def test_pair_lp_where_the_semidefinite_bound_does_not_run() -> None:
    """`--sdp-bound off`: the pair LP of triangles and stars bounds the traffic instead.

    R-ROSACE, 4 processors, load <= 0.25: the optimum is 7, so a valid bound is
    at most 7; the output names the pair LP, and no semidefinite figure is given.
    """
    opts = AllocationOptions(processors=4, objective="traffic", load_bound=0.25, sdp_bound="off")
    r = allocate_with(load_sla(str(RR)), opts)
    assert r.objective_value == 7
    assert "sdp_bound" not in r.details
    assert 0 <= r.details["pair_bound"] <= 7
    (line,) = _bounds(r)
    assert line.startswith("bounds: solver ")
    assert f", pair LP {r.details['pair_bound']:g} (" in line


def test_options_file_refuses_a_bad_mode() -> None:
    """`maybe` is no mode (E106 at 1:12); `off` and `on`, YAML 1.1 booleans, are the modes."""
    with pytest.raises(LoadError) as info:
        load_options_text("sdp_bound: maybe\n", "allocation.yaml")
    (d,) = info.value.diagnostics
    assert d.span is not None
    assert (d.code, d.span.line, d.span.column) == ("E106", 1, 12)
    assert load_options_text("sdp_bound: off\n").sdp_bound == "off"
    assert load_options_text("sdp_bound: on\n").sdp_bound == "on"
    assert load_options_text("sdp_bound: auto\n").sdp_bound == "auto"


def test_progress_line_shows_the_semidefinite_bound() -> None:
    """Best 170, solver bound 14.8, SDP 124: gap (170 - 124) / 170 = 27.1 %."""
    p = Progress(_Sink(), live=False)
    p.update("exact search", 170.0, 14.8)
    p.set_sdp(124.0)
    line = p.line()
    assert "bound     124 (sdp 124)" in line
    assert "gap  27.1%" in line
    assert math.isclose(p.bound or 0.0, 124.0)


class _Sink:
    def write(self, _text: str) -> int:
        return 0

    def flush(self) -> None:
        return None
