"""The step-size search: the least simulation cost whose steps keep every constraint.

``tune_steps(sla)`` builds the MILP of the ``tune:`` ranges (``problem.py``), runs the
allocator's propose-verify-cut loop on it (``allocator/loop.py``: HiGHS proposes,
the checker verifies the SLA at the proposed steps under the master's SEA, a
failure becomes a cut), starting from the current steps when they already hold,
and when no steps in the ranges work, names a small set of constraints that
conflict by the allocator's deletion filtering (``allocator/explain.py``).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.explain import explain as deletion_filter
from sla_sea.allocator.loop import SearchLoop
from sla_sea.allocator.progress import Progress
from sla_sea.allocator.result import ERROR, FEASIBLE, INFEASIBLE, OPTIMAL, UNKNOWN
from sla_sea.allocator.tune.problem import TuneProblem, build
from sla_sea.allocator.tune.space import StepSpace, space_of
from sla_sea.allocator.warm import Best
from sla_sea.analysis.checker import CheckOptions, check
from sla_sea.analysis.report import Report
from sla_sea.masters.steps import StepRule
from sla_sea.model import Constraint, Sea, Sla

#: Share of the time limit the up-front encoding may take (the rest is left to cuts).
ENCODE_SHARE = 0.5


@dataclass(frozen=True, slots=True)
class TuneResult:
    """What :func:`tune_steps` found; ``steps`` are always checker-verified when present."""

    status: str
    #: Every decision's chosen step, by its first simulator (None: no verified answer).
    steps: Mapping[str, int] | None
    #: ``(decision, step before, step after)`` for each step that changes.
    changes: tuple[tuple[str, int, int], ...]
    #: ``sum(cost / step)`` at the chosen steps, and at the current ones (per time unit).
    cost: Fraction | None
    cost_before: Fraction
    #: A proven lower bound on the least cost, and the relative gap to it.
    bound: float | None
    gap: float | None
    #: The SLA at the chosen steps, the SEA the master runs, the checker's report.
    sla: Sla | None
    sea: Sea | None
    report: Report | None
    #: The checker's report at the current steps (the failing gate, usually).
    before: Report
    seconds: float
    solves: int
    cuts: int
    #: Ties (equal least cost) broken exactly by the fewest changed steps.
    exact_ties: bool
    exact_constraints: tuple[str, ...] = ()
    lazy_constraints: tuple[str, ...] = ()
    conflict: tuple[str, ...] = ()
    conflict_minimal: bool = True
    #: The constraints of ``conflict`` that no steps keep even alone (the rest conflict
    #: together, a minimal set when ``conflict_minimal``).
    conflict_alone: tuple[str, ...] = ()
    message: str = ""
    #: The simulators each decision sets (itself first; several for a shared step).
    members: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    #: The master whose rule the steps follow.
    master: str = "libcosim"
    details: Mapping[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.steps is not None

    def __repr__(self) -> str:
        found = (
            ", ".join(f"{m} {a}->{b}" for m, a, b in self.changes) or "no change"
            if self.steps is not None
            else "no steps"
        )
        cost = "?" if self.cost is None else f"{float(self.cost):.6g}"
        return f"<TuneResult {self.status}: {found}, cost {cost}, {self.seconds:.2f} s>"


def objective_of(problem: TuneProblem, steps: Mapping[str, int]) -> float:
    """The MILP objective of ``steps`` (scaled cost and tie-break terms)."""
    milp = problem.milp
    on = [k for (m, s), k in problem.y.items() if steps[m] == s]
    return milp.constant + sum(milp.objective.get(k, 0.0) for k in on)


def _mip_gap(problem: TuneProblem) -> float:
    """A relative gap small enough that a proven answer is exact (tie-break included)."""
    milp = problem.milp
    top = milp.constant + sum(
        max(milp.objective.get(problem.y[(m, s)], 0.0) for s in problem.space.choices[m])
        for m in problem.space.names
    )
    return max(1e-12, min(1e-9, 0.25 * problem.tie / max(top, 1e-9)))


def tune_steps(
    sla: Sla,
    ranges: Mapping[str, Sequence[int]] | None = None,
    *,
    master: str | StepRule | None = None,
    time_limit: float | None = None,
    solver: str = "highs",
    explain: bool = True,
    progress: Progress | None = None,
) -> TuneResult:
    """The steps of the tuned simulators that keep every constraint, at the least cost.

    ``ranges`` (simulator -> allowed steps) default to the model file's ``tune:``
    section; ``master`` to the master of its configuration (libcosim when none).
    Ties in cost go to the fewest changed steps. Every answer is the checker's: ``result.report`` is
    :func:`sla_sea.analysis.checker.check` of the SLA at those steps.

    Raises:
        TuneError: invalid ranges or master.
        MissingDependencyError: cvxpy or HiGHS is not installed.
    """
    start = time.perf_counter()
    space = space_of(sla, ranges, master)
    deadline = None if time_limit is None else start + time_limit
    now = {m: space.step(m) for m in space.names}
    stepped, sea_now = space.execution(now)
    before = check(stepped, sea_now, options=CheckOptions(verify_help=False))
    if progress is not None:
        progress.update("encoding the constraints")
    until = None if deadline is None else start + ENCODE_SHARE * (deadline - start)
    problem = build(space, encode_until=until)
    # The loop's live line would set the MILP's bound (scaled costs, tie-break terms)
    # beside the cost: the phases are reported here instead.
    loop = SearchLoop(problem, deadline, _mip_gap(problem), solver)
    if progress is not None:
        progress.update("searching the steps")
    if before.ok and all(now[m] in space.choices[m] for m in space.names):
        # The current steps hold and are allowed: the answer to beat, and a start for HiGHS.
        loop.best = Best(problem.adopt(now), before, objective_of(problem, now))
        loop.start = problem.values_of(now)
    try:
        status, sea, report = loop.run()
    except KeyboardInterrupt:
        loop.interrupted = True
        status, sea, report = (
            (FEASIBLE, loop.best.sea, loop.best.report)
            if loop.best
            else (
                UNKNOWN,
                None,
                None,
            )
        )
    return _result(space, problem, loop, (status, sea, report), before, start, deadline, explain)


def _result(  # noqa: PLR0917 - the run's pieces, handed over once
    space: StepSpace,
    problem: TuneProblem,
    loop: SearchLoop[TuneProblem],
    found: tuple[str, Sea | None, Report | None],
    before: Report,
    start: float,
    deadline: float | None,
    explain: bool,
) -> TuneResult:
    status, sea, report = found
    bound = problem.cost_bound(loop.bound)
    common: dict[str, Any] = {
        "cost_before": space.cost({m: space.step(m) for m in space.names}),
        "bound": bound,
        "before": before,
        "solves": loop.solves,
        "cuts": problem.cuts,
        "exact_ties": problem.scale is not None,
        "members": dict(space.members),
        "master": space.master.master,
        "exact_constraints": tuple(e.constraint.name for e in problem.encodings if e.exact),
        "lazy_constraints": tuple(e.constraint.name for e in problem.encodings if not e.exact),
        "details": {
            "variables": len(problem.milp.names),
            "rows": len(problem.milp.rows),
            "scale": problem.scale,
            "combinations": sum(e.combinations for e in problem.encodings),
        },
    }
    if sea is not None and report is not None:
        sla, steps = problem.proposal(sea)
        cost = space.cost(steps)
        gap = 0.0 if status == OPTIMAL else None
        if gap is None and bound is not None:
            gap = max(0.0, float(cost) - bound) / max(float(cost), 1e-12)
        note = "" if status == OPTIMAL else _note(loop)
        return TuneResult(
            status,
            steps,
            space.changes(steps),
            cost,
            gap=gap,
            sla=sla,
            sea=sea,
            report=report,
            seconds=time.perf_counter() - start,
            message=note,
            **common,
        )
    message = _no_steps(status, loop)
    conflict: tuple[str, ...] = ()
    alone: tuple[str, ...] = ()
    minimal = True
    if status == INFEASIBLE and explain:
        found_conflict = deletion_filter(
            space.sla, AllocationOptions(), 1, _feasible(space, deadline, loop.solver)
        )
        conflict, minimal = found_conflict.constraints, found_conflict.minimal
        alone = found_conflict.alone
        message = phrase(space, conflict, minimal, alone)
    return TuneResult(
        status,
        None,
        (),
        None,
        gap=None,
        sla=None,
        sea=None,
        report=None,
        seconds=time.perf_counter() - start,
        conflict=conflict,
        conflict_minimal=minimal,
        conflict_alone=alone,
        message=message,
        **common,
    )


def _note(loop: SearchLoop[TuneProblem]) -> str:
    if loop.interrupted:
        return "interrupted; best verified steps so far"
    if loop.solver == "cpsat":
        return "OR-Tools CP-SAT proves no optimum here; verified steps, least cost not proven"
    last = loop.last
    if last is not None and last.status == "error":
        return f"solver failure: {last.message or 'error'}; best verified steps so far"
    return "time limit reached; verified steps, least cost not proven"


def _no_steps(status: str, loop: SearchLoop[TuneProblem]) -> str:
    if status == UNKNOWN:
        why = "interrupted" if loop.interrupted else "time limit reached"
        return f"{why} before verified steps were found"
    if status == ERROR:
        last = loop.last
        return f"solver failure: {last.message if last and last.message else 'error'}"
    return "no steps in the ranges keep every constraint"


def _feasible(space: StepSpace, deadline: float | None, solver: str) -> Any:
    def feasible(_opts: AllocationOptions, constraints: Sequence[Constraint]) -> bool | None:
        problem = build(space, constraints=constraints, feasibility=True)
        status, _sea, _report = SearchLoop(problem, deadline, 1.0, solver).run()
        if status == INFEASIBLE:
            return False
        return True if status in (OPTIMAL, FEASIBLE) else None

    return feasible


def _listed(names: Sequence[str]) -> str:
    quoted = [f"`{n}`" for n in names]
    return quoted[0] if len(quoted) == 1 else f"{', '.join(quoted[:-1])} and {quoted[-1]}"


def phrase(
    space: StepSpace, conflict: Sequence[str], minimal: bool, alone: Sequence[str] = ()
) -> str:
    """Why no steps work, in one sentence: the constraints (those that cannot hold even
    alone first, as the allocator names them), and the ranges they involve."""
    joint = [n for n in conflict if n not in alone]
    heads = []
    if alone:
        heads.append(f"{_listed(alone)} cannot hold{' each' * (len(alone) > 1)} even alone")
    if len(joint) == 1:
        heads.append(f"{_listed(joint)} cannot hold")
    elif joint:
        heads.append(f"{_listed(joint)} cannot {'both' if len(joint) == 2 else 'all'} hold")
    head = "; ".join(heads)
    named = set(conflict)
    involved: dict[str, None] = {}
    for c in space.sla.constraints:
        if c.name in named:
            from sla_sea.allocator.encoding import constraint_paths  # noqa: PLC0415

            for p in constraint_paths(space.sla, c):
                involved.update((m, None) for m in p.models)
    ranges = [
        f"{d} {'/'.join(str(s) for s in space.choices[d])}"
        for d in space.names
        if any(m in involved for m in space.members[d])
    ]
    untuned = set(space.fixed())
    fixed = [f"{m} {space.sla.model(m).period}" for m in involved if m in untuned]
    parts = [
        f"steps in {', '.join(ranges)}" if ranges else "",
        f"fixed {', '.join(fixed)}" if fixed else "",
    ]
    text = f"{head} with {'; '.join(p for p in parts if p)} {space.sla.time_unit}"
    if not minimal:
        text += " (time limit reached: the set may not be minimal)"
    return text
