"""The step-size search against brute force on small random systems (libcosim's rule).

Every assignment of the tuned simulators' steps is checked with the checker on
the SLA and SEA libcosim runs (one processor per simulator, timestep = step,
``exchange: common-steps``), independently of the search's encoding. Laws:

- completeness: when some assignment keeps every constraint, the search finds one;
- soundness: the steps it returns pass the checker;
- least cost: its ``sum(cost / step)`` equals the brute-force least cost, exactly;
- tie-break: among the least-cost assignments, it changes the fewest steps;
- infeasibility is claimed only when no assignment works, and the conflicting
  constraints it names cannot hold together while each proper subset can.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from fractions import Fraction
from unittest import mock

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sla_sea.analysis.checker import CheckOptions, check
from sla_sea.masters.steps import rule
from sla_sea.model import (
    CoincidenceConstraint,
    Constraint,
    Dataflow,
    LatencyConstraint,
    Model,
    Path,
    Port,
    Sla,
)
from tests.property.budget import costly

pytest.importorskip("cvxpy")

from sla_sea.allocator.tune import encode as encode_module
from sla_sea.allocator.tune import search as search_module
from sla_sea.allocator.tune import tune_steps

#: libcosim's rule on a base step of one tick (the SLAs here have no configuration).
LIBCOSIM = rule("libcosim", "ms")

pytestmark = pytest.mark.property

#: Steps in multiples of a 1 ms base step: harmonic and non-harmonic pairs.
STEPS = (2, 3, 4, 5, 6, 10)


@st.composite
def systems(draw: st.DrawFn) -> tuple[Sla, dict[str, tuple[int, ...]]]:
    """2-4 simulators, 1-5 allowed steps each for 1-3 of them, a few dataflows and constraints."""
    n = draw(st.integers(2, 4))
    names = [f"s{i}" for i in range(n)]
    now = {m: draw(st.sampled_from(STEPS)) for m in names}
    edges = draw(
        st.lists(
            st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)),
            min_size=1,
            max_size=5,
            unique=True,
        )
    )
    inputs: dict[int, list[str]] = {i: [] for i in range(n)}
    flows: list[Dataflow] = []
    for a, b in edges:
        port = f"i{len(inputs[b])}"
        inputs[b].append(port)
        flows.append(Dataflow(f"s{a}", "o", f"s{b}", port))
    # A zero cost makes every step of that simulator cost the same: a tie.
    costs = [draw(st.sampled_from((None, 1.0, 2.0, 0.5, 0.3, 0.0))) for _ in range(n)]
    tuned = draw(st.lists(st.sampled_from(names), min_size=1, max_size=min(3, n), unique=True))
    # Symmetric simulators (one range, one cost) make equal-cost answers that differ in
    # how many steps they change: the tie-break decides between them.
    symmetric = draw(st.booleans())
    shared = draw(st.lists(st.sampled_from(STEPS), min_size=1, max_size=4, unique=True))
    if symmetric:
        free = draw(st.booleans())
        for m in tuned:
            costs[names.index(m)] = 0.0 if free and m == tuned[0] else None
    ranges: dict[str, tuple[int, ...]] = {}
    for m in tuned:
        steps = (
            list(shared)
            if symmetric
            else draw(st.lists(st.sampled_from(STEPS), min_size=1, max_size=4, unique=True))
        )
        # Often the current step is allowed too: keeping it competes with changing it.
        if (symmetric or draw(st.booleans())) and now[m] not in steps:
            steps.append(now[m])
        ranges[m] = tuple(steps)
    models = tuple(
        Model(
            m,
            now[m],
            inputs=tuple(Port(p) for p in inputs[i]),
            outputs=(Port("o"),),
            cost=costs[i],
        )
        for i, m in enumerate(names)
    )
    constraints = _constraints(draw, flows)
    return Sla("random", "ms", models, tuple(flows), tuple(constraints)), ranges


def _constraints(draw: st.DrawFn, flows: list[Dataflow]) -> list[Constraint]:
    out: list[Constraint] = []
    remote = [d for d in flows if d.producer != d.consumer]
    for k, df in enumerate(remote[:2]):
        lo = draw(st.sampled_from((None, None, None, 4)))
        hi = draw(st.sampled_from((None, 4, 6, 10, 15)))
        if lo is None and hi is None:
            hi = 10
        out.append(LatencyConstraint(f"lat{k}", Path((df,)), min=lo, max=hi))
    two = [
        (a, b)
        for a in remote
        for b in remote
        if a.consumer == b.producer and b.consumer != a.producer
    ]
    if two and draw(st.booleans()):
        a, b = draw(st.sampled_from(two))
        out.append(LatencyConstraint("path", Path((a, b)), max=draw(st.sampled_from((10, 15, 25)))))
    for c in sorted({d.consumer for d in remote}):
        cands = [Path((d,)) for d in remote if d.consumer == c] + [
            Path((a, b)) for a, b in two if b.consumer == c and a.producer != c
        ]
        if len(cands) >= 2 and draw(st.booleans()):
            k = draw(st.integers(2, min(3, len(cands))))
            picks = draw(st.lists(st.sampled_from(cands), min_size=k, max_size=k, unique=True))
            tol = draw(st.sampled_from((0, 2, 5, 10)))
            out.append(CoincidenceConstraint("coinc", c, paths=tuple(picks), tolerance=tol))
            break
    return out


def _holds(sla: Sla, steps: Mapping[str, int], constraints: tuple[Constraint, ...]) -> bool:
    sub = Sla(sla.name, sla.time_unit, sla.models, sla.dataflows, constraints)
    stepped, sea = LIBCOSIM.execution(sub, steps)
    return check(stepped, sea, options=CheckOptions(verify_help=False)).ok


def _cost(sla: Sla, steps: Mapping[str, int]) -> Fraction:
    total = Fraction(0)
    for m in sla.models:
        weight = Fraction(1) if m.cost is None else Fraction(repr(m.cost))
        total += weight / steps.get(m.name, m.period)
    return total


def _assignments(ranges: Mapping[str, tuple[int, ...]]) -> list[dict[str, int]]:
    keys = list(ranges)
    return [
        dict(zip(keys, combo, strict=True))
        for combo in itertools.product(*(ranges[k] for k in keys))
    ]


def _changes(sla: Sla, steps: Mapping[str, int]) -> int:
    return sum(1 for m, s in steps.items() if sla.model(m).period != s)


def _agrees(sla: Sla, ranges: dict[str, tuple[int, ...]], time_limit: float | None = None) -> None:
    valid = [a for a in _assignments(ranges) if _holds(sla, a, sla.constraints)]
    result = tune_steps(sla, ranges, time_limit=time_limit)
    if not valid:
        assert result.status == "infeasible", result
        conflict = tuple(c for c in sla.constraints if c.name in result.conflict)
        assert conflict, "an infeasible search names the constraints that conflict"
        assert not any(_holds(sla, a, conflict) for a in _assignments(ranges))
        # Those that cannot hold even alone are each named (as the allocator names them) ...
        alone = [c for c in conflict if c.name in result.conflict_alone]
        for c in alone:
            assert not any(_holds(sla, a, (c,)) for a in _assignments(ranges)), c.name
        # ... and the others form a minimal conflicting set.
        joint = tuple(c for c in conflict if c not in alone)
        assert not joint or not any(_holds(sla, a, joint) for a in _assignments(ranges))
        for dropped in joint:
            rest = tuple(c for c in joint if c is not dropped)
            assert any(_holds(sla, a, rest) for a in _assignments(ranges)), "not minimal"
        return
    assert result.status == "optimal", result
    assert result.steps is not None and result.sla is not None and result.sea is not None
    assert check(result.sla, result.sea).ok
    assert _holds(sla, result.steps, sla.constraints)
    least = min(_cost(sla, a) for a in valid)
    assert result.cost == least == _cost(sla, result.steps)
    fewest = min(_changes(sla, a) for a in valid if _cost(sla, a) == least)
    assert len(result.changes) == _changes(sla, result.steps) == fewest


class TestTuneAgainstBruteForce:
    @costly(40)
    @given(systems())
    def test_least_cost_and_fewest_changes(
        self, system: tuple[Sla, dict[str, tuple[int, ...]]]
    ) -> None:
        """The search's steps are the brute-force least cost, ties to the fewest changes."""
        _agrees(*system)

    @costly(20)
    @given(systems())
    def test_pairwise_encoding_agrees(self, system: tuple[Sla, dict[str, tuple[int, ...]]]) -> None:
        """With every coincidence group encoded by pairs of paths, the answers are the same."""
        with mock.patch.object(encode_module, "PAIRWISE_PATHS", 1):
            _agrees(*system)

    @costly(15)
    @given(systems())
    def test_cut_loop_alone_agrees(self, system: tuple[Sla, dict[str, tuple[int, ...]]]) -> None:
        """With nothing encoded up front (every constraint left to cuts), the same answers."""
        with (
            mock.patch.object(encode_module, "MAX_COMBINATIONS", 0),
            mock.patch.object(encode_module, "MAX_PATH_COMBINATIONS", 0),
        ):
            _agrees(*system)

    @costly(15)
    @given(systems())
    def test_encoding_on_failure_agrees(
        self, system: tuple[Sla, dict[str, tuple[int, ...]]]
    ) -> None:
        """With no time to encode up front, each constraint is encoded whole when it first
        fails (as on a large system under a time limit): the same answers."""
        with mock.patch.object(search_module, "ENCODE_SHARE", 0.0):
            _agrees(*system, time_limit=600.0)
