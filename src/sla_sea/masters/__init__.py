"""Co-simulation masters: what libcosim, Ecos and FMPy execute for a configuration.

A configuration asks for step sizes; the master that runs it decides what
happens: libcosim rounds a step down to whole base steps and moves values at
common step boundaries, Ecos rounds up (in floating point) and moves values
after every base step, FMPy runs everything at one step and zeroes inputs at
``t = 0``. :func:`plan` gives that master's :class:`~sla_sea.masters.plan.Plan`
(periods, the SEA, initial values, a located warning for each change); both
routes use it, ``sla import --master`` and ``structure:`` with ``master:``.

Modules: ``basestep`` (the base step as written), ``plan`` (the plan and its SEA),
one per master (``libcosim``, ``ecos``, ``fmpy``): each holds its rounding rule.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import get_args

from sla_sea.importers.structure import Structure
from sla_sea.loading.reporter import Reporter
from sla_sea.masters import ecos, fmpy, libcosim
from sla_sea.masters.plan import BaseStep, MasterName, Plan

__all__ = ["MASTERS", "BaseStep", "Plan", "default_master", "plan"]

#: The masters sla_sea predicts, in the order the documentation lists them.
MASTERS: tuple[MasterName, ...] = get_args(MasterName)

_PROFILES: dict[str, Callable[[Structure, BaseStep | None, Reporter, str | None], Plan | None]] = {
    "libcosim": libcosim.plan,
    "ecos": ecos.plan,
    "fmpy": fmpy.plan,
}


def default_master(structure: Structure) -> tuple[MasterName, str] | None:
    """The master a file is written for, and the format that says so; None if none is.

    OSP-IS is libcosim's format; an SSP with OSP's ``osp:FixedStepAlgorithm`` is
    written for libcosim too. Any other file (plain SSP, FMUs) names no master:
    each component then runs at its own period under the SEA the user gives.
    """
    if structure.format == "osp":
        return "libcosim", "OSP-IS"
    if structure.format == "ssp" and structure.base_step is not None:
        return "libcosim", "SSP with `osp:FixedStepAlgorithm`"
    return None


def plan(
    structure: Structure, master: str | None, base: BaseStep | None, report: Reporter
) -> Plan | None:
    """The plan of ``master`` (its default for the file when None) for ``structure``.

    None when no master applies (no default) or the master cannot run the file
    (an E128 in ``report``).
    """
    default_for = None
    if master is None:
        default = default_master(structure)
        if default is None:
            return None
        master, default_for = default
    return _PROFILES[master](structure, base, report, default_for)
