"""The SEA: reads a mapping file's tree into a :class:`~sla_sea.model.Sea`, against its SLA."""

from __future__ import annotations

from dataclasses import replace
from typing import Final

from sla_sea.diagnostics import Label
from sla_sea.loading.fields import EXAMPLES, Reader
from sla_sea.loading.reporter import Reporter, code, names, point
from sla_sea.loading.suggest import Suggester
from sla_sea.loading.yamlnodes import YMap, YNode, YScalar, YSeq, kind_name
from sla_sea.model import EXCHANGES, Processor, Sea, Sla, default_timestep
from sla_sea.source import Span

_SEA_KEYS: Final = ("sea", "description", "processors", "exchange")
_PROCESSOR_KEYS: Final = ("order", "timestep", "phase")
MINIMAL_SEA: Final = ("sea: example", "processors: {lp1: [A]}")


class SeaLoader(Reader):
    """Reads the mapping file against a loaded SLA."""

    def __init__(self, report: Reporter, file: str, sla: Sla) -> None:
        super().__init__(report, sla.time_unit)
        self.file = file
        self.sla = sla
        self.placed: dict[str, tuple[str, Span]] = {}
        self.suggester = Suggester(sla.model_names)
        #: Models an unknown name on a processor probably meant (by diagnostic index).
        self.meant: dict[str, int] = {}

    def load(self, root: YMap) -> Sea | None:
        fields = self.fields(
            root,
            _SEA_KEYS,
            "the mapping file",
            point(root.span),
            required=("sea", "processors"),
            unknown_help=dict.fromkeys(
                ("sla", "models", "time_unit", "dataflows"),
                "this looks like a model (SLA) file; the mapping (SEA) file starts with `sea:`",
            ),
        )
        name_node = fields.get("sea")
        name = self.string(name_node, "`sea` (the mapping's name)") if name_node else None
        description_node = fields.get("description")
        description = self.string(description_node, "`description`") if description_node else None
        exchange_node = fields.get("exchange")
        exchange = self.choice(exchange_node, "`exchange`", EXCHANGES) if exchange_node else None
        processors: list[Processor] = []
        node = fields.get("processors")
        if node is not None:
            key_span = fields.keys["processors"].span
            processors = self._processors(node, key_span)
        phased = [p.name for p in processors if p.phase]
        if exchange == "common-steps" and phased and exchange_node is not None:
            # libcosim steps every simulator from the start time: common steps are
            # multiples of the lcm counted from 0, which a phased clock never meets.
            self.report.error(
                "E106",
                f"`exchange: common-steps` counts common steps from time 0, so every"
                f" processor's phase must be 0; `{phased[0]}` has a phase",
                exchange_node.span,
                "needs phase 0 everywhere",
                help="remove the `phase:` entries, or use `exchange: every-step`",
            )
        if self.report.count or name is None or name_node is None:
            return None
        return Sea(
            name=name,
            processors=tuple(processors),
            description=description,
            file=self.file,
            span=name_node.span,
            exchange=exchange or "every-step",
        )

    def _processors(self, node: YNode, key_span: Span) -> list[Processor]:
        body = self.mapping(node, "`processors`", EXAMPLES["processors"])
        if body is None:
            return []
        result: list[Processor] = []
        if not body.entries:
            self.report.error(
                "E106",
                "`processors` declares no processor",
                key_span,
                "no processors",
                help=f"map every model: {code(EXAMPLES['processors'])}",
            )
        for key, value in body.entries:
            before = self.report.count
            processor = self._processor(key, value)
            if processor is not None:
                result.append(processor)
            elif self.report.count > before:
                # The models this broken entry lists are unmapped because of its error.
                for name in _named(value):
                    if self.sla.has_model(name) and name not in self.placed:
                        self.meant.setdefault(name, before)
        unmapped = [m for m in self.sla.model_names if m not in self.placed]
        unmapped = self._explained(unmapped, body.span)
        if unmapped and body.entries:
            first = result[0].name if result else "lp1"
            message = (
                f"model `{unmapped[0]}` is not mapped to a processor"
                if len(unmapped) == 1
                else f"{len(unmapped)} models are not mapped to a processor: {names(unmapped)}"
            )
            self.report.error(
                "E213",
                message,
                key_span,
                "every model must be mapped",
                help=f"add {'it' if len(unmapped) == 1 else 'them'} to a processor, e.g."
                f" `{first}: [..., {unmapped[0]}]`",
            )
        return result

    def _explained(self, unmapped: list[str], body: Span) -> list[str]:
        """The unmapped models that no earlier error explains.

        A misspelt model (its E201 says "did you mean"), a processor entry that
        could not be read (its first error), and the value of a duplicate
        processor key (E102, which the YAML reader drops) leave models unmapped:
        the cause gets a note instead of a second error.
        """
        diags = self.report.diagnostics
        dupes = [
            i
            for i, d in enumerate(diags)
            if d.code == "E102" and d.span is not None and _within(d.span, body)
        ]
        rest: list[str] = []
        for m in unmapped:
            i = self.meant.get(m)
            if i is None:
                rest.append(m)
                continue
            note = f"`{m}` is not mapped to a processor"
            diags[i] = replace(diags[i], notes=(*diags[i].notes, note))
        if not dupes or not rest:
            return rest
        verb = "is" if len(rest) == 1 else "are"
        note = f"only the first value is read: {names(rest)} {verb} not mapped to a processor"
        for i in dupes:
            diags[i] = replace(diags[i], notes=(*diags[i].notes, note))
        return []

    def _processor(self, key: YNode, value: YNode) -> Processor | None:
        # Any name a model may have: `sla import` names each processor after its component.
        name = self.name(key, "processor name")
        if name is None:
            return None
        where = f"processor `{name}`"
        order_node: YNode | None = None
        ts_node: YNode | None = None
        phase_node: YNode | None = None
        if isinstance(value, YScalar) and value.tag == "null":
            pass
        elif isinstance(value, YMap):
            f = self.fields(value, _PROCESSOR_KEYS, where, key.span, required=("order",))
            order_node, ts_node = f.get("order"), f.get("timestep")
            phase_node = f.get("phase")
            if order_node is None:
                return None
        elif isinstance(value, YSeq):
            order_node = value
        else:
            self.report.error(
                "E104",
                f"{where} must be a list of models or a mapping with `order`, not"
                f" {kind_name(value)}",
                value.span,
                "expected a list",
                help=f"write `{name}: [A, B]` or `{name}: {{order: [A, B], timestep: 10}}`",
            )
            return None
        before = self.report.count
        read = self._order(order_node, key, name, where)
        if read is None:
            return None
        order, spans = read
        phase = 0
        if phase_node is not None:
            got = self.integer(phase_node, f"`phase` of {where}", "phase", minimum=0, time=True)
            phase = 0 if got is None else got
        timestep: int | None = None
        if ts_node is not None:
            timestep = self.integer(
                ts_node, f"`timestep` of {where}", "timestep", minimum=1, time=True
            )
        if self.report.count != before:
            return None
        models = [self.sla.model(m) for m in order]
        if timestep is None:
            # Listing 1's rule, counted from the phase: the gcd of the periods and
            # of the offsets' distances to the phase.
            times = tuple(v for m in models for v in (m.period, abs(m.offset - phase)) if v)
            timestep = default_timestep(times)
        assert phase_node is not None or phase == 0
        if phase >= timestep and phase_node is not None:
            self.report.error(
                "E106",
                f"`phase` of {where} must be less than its timestep {timestep}, got {phase}",
                phase_node.span,
                "out of range",
                help=f"steps are at phase + k * timestep: write `phase: {phase % timestep}`",
            )
            return None
        at = (ts_node or phase_node or key).span
        self._check_timestep(name, timestep, phase, at, order=order, spans=spans)
        if self.report.count != before:
            return None
        return Processor(
            name=name,
            order=tuple(order),
            timestep=timestep,
            timestep_given=ts_node is not None,
            span=key.span,
            entry_spans=tuple(spans),
            phase=phase,
        )

    def _order(
        self, order_node: YNode | None, key: YNode, name: str, where: str
    ) -> tuple[list[str], list[Span]] | None:
        """The models a processor runs, in order, with their entries' spans (None: unusable)."""
        before = self.report.count
        order: list[str] = []
        spans: list[Span] = []
        seq = (
            self.sequence(order_node, f"`order` of {where}", "order: [A, B]")
            if order_node is not None
            else None
        )
        if order_node is not None and seq is None:
            return None
        for item in seq.items if seq is not None else ():
            model = self._entry(item, name)
            if model is not None:
                order.append(model)
                spans.append(item.span)
        if (seq is None or not seq.items) and self.report.count == before:
            self.report.error(
                "E215",
                f"{where} runs no model",
                key.span,
                "empty processor",
                help=f"list its models, e.g. `{name}: [A, B]`, or remove the processor",
            )
        return order, spans

    def _entry(self, item: YNode, processor: str) -> str | None:
        known = isinstance(item, YScalar) and item.tag == "str" and self.sla.has_model(item.text)
        # Imported models keep their configuration's spelling, which may not be a plain name.
        model = item.text if known and isinstance(item, YScalar) else self.name(item, "model name")
        if model is None:
            return None
        if not self.sla.has_model(model):
            meant = self.suggester.closest(model)
            if meant is not None:
                self.meant.setdefault(meant, self.report.count)
            self.report.error(
                "E201",
                f"unknown model `{model}` on processor `{processor}`",
                item.span,
                "no such model",
                help=self.suggester.did_you_mean(model)
                or f"the models of `{self.sla.name}` are {names(self.sla.model_names)}",
            )
            return None
        first = self.placed.get(model)
        if first is not None:
            where = "again on" if first[0] == processor else "also on"
            self.report.error(
                "E212",
                f"model `{model}` is mapped twice: on `{first[0]}` and {where} `{processor}`"
                if first[0] != processor
                else f"model `{model}` is listed twice on `{processor}`",
                item.span,
                "mapped again here",
                secondary=[Label(first[1], "first mapped here")],
                help="map every model to exactly one processor, once",
            )
            return None
        self.placed[model] = (processor, item.span)
        return model

    def _check_timestep(
        self,
        processor: str,
        timestep: int,
        phase: int,
        span: Span,
        *,
        order: list[str],
        spans: list[Span],
    ) -> None:
        problems: list[tuple[str, str, int, Span]] = []
        for model_name, entry in zip(order, spans, strict=True):
            model = self.sla.model(model_name)
            if model.period % timestep:
                problems.append((model_name, "period", model.period, entry))
            elif (model.offset - phase) % timestep:
                problems.append((model_name, "offset", model.offset, entry))
        if not problems:
            return
        model_name, what, value, entry = problems[0]
        models = [self.sla.model(m) for m in order]
        times = tuple(v for m in models for v in (m.period, abs(m.offset - phase)) if v)
        g = default_timestep(times)
        verb = "fit" if phase else "divide"
        notes = [f"it does not {verb} the {w} {v} of `{m}` either" for m, w, v, _ in problems[1:6]]
        if len(problems) > 6:
            notes.append(f"and {len(problems) - 6} more models")
        if what == "offset" and phase:
            message = (
                f"the offset {value} of `{model_name}` is not a step of `{processor}`"
                f" (phase {phase} + k * timestep {timestep})"
            )
        else:
            message = (
                f"timestep {timestep} of `{processor}` does not divide the {what} {value} of"
                f" `{model_name}`"
            )
        of = "non-zero offsets" if not phase else "offsets' distances to the phase"
        help_text = (
            f"use a divisor of {g}, the gcd of the periods and {of} on"
            f" `{processor}` (e.g. `timestep: {g}`), or leave `timestep` out"
        )
        residues = {m.offset % timestep for m in models}
        if all(m.period % timestep == 0 for m in models) and len(residues) == 1:
            help_text += (
                f"; or keep `timestep: {timestep}` and step at the models' offsets with"
                f" `phase: {residues.pop()}`"
            )
        self.report.error(
            "E214",
            message,
            span,
            f"does not {verb} {value}",
            secondary=[Label(entry, f"`{model_name}` runs on `{processor}`")],
            notes=notes,
            help=help_text,
        )


def _named(node: YNode) -> list[str]:
    """The plain strings written anywhere inside ``node`` (a processor's entry)."""
    if isinstance(node, YScalar):
        return [node.text] if node.tag == "str" else []
    if isinstance(node, YSeq):
        return [n for item in node.items for n in _named(item)]
    if isinstance(node, YMap):
        return [n for _, value in node.entries for n in _named(value)]
    return []


def _within(inner: Span, outer: Span) -> bool:
    start = (inner.line, inner.column)
    return (outer.line, outer.column) <= start < (outer.end_line, outer.end_column)
