"""The propose-verify-cut loop: the solver proposes, the checker verifies, failures become cuts.

It ends when a proposal passes (its optimality then holds for the true problem,
since cuts remove only invalid mappings), when the cut MILP is infeasible (no
mapping exists), or at the deadline; the best verified mapping (the
partitioner's incumbent, or a proposal) is kept throughout.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Generic, Protocol, TypeVar

from sla_sea.allocator.adapter import solve_milp
from sla_sea.allocator.milp import Milp
from sla_sea.allocator.outcome import RESERVE, MilpOutcome
from sla_sea.allocator.progress import Progress
from sla_sea.allocator.result import ERROR, FEASIBLE, INFEASIBLE, OPTIMAL, UNKNOWN
from sla_sea.allocator.warm import Best
from sla_sea.analysis.report import Report
from sla_sea.model import Sea


class Judged(Protocol):
    """The checker's verdict on a proposal (``verify.Verdict`` and the like)."""

    @property
    def ok(self) -> bool: ...

    @property
    def report(self) -> Report: ...

    @property
    def cuts(self) -> Sequence[tuple[str, Any]]:
        """``(constraint name, no-good)`` per violated constraint."""
        ...


class Proposals(Protocol):
    """A problem the loop can run: its MILP, how a solution reads as a SEA, the checker's word.

    The allocator's problem (``problem.AllocationProblem``: partition, order and
    timesteps) and the step-size search's (``tune.problem.TuneProblem``) both are.
    """

    milp: Milp
    #: How many cut rows the loop has appended.
    cuts: int

    @property
    def lazy(self) -> bool:
        """Some constraint is left to cuts, so a proposal may fail the checker."""
        ...

    def add_nogood(self, nogood: Any, name: str) -> None:
        """Forbid a combination of the MILP's choices (one of the judge's cuts)."""
        ...

    def propose(self, values: Sequence[float]) -> Sea:
        """The SEA a MILP solution encodes."""
        ...

    def judge(self, sea: Sea) -> Judged:
        """The checker's verdict on ``sea`` and its cuts (raises when it cannot verify)."""
        ...

    def value(self, sea: Sea) -> float:
        """What the user asked to minimise, on ``sea``."""
        ...


P = TypeVar("P", bound=Proposals)


