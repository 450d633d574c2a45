"""Valid inequalities for ``traffic`` under a load bound, in the space of model pairs.

The assignment formulation's linear relaxation is weak for graph partitioning:
``x[m, p] = 1/|P|`` everywhere makes every ``same`` sum 1, so every dataflow
local and the bound 0. These families work on ``same[i, j]``, "``i`` and ``j``
share a processor", for the pairs that are joined by a dataflow (the
objective's own sums) and for the pairs two dataflows apart (new continuous
variables), as the partitioning literature does (Chopra and Rao, "The
partition problem", 1993; Ferreira, Martin, de Souza, Weismantel and Wolsey,
node-capacitated graph partitioning, 1998):

* ``add_triangles``: transitivity on every path ``i - j - k`` of the
  dataflow graph;
* ``add_stars``: the load bound seen from one model (its processor-mates fit
  in what it leaves).

Together they put the uniform point out of reach (``same = 1`` on two
dataflows forces the pair two apart into the star). Each is valid for every
feasible mapping, with ``same`` set to the exact indicator
(``tests/property/test_allocator_pairs.py`` checks that against brute force).
In the MILP (``add_pair_families``) they make HiGHS's root LP far too slow, so
they are off there by default (``MILP_MAX_MODELS``); alone, over the pairs,
they give the ``traffic`` bound of ``pairs_bound.py`` (``docs/allocation.md``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping

from sla_sea.allocator.families import Pair, Rows, pair
from sla_sea.allocator.milp import Milp
from sla_sea.model import Sla

#: The families ``build_problem`` adds (the benchmark switches them to measure).
FAMILIES: tuple[str, ...] = ("triangles", "stars")
#: Up to this many models the MILP gets the rows: none by default. Measured
#: (``benchmarks/bench_traffic_cuts.py``, shared 2-core machine): on gen100 x 8
#: HiGHS's root LP with them takes 130 s against 2 s without, so the root bound
#: never arrives within the budget; on R-ROSACE (15 models, proven optimal in
#: well under a second either way) they only add time. Their bound comes from
#: ``pairs_bound.py`` instead, which solves them without the placement.
MILP_MAX_MODELS = 0
#: Above this many paths of two dataflows, the rows are left out (size gate).
MAX_PATHS2 = 40_000

#: A pair's "same processor" as coefficients over the MILP's variables.
PairExpr = Callable[[Pair], Mapping[int, float]]


def applies(b: Rows, feasibility: bool, near: object) -> bool:
    """The MILP gets the rows for ``traffic`` under a load bound, up to ``MILP_MAX_MODELS``."""
    return (
        not feasibility
        and near is None
        and b.opts.objective == "traffic"
        and b.opts.load_bound is not None
        and len(b.models) <= MILP_MAX_MODELS
    )


def neighbours(sla: Sla) -> dict[str, list[str]]:
    """Each model's dataflow neighbours (either direction, no self-loop), in rank order."""
    rank = {m: i for i, m in enumerate(sla.model_names)}
    adj: dict[str, set[str]] = {m: set() for m in sla.model_names}
    for df in sla.dataflows:
        if df.producer != df.consumer:
            adj[df.producer].add(df.consumer)
            adj[df.consumer].add(df.producer)
    return {m: sorted(ns, key=rank.__getitem__) for m, ns in adj.items()}


def two_paths(adj: Mapping[str, list[str]]) -> list[tuple[str, str, str]]:
    """Every path ``i - j - k`` of two dataflows as ``(i, j, k)``, ``i`` before ``k``;
    empty above ``MAX_PATHS2``."""
    if sum(len(ns) * (len(ns) - 1) // 2 for ns in adj.values()) > MAX_PATHS2:
        return []
    return [(i, j, k) for j, ns in adj.items() for a, i in enumerate(ns) for k in ns[a + 1 :]]


def add_triangles(
    milp: Milp,
    paths: Iterable[tuple[str, str, str]],
    rank: Mapping[str, int],
    expr: PairExpr,
    rotations: bool = False,
) -> None:
    """Transitivity: ``same[i,j] + same[j,k] - same[i,k] <= 1`` for each path ``i - j - k``.

    Valid: if ``i`` and ``j`` share a processor and ``j`` and ``k`` do, so do
    ``i`` and ``k``; every other case has left side at most 1. The three
    rotations of a triangle of dataflows come from its three middle models;
    ``rotations`` adds the other two of every path's triple too (once each).

    Alone it leaves the relaxation's bound where it was (the uniform point has
    every ``same`` at 1 and satisfies it); with the stars it lifts it.
    """
    seen: set[tuple[Pair, str]] = set()
    for i, j, k in paths:
        sides = (pair(rank, i, j), pair(rank, j, k), pair(rank, i, k))
        tops = ((0, 1, 2), (0, 2, 1), (1, 2, 0)) if rotations else ((0, 1, 2),)
        for p1, p2, neg in tops:
            key = (sides[neg], (k, i, j)[neg])  # the negated side and its opposite model
            if rotations and key in seen:
                continue
            seen.add(key)
            row: dict[int, float] = {}
            for side, sign in ((sides[p1], 1.0), (sides[p2], 1.0), (sides[neg], -1.0)):
                for v, c in expr(side).items():
                    row[v] = row.get(v, 0.0) + sign * c
            milp.add(row, None, 1, f"triangle[{i},{j},{k}]")


def add_stars(
    milp: Milp,
    exprs: Mapping[Pair, Mapping[int, float]],
    loads: Mapping[str, float],
    bound: float,
    models: Iterable[str],
) -> None:
    """Capacity seen from model ``i``: ``sum_j l_j same[i,j] <= U - l_i`` over ``i``'s pairs.

    Valid: the models sharing ``i``'s processor, ``i`` included, load it by at
    most ``U``, and the pairs present are some of them. Built after the
    triangles, so that it covers the pairs two dataflows apart as well.
    """
    rows: dict[str, dict[int, float]] = {m: {} for m in models}
    for (i, j), expr in exprs.items():
        for m, other in ((i, j), (j, i)):
            w = loads[other]
            if w:
                row = rows[m]
                for v, c in expr.items():
                    row[v] = row.get(v, 0.0) + w * c
    for m, row in rows.items():
        if row:
            milp.add(row, None, bound - loads[m], f"star[{m}]")


def pair_expr(b: Rows, k: Pair) -> Mapping[int, float]:
    """``same[k]`` as coefficients: the objective's sum, or a new variable in [0, 1].

    A new variable has no row tying it to ``x``: each row above bounds it from
    below (a triangle's third side) or uses it in a sum under an upper bound,
    so the exact indicator of any feasible mapping satisfies them.
    """
    if k not in b.same:
        b.same[k] = {b.milp.var(f"same[{k[0]},{k[1]}]", binary=False): 1.0}
    return b.same[k]


def add_pair_families(b: Rows) -> None:
    """The families of ``FAMILIES`` on the MILP of ``b``, in a fixed order."""
    paths = two_paths(neighbours(b.sla))
    if "triangles" in FAMILIES:
        add_triangles(b.milp, paths, b.rank, lambda k: pair_expr(b, k))
    if "stars" in FAMILIES and b.opts.load_bound is not None:
        add_stars(b.milp, b.same, b.loads, b.opts.load_bound, b.models)
