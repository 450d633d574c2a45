"""A ``traffic`` bound from the pair families alone: a linear program over model pairs.

Variables ``same[i, j]`` in [0, 1] for the pairs joined by a dataflow and the
pairs two dataflows apart; rows: the triangles of every path of two dataflows
(all three rotations) and the capacity stars of ``pairs.py``; objective: the
dataflows between two models minus their ``same``. Every mapping within the
load bound gives a feasible point (each ``same`` at its exact indicator), so
the optimum is a lower bound on its traffic; timing is ignored, so it bounds
the allocation too. Traffic is a whole number, so the bound is rounded up.

Then rounds of separation: the triangles ``i - j - k`` with ``i - j`` a
dataflow and ``k`` two dataflows from ``j`` (pairs up to three apart) that the
last optimum violates are added, with their new pairs (the stars grow with
them), and the LP solved again, until none is violated, a round gains less
than ``GAIN``, or the time is up.
Every round's optimum is a bound (its rows are valid), and they only rise.

It is the MILP's own relaxation with the placement variables projected out,
and much smaller: on the generated systems its first round solves in 0.2-9 s
where the MILP with the same rows needs minutes for its root LP
(``docs/allocation.md``). HiGHS's interior-point method, called directly.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Mapping

from sla_sea.allocator.adapter import _swallow_highs_banner
from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.encoding import model_load
from sla_sea.allocator.families import Pair, pair
from sla_sea.allocator.milp import Milp
from sla_sea.allocator.pairs import add_stars, add_triangles, neighbours, two_paths
from sla_sea.model import Sla
from sla_sea.optional import require

#: Above this many paths of two dataflows the bound is skipped: gen1000 (29 277)
#: did not finish its first LP within its share (33 s in all, against 15 s without
#: it), gen200 (5 527) solves it in 1-9 s (shared 2-core machine).
MAX_PATHS = 12_000
#: Share of the time limit the bound may take (HiGHS's own limit).
SHARE = 0.25
#: Rounding slack: an LP optimum within this of a whole number counts as it (far
#: above the interior point's tolerance, 1e-8 relative, so the rounding stays valid).
EPS = 1e-3
#: A triangle is separated when violated by more than this.
VIOLATION = 1e-3
#: At most this many triangles are added per round (the most violated first).
PER_ROUND = 5_000
#: A round that raises the bound by less than this is the last.
GAIN = 0.5
#: Separation rounds after the first solve.
ROUNDS = 8
#: Crossover after the interior point (a vertex is not needed).
CROSSOVER = "off"

Triple = tuple[str, str, str]


class PairLp:
    """The linear program over a growing set of triangles, kept as a :class:`Milp`."""

    def __init__(self, sla: Sla, bound: float) -> None:
        models = sla.model_names
        self.rank = {m: i for i, m in enumerate(models)}
        self.loads = {m: model_load(sla, m) for m in models}
        self.milp = Milp()
        self.var: dict[Pair, int] = {}
        self.star: dict[str, int] = {}
        for df in sla.dataflows:
            if df.producer != df.consumer:
                self.milp.cost({self.pair_var(pair(self.rank, df.producer, df.consumer)): -1.0})
                self.milp.constant += 1
        add_stars(self.milp, {k: {v: 1.0} for k, v in self.var.items()}, self.loads, bound, models)
        have = {name[len("star[") : -1] for *_, name in self.milp.rows}
        for m in models:
            if m not in have:
                self.milp.add({}, None, bound - self.loads[m], f"star[{m}]")
        self.star = {name[len("star[") : -1]: r for r, (*_, name) in enumerate(self.milp.rows)}

    def pair_var(self, k: Pair) -> int:
        """``same[k]``'s variable; a new one enters the stars of both its models."""
        if k not in self.var:
            v = self.milp.var(f"same[{k[0]},{k[1]}]", binary=False)
            self.var[k] = v
            for m, other in ((k[0], k[1]), (k[1], k[0])):
                if self.star and self.loads[other]:
                    self.milp.rows[self.star[m]][0][v] = self.loads[other]
        return self.var[k]

    def add(self, triples: Iterable[Triple]) -> None:
        add_triangles(self.milp, triples, self.rank, lambda k: {self.pair_var(k): 1.0}, True)


