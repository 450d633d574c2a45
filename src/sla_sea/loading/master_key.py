"""The ``master:`` and ``base_step:`` keys beside ``structure:``: whose execution is checked.

``master: libcosim | ecos | fmpy`` names the co-simulation master that runs the
configuration; ``base_step:`` the base step it is run with (seconds, or with a
unit: ``10ms``), which Ecos needs and FMPy uses as its one step size. Without
``master:``, OSP-IS files (and SSP files with ``osp:FixedStepAlgorithm``) are
libcosim's; other files name no master. ``sla-check --master`` overrides both
keys. The master's plan (``sla_sea.masters``) gives every imported model its
period and, when no mapping is given, the SEA that is checked.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

from sla_sea.importers.structure import Structure
from sla_sea.loading.yamlnodes import YNode, YScalar
from sla_sea.masters import MASTERS, plan
from sla_sea.masters.basestep import EXPECTED, parse_base_step
from sla_sea.masters.plan import BaseStep, Plan, merged
from sla_sea.source import Span

if TYPE_CHECKING:
    from sla_sea.loading.sla_reader import SlaReader


def master_plan(
    loader: SlaReader, structure: Structure, master_node: YNode | None, base_node: YNode | None
) -> tuple[Structure, Plan | None] | None:
    """The structure at the chosen master's periods, and its plan; None after an error."""
    errors = loader.report.count
    choice = loader.master
    name: str | None = choice.name if choice is not None else None
    if name is None and master_node is not None:
        name = loader.choice(master_node, "`master`", MASTERS)
    base = choice.base if choice is not None and choice.base is not None else None
    if base is None and base_node is not None:
        base = _base_step(loader, base_node)
    if loader.report.count > errors:
        return None
    chosen = plan(structure, name, base, loader.report)
    if chosen is None:
        if loader.report.count > errors:
            return None
        if base is not None:
            loader.report.error(
                "E103" if base.span else "E128",
                f"{base.what} is a master's, and no master runs this configuration",
                base.span or Span.point(loader.file),
                "no master",
                help="name the master (`master: ecos` beside it, or `--master ecos`),"
                " or remove the base step",
            )
            return None
        return structure, None
    applied = chosen.applied(structure)
    return replace(applied, warnings=merged(applied, chosen)), chosen


def _base_step(loader: SlaReader, node: YNode) -> BaseStep | None:
    text = node.text if isinstance(node, YScalar) and node.tag in ("str", "int", "float") else ""
    seconds = parse_base_step(text)
    if seconds is None:
        loader.report.error(
            "E106",
            f"`base_step` must be {EXPECTED}",
            node.span,
            "not a base step",
            help="write `base_step: 0.01` or `base_step: 10ms`",
        )
        return None
    return BaseStep(seconds, node.span, f"`base_step: {text}`")
