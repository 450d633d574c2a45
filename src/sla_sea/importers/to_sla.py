"""A :class:`Structure` as SLA pieces: integer periods, models, dataflows.

Periods, in order of precedence: the configuration's own step size (OSP
``stepSize``, else ``BaseStepSize``; the SSP annotations; ``--step-size`` where
the file has none), then a period the model file writes, then the FMU's (FMI 3
periodic clock, else ``DefaultExperiment stepSize``). A model file period that
contradicts the configuration is refused: the gate would check a system the tool
does not run. Only the times used choose the unit: an FMU's unused
``DefaultExperiment`` step (``0.0333...``) does not make the import fail.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from types import MappingProxyType

from sla_sea.diagnostics import Diagnostic, Label, Severity
from sla_sea.importers.structure import Component, Structure, Timing
from sla_sea.importers.units import coarsest_unit, show, to_ticks
from sla_sea.loading.reporter import Reporter
from sla_sea.model import Dataflow, Model, Port
from sla_sea.names import yaml_text
from sla_sea.source import Span

#: Largest tick count: the 64-bit logical time of the YAML files.
MAX_TICKS = 2**63 - 1
#: The origin the FMU reader gives a `DefaultExperiment stepSize`.
_DEFAULT_EXPERIMENT = "FMU `DefaultExperiment stepSize`"


@dataclass(frozen=True, slots=True)
class Timed:
    """A component's period and offset in ticks, and what gave the period."""

    period: int
    offset: int
    origin: str
    span: Span


def used_period(c: Component, written: Collection[str] = ()) -> Timing | None:
    """The configuration time that gives ``c`` its period, if one does (else the model file)."""
    if c.period is not None:
        return c.period
    return None if c.name in written else c.fmu_period


def choose_unit(
    structure: Structure,
    report: Reporter,
    extra: Iterable[Timing] = (),
    written: Collection[str] = (),
) -> str | None:
    """The coarsest unit holding every time used exactly (E126 if none down to ns).

    ``extra``: other times it must hold (a master's base step); ``written``: the
    components whose period the model file gives (their FMU's step is not used).
    """
    times: list[tuple[Fraction, Span]] = [(t.seconds, t.span) for t in extra]
    for c in structure.components:
        for t in (used_period(c, written), c.offset):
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
    notes: list[Diagnostic] | None = None,
) -> dict[str, Timed]:
    """Each component's period and offset in ``unit``; ``written``: periods from the model file.

    ``notes`` receives N501 for an SSP component whose period is its FMU's
    ``DefaultExperiment`` step, which no SSP master reads.
    """
    result: dict[str, Timed] = {}
    from_fmu: list[Component] = []
    for c in structure.components:
        timed = _timed(c, unit, written.get(c.name), report)
        if timed is not None:
            result[c.name] = timed
            if timed.origin == _DEFAULT_EXPERIMENT and structure.format == "ssp":
                from_fmu.append(c)
    if from_fmu and notes is not None:
        first = from_fmu[0]
        notes.append(
            Diagnostic(
                "N501",
                f"{len(from_fmu)} component(s) (`{first.name}` first) have no step size in the"
                " configuration: their period is their FMU's `DefaultExperiment stepSize`,"
                " which libcosim, Ecos and OMSimulator do not read",
                Severity.NOTE,
                Label(first.fmu_period.span if first.fmu_period else first.span, "period"),
                help="give the step the master runs: `sla import --step-size 10ms`, or"
                " `periods:` beside `structure:`",
            )
        )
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
                help="the configuration gives it no step size and its FMU none: give one with"
                " `sla import --step-size 10ms`, or with `periods:"
                f" {{{_key(c.name)}: 10}}` beside `structure:` in the model file",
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


def _key(name: str) -> str:
    """A component name as a YAML key of a flow mapping (quoted where YAML needs it)."""
    return yaml_text(name)


def _ticks(seconds: Fraction, unit: str, span: Span, what: str, report: Reporter) -> int | None:
    ticks = to_ticks(seconds, unit)
    if ticks is not None and ticks > MAX_TICKS:
        report.error(
            "E126",
            f"{what}, {show(seconds)}, is more than 2**63 - 1 `{unit}` (64-bit logical time)",
            span,
            "too large",
            help="check the value; sla_sea counts time in 64-bit integer ticks",
        )
        return None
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
