"""The allocator against brute force on small random SLAs (3-4 models, 2 processors).

Laws:
- completeness: when some partition and order (checked with ``checker.is_valid``)
  satisfies every constraint, the allocator finds a mapping;
- soundness: every mapping it returns passes the checker;
- optimality: its objective value equals the brute-force optimum;
- infeasibility is only claimed when brute force finds nothing.
"""

from __future__ import annotations

import itertools
from unittest import mock

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sla_sea.analysis.checker import is_valid
from sla_sea.model import (
    CoincidenceConstraint,
    Constraint,
    Dataflow,
    LatencyConstraint,
    Model,
    Path,
    Port,
    Processor,
    Sea,
    Sla,
    default_timestep,
)
from tests.property.budget import costly

pytest.importorskip("cvxpy")

from sla_sea.allocator import AllocationResult, allocate
from sla_sea.allocator import encoding as encoding_module
from sla_sea.allocator.verify import max_load, traffic

pytestmark = pytest.mark.property

PERIODS = (5, 10, 20, 10, 4, 6)


@st.composite
def small_slas(draw: st.DrawFn, offsets: bool = True) -> Sla:
    """3-4 models, a few dataflows, latency and coincidence constraints."""
    n = draw(st.integers(3, 4))
    periods = [draw(st.sampled_from(PERIODS)) for _ in range(n)]
    offsets_ = [draw(st.sampled_from((0, 0, 0, p // 2))) if offsets else 0 for p in periods]
    edges = draw(
        st.lists(
            st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)).filter(lambda e: e[0] != e[1]),
            min_size=2,
            max_size=6,
            unique=True,
        )
    )
    inputs: dict[int, list[str]] = {i: [] for i in range(n)}
    dfs: list[Dataflow] = []
    for a, b in edges:
        port = f"i{len(inputs[b])}"
        inputs[b].append(port)
        dfs.append(Dataflow(f"m{a}", "o", f"m{b}", port))
    costs = [draw(st.sampled_from((None, 1.0, 2.0, 3.0))) for _ in range(n)]
    models = tuple(
        Model(
            f"m{i}",
            periods[i],
            offsets_[i],
            inputs=tuple(Port(p) for p in inputs[i]),
            outputs=(Port("o"),),
            cost=costs[i],
        )
        for i in range(n)
    )
    constraints: list[Constraint] = []
    for k, df in enumerate(dfs[:2]):
        lo = draw(st.sampled_from((None, None, 5)))
        hi = draw(st.sampled_from((None, 0, 5, 10, 20)))
        if lo is None and hi is None:
            hi = 10
        constraints.append(LatencyConstraint(f"lat{k}", Path((df,)), min=lo, max=hi))
    # A coincidence at a consumer with two inputs: the direct path and a two-hop one if any.
    for df in dfs:
        into = [d for d in dfs if d.consumer == df.consumer and d != df]
        if into and draw(st.booleans()):
            paths = (Path((df,)), Path((into[0],)))
            constraints.append(CoincidenceConstraint("coinc", df.consumer, paths=paths))
            break
    # A group of three paths (one- and two-hop, possibly sharing hops): pairwise-encoded.
    if draw(st.integers(0, 3)):
        for c in sorted({d.consumer for d in dfs}):
            cands = [Path((d,)) for d in dfs if d.consumer == c] + [
                Path((a, b))
                for b in dfs
                if b.consumer == c
                for a in dfs
                if a.consumer == b.producer and a.producer != c
            ]
            if len(cands) >= 3:
                picks = draw(st.lists(st.sampled_from(cands), min_size=3, max_size=3, unique=True))
                tol = draw(st.sampled_from((0, 0, 5, 10)))
                constraints.append(
                    CoincidenceConstraint("coinc3", c, paths=tuple(picks), tolerance=tol)
                )
                break
    return Sla("random", "ms", models, tuple(dfs), tuple(constraints))


def _ts(sla: Sla, order: tuple[str, ...]) -> int:
    vals: list[int] = []
    for m in order:
        mod = sla.model(m)
        vals.append(mod.period)
        if mod.offset:
            vals.append(mod.offset)
    return default_timestep(tuple(vals))


def brute_force(sla: Sla, processors: int, exchange: str = "every-step") -> list[Sea]:
    """Every valid SEA on at most ``processors`` processors (gcd-rule timesteps)."""
    names = sla.model_names
    out: list[Sea] = []
    for assign in itertools.product(range(processors), repeat=len(names)):
        groups = [
            [m for m, a in zip(names, assign, strict=True) if a == p] for p in range(processors)
        ]
        groups = [g for g in groups if g]
        for orders in itertools.product(*(itertools.permutations(g) for g in groups)):
            sea = Sea(
                "bf",
                tuple(Processor(f"lp{i + 1}", o, _ts(sla, o)) for i, o in enumerate(orders)),
                exchange=exchange,
            )
            if is_valid(sla, sea):
                out.append(sea)
    return out


def value(sla: Sla, sea: Sea, objective: str) -> float:
    if objective == "traffic":
        return float(traffic(sla, sea))
    if objective == "balance":
        return max_load(sla, sea)
    return float(len(sea.processors))


class TestAllocatorAgainstBruteForce:
    @costly(20)
    @given(small_slas(), st.sampled_from(("traffic", "balance", "processors")))
    def test_finds_the_brute_force_optimum(self, sla: Sla, objective: str) -> None:
        """The allocator finds a valid mapping exactly when one exists, with the optimal value."""
        _agrees_with_brute_force(sla, objective)

    @costly(15)
    @given(small_slas(), st.sampled_from(("traffic", "balance")))
    def test_pairwise_encoding_matches_brute_force(self, sla: Sla, objective: str) -> None:
        """With every group encoded by pairs of paths, answers agree and need no cut."""
        with mock.patch.object(encoding_module, "PAIRWISE_PATHS", 1):
            result = _agrees_with_brute_force(sla, objective)
        if result.status == "optimal":
            assert result.cuts == 0


    @costly(20)
    @given(small_slas(), st.sampled_from(("traffic", "balance", "processors")))
    def test_common_steps_finds_the_brute_force_optimum(self, sla: Sla, objective: str) -> None:
        """Under libcosim's rule (values cross at common step boundaries) the same laws hold,
        and the MILP's rows are exact: no proposal needs a cut."""
        result = _agrees_with_brute_force(sla, objective, exchange="common-steps")
        assert result.cuts == 0

    @costly(10)
    @given(small_slas(), st.sampled_from(("traffic", "balance")))
    def test_common_steps_pairwise_matches_brute_force(self, sla: Sla, objective: str) -> None:
        """Common-step exchange with every group encoded by pairs of paths."""
        with mock.patch.object(encoding_module, "PAIRWISE_PATHS", 1):
            result = _agrees_with_brute_force(sla, objective, exchange="common-steps")
        assert result.cuts == 0

    @costly(10)
    @given(
        small_slas(),
        st.sampled_from(("traffic", "balance")),
        st.sampled_from((("highs", "none"), ("scip", "auto"), ("scip", "none"))),
    )
    def test_every_solver_path_finds_the_optimum(
        self, sla: Sla, objective: str, path: tuple[str, str]
    ) -> None:
        """HiGHS without the partitioner's warm start, and SCIP with or without it, agree too."""
        pytest.importorskip("pyscipopt")
        _agrees_with_brute_force(sla, objective, solver=path[0], partitioner=path[1])

    @costly(10)
    @given(
        small_slas(),
        st.sampled_from(("traffic", "balance")),
        st.sampled_from(("auto", "none")),
    )
    def test_cpsat_finds_a_valid_mapping_and_claims_no_optimum(
        self, sla: Sla, objective: str, partitioner: str
    ) -> None:
        """CP-SAT's integer model is a restriction of the MILP (this test found optima it
        cuts off): it must still find a valid mapping whenever one exists, never one
        better than the optimum, and never claim optimality or infeasibility by itself."""
        pytest.importorskip("ortools")
        valid = brute_force(sla, 2)
        result = allocate(
            sla, 2, objective=objective, explain=False, solver="cpsat", partitioner=partitioner
        )
        if not valid:
            assert result.status == "infeasible"  # settled by HiGHS, not by CP-SAT
            return
        assert result.sea is not None, result.message
        assert is_valid(sla, result.sea)
        best = min(value(sla, s, objective) for s in valid)
        got = value(sla, result.sea, objective)
        assert got >= best - 1e-6
        if result.status == "optimal":  # only HiGHS, settling a CP-SAT "infeasible", proves it
            assert got == pytest.approx(best, rel=1e-3, abs=1e-6)


def _agrees_with_brute_force(
    sla: Sla,
    objective: str,
    solver: str = "highs",
    partitioner: str = "auto",
    exchange: str = "every-step",
) -> AllocationResult:
    valid = brute_force(sla, 2, exchange)
    result = allocate(
        sla,
        2,
        objective=objective,
        explain=False,
        solver=solver,
        partitioner=partitioner,
        exchange=exchange,
    )
    if not valid:
        assert result.status == "infeasible"
        return result
    assert result.sea is not None, result.message
    assert result.sea.exchange == exchange
    assert is_valid(sla, result.sea)
    best = min(value(sla, s, objective) for s in valid)
    assert value(sla, result.sea, objective) == pytest.approx(best, rel=1e-3, abs=1e-6)
    if objective == "balance" and result.status == "optimal":
        # Lexicographic: the least traffic among the mappings of least max load.
        tied = [s for s in valid if value(sla, s, objective) <= best * (1 + 1e-9) + 1e-12]
        assert traffic(sla, result.sea) == min(traffic(sla, s) for s in tied)
    return result
