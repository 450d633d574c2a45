"""The `models:` section of a model file: each model, its ports, its initial values."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from types import MappingProxyType
from typing import Final

from sla_sea.diagnostics import Label
from sla_sea.loading.endpoints import (
    ModelInfo,
)
from sla_sea.loading.fields import EXAMPLES, Fields
from sla_sea.loading.reporter import code, names
from sla_sea.loading.sla_reader import Imported, SlaReader
from sla_sea.loading.suggest import did_you_mean
from sla_sea.loading.yamlnodes import YNode, YScalar, YSeq, kind_name
from sla_sea.model import (
    Model,
    Port,
    Value,
)
from sla_sea.names import endpoint
from sla_sea.source import Span

_MODEL_KEYS: Final = (
    "period",
    "offset",
    "inputs",
    "outputs",
    "initial",
    "cost",
    "kind",
    "description",
    "fmu",
)
_KINDS: Final = ("continuous", "discrete")


class ModelsReader(SlaReader):
    """Reads `models:` into ``self.models`` and ``self.infos``."""

    # -- models -------------------------------------------------------------

    def _models(self, node: YNode, key_span: Span) -> None:
        models = self.mapping(node, "`models`", EXAMPLES["models"])
        if models is None:
            return
        if not models.entries and self.imported is None:
            self.report.error(
                "E106",
                "`models` declares no model",
                key_span,
                "no models",
                help=f"declare at least one: {code(EXAMPLES['models'])}",
            )
            return
        for key, value in models.entries:
            if (
                self.imported is not None
                and isinstance(key, YScalar)
                and key.text in self.imported.models
            ):
                self._overlay(self.imported, key, value)
                continue
            before = self.report.count
            name = self.name(key, "model name")
            if name is None:
                if isinstance(key, YScalar) and key.text:
                    # Known by its text, so that references to it are not reported again
                    # (but noted on the name's error).
                    cause = before if self.report.count > before else None
                    info = ModelInfo(key.text, key.span, None, None, cause)
                    self.infos.setdefault(key.text, info)
                continue
            info = ModelInfo(name, key.span, None, None)
            self.infos[name] = info
            model = self._model(name, key, value, info)
            unread = info.inputs is None or info.outputs is None
            if unread and info.cause is None and self.report.count > before:
                info.cause = before  # e.g. no definition: what references it wait for
            if model is not None and self.report.count == before:
                self.models.append(model)

    def _model(self, name: str, key: YNode, value: YNode, info: ModelInfo) -> Model | None:
        where = f"model `{name}`"
        if isinstance(value, YScalar) and value.tag == "null":
            self.report.error(
                "E105",
                f"{where} has no definition",
                key.span,
                "empty model",
                help=f"give at least a period: `{name}: {{period: 10}}`",
            )
            return None
        body = self.mapping(value, where, f"{name}: {{period: 10, outputs: [t]}}")
        if body is None:
            return None
        f = self.fields(body, _MODEL_KEYS, where, key.span, required=("period",))
        period = offset = None
        if "period" in f:
            period = self.integer(
                f.values["period"], f"`period` of `{name}`", "period", minimum=1, time=True
            )
        if "offset" in f:
            offset = self.integer(
                f.values["offset"], f"`offset` of `{name}`", "offset", minimum=0, time=True
            )
            if offset is not None and period is not None and offset >= period:
                self.report.error(
                    "E106",
                    f"`offset` {offset} of `{name}` is not below its period {period}",
                    f.values["offset"].span,
                    "offset >= period",
                    help=f"use an offset from 0 to {period - 1}",
                    secondary=[Label(f.values["period"].span, "period declared here")],
                )
                offset = None
        before = self.report.count
        inputs, outputs = self._ports(name, f)
        if inputs is None or outputs is None:
            info.cause = before if self.report.count > before else None
        info.inputs = {p.name: p.span or key.span for p in inputs} if inputs is not None else None
        info.outputs = (
            {p.name: p.span or key.span for p in outputs} if outputs is not None else None
        )
        cost = self.number(f.values["cost"], f"`cost` of `{name}`", "cost") if "cost" in f else None
        kind = self.choice(f.values["kind"], f"`kind` of `{name}`", _KINDS) if "kind" in f else None
        if "fmu" in f and self._flag(f.values["fmu"], f"`fmu` of `{name}`"):
            self.fmu_models.add(name)
        description = (
            self.string(f.values["description"], f"`description` of `{name}`")
            if "description" in f
            else None
        )
        initial: dict[str, Value] = {}
        if "initial" in f and outputs is not None and inputs is not None:
            initial = self._initial(name, f.values["initial"], inputs, outputs)
        if period is None or inputs is None or outputs is None:
            return None
        return Model(
            name=name,
            period=period,
            offset=offset or 0,
            inputs=inputs,
            outputs=outputs,
            initial=MappingProxyType(initial),
            cost=cost,
            kind=kind,
            description=description,
            span=key.span,
        )

    def _ports(
        self, model: str, f: Fields
    ) -> tuple[tuple[Port, ...] | None, tuple[Port, ...] | None]:
        seen: dict[str, tuple[str, Span]] = {}
        result: list[tuple[Port, ...] | None] = []
        for key in ("inputs", "outputs"):
            node = f.get(key)
            if node is None:
                result.append(())
                continue
            seq = self.sequence(node, f"`{key}` of `{model}`", EXAMPLES[key])
            if seq is None:
                result.append(None)
                continue
            ports: list[Port] = []
            for item in seq.items:
                port = self.name(item, "port name")
                if port is None:
                    continue
                first = seen.get(port)
                if first is not None:
                    direction = "an input" if first[0] == "inputs" else "an output"
                    both = first[0] != key
                    self.report.error(
                        "E205",
                        f"port `{port}` of `{model}` is both an input and an output"
                        if both
                        else f"port `{port}` is declared twice in `{model}`",
                        item.span,
                        "declared again here",
                        secondary=[Label(first[1], f"declared as {direction} here")],
                        help="give every port of a model its own name"
                        if both
                        else "remove the second entry",
                    )
                    continue
                seen[port] = (key, item.span)
                ports.append(Port(port, item.span))
            result.append(tuple(ports))
        return result[0], result[1]

    def _initial(
        self, model: str, node: YNode, inputs: tuple[Port, ...], outputs: tuple[Port, ...]
    ) -> dict[str, Value]:
        body = self.mapping(node, f"`initial` of `{model}`", EXAMPLES["initial"])
        if body is None:
            return {}
        out_names = [p.name for p in outputs]
        in_names = {p.name for p in inputs}
        values: dict[str, Value] = {}
        for key, value in body.entries:
            port = self.name(key, "port name")
            if port is None:
                continue
            if port not in out_names:
                if port in in_names:
                    message = f"`{port}` is an input port of `{model}`"
                    help_text = "`initial` gives the values of output ports, read before the"
                    help_text += " model first runs"
                else:
                    message = f"model `{model}` has no output port `{port}`"
                    help_text = did_you_mean(port, out_names) or (
                        f"output ports of `{model}`: {names(out_names)}"
                        if out_names
                        else f"`{model}` declares no output ports"
                    )
                self.report.error("E202", message, key.span, "not an output port", help=help_text)
                continue
            parsed = _initial_value(value)
            if parsed is None:
                self.report.error(
                    "E216",
                    f"initial value of `{endpoint(model, port)}` must be a number, a boolean or"
                    f" a list of numbers, not {kind_name(value)}",
                    value.span,
                    "invalid initial value",
                    help=f"write e.g. `{port}: 0` or `{port}: [0.0, 0.0]`",
                )
                continue
            values[port] = parsed
        return values

    # -- dataflows ----------------------------------------------------------

    # -- what the model file adds to an imported model ------------------------

    def _overlay(self, imported: Imported, key: YScalar, value: YNode) -> None:
        """What the model file adds to the imported model ``key``."""
        base = imported.models[key.text]
        name = base.name
        where = f"model `{name}`"
        if isinstance(value, YScalar) and value.tag == "null":
            return
        body = self.mapping(value, where, f"{name}: {{offset: 5}}")
        if body is None:
            return
        f = self.fields(body, _MODEL_KEYS, where, key.span)
        changes: dict[str, object] = {}
        if "period" in f:
            self.integer(
                f.values["period"], f"`period` of `{name}`", "period", minimum=1, time=True
            )
        if "offset" in f:
            offset = self.integer(
                f.values["offset"], f"`offset` of `{name}`", "offset", minimum=0, time=True
            )
            if offset is not None and offset >= base.period:
                self.report.error(
                    "E106",
                    f"`offset` {offset} of `{name}` is not below its period {base.period}",
                    f.values["offset"].span,
                    "offset >= period",
                    help=f"use an offset from 0 to {base.period - 1}",
                )
            elif offset is not None:
                changes["offset"] = offset
        inputs, outputs = self._new_ports(base, f.values)
        changes["inputs"], changes["outputs"] = inputs, outputs
        info = self.infos[name]
        info.inputs = {p.name: p.span or key.span for p in inputs}
        info.outputs = {p.name: p.span or key.span for p in outputs}
        if "cost" in f:
            changes["cost"] = self.number(f.values["cost"], f"`cost` of `{name}`", "cost")
        if "kind" in f:
            changes["kind"] = self.choice(
                f.values["kind"], f"`kind` of `{name}`", ("continuous", "discrete")
            )
        if "description" in f:
            changes["description"] = self.string(
                f.values["description"], f"`description` of `{name}`"
            )
        if "initial" in f:
            initial: Mapping[str, Value] = self._initial(name, f.values["initial"], inputs, outputs)
            changes["initial"] = MappingProxyType(dict(initial))
        if "fmu" in f and self._flag(f.values["fmu"], f"`fmu` of `{name}`") is False:
            self.report.error(
                "E127",
                f"`{name}` comes from the configuration, whose models step as FMUs",
                f.values["fmu"].span,
                "contradicts the configuration",
                help="remove `fmu: false`",
            )
        imported.models[name] = replace(base, **changes)  # type: ignore[arg-type]

    def _flag(self, node: YNode, what: str) -> bool | None:
        """`true` or `false` (E104 for anything else)."""
        if isinstance(node, YScalar) and node.tag == "bool":
            return bool(node.value)
        self.report.error(
            "E104",
            f"{what} must be `true` or `false`, not {kind_name(node)}",
            node.span,
            "expected a boolean",
            help="write `fmu: true`",
        )
        return None

    def _new_ports(
        self, base: Model, values: Mapping[str, YNode]
    ) -> tuple[tuple[Port, ...], tuple[Port, ...]]:
        result: list[tuple[Port, ...]] = []
        known = {p.name: p for p in (*base.inputs, *base.outputs)}
        for key, ports in (("inputs", base.inputs), ("outputs", base.outputs)):
            node = values.get(key)
            added = list(ports)
            seq = self.sequence(node, f"`{key}` of `{base.name}`", f"{key}: [x]") if node else None
            for item in seq.items if seq is not None else ():
                port = self.name(item, "port name")
                if port is None:
                    continue
                first = known.get(port)
                if first is not None:
                    self.report.error(
                        "E127",
                        f"port `{endpoint(base.name, port)}` is already declared by the"
                        " configuration",
                        item.span,
                        "declared again here",
                        secondary=[Label(first.span, "declared here")] if first.span else [],
                        help="remove it from the model file: the configuration declares it",
                    )
                    continue
                new = Port(port, item.span)
                known[port] = new
                added.append(new)
            result.append(tuple(added))
        return result[0], result[1]


def _initial_value(node: YNode) -> Value | None:
    if isinstance(node, YScalar):
        if node.tag in ("int", "bool"):
            assert isinstance(node.value, int)  # bool is an int; the tag fixes the type
            return node.value
        if node.tag == "float":
            assert isinstance(node.value, float)
            return node.value
        return None
    if isinstance(node, YSeq):
        numbers: list[float] = []
        for item in node.items:
            if not (isinstance(item, YScalar) and item.tag in ("int", "float")):
                return None
            assert isinstance(item.value, int | float)
            try:
                numbers.append(float(item.value))
            except OverflowError:  # an integer beyond the float range
                return None
        return tuple(numbers)
    return None
