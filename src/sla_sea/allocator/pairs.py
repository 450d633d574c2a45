"""Valid inequalities for ``traffic`` under a load bound, in the space of model pairs.

The assignment formulation's linear relaxation is weak for graph partitioning:
``x[m, p] = 1/|P|`` everywhere makes every ``same`` sum 1, so every dataflow
local and the bound 0. These families work on ``same[i, j]``, "``i`` and ``j``
share a processor", for the pairs that are joined by a dataflow (the
objective's own sums) and for the pairs two dataflows apart (new continuous
variables), as the partitioning literature does (Chopra and Rao, "The
partition problem", 1993; Ferreira, Martin, de Souza, Weismantel and Wolsey,
node-capacitated graph partitioning, 1998):

* ``add_pair_triangles``: transitivity on every path ``i - j - k`` of the
  dataflow graph;
* ``add_pair_stars``: the load bound seen from one model (its processor-mates
  fit in what it leaves).

Together they put the uniform point out of reach (``same = 1`` on two
dataflows forces the pair two apart into the star); on the generated 100-model
system they raise the root bound from 14.8 to about 106 (``docs/allocation.md``).
Each is valid for every feasible mapping, with ``same`` set to the exact
indicator; ``tests/property/test_allocator_pairs.py`` checks that against brute
force.
"""

from __future__ import annotations

from collections.abc import Mapping

from sla_sea.allocator.families import Pair, Rows, pair

#: The families ``build_problem`` adds (the benchmark switches them to measure).
FAMILIES: tuple[str, ...] = ("triangles", "stars")
#: Above this many paths of two dataflows, the rows are left out (size gate).
MAX_PATHS2 = 20_000


def applies(b: Rows, feasibility: bool, near: object) -> bool:
    """The families serve ``traffic`` under a load bound, and only there."""
    return (
        not feasibility
        and near is None
        and b.opts.objective == "traffic"
        and b.opts.load_bound is not None
    )


def neighbours(b: Rows) -> dict[str, list[str]]:
    """Each model's dataflow neighbours (either direction, no self-loop), in rank order."""
    adj: dict[str, set[str]] = {m: set() for m in b.models}
    for df in b.sla.dataflows:
        if df.producer != df.consumer:
            adj[df.producer].add(df.consumer)
            adj[df.consumer].add(df.producer)
    return {m: sorted(ns, key=b.rank.__getitem__) for m, ns in adj.items()}


def pair_expr(b: Rows, k: Pair) -> Mapping[int, float]:
    """``same[k]`` as coefficients: the objective's sum, or a new variable in [0, 1].

    A new variable has no row tying it to ``x``: each row below only bounds it
    from below (triangles) or uses it with a positive coefficient under an upper
    bound (stars), so the exact indicator of any feasible mapping satisfies them.
    """
    if k not in b.same:
        b.same[k] = {b.milp.var(f"same[{k[0]},{k[1]}]", binary=False): 1.0}
    return b.same[k]


def add_pair_triangles(b: Rows, adj: Mapping[str, list[str]]) -> int:
    """Transitivity: ``same[i,j] + same[j,k] - same[i,k] <= 1`` for each path ``i - j - k``.

    Valid: if ``i`` and ``j`` share a processor and ``j`` and ``k`` do, so do
    ``i`` and ``k``; every other case has left side at most 1. The three
    rotations of a triangle of dataflows come from its three middle models.
    Returns the number of rows (0 when the graph has more than ``MAX_PATHS2``
    such paths).

    Alone it leaves the relaxation's bound where it was (the uniform point has
    every ``same`` at 1 and satisfies it); with the stars it lifts it.
    """
    n_paths = sum(len(ns) * (len(ns) - 1) // 2 for ns in adj.values())
    if n_paths > MAX_PATHS2:
        return 0
    milp = b.milp
    for j in b.models:
        ns = adj[j]
        for a_i, i in enumerate(ns):
            for k in ns[a_i + 1 :]:
                row: dict[int, float] = {}
                for key, sign in ((pair(b.rank, i, j), 1.0), (pair(b.rank, j, k), 1.0)):
                    for v, c in pair_expr(b, key).items():
                        row[v] = row.get(v, 0.0) + sign * c
                for v, c in pair_expr(b, pair(b.rank, i, k)).items():
                    row[v] = row.get(v, 0.0) - c
                milp.add(row, None, 1, f"triangle[{i},{j},{k}]")
    return n_paths


def add_pair_stars(b: Rows) -> None:
    """Capacity seen from model ``i``: ``sum_j l_j same[i,j] <= U - l_i`` over ``i``'s pairs.

    Valid: the models sharing ``i``'s processor, ``i`` included, load it by at
    most ``U``, and the pairs present are some of them. Run after the
    triangles, so that it covers the pairs two dataflows apart as well.
    """
    bound = b.opts.load_bound
    if bound is None:
        return
    rows: dict[str, dict[int, float]] = {m: {} for m in b.models}
    for (i, j), expr in b.same.items():
        for m, other in ((i, j), (j, i)):
            w = b.loads[other]
            if w:
                row = rows[m]
                for v, c in expr.items():
                    row[v] = row.get(v, 0.0) + w * c
    for m in b.models:
        if rows[m]:
            b.milp.add(rows[m], None, bound - b.loads[m], f"star[{m}]")


def add_pair_families(b: Rows) -> None:
    """The families of ``FAMILIES``, in a fixed order."""
    adj = neighbours(b)
    if "triangles" in FAMILIES:
        add_pair_triangles(b, adj)
    if "stars" in FAMILIES:
        add_pair_stars(b)
