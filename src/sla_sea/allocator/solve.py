"""The allocation use case: incumbent, MILP, verification loop, second stage, explanation.

``allocate`` finds the partitioner's verified incumbent (``warm.py``), builds
the MILP (``problem.py``), runs the propose-verify-cut loop (``loop.py``) from
that start, and, for ``balance``, a second stage that minimises traffic at the
least load; when no mapping exists, ``explain.py`` names the conflict. cvxpy
and the solvers are imported on demand (``adapter.py``), so that checking never
pays for them.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from typing import Any

from sla_sea.allocator.bounds import first_bound
from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.explain import explain as explain_conflict
from sla_sea.allocator.explain import phrase
from sla_sea.allocator.incumbent import Incumbent
from sla_sea.allocator.loop import SearchLoop
from sla_sea.allocator.neighbourhood import improve
from sla_sea.allocator.problem import (
    AllocationError,
    AllocationProblem,
    build_problem,
    validate_request,
)
from sla_sea.allocator.progress import Progress
from sla_sea.allocator.repair import distance, moves
from sla_sea.allocator.result import ERROR, FEASIBLE, INFEASIBLE, OPTIMAL, UNKNOWN, AllocationResult
from sla_sea.allocator.verify import max_load, primary_value, traffic
from sla_sea.allocator.warm import LARGE_CELLS, first_incumbent, warm_start
from sla_sea.analysis.report import Report
from sla_sea.model import Constraint, Sea, Sla

#: Above this many model-processor pairs (with a time limit and a verified
#: incumbent), the exact search is skipped: gen1000 x 16 is 16 000.
MAX_CELLS = LARGE_CELLS
_Loop = SearchLoop[AllocationProblem]


def _processors(opts: AllocationOptions, near: Sea | None) -> tuple[str, ...]:
    if near is None:
        return opts.processor_names
    names = [p.name for p in near.processors]
    want = opts.processors if isinstance(opts.processors, int) else len(opts.processors)
    if not isinstance(opts.processors, int):
        names.extend(p for p in opts.processors if p not in names)
    k = 1
    while len(names) < want:
        cand = f"lp{k}"
        if cand not in names:
            names.append(cand)
        k += 1
    return tuple(names)


def allocate_with(
    sla: Sla,
    opts: AllocationOptions,
    *,
    near: Sea | None = None,
    explain: bool = True,
    progress: Progress | None = None,
) -> AllocationResult:
    """:func:`allocate` with a complete :class:`AllocationOptions`.

    ``balance`` is lexicographic: once the least maximum load is proven, a
    second search minimises the traffic among the mappings with that load.
    """
    start = time.perf_counter()
    first = _allocate_once(sla, opts, near=near, explain=explain, progress=progress)
    if near is not None or opts.objective != "balance" or first.status != OPTIMAL:
        return first
    value = first.objective_value
    left = None if opts.time_limit is None else opts.time_limit - (time.perf_counter() - start)
    if value is None or (left is not None and left <= 1.0):
        return first
    bound = value * (1 + 1e-9) + 1e-12
    if opts.load_bound is not None:
        bound = min(bound, opts.load_bound)
    second = _allocate_once(
        sla,
        replace(opts, objective="traffic", load_bound=bound, time_limit=left),
        near=None,
        explain=False,
        progress=progress,
        seed=first.sea,
    )
    if second.sea is None or first.sea is None:
        return first
    if traffic(sla, second.sea) >= traffic(sla, first.sea):
        return first
    return replace(
        second,
        status=OPTIMAL if second.status == OPTIMAL else FEASIBLE,
        objective="balance",
        objective_value=max_load(sla, second.sea),
        gap=first.gap,
        seconds=time.perf_counter() - start,
        solves=first.solves + second.solves,
        cuts=first.cuts + second.cuts,
        message="" if second.status == OPTIMAL else "least load proven; traffic not proven least",
    )


def _repair_options(opts: AllocationOptions, near: Sea) -> AllocationOptions:
    """``opts`` for a repair of ``near``: its given timesteps stay, under a new name."""
    fixed = {p.name: p.timestep for p in near.processors if p.timestep_given}
    # A phased processor's fixed timestep needs phases, or it forbids its own models.
    phased = opts.phases or any(p.phase for p in near.processors)
    # The mapping's exchange is its platform's (libcosim transfers at common steps).
    exchange = "common-steps" if near.exchange == "common-steps" else opts.exchange
    return replace(
        opts,
        timesteps={**fixed, **opts.timesteps},
        sea=opts.sea or f"{near.name}-repaired",
        phases=phased,
        exchange=exchange,
    )


def _exact_solver(
    opts: AllocationOptions,
    timed_incumbent: bool,
    sla: Sla,
    processors: tuple[str, ...],
    details: dict[str, Any],
) -> str:
    """The solver of the exact search: none on a large system with a verified incumbent."""
    if timed_incumbent and len(sla.models) * len(processors) > MAX_CELLS:
        # One HiGHS call on such a MILP overshoots a minute-scale limit several
        # times over (docs/allocation.md): keep the verified incumbent instead.
        details["exact_search"] = f"skipped: more than {MAX_CELLS} model-processor pairs"
        return "none"
    return opts.solver


def _allocate_once(
    sla: Sla,
    opts: AllocationOptions,
    *,
    near: Sea | None,
    explain: bool,
    progress: Progress | None,
    seed: Sea | None = None,
) -> AllocationResult:
    """One search for ``opts.objective`` (``seed``: a verified mapping to start from)."""
    start = time.perf_counter()
    if near is not None:
        opts = _repair_options(opts, near)
    processors = _processors(opts, near)
    validate_request(sla, opts, processors)
    deadline = None if opts.time_limit is None else start + opts.time_limit
    details: dict[str, Any] = {}
    inc = None if seed is None else Incumbent(seed, -1, 0, 0.0)
    if near is None and seed is None:
        if progress is not None:
            progress.update("partitioning")
        inc, details = first_incumbent(sla, opts, processors, start, deadline)
    problem = build_problem(sla, opts, processors, near=near)
    exact_names = tuple(e.constraint.name for e in problem.encodings if e.exact)
    lazy_names = tuple(e.constraint.name for e in problem.encodings if not e.exact)
    solver = _exact_solver(opts, inc is not None and deadline is not None, sla, processors, details)
    loop = SearchLoop(problem, deadline, opts.mip_gap, solver, progress=progress)
    loop.best, loop.start, more = warm_start(sla, problem, inc, deadline, solver)
    fresh = near is None and seed is None  # not a repair, not the second stage
    bound = first_bound(sla, opts, len(processors), deadline, details, progress, fresh)
    loop.bound = loop.primary_bound = bound
    loop.interrupted = bool(more.get("interrupted") or details.get("interrupted"))
    details.update(more, **improve(loop, opts, fresh=fresh))
    if progress is not None:
        progress.update("exact search", loop.shown())
    objective = "repair" if near is not None else opts.objective

    def result(status: str, **kw: Any) -> AllocationResult:
        last = loop.last
        return AllocationResult(
            status=status,
            objective=objective,
            # CP-SAT's own word (OPTIMAL, FEASIBLE): its model is a restriction of
            # the MILP, so the loop's "user_limit" would misname why it stopped.
            solver_status=(last.native if solver == "cpsat" and last.native else last.status)
            if last
            else "not run",
            seconds=time.perf_counter() - start,
            solves=loop.solves,
            cuts=problem.cuts,
            exact_constraints=exact_names,
            lazy_constraints=lazy_names,
            details={
                "variables": len(problem.milp.names),
                "rows": len(problem.milp.rows),
                "candidate_timesteps": problem.candidates,
                "processors": processors,
                "bound": loop.bound,
                "solver_bound": loop.solver_bound,
                **details,
            },
            **kw,
        )

    status, sea, report = _search(loop, solver)
    if sea is not None:
        value = primary_value(sla, sea, opts.objective, near)
        rd = distance(near, sea) if near is not None else None
        return result(
            status,
            sea=sea,
            report=report,
            objective_value=value,
            gap=loop.final_gap(status, value),
            message=_note(status, loop, solver, loop.final_gap(status, value), opts.objective),
            moves=moves(near, sea) if near is not None else (),
            distance=rd,
        )
    return _no_mapping(status, loop, result, sla, opts, processors, deadline, explain=explain)


def _search(loop: _Loop, solver: str) -> tuple[str, Sea | None, Report | None]:
    """Run the loop (unless there is nothing to run); Ctrl-C keeps the best verified mapping."""
    try:
        if solver != "none" and not loop.interrupted:
            return loop.run()
    except KeyboardInterrupt:
        loop.interrupted = True
    best = loop.best
    if best is None:
        return UNKNOWN, None, None
    return FEASIBLE, best.sea, best.report


def _note(status: str, loop: _Loop, solver: str, gap: float | None, objective: str) -> str:
    """What is true of a verified mapping whose optimality the solver did not prove."""
    last = loop.last
    if loop.interrupted:
        return "interrupted; best verified mapping so far"
    if status != FEASIBLE:
        return ""
    if last is not None and last.status == "error":
        return f"solver failure: {last.message or 'error'}; the partitioner's verified mapping"
    if solver == "none":
        return "the partitioner's verified mapping (no exact search: optimality not proven)"
    left = loop.remaining()
    if (last is not None and last.timed_out) or (left is not None and left <= 0):
        why = "time limit reached; verified mapping, optimality not proven"
    elif solver == "cpsat" and last is not None:
        why = (
            f"verified mapping; CP-SAT reports {last.native or 'a solution'} on its integer "
            "model, a restriction of the MILP, which proves no optimality"
        )
    else:
        shown = last.native or last.status if last is not None else "no status"
        why = f"verified mapping; the solver stopped ({shown}) without proving optimality"
    if gap is not None and gap <= 1e-9:
        # The value meets a lower bound on the primary objective: that part is proven.
        why += "; its value meets the lower bound, so it is optimal"
        if objective == "balance":
            why += " for the max load (the least traffic at that load is not proven)"
    return why


def _no_mapping(  # noqa: PLR0917 - the run's pieces, handed over once
    status: str,
    loop: _Loop,
    result: Callable[..., AllocationResult],
    sla: Sla,
    opts: AllocationOptions,
    processors: tuple[str, ...],
    deadline: float | None,
    *,
    explain: bool,
) -> AllocationResult:
    """The result without a mapping: not found yet, solver failure, or infeasible (why)."""
    last = loop.last
    if status == UNKNOWN:
        why = "interrupted" if loop.interrupted else "time limit reached"
        return result(
            UNKNOWN,
            sea=None,
            objective_value=None,
            gap=None,
            message=f"{why} before a verified mapping was found",
        )
    if status == ERROR:
        msg = (
            last.message
            if last and last.message
            else f"solver status {last.status if last else '?'}"
        )
        return result(
            ERROR, sea=None, objective_value=None, gap=None, message=f"solver failure: {msg}"
        )
    if not explain:
        return result(
            INFEASIBLE,
            sea=None,
            objective_value=None,
            gap=None,
            message="no mapping satisfies every requirement",
        )
    found = explain_conflict(sla, opts, len(processors), _feasible(sla, processors, deadline))
    return result(
        INFEASIBLE,
        sea=None,
        objective_value=None,
        gap=None,
        conflict=found.constraints,
        conflict_alone=found.alone,
        conflict_options=found.options,
        conflict_minimal=found.minimal,
        message=phrase(found, opts, len(processors)),
    )


def _feasible(
    sla: Sla, processors: tuple[str, ...], deadline: float | None
) -> Callable[[AllocationOptions, Sequence[Constraint]], bool | None]:
    def feasible(opts: AllocationOptions, constraints: Sequence[Constraint]) -> bool | None:
        problem = build_problem(sla, opts, processors, constraints=constraints, feasibility=True)
        status, _sea, _r = SearchLoop(problem, deadline, 1.0, opts.solver).run()
        if status == INFEASIBLE:
            return False
        if status in (OPTIMAL, FEASIBLE):
            return True
        return None

    return feasible


def allocate(
    sla: Sla,
    processors: int | Sequence[str] | None = None,
    *,
    options: AllocationOptions | None = None,
    near: Sea | None = None,
    objective: str | None = None,
    exact: bool | None = None,
    load_bound: float | None = None,
    pinned: Mapping[str, str] | None = None,
    together: Sequence[Sequence[str]] | None = None,
    apart: Sequence[Sequence[str]] | None = None,
    timesteps: Mapping[str, int] | None = None,
    timestep_rule: str | None = None,
    time_limit: float | None = None,
    mip_gap: float | None = None,
    solver: str | None = None,
    partitioner: str | None = None,
    explain: bool = True,
    phases: bool | None = None,
    exchange: str | None = None,
) -> AllocationResult:
    """Choose a processor and an order for every model so that every constraint holds.

    Keyword arguments override ``options``. With ``near``, the objective is the
    repair distance to that mapping (moves, then order flips). The returned
    SEA, when there is one, has passed :func:`sla_sea.analysis.checker.check`.

    Raises:
        AllocationError: the request names unknown models/processors, cvxpy/HiGHS
            is missing, or the checker cannot analyse a proposed mapping.
    """
    base = options or AllocationOptions()
    procs: int | tuple[str, ...] | None
    if processors is None:
        procs = None if options is not None or near is not None else 1
        if near is not None and options is None:
            procs = len(near.processors)
    elif isinstance(processors, int):
        procs = processors
    else:
        procs = tuple(processors)
    if isinstance(procs, int) and procs < 1:
        msg = "at least one processor is needed"
        raise AllocationError(msg)
    opts = base.merged(
        processors=procs,
        objective=objective,
        exact=exact,
        load_bound=load_bound,
        pinned=dict(pinned) if pinned is not None else None,
        together=tuple(tuple(g) for g in together) if together is not None else None,
        apart=tuple(tuple(g) for g in apart) if apart is not None else None,
        timesteps=dict(timesteps) if timesteps is not None else None,
        timestep_rule=timestep_rule,
        phases=phases,
        exchange=exchange,
        time_limit=time_limit,
        mip_gap=mip_gap,
        solver=solver,
        partitioner=partitioner,
    )
    return allocate_with(sla, opts, near=near, explain=explain)
