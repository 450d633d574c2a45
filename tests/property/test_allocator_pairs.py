"""The pair families of ``traffic`` under a load bound (``allocator/pairs.py``).

Laws:
- validity: every placement that respects the load bound satisfies every
  triangle and star row, with each ``same`` variable at its exact indicator
  (brute force over all placements of small random systems); the pair LP's
  bound never exceeds the least traffic of those placements;
- strength: on a hand-worked path of three models the rows raise the MILP's
  linear relaxation bound from 1/2 to the optimum, 1, and the pair LP gives 1;
- with the rows in the MILP (forced on: they are off by default), the allocator
  still finds the brute-force optimum, on every solver path (slow).
"""

from __future__ import annotations

import itertools
from unittest import mock

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sla_sea.model import Dataflow, Model, Port, Sla

pytest.importorskip("cvxpy")

from sla_sea.allocator import allocate, pairs
from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.milp import Milp
from sla_sea.allocator.pairs import neighbours, two_paths
from sla_sea.allocator.pairs_bound import PairLp, Solver, pair_bound
from sla_sea.allocator.problem import build_problem
from sla_sea.allocator.verify import max_load, traffic
from tests.property.test_allocator_bruteforce import brute_force, small_slas

pytestmark = pytest.mark.property


@st.composite
def loaded_graphs(draw: st.DrawFn) -> tuple[Sla, float, int]:
    """4-6 models with loads, a random dataflow graph, a load bound, 2-3 processors."""
    n = draw(st.integers(4, 6))
    edges = draw(
        st.lists(
            st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)).filter(lambda e: e[0] != e[1]),
            min_size=2,
            max_size=10,
            unique=True,
        )
    )
    costs = [draw(st.sampled_from((None, 1.0, 2.0, 3.0, 4.0))) for _ in range(n)]
    inputs: dict[int, list[str]] = {i: [] for i in range(n)}
    dfs = []
    for a, b in edges:
        inputs[b].append(f"i{len(inputs[b])}")
        dfs.append(Dataflow(f"m{a}", "o", f"m{b}", inputs[b][-1]))
    models = tuple(
        Model(f"m{i}", 10, 0, tuple(Port(p) for p in inputs[i]), (Port("o"),), cost=costs[i])
        for i in range(n)
    )
    bound = draw(st.sampled_from((0.3, 0.4, 0.5, 0.6, 0.8)))
    return Sla("g", "ms", models, tuple(dfs), ()), bound, draw(st.integers(2, 3))


def _pair_rows(milp: Milp) -> list[tuple[dict[int, float], float | None, float | None, str]]:
    return [r for r in milp.rows if r[3].startswith(("triangle[", "star["))]


def _exact_values(milp: Milp, place: dict[str, str]) -> dict[int, float]:
    """The ``same`` variables of the pair rows at their exact indicators under ``place``."""
    out: dict[int, float] = {}
    for name, k in milp.index.items():
        if name.startswith("same["):
            parts = name[len("same[") : -1].split(",")
            together = place[parts[0]] == place[parts[1]]
            on = len(parts) == 2 or place[parts[0]] == parts[2]
            out[k] = float(together and on)
    return out