def pair_bound(sla: Sla, opts: AllocationOptions, deadline: float | None) -> float | None:
    """The bound for ``traffic`` under ``opts.load_bound``; None without one, time, or optimum."""
    if opts.objective != "traffic" or opts.load_bound is None:
        return None
    stop = None
    if deadline is not None:
        left = deadline - time.perf_counter()
        stop = time.perf_counter() + min(left / 2, SHARE * (opts.time_limit or left))
    adj = neighbours(sla)
    triples = two_paths(adj)
    if len(triples) > MAX_PATHS:
        return None
    lp = PairLp(sla, opts.load_bound)
    have = set(triples)
    lp.add(triples)
    solver = Solver()
    best: float | None = None
    for _ in range(ROUNDS + 1):
        limit = None if stop is None else stop - time.perf_counter()
        if limit is not None and limit < 0.2:
            break
        got = solver.solve(lp.milp, limit)
        if got is None:
            break
        value, values = got
        if best is not None and value < best + GAIN:
            best = max(best, value)
            break
        best = value if best is None else max(best, value)
        more = violated(adj, lp.rank, {k: values[v] for k, v in lp.var.items()}, have)
        if not more:
            break
        lp.add(more)
    return None if best is None else float(max(0, math.ceil(best - EPS)))


def violated(
    adj: Mapping[str, list[str]],
    rank: Mapping[str, int],
    same: Mapping[Pair, float],
    have: set[Triple],
) -> list[Triple]:
    """Triangles ``i - j - k`` (``i - j`` a dataflow, ``k`` two from ``j``) the point violates.

    A pair with no variable yet counts 0 (its row would bound it from below).
    """
    found: list[tuple[float, Triple]] = []
    for j, ns in adj.items():
        far = {k for n in ns for k in adj[n] if k != j}
        for i in ns:
            sij = same.get(pair(rank, i, j), 0.0)
            for k in far:
                if k == i:
                    continue
                excess = sij + same.get(pair(rank, j, k), 0.0) - same.get(pair(rank, i, k), 0.0)
                t = (i, j, k) if rank[i] < rank[k] else (k, j, i)
                if excess > 1 + VIOLATION and t not in have:
                    found.append((excess, t))
    found.sort(key=lambda e: (-e[0], rank[e[1][0]], rank[e[1][1]], rank[e[1][2]]))
    out: list[Triple] = []
    for _, t in found:
        if t not in have:
            have.add(t)
            out.append(t)
            if len(out) >= PER_ROUND:
                break
    return out


class Solver:
    """One HiGHS model, grown between solves (interior point each time: warm dual simplex
    was slower here, 12 s against 4.5 s for gen100's second round)."""

    def __init__(self) -> None:
        self.highspy = require("highspy", purpose="the allocator")
        self.np = require("numpy", purpose="the allocator")
        _swallow_highs_banner()
        self.h = self.highspy.Highs()
        self.h.setOptionValue("output_flag", False)
        self.h.setOptionValue("solver", "ipm")
        # No vertex is needed (the separation reads any optimum): no crossover.
        self.h.setOptionValue("run_crossover", CROSSOVER)
        self.h.setOptionValue("random_seed", 0)
        self.cols = 0
        self.rows = 0

    def solve(self, milp: Milp, limit: float | None) -> tuple[float, list[float]] | None:
        """The optimum and solution of the all-continuous ``milp`` (its new parts pushed)."""
        h, np, inf = self.h, self.np, self.highspy.kHighsInf
        if limit is not None:
            # HiGHS's clock runs across the solves of one model.
            h.setOptionValue("time_limit", float(h.getRunTime() + limit))
        n, old = len(milp.names), self.cols
        if n > old:
            new = np.arange(old, n, dtype=np.int32)
            h.addVars(n - old, np.array(milp.lower[old:]), np.array(milp.upper[old:]))
            cost = [milp.objective.get(k, 0.0) for k in range(old, n)]
            h.changeColsCost(len(new), new, np.array(cost))
            # New pairs enter rows already pushed (the stars).
            for r in range(self.rows):
                for k, v in milp.rows[r][0].items():
                    if k >= old:
                        h.changeCoeff(r, k, v)
        starts: list[int] = []
        index: list[int] = []
        value: list[float] = []
        upper: list[float] = []
        for coeffs, _lo, hi, _name in milp.rows[self.rows :]:
            starts.append(len(index))
            index.extend(coeffs)
            value.extend(coeffs.values())
            upper.append(inf if hi is None else hi)
        if upper:
            h.addRows(
                len(upper), np.full(len(upper), -inf), np.array(upper), len(index),
                np.array(starts, dtype=np.int32), np.array(index, dtype=np.int32),
                np.array(value),
            )
        self.cols, self.rows = n, len(milp.rows)
        h.run()
        if h.getModelStatus() != self.highspy.HighsModelStatus.kOptimal:
            return None
        optimum = float(h.getInfo().objective_function_value) + milp.constant
        return optimum, [float(v) for v in h.getSolution().col_value]
