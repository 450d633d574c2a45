"""Large-neighbourhood search: the exact MILP on two processors at a time, from a verified mapping.

HiGHS on the whole ``traffic`` MILP of a hundred models never improves on the
partitioner's mapping within a minute (``docs/allocation.md``), but the same
MILP with every model fixed except those of two processors is small: HiGHS
solves it in seconds, from the current mapping as its start. Each proposal
goes through the checker like any other (a violated constraint becomes the
loop's cut, valid for the whole problem); a verified proposal of lower
objective becomes the current mapping, and the next round starts from it.
Processor pairs, then triples, are tried by the dataflows among them, most first.

Each sub-solve frees at most a few dozen models (those with the most dataflows
among the group's processors) and runs to optimality: a node or time cap would make the
answer depend on the machine's speed, and two processors' worth of models
(about 25 on gen100) take HiGHS more than 30 s to prove. The deadline stays a
safety net, which only a run that reaches it can feel.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from itertools import combinations
from typing import Any

from sla_sea.allocator.adapter import solve_milp
from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.loop import SearchLoop
from sla_sea.allocator.milp import Milp
from sla_sea.allocator.problem import AllocationProblem, decode
from sla_sea.allocator.progress import Progress
from sla_sea.allocator.verify import problem_value, traffic, verify
from sla_sea.allocator.warm import Best

#: Seconds a sub-solve may take at most (a safety net; the node cap ends most first).
SUB_SECONDS = 15.0
#: (processors, models freed at most) per stage: the models with the most
#: dataflows among the group's processors are freed; the next stage starts when
#: no group improves at the last one (measured: the triples took gen200 from 271
#: to 270, and gave gen100 nothing).
STAGES = ((2, 20), (2, 30), (3, 30))
#: Groups of three processors or more tried per round (those with the most dataflows).
GROUPS = 12
#: Share of the time left the search may take (the exact search gets the rest).
SHARE = 0.85
#: Without a time limit, the search stops after this many seconds at most.
UNLIMITED = 60.0
#: Below this many model-processor pairs the exact search alone is fast (R-ROSACE
#: is 90): the neighbourhood search runs only above it.
MIN_CELLS = 300


def _boundary(
    problem: AllocationProblem, start: Sequence[float], group: set[str], size: int
) -> set[str]:
    """The ``size`` models of ``group`` with the most dataflows to another of its processors."""
    where = {m: p for (m, p), k in problem.x.items() if start[k] > 0.5}
    cross: dict[str, int] = {}
    for df in problem.sla.dataflows:
        a, b = where[df.producer], where[df.consumer]
        if a != b and a in group and b in group:
            for m in (df.producer, df.consumer):
                cross[m] = cross.get(m, 0) + 1
    rank = {m: i for i, m in enumerate(problem.sla.model_names)}
    ranked = sorted(cross, key=lambda m: (-cross[m], rank[m]))
    return set(ranked[:size])


def _fixed(
    problem: AllocationProblem,
    start: Sequence[float],
    free: set[str],
    models: set[str] | None = None,
) -> Milp:
    """The MILP with the placement, timesteps and order of ``start`` fixed outside ``free``."""
    lower = list(problem.milp.lower)
    upper = list(problem.milp.upper)
    where = {m: p for (m, p), k in problem.x.items() if start[k] > 0.5}
    loose = {m for m, p in where.items() if p in free} if models is None else models

    def fix(k: int) -> None:
        lower[k] = upper[k] = 1.0 if start[k] > 0.5 else 0.0

    for (m, _p), k in problem.x.items():
        if m not in loose:
            fix(k)
    for (p, _t), k in problem.z.items():
        if p not in free:
            fix(k)
    for (a, b), k in problem.order.items():
        if a not in loose and b not in loose:
            fix(k)
    return replace(problem.milp, lower=lower, upper=upper)


def _groups(problem: AllocationProblem, start: Sequence[float], size: int) -> list[tuple[str, ...]]:
    """Groups of ``size`` processors by the dataflows among them (most first, ties by order).

    Every pair; for larger groups only the first :data:`GROUPS`.
    """
    where = {m: p for (m, p), k in problem.x.items() if start[k] > 0.5}
    rank = {p: i for i, p in enumerate(problem.processors)}
    count: dict[tuple[str, str], int] = {}
    for df in problem.sla.dataflows:
        a, b = where[df.producer], where[df.consumer]
        if a != b:
            key = (a, b) if rank[a] < rank[b] else (b, a)
            count[key] = count.get(key, 0) + 1
    weight = {
        group: sum(count.get(pair, 0) for pair in combinations(group, 2))
        for group in combinations(problem.processors, size)
    }
    ranked = sorted(weight, key=lambda g: (-weight[g], [rank[p] for p in g]))
    ranked = [g for g in ranked if weight[g] > 0]
    return ranked if size == 2 else ranked[:GROUPS]


def improve(
    loop: SearchLoop[AllocationProblem], opts: AllocationOptions, *, fresh: bool
) -> dict[str, Any]:
    """Run the search on ``loop``'s verified mapping when it applies; its details.

    It applies to a fresh ``traffic`` search with HiGHS from a completed
    incumbent on more than :data:`MIN_CELLS` model-processor pairs, and takes
    at most :data:`SHARE` of the time left (it stops earlier when no group
    improves). Ctrl-C keeps the best verified mapping (``loop.interrupted``).
    """
    problem = loop.problem
    best, start = loop.best, loop.start
    cells = len(problem.sla.models) * len(problem.processors)
    if not fresh or opts.objective != "traffic" or loop.solver != "highs" or cells < MIN_CELLS:
        return {}
    if best is None or best.objective is None or start is None or loop.interrupted:
        return {}
    t0 = time.perf_counter()
    left = loop.remaining()
    deadline = t0 + (UNLIMITED if left is None else max(0.0, left) * SHARE)
    if loop.progress is not None:
        loop.progress.update("neighbourhood search", loop.shown(best), loop.bound)
    state = _Search(problem, best, start, loop.progress, loop.bound)
    try:
        state.run(deadline)
    except KeyboardInterrupt:
        loop.interrupted = True
    loop.best, loop.start = state.best, state.start
    return {"neighbourhood_solves": state.solves, "neighbourhood_seconds": time.perf_counter() - t0}


@dataclass(slots=True)
class _Search:
    """The search's state (mutable), so that Ctrl-C keeps the last verified mapping."""

    problem: AllocationProblem
    best: Best
    start: tuple[float, ...]
    progress: Progress | None
    bound: float | None
    solves: int = 0

    def run(self, deadline: float) -> None:
        for group, size in STAGES:
            while True:
                found, start, solves = _round(
                    self.problem, self.best, self.start, deadline, (group, size)
                )
                self.solves += solves
                if found is None:
                    break
                self.best, self.start = found, start
                if self.progress is not None:
                    phase = f"neighbourhood search ({self.solves} solves)"
                    shown = problem_value(self.problem, found.sea)
                    self.progress.update(phase, shown, self.bound)
            if time.perf_counter() >= deadline:
                return


