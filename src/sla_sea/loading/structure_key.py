"""The ``structure:`` key of a model file: models and dataflows from a configuration.

``structure: system.ssp`` (or ``SystemStructure.ssd``, ``OspSystemStructure.xml``,
or a list of ``.fmu`` files), relative to the model file. The imported models
and dataflows come first; the model file's ``models:`` may then add to an
imported model what the configuration does not say (``period`` where it has
none, ``offset``, ``cost``, ``initial``, ``kind``, ``description``, new ports),
declare new models, and its ``dataflows:`` may add new dataflows. Anything that
contradicts the configuration (a port declared again, a second feed of an
input, another period) is an error located in both files.
"""

from __future__ import annotations

import os
from dataclasses import replace
from typing import TYPE_CHECKING

from sla_sea.diagnostics import Diagnostic, Label, LoadError
from sla_sea.importers import Structure, read_fmus, read_structure
from sla_sea.importers.to_sla import choose_unit, dataflows, models, timings
from sla_sea.loading.endpoints import ModelInfo
from sla_sea.loading.files import LoadLimits
from sla_sea.loading.master_key import master_plan
from sla_sea.loading.sla_reader import Imported
from sla_sea.loading.suggest import did_you_mean
from sla_sea.loading.yamlnodes import YMap, YNode, YScalar, YSeq
from sla_sea.source import Span

if TYPE_CHECKING:
    from sla_sea.loading.sla_reader import SlaReader


def _paths(loader: SlaReader, node: YNode) -> list[tuple[str, Span]] | None:
    items = node.items if isinstance(node, YSeq) else (node,)
    found: list[tuple[str, Span]] = []
    for item in items:
        if not (isinstance(item, YScalar) and item.tag == "str" and item.text):
            loader.report.error(
                "E104",
                "`structure` names a configuration file, or a list of `.fmu` files",
                item.span,
                "expected a file name",
                help="write `structure: OspSystemStructure.xml` or `structure: [a.fmu, b.fmu]`",
            )
            return None
        found.append((os.path.join(os.path.dirname(loader.file), item.text), item.span))
    return found


def read_key(
    loader: SlaReader,
    node: YNode,
    models_node: YNode | None,
    limits: LoadLimits,
    periods_node: YNode | None = None,
    *,
    master_nodes: tuple[YNode | None, YNode | None] = (None, None),
) -> Imported | None:
    """Import the configuration; set the loader's unit and register its models and dataflows.

    ``master_nodes``: the model file's ``master:`` and ``base_step:`` (the loader's
    ``--master`` choice overrides them): the master whose execution gives the periods.
    """
    files = _paths(loader, node)
    if not files:
        return None
    try:
        if len(files) == 1 and not files[0][0].lower().endswith(".fmu"):
            structure = read_structure(files[0][0], limits=limits)
        else:
            structure = read_fmus([f for f, _ in files], limits=limits)
    except LoadError as exc:
        loader.report.diagnostics.extend(exc.diagnostics)
        loader.sources.update(exc.sources)
        return None
    loader.sources.update(structure.sources)
    as_written = structure
    planned = master_plan(loader, structure, *master_nodes)
    if planned is None:
        return None
    structure, plan = planned
    written = _written_periods(loader, structure, models_node)
    if periods_node is not None:
        _periods_key(loader, structure, periods_node, written)
    if loader.unit is None:
        # Only the times used choose the unit: a period the model file writes
        # replaces the FMU's, whose step then need not be representable.
        steps = plan.timesteps() if plan else ()
        loader.unit = choose_unit(structure, loader.report, steps, written)
        if loader.unit is None:
            return None
    notes: list[Diagnostic] = []
    timed = timings(structure, loader.unit, written, loader.report, notes)
    if len(timed) != len(structure.components):
        return None
    if notes:
        structure = replace(structure, warnings=(*structure.warnings, *notes))
    imported = Imported(structure, plan=plan, written=as_written)
    for m in models(structure, timed):
        m = plan.with_initial(m) if plan else m  # noqa: PLW2901 - the master's initial values
        imported.models[m.name] = m
        imported.names.add(m.name)
        imported.names.update(p.name for p in (*m.inputs, *m.outputs))
        loader.infos[m.name] = ModelInfo(
            m.name,
            m.span or node.span,
            {p.name: p.span or node.span for p in m.inputs},
            {p.name: p.span or node.span for p in m.outputs},
        )
    for df in dataflows(structure):
        loader.fed[(df.consumer, df.input)] = df
        loader.dataflows.append(df)
        loader.graph.add(df)
    return imported


def _written_periods(
    loader: SlaReader, structure: Structure, node: YNode | None
) -> dict[str, tuple[int, Span]]:
    """Periods the model file gives to imported models (read again, fully, as overlays)."""
    found: dict[str, tuple[int, Span]] = {}
    if not isinstance(node, YMap):
        return found
    for key, value in node.entries:
        if not (
            isinstance(key, YScalar) and structure.component(key.text) and isinstance(value, YMap)
        ):
            continue
        for k, v in value.entries:
            if (
                isinstance(k, YScalar)
                and k.text == "period"
                and isinstance(v, YScalar)
                and isinstance(v.value, int)
                and v.tag == "int"
                and v.value > 0
            ):
                found[key.text] = (v.value, v.span)
    return found


def _periods_key(
    loader: SlaReader,
    structure: Structure,
    node: YNode,
    written: dict[str, tuple[int, Span]],
) -> None:
    """``periods: {component: period}``: the compact form of ``models: {c: {period: ...}}``."""
    body = loader.mapping(node, "`periods`", "periods: {engine: 5}")
    names = [c.name for c in structure.components]
    for key, value in body.entries if body is not None else ():
        name = key.text if isinstance(key, YScalar) else ""
        if structure.component(name) is None:
            loader.report.error(
                "E201",
                f"`periods` names `{name}`, which is not a component of the configuration",
                key.span,
                "no such component",
                help=did_you_mean(name, names) or f"components: {', '.join(names[:8])}",
            )
            continue
        period = loader.integer(value, f"period of `{name}`", "period", minimum=1, time=True)
        if period is None:
            continue
        first = written.get(name)
        if first is not None:
            loader.report.error(
                "E127",
                f"the period of `{name}` is given twice",
                value.span,
                "given again here",
                secondary=[Label(first[1], "first given here")],
                help="keep one of them",
            )
            continue
        written[name] = (period, value.span)
