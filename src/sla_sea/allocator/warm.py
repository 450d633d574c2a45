"""The warm start: the partitioner's verified incumbent, completed into a MILP solution.

``incumbent.py`` gives a checker-verified mapping. Its placement, timesteps and
order fix the MILP's ``x``, ``z`` and precedence binaries; one short solve with
those fixed completes the other variables (delays, profiles, loads), which
gives the mapping's exact MILP objective and a complete starting solution for
the exact search. The incumbent is the best mapping until the solver beats it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Any

from sla_sea.allocator.adapter import solve_milp
from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.incumbent import Incumbent, find_incumbent
from sla_sea.allocator.outcome import MilpOutcome
from sla_sea.allocator.pool import MIN_CELLS as POOL_MIN_CELLS
from sla_sea.allocator.pool import pool_incumbent
from sla_sea.allocator.problem import AllocationProblem
from sla_sea.analysis.checker import check
from sla_sea.analysis.report import Report
from sla_sea.model import Sea, Sla
from sla_sea.optional import MissingDependencyError

#: Share of the time limit the partitioner and its repair may take (gen1000 x 16
#: needs 5 to 15 s on the 2-core machine).
INCUMBENT_SHARE = 0.4
#: Above this many model-processor pairs the exact search is skipped (``solve.MAX_CELLS``).
LARGE_CELLS = 8000
#: Without a time limit, the partitioner's repair stops after this many seconds.
INCUMBENT_SECONDS = 30.0


@dataclass(frozen=True, slots=True)
class Best:
    """A verified mapping, its report and its MILP objective (None: not evaluated)."""

    sea: Sea
    report: Report
    objective: float | None


def complete(
    problem: AllocationProblem, sea: Sea, deadline: float | None, solver: str
) -> MilpOutcome:
    """The MILP solution that encodes ``sea`` (placement, timesteps and order fixed)."""
    lower = list(problem.milp.lower)
    upper = list(problem.milp.upper)

    def fix(k: int, on: bool) -> None:
        lower[k] = upper[k] = 1.0 if on else 0.0

    where = {m: p.name for p in sea.processors for m in p.order}
    # Processors concatenated give a global order consistent with each one.
    rank = {m: i for i, m in enumerate(m for p in sea.processors for m in p.order)}
    for (m, p), k in problem.x.items():
        fix(k, where[m] == p)
    ts = {p.name: p.timestep for p in sea.processors}
    for (p, t), k in problem.z.items():
        fix(k, ts.get(p) == t)
    for (a, b), k in problem.order.items():
        fix(k, rank[a] < rank[b])
    milp = replace(problem.milp, lower=lower, upper=upper)
    return solve_milp(milp, deadline=deadline, mip_gap=1e-9, solver=solver)


def first_incumbent(
    sla: Sla,
    opts: AllocationOptions,
    processors: tuple[str, ...],
    start: float,
    deadline: float | None,
) -> tuple[Incumbent | None, dict[str, Any]]:
    """The partitioner's repaired, verified mapping (before the MILP is even built)."""
    if opts.partitioner == "none":
        return None, {}
    large = len(sla.models) * len(processors) > LARGE_CELLS
    # No exact search will follow a large incumbent (solve.py): it may take the budget.
    share = 0.9 if large else INCUMBENT_SHARE
    budget = INCUMBENT_SECONDS if opts.time_limit is None else opts.time_limit * share
    until = start + budget if deadline is None else min(deadline, start + budget)
    # Measured (docs/allocation.md): KaHIP cuts less; at 1 000 models only METIS's
    # balanced partition was repaired, and KaHIP's failed attempts cost the budget.
    metis_first = large and opts.objective != "traffic"
    auto = ("metis", "kahip") if metis_first else ("kahip", "metis")
    methods = auto if opts.partitioner == "auto" else (opts.partitioner,)
    inc, stopped = None, False
    try:
        cells = len(sla.models) * len(processors)
        if _pooled(opts) and POOL_MIN_CELLS <= cells <= LARGE_CELLS:
            inc, stopped = pool_incumbent(sla, opts, processors, until)
        if inc is None and not stopped:
            inc = find_incumbent(sla, opts, processors, until, methods)
    except MissingDependencyError:
        return None, {"incumbent": "partitioner not installed"}
    flag = {"interrupted": True} if stopped else {}
    if inc is None:
        return None, {"incumbent": "none found", **flag}
    return inc, {
        **flag,
        "incumbent": "found",
        "incumbent_seconds": inc.seconds,
        "partition_cut": inc.partition_cut,
        "incumbent_sea": inc.sea,
    }


def _pooled(opts: AllocationOptions) -> bool:
    """Whether several partitions are repaired (``pool.py``): ``traffic`` under a load bound.

    Not with a requirement the partitioners ignore (``find_incumbent`` returns None then too).
    """
    if opts.pinned or opts.together or opts.apart or opts.timesteps:
        return False
    return (
        opts.objective == "traffic"
        and opts.load_bound is not None
        and opts.partitioner in ("auto", "kahip")
    )


def warm_start(
    sla: Sla,
    problem: AllocationProblem,
    inc: Incumbent | None,
    deadline: float | None,
    solver: str,
) -> tuple[Best | None, tuple[float, ...] | None, dict[str, Any]]:
    """``(best so far, complete MILP start, details)`` from the incumbent (or Nones)."""
    if inc is None:
        return None, None, {}
    report = check(sla, inc.sea)
    if solver == "none":
        return Best(inc.sea, report, None), None, {}
    t0 = time.perf_counter()
    done = complete(problem, inc.sea, deadline, solver)
    details: dict[str, Any] = {"completion_seconds": time.perf_counter() - t0}
    if done.interrupted:
        details["interrupted"] = True
    if done.values is None:
        return Best(inc.sea, report, None), None, details
    start_values = done.values if solver in ("highs", "cpsat") else None
    return Best(inc.sea, report, done.objective), start_values, details