def _round(
    problem: AllocationProblem,
    best: Best,
    start: tuple[float, ...],
    deadline: float,
    stage: tuple[int, int],
) -> tuple[Best | None, tuple[float, ...], int]:
    """The first group whose sub-solve improves on ``best``: ``(mapping or None, start, n)``."""
    solves = 0
    group, size = stage
    for procs in _groups(problem, start, group):
        now = time.perf_counter()
        if now >= deadline:
            break
        out = solve_milp(
            _fixed(problem, start, set(procs), _boundary(problem, start, set(procs), size)),
            deadline=min(deadline, now + SUB_SECONDS),
            mip_gap=1e-6,
            start=start,
        )
        solves += 1
        if out.interrupted:
            raise KeyboardInterrupt
        if out.values is None or out.objective is None:
            continue
        if best.objective is None or out.objective >= best.objective - 1e-6:
            continue
        sea = decode(problem, out.values)
        if traffic(problem.sla, sea) > traffic(problem.sla, best.sea):
            continue  # the objective's tie-breaking terms never outweigh a dataflow: a safeguard
        verdict = verify(problem, sea)
        if verdict.errors:
            continue
        if verdict.ok:
            return Best(sea, verdict.report, out.objective), out.values, solves
        for name, nogood in verdict.cuts:  # valid for every mapping: keep them
            problem.cuts += 1
            problem.add_nogood(nogood, f"cut{problem.cuts}[{name}]")
    return None, start, solves
