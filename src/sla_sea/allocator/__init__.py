"""The allocator: search partitions and orders of an SLA's models that satisfy every constraint.

``allocate(sla, processors=3)`` builds an exact MILP (``problem.py``), solves it
with HiGHS through cvxpy (``solve.py``, imported on demand), verifies each
proposal with the exact checker (``verify.py``) and cuts what fails, until a
verified optimum or a proof of infeasibility with a named conflict. See
``docs/allocation.md``. The options file is read by the input boundary
(``sla_sea.loading.allocation_file.load_options``), like the model file.
"""

from __future__ import annotations

from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.output import render_mapping
from sla_sea.allocator.problem import AllocationError
from sla_sea.allocator.repair import RepairDistance, distance, moves
from sla_sea.allocator.result import AllocationResult
from sla_sea.allocator.solve import allocate

__all__ = [
    "AllocationError",
    "AllocationOptions",
    "AllocationResult",
    "RepairDistance",
    "allocate",
    "distance",
    "moves",
    "render_mapping",
]
