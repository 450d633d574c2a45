"""Choosing simulators' step sizes so that every constraint holds, at the least cost.

``tune_steps(sla)`` searches the steps the model file's ``tune:`` section allows
(``space.py``), under the master that runs the configuration
(``sla_sea.semantics.masters``: its step grid and exchange rule are the only
master-specific inputs), with the allocator's MILP container, solvers and
propose-verify-cut loop (``problem.py``, ``encode.py``, ``search.py``). See
``docs/allocation.md``, "Step sizes".
"""

from __future__ import annotations

from sla_sea.allocator.tune.search import TuneResult, tune_steps
from sla_sea.allocator.tune.space import StepSpace, TuneError, space_of

__all__ = ["StepSpace", "TuneError", "TuneResult", "space_of", "tune_steps"]
