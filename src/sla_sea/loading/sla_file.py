"""The SLA: reads a model file's tree into an :class:`~sla_sea.model.Sla`.

One class per section of the file, each in its module, over the shared state
of :class:`~sla_sea.loading.sla_reader.SlaReader`: `models:`
(``sla_models``), `dataflows:` (``sla_dataflows``), `constraints:`
(``sla_constraints``). This module reads the document itself (`sla:`,
`time_unit:`, `description:`) and hooks in the `structure:` key
(``structure_key``, imported only for a file that has one).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Final

from sla_sea.loading.fields import Fields
from sla_sea.loading.reporter import names, point
from sla_sea.loading.sla_constraints import ConstraintsReader
from sla_sea.loading.sla_dataflows import DataflowsReader
from sla_sea.loading.sla_models import ModelsReader
from sla_sea.loading.suggest import did_you_mean
from sla_sea.loading.yamlnodes import YMap, YNode, YScalar
from sla_sea.model import (
    TIME_UNITS,
    Constraint,
    Execution,
    Sla,
)

_UNIT_ALIASES: Final = {
    "sec": "s",
    "second": "s",
    "seconds": "s",
    "msec": "ms",
    "millisecond": "ms",
    "milliseconds": "ms",
    "µs": "us",
    "μs": "us",
    "usec": "us",
    "microsecond": "us",
    "microseconds": "us",
    "nsec": "ns",
    "nanosecond": "ns",
    "nanoseconds": "ns",
}

_SLA_KEYS: Final = (
    "sla",
    "time_unit",
    "description",
    "models",
    "dataflows",
    "constraints",
    "structure",
    "periods",
    "master",
    "base_step",
    "tune",
)
MINIMAL_SLA: Final = ("sla: example", "time_unit: ms", "models: {A: {period: 10}}")


class SlaLoader(ModelsReader, DataflowsReader, ConstraintsReader):
    """Reads the model file; collects every problem in ``report``."""

    def load(self, root: YMap) -> Sla | None:
        imports = any(isinstance(k, YScalar) and k.text == "structure" for k, _ in root.entries)
        fields = self.fields(
            root,
            _SLA_KEYS,
            "the model file",
            point(root.span),
            required=("sla",) if imports else ("sla", "time_unit", "models"),
            unknown_help=dict.fromkeys(
                ("sea", "processors"),
                "this looks like a mapping (SEA) file; the model (SLA) file starts with `sla:`",
            ),
        )
        name = self._opt(fields, "sla", lambda n: self.string(n, "`sla` (the model's name)"))
        unit_node = fields.get("time_unit")
        if unit_node is not None:
            self.unit = self._time_unit(unit_node)
        description = self._opt(fields, "description", lambda n: self.string(n, "`description`"))
        models_node = fields.get("models")
        structure_node = fields.get("structure")
        if structure_node is not None and (unit_node is None or self.unit is not None):
            # Imported only here: a model file without `structure:` pays nothing for it.
            from sla_sea.loading.structure_key import read_key  # noqa: PLC0415

            self.imported = read_key(
                self,
                structure_node,
                models_node,
                self.limits,
                fields.get("periods"),
                master_nodes=(fields.get("master"), fields.get("base_step")),
            )
            if self.imported is None and self.report.count:
                # Without the configuration every reference to its models would be
                # reported again: its own errors say what is wrong.
                return None
        if structure_node is None:
            self._without_structure(fields, root)
        if models_node is not None:
            self._models(models_node, fields.keys["models"].span)
        dataflows_node = fields.get("dataflows")
        if dataflows_node is not None:
            self._dataflows(dataflows_node)
        constraints: tuple[Constraint, ...] = ()
        constraints_node = fields.get("constraints")
        if constraints_node is not None:
            constraints = self._constraints(constraints_node)
        tune_node = fields.get("tune")
        tuning = None
        if tune_node is not None and (structure_node is None or self.imported is not None):
            from sla_sea.loading.tune_section import read_tune  # noqa: PLC0415 - as `structure:`

            tuning = read_tune(self, tune_node, fields.keys["tune"].span, unit_node is not None)
        if self.report.count or name is None or self.unit is None:
            return None
        imported = self.imported
        execution = None
        if imported is not None and imported.plan is not None:
            sea = imported.plan.sea(self.unit, self.report)
            if sea is None:
                return None
            execution = Execution(imported.plan.master, sea, imported.plan.label)
        return Sla(
            name=name,
            time_unit=self.unit,
            models=(*imported.models.values(), *self.models) if imported else tuple(self.models),
            warnings=imported.structure.warnings if imported else (),
            fmus=frozenset(imported.models if imported else ()) | frozenset(self.fmu_models),
            execution=execution,
            sources=self.sources,
            tuning=tuning,
            dataflows=tuple(self.dataflows),
            constraints=constraints,
            description=description,
            file=self.file,
            span=fields.values["sla"].span,
        )

    def _without_structure(self, fields: Fields, root: YMap) -> None:
        """``periods``, ``master``, ``base_step`` (and ``--master``) need a configuration."""
        for key, what in (
            ("periods", "gives periods to imported models"),
            ("master", "names the master that runs an imported configuration"),
            ("base_step", "gives that master's base step"),
        ):
            if key in fields:
                self.report.error(
                    "E103",
                    f"`{key}` {what}: it needs a `structure:` key",
                    fields.keys[key].span,
                    "no configuration imported",
                    help="give each model its `period` under `models:`"
                    if key == "periods"
                    else "import the configuration with `structure:`, or remove the key",
                )
        if self.master is not None:
            # Name what was given: `--base-step` alone is refused as well as `--master`.
            base = self.master.base if self.master.name is None else None
            option, what = (
                ("`--master`", "`--master` predicts the master of")
                if base is None
                else ("`--base-step`", f"{base.what} is a master's base step for")
            )
            self.report.error(
                "E128",
                f"{what} an imported configuration, and this model file has no `structure:` key",
                point(root.span),
                "no configuration imported",
                help="check a model file that names its configuration (`structure: system.ssp`),"
                f" or drop {option} and give a mapping file",
            )

    @staticmethod
    def _opt(fields: Fields, key: str, read: Callable[[YNode], str | None]) -> str | None:
        node = fields.get(key)
        return read(node) if node is not None else None

    def _time_unit(self, node: YNode) -> str | None:
        text = self.string(node, "`time_unit`")
        if text is None:
            return None
        if text in TIME_UNITS:
            return text
        alias = _UNIT_ALIASES.get(text.lower())
        hint = f"did you mean `{alias}`?" if alias else did_you_mean(text, TIME_UNITS)
        self.report.error(
            "E106",
            f"unknown time unit `{text}`",
            node.span,
            "not a time unit",
            help=(hint + " " if hint else "") + f"use one of {names(TIME_UNITS)}",
        )
        return None
