"""What an allocation returns: its status and the verified mapping, in plain data."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from sla_sea.allocator.repair import RepairDistance
from sla_sea.analysis.report import Report
from sla_sea.model import Sea

#: Result statuses.
OPTIMAL = "optimal"  # verified and proven optimal (within the MIP gap)
FEASIBLE = "feasible"  # verified, optimality not proven (time limit or Ctrl-C)
INFEASIBLE = "infeasible"  # proven: no mapping satisfies every requirement
UNKNOWN = "unknown"  # no verified mapping yet (time limit or Ctrl-C)
ERROR = "error"  # the solver failed


@dataclass(frozen=True, slots=True)
class AllocationResult:
    """What :func:`allocate` found; ``sea`` is always checker-verified when present."""

    status: str
    sea: Sea | None
    objective: str
    #: The objective's primary value on ``sea`` (dataflows, max load, processors, or moves).
    objective_value: float | None
    gap: float | None
    solver_status: str
    seconds: float
    solves: int
    cuts: int
    report: Report | None = None
    #: A minimal set of constraints that cannot hold together (when infeasible).
    conflict: tuple[str, ...] = ()
    conflict_minimal: bool = True
    #: Those of ``conflict`` that cannot hold even alone (each a conflict of its own).
    conflict_alone: tuple[str, ...] = ()
    #: The options (as typed on the command line) that take part in the conflict.
    conflict_options: tuple[str, ...] = ()
    message: str = ""
    #: Repair mode: the edits from the given mapping, and their count.
    moves: tuple[str, ...] = ()
    distance: RepairDistance | None = None
    #: Constraints encoded exactly up front, and those left to the cut loop.
    exact_constraints: tuple[str, ...] = ()
    lazy_constraints: tuple[str, ...] = ()
    details: Mapping[str, Any] = field(default_factory=dict)

    def __repr__(self) -> str:
        # One line in a REPL; the mapping and the report stay in the attributes.
        def count(n: int, noun: str) -> str:
            return f"{n} {noun}{'s' * (n != 1)}"

        sea = self.sea
        found = f"SEA {sea.name!r}, {count(len(sea.processors), 'processor')}" if sea else "no SEA"
        value = "?" if self.objective_value is None else f"{self.objective_value:g}"
        return (
            f"<AllocationResult {self.status}: {found}, {self.objective} = {value}, "
            f"{count(self.solves, 'solve')}, {count(self.cuts, 'cut')}, {self.seconds:.2f} s>"
        )

    @property
    def ok(self) -> bool:
        return self.sea is not None