class TestPairFamilies:
    @settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(loaded_graphs())
    def test_no_feasible_placement_is_cut_off(self, case: tuple[Sla, float, int]) -> None:
        """Every placement within the load bound satisfies every triangle and star row."""
        sla, bound, k = case
        opts = AllocationOptions(processors=k, objective="traffic", load_bound=bound)
        procs = opts.processor_names
        with mock.patch.object(pairs, "MILP_MAX_MODELS", 100):
            milp = build_problem(sla, opts, procs).milp
        rows = _pair_rows(milp)
        # One triangle row per path of two dataflows (its middle model, two neighbours).
        nbrs = {m: set() for m in sla.model_names}
        for df in sla.dataflows:
            nbrs[df.producer].add(df.consumer)
            nbrs[df.consumer].add(df.producer)
        paths2 = sum(len(v) * (len(v) - 1) // 2 for v in nbrs.values())
        assert sum(r[3].startswith("triangle[") for r in rows) == paths2
        loads = {m.name: (m.cost or 0.0) / m.period for m in sla.models}
        least: int | None = None
        for assign in itertools.product(procs, repeat=len(sla.models)):
            place = dict(zip(sla.model_names, assign, strict=True))
            if any(
                sum(loads[m] for m in place if place[m] == p) > bound + 1e-9 for p in procs
            ):
                continue
            cut = sum(place[d.producer] != place[d.consumer] for d in sla.dataflows)
            least = cut if least is None else min(least, cut)
            values = _exact_values(milp, place)
            for coeffs, _lo, hi, name in rows:
                assert hi is not None
                lhs = sum(c * values[v] for v, c in coeffs.items())
                assert lhs <= hi + 1e-9, (name, place)
        lp = pair_bound(sla, opts, None)
        if least is not None and lp is not None:
            assert lp <= least

    def test_the_rows_raise_a_hand_worked_bound(self) -> None:
        """Path a -> b -> c, loads 0.5 each, bound 1, two processors: LP 1/2 becomes 1.

        Without the rows (symmetry puts ``a`` on ``lp1``): ``b`` half on each
        processor, ``c`` the other way round: ``same[a,b] = 1/2``,
        ``same[b,c] = 1/2 + 1/2``, load of ``lp1`` ``0.5 + 0.25 + 0.25 <= 1``;
        traffic ``2 - 3/2 = 1/2``, and no point does better (``same[a,b] = t``
        and ``same[b,c] <= 2 min(t, 1 - t)`` under ``lp1``'s load). With the
        star of ``b``, ``0.5 same[a,b] + 0.5 same[b,c] <= 1 - 0.5``, so at most
        one dataflow is local: the bound is 1, the optimum (``a, b`` together).
        """
        scipy_optimize = pytest.importorskip("scipy.optimize")
        models = (
            Model("a", 10, 0, (), (Port("o"),), cost=5.0),
            Model("b", 10, 0, (Port("i"),), (Port("o"),), cost=5.0),
            Model("c", 10, 0, (Port("i"),), (), cost=5.0),
        )
        dfs = (Dataflow("a", "o", "b", "i"), Dataflow("b", "o", "c", "i"))
        sla = Sla("path", "ms", models, dfs, ())
        opts = AllocationOptions(processors=2, objective="traffic", load_bound=1.0)

        def bound(families: tuple[str, ...]) -> float:
            with (
                mock.patch.object(pairs, "FAMILIES", families),
                mock.patch.object(pairs, "MILP_MAX_MODELS", 100),
            ):
                milp = build_problem(sla, opts, opts.processor_names).milp
            return _traffic_lp(milp, scipy_optimize)

        assert bound(()) == pytest.approx(0.5)
        assert bound(("triangles", "stars")) == pytest.approx(1.0)
        assert pair_bound(sla, opts, None) == 1
        found = allocate(sla, 2, objective="traffic", load_bound=1.0, explain=False)
        assert found.objective_value == 1

    def test_triangles_let_the_stars_see_two_dataflows_away(self) -> None:
        """Path a - b - c - d - e, loads 0.2, bound 0.6 (three models a processor): 0 becomes 1.

        Stars over the dataflows alone never bind (each model has at most two
        neighbours, and ``0.2 * 2 <= 0.6 - 0.2``): every ``same`` at 1 is
        feasible, bound 0. The triangles of ``a-b-c``, ``b-c-d``, ``c-d-e`` then
        force ``same[a,c] >= same[a,b] + same[b,c] - 1`` (and so for ``b,d`` and
        ``c,e``), which the star of ``c`` counts:
        ``same[b,c] + same[c,d] + same[a,c] + same[c,e] <= 2``. With
        ``same[a,b] = same[d,e] = s`` and ``same[b,c] = same[c,d] = t``, the star
        gives ``2t + 2 max(0, s + t - 1) <= 2``, so at most ``2s + 2t <= 3``
        dataflows are local (``s = 1``, ``t = 1/2``): bound 1, the optimum
        (``a, b, c`` on one processor, ``d, e`` on the other).
        """
        names = "abcde"
        models = tuple(
            Model(m, 10, 0, (Port("i"),) if m != "a" else (), (Port("o"),), cost=2.0)
            for m in names
        )
        dfs = tuple(Dataflow(p, "o", c, "i") for p, c in itertools.pairwise(names))
        sla = Sla("path5", "ms", models, dfs, ())
        stars_only = PairLp(sla, 0.6)
        got = Solver().solve(stars_only.milp, None)
        assert got is not None and got[0] == pytest.approx(0.0, abs=1e-6)
        both = PairLp(sla, 0.6)
        both.add(two_paths(neighbours(sla)))
        got = Solver().solve(both.milp, None)
        assert got is not None and got[0] == pytest.approx(1.0, abs=1e-6)
        opts = AllocationOptions(processors=2, objective="traffic", load_bound=0.6)
        assert pair_bound(sla, opts, None) == 1
        found = allocate(sla, 2, objective="traffic", load_bound=0.6, explain=False)
        assert found.objective_value == 1

    @pytest.mark.slow
    @settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(
        small_slas(),
        st.sampled_from((0.1, 0.2, 0.3, 0.5)),
        st.sampled_from(
            (("highs", "auto"), ("highs", "none"), ("scip", "auto"), ("scip", "none"))
        ),
    )
    def test_traffic_under_a_load_bound_is_the_brute_force_optimum(
        self, sla: Sla, bound: float, path: tuple[str, str]
    ) -> None:
        """With the rows, every solver path that proves optima finds the least traffic."""
        if path[0] == "scip":
            pytest.importorskip("pyscipopt")
        valid = [s for s in brute_force(sla, 2) if max_load(sla, s) <= bound + 1e-9]
        with mock.patch.object(pairs, "MILP_MAX_MODELS", 100):
            result = allocate(
                sla, 2, objective="traffic", load_bound=bound, explain=False,
                solver=path[0], partitioner=path[1],
            )
        if not valid:
            assert result.status == "infeasible"
            return
        assert result.sea is not None, result.message
        assert traffic(sla, result.sea) == min(traffic(sla, s) for s in valid)


def _traffic_lp(milp: Milp, scipy_optimize: object) -> float:
    """The linear relaxation's least traffic (the ``same`` terms of the objective only)."""
    import numpy as np

    n = len(milp.names)
    cost = np.zeros(n)
    for k, v in milp.objective.items():
        if milp.names[k].startswith("same["):
            cost[k] = v
    a_ub, b_ub, a_eq, b_eq = [], [], [], []
    for coeffs, lo, hi, _ in milp.rows:
        row = np.zeros(n)
        for k, v in coeffs.items():
            row[k] = v
        if lo is not None and hi is not None and lo == hi:
            a_eq.append(row)
            b_eq.append(hi)
            continue
        if hi is not None:
            a_ub.append(row)
            b_ub.append(hi)
        if lo is not None:
            a_ub.append(-row)
            b_ub.append(-lo)
    res = scipy_optimize.linprog(  # type: ignore[attr-defined]
        cost, A_ub=np.array(a_ub), b_ub=b_ub, A_eq=np.array(a_eq) if a_eq else None,
        b_eq=b_eq or None, bounds=list(zip(milp.lower, milp.upper, strict=True)), method="highs",
    )
    assert res.status == 0
    # The constant counts the dataflows between two models (no order terms here).
    return float(res.fun) + round(milp.constant)