@dataclass(slots=True)
class SearchLoop(Generic[P]):
    """The propose-verify-cut loop on one problem (mutable run state)."""

    problem: P
    deadline: float | None
    mip_gap: float
    solver: str = "highs"
    #: The best verified mapping so far (e.g. the partitioner's incumbent).
    best: Best | None = None
    #: A complete MILP solution to start the solver from.
    start: tuple[float, ...] | None = None
    solves: int = 0
    last: MilpOutcome | None = None
    interrupted: bool = False
    #: The best dual bound the solver proved (a lower bound on the objective).
    bound: float | None = None
    #: The solver's own bound alone (``bound`` may also hold the semidefinite one).
    solver_bound: float | None = None
    #: A bound on the primary objective alone, known before any solve (the mean
    #: load, the semidefinite or pair LP traffic bound): the MILP's objective adds
    #: tie-break terms below one unit, which this bound does not count.
    primary_bound: float | None = None
    progress: Progress | None = None

    def final_gap(self, status: str, value: float) -> float | None:
        """The verified mapping's gap against the best bound known.

        Two gaps are valid: the MILP objective's (with its tie-break terms) against
        the best bound, and the primary objective's (``value``, what is reported)
        against a bound on the primary alone; the smaller is the tighter statement.
        ``value`` stands in for the MILP objective when no solve evaluated the
        mapping (the partitioner alone).
        """
        last = self.last
        if status == OPTIMAL:
            return last.gap if last is not None and last.gap is not None else 0.0
        best = self.best
        if best is None:
            return None
        gaps = []
        if self.bound is not None:
            obj = value if best.objective is None else best.objective
            gaps.append(max(0.0, obj - self.bound) / max(abs(obj), 1e-9))
        if self.primary_bound is not None:
            gaps.append(max(0.0, value - self.primary_bound) / max(abs(value), 1e-9))
        return min(gaps, default=None)

    def shown(self, best: Best | None = None) -> float | None:
        """The primary value of ``best`` (default: the best so far), for the progress line.

        The MILP objective adds tie-break terms (``154.072`` for a traffic of 154):
        the line shows what the user asked to minimise.
        """
        best = best or self.best
        return None if best is None else self.problem.value(best.sea)

    def remaining(self) -> float | None:
        return None if self.deadline is None else self.deadline - time.perf_counter()

    def run(self) -> tuple[str, Sea | None, Report | None]:
        """``(status, verified sea or None, its report)``.

        With constraints left to the cut loop and a time limit, one solve may
        not take all the time left: its incumbent can break a lazy constraint,
        and a cut then needs time for another solve. So each solve gets half
        the remaining time until a proposal passes (all of it when little is
        left, or once one has passed), and the best
        verified mapping is kept while later solves try to improve on it.
        """
        # Halve only while the last proposal was cut (or before the first one).
        halve = self.problem.lazy

        def give_up(status: str) -> tuple[str, Sea | None, Report | None]:
            best = self.best
            if best is None:
                return status, None, None
            return FEASIBLE, best.sea, best.report

        while True:
            left = self.remaining()
            if left is not None and left <= 0:
                return give_up(UNKNOWN)
            share = self.deadline
            if halve and left is not None and left > 4 * RESERVE + 2.0:
                share = time.perf_counter() + left / 2
            out = solve_milp(
                self.problem.milp,
                deadline=share,
                mip_gap=self.mip_gap,
                solver=self.solver,
                start=self.start,
            )
            self.solves += 1
            self.last = out
            if self.start is not None and _inconsistent(out, self.mip_gap):
                # HiGHS's presolve can map a MIP start to a point of another value
                # and then claim "optimal" far from its own bound: solve again cold.
                self.start = None
                continue
            self._record_bound(out)
            if out.interrupted:
                self.interrupted = True
                return give_up(UNKNOWN)
            if out.status == "infeasible":
                # Cuts only remove invalid mappings: a verified one stays optimal so far.
                return give_up(INFEASIBLE)
            if out.values is None:
                if out.status in ("user_limit",):
                    if share != self.deadline:
                        halve = False
                        continue
                    return give_up(UNKNOWN)
                return give_up(ERROR)
            sea = self.problem.propose(out.values)
            verdict = self._verify(sea)
            if verdict is None:
                return give_up(UNKNOWN)
            if verdict.ok:
                better = (
                    self.best is None
                    or self.best.objective is None
                    or (out.objective is not None and out.objective < self.best.objective)
                )
                if better:
                    self.best = Best(sea, verdict.report, out.objective)
                if out.status == "optimal" and self.best is not None:
                    # Proven optimal: the incumbent, if kept, is as good (the same value).
                    return OPTIMAL, self.best.sea, self.best.report
                if share == self.deadline:
                    return give_up(UNKNOWN)
                halve = False
                continue
            halve = self.problem.lazy
            for name, nogood in verdict.cuts:
                self.problem.cuts += 1
                self.problem.add_nogood(nogood, f"cut{self.problem.cuts}[{name}]")

    def _record_bound(self, out: MilpOutcome) -> None:
        if out.bound is not None:
            # Every objective is >= 0 (counts, loads, moves): a negative bound says nothing.
            self.solver_bound = max(out.bound, 0.0, self.solver_bound or 0.0)
            self.bound = max(self.solver_bound, self.bound or 0.0)
        if self.progress is not None:
            self.progress.update(f"exact search ({self.solves} solves)", self.shown(), self.bound)

    def _verify(self, sea: Sea) -> Judged | None:
        """The checker's verdict on a proposal; None when interrupted.

        Raises:
            AllocationError: the checker cannot verify it, or it breaks the MILP's structure.
        """
        try:
            return self.problem.judge(sea)
        except KeyboardInterrupt:
            self.interrupted = True
            return None


def _inconsistent(out: MilpOutcome, mip_gap: float) -> bool:
    """An "optimal" answer whose value is far above the solver's own bound."""
    if out.status != "optimal" or out.objective is None or out.bound is None:
        return False
    return out.objective - out.bound > max(10 * mip_gap * abs(out.objective), 1e-6)
