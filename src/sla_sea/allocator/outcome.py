"""What one solver run gives back, whichever solver ran (HiGHS, SCIP, CP-SAT).

Solver-independent, so that the solver modules and the loop share it without
importing one another.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

#: Seconds kept back from the solver's time limit for unpacking and verifying its answer.
RESERVE = 0.5
#: Fixed seed (the same inputs give the same mapping).
SEED = 0


class SolveStatus(enum.Enum):
    OPTIMAL = "optimal"
    LIMIT = "user_limit"  # time limit: an incumbent may or may not exist
    INFEASIBLE = "infeasible"
    INTERRUPTED = "interrupted"
    ERROR = "error"


@dataclass(frozen=True, slots=True)
class MilpOutcome:
    """One solver run, in plain data."""

    status: str
    values: tuple[float, ...] | None
    objective: float | None
    gap: float | None
    seconds: float
    interrupted: bool = False
    message: str = ""
    #: The solver's dual bound on the objective (with ``Milp.constant``), if any.
    bound: float | None = None
    #: The solver's own word for how it ended (CP-SAT ``OPTIMAL``, SCIP ``gaplimit``...).
    native: str = ""
    #: It stopped at the time limit it was given (not at its gap, not by a proof).
    timed_out: bool = False
