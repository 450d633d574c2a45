"""A :class:`Structure` as SLA pieces: integer periods, models, dataflows.

Periods, in order of precedence: the configuration's own step size (OSP
``stepSize``, else ``BaseStepSize``; the SSP OSP annotation), then a period the
model file writes, then the FMU's (FMI 3 periodic clock, else
``DefaultExperiment stepSize``). A model file period that contradicts the
configuration is refused: the gate would check a system the tool does not run.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from types import MappingProxyType

from sla_sea.diagnostics import Label
from sla_sea.importers.structure import Component, Structure, Timing
from sla_sea.importers.units import coarsest_unit, show, to_ticks
from sla_sea.loading.reporter import Reporter
from sla_sea.model import Dataflow, Model, Port
from sla_sea.source import Span


@dataclass(frozen=True, slots=True)
class Timed:
    """A component's period and offset in ticks, and what gave the period."""

    period: int
    offset: int
    origin: str
    span: Span


def choose_unit(
    structure: Structure, report: Reporter, extra: Iterable[Timing] = ()
) -> str | None:
    """The coarsest unit holding every configuration time exactly (E126 if none down to ns);
    ``extra``: other times it must hold (a master's base step)."""
    times: list[tuple[Fraction, Span]] = [(t.seconds, t.span) for t in extra]
    for c in structure.components:
        for t in (c.period, c.fmu_period, c.offset):
            if t is not None:
                times.append((t.seconds, t.span))
    unit = coarsest_unit(t for t, _ in times)
    if unit is None:
        bad = next(((t, s) for t, s in times if to_ticks(t, "ns") is None), times[0])
        report.error(
            "E126",
            f"time {show(bad[0])} is not a whole number of nanoseconds",
            bad[1],
            "not representable",
            help="sla_sea counts time in integer s, ms, us or ns: round the step size",
        )
    return unit


def timings(
    structure: Structure,
    unit: str,
    written: Mapping[str, tuple[int, Span]],
    report: Reporter,
) -> dict[str, Timed]:
    """Each component's period and offset in ``unit``; ``written``: periods from the model file."""
    result: dict[str, Timed] = {}
    for c in structure.components:
        timed = _timed(c, unit, written.get(c.name), report)
        if timed is not None:
            result[c.name] = timed
    return result


def _timed(
    c: Component, unit: str, written: tuple[int, Span] | None, report: Reporter
) -> Timed | None:
    source = c.period
    if source is not None and written is not None:
        ticks = to_ticks(source.seconds, unit)
        if ticks != written[0]:
            report.error(
                "E127",
                f"the model file gives `{c.name}` period {written[0]} {unit}, but the"
                f" configuration's {source.origin} is {show(source.seconds)}",
                written[1],
                "contradicts the configuration",
                secondary=[Label(source.span, f"{source.origin} here")],
                help="remove the period from the model file, or change the configuration",
            )
            return None
    if source is None and written is not None:
        period = written[0]
        origin, span = "the model file", written[1]
    else:
        source = source or c.fmu_period
        if source is None:
            report.error(
                "E125",
                f"component `{c.name}` has no period",
                c.span,
                "no step size",
                help="give it a `stepSize` in the configuration, a period in the model file"
                f" (`periods: {{{c.name}: 10}}`), or a `DefaultExperiment stepSize` in its FMU",
            )
            return None
        ticks = _ticks(source.seconds, unit, source.span, f"period of `{c.name}`", report)
        if ticks is None:
            return None
        period, origin, span = ticks, source.origin, source.span
    offset = 0
    if c.offset is not None:
        off = _ticks(c.offset.seconds, unit, c.offset.span, f"offset of `{c.name}`", report)
        offset = (off or 0) % period
    return Timed(period, offset, origin, span)


def _ticks(seconds: Fraction, unit: str, span: Span, what: str, report: Reporter) -> int | None:
    ticks = to_ticks(seconds, unit)
    if ticks is None or ticks <= 0:
        finer = coarsest_unit([seconds])
        report.error(
            "E126",
            f"{what}, {show(seconds)}, is not a whole number of `{unit}`",
            span,
            "not representable",
            help=f"use `time_unit: {finer}`" if finer else "round the step size to nanoseconds",
        )
        return None
    return ticks


def models(structure: Structure, timed: Mapping[str, Timed]) -> list[Model]:
    """One model per component, its ports as the configuration spells them."""
    out: list[Model] = []
    for c in structure.components:
        t = timed[c.name]
        out.append(
            Model(
                name=c.name,
                period=t.period,
                offset=t.offset,
                inputs=tuple(Port(p.name, p.span) for p in c.inputs),
                outputs=tuple(Port(p.name, p.span) for p in c.outputs),
                initial=MappingProxyType({}),
                span=c.span,
            )
        )
    return out


def dataflows(structure: Structure) -> list[Dataflow]:
    return [Dataflow(c.start, c.output, c.end, c.input, c.span) for c in structure.connections]
