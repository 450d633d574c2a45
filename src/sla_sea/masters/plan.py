"""What one master executes for a configuration: a :class:`Plan`, and its SEA.

A plan gives every component the period the master really steps it at (after
the master's own rounding), the timestep of the logical processor that stands
for it, how values cross between them, the values inputs see before the first
step when the master imposes them, and a located warning wherever the master
changes what the file asks. The three profiles (``libcosim``, ``ecos``,
``fmpy``) each build one; this module holds what they share.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from fractions import Fraction
from types import MappingProxyType
from typing import Literal

from sla_sea.diagnostics import Diagnostic, Label, Severity
from sla_sea.importers.structure import Component, Structure, Timing
from sla_sea.importers.units import show, to_ticks
from sla_sea.loading.reporter import Reporter
from sla_sea.model import Model, Processor, Sea
from sla_sea.source import Span

MasterName = Literal["libcosim", "ecos", "fmpy"]


@dataclass(frozen=True, slots=True)
class BaseStep:
    """A base step the user gave (``--base-step``, ``base_step:``), exact seconds."""

    seconds: Fraction
    #: Where it was written (``base_step:`` in the model file); None on the command line.
    span: Span | None
    #: How to name it in a message: "`--base-step 0.01`", "`base_step: 10ms`".
    what: str


@dataclass(frozen=True, slots=True)
class MasterChoice:
    """``sla-check --master NAME [--base-step S]``: overrides the model file's choice."""

    name: MasterName | None
    base: BaseStep | None = None


@dataclass(frozen=True, slots=True)
class ModelStep:
    """How the master steps one component."""

    name: str
    #: The period the master steps it at, where the file asked for it, and which rule gave it.
    period: Timing
    #: The timestep of its logical processor (seconds).
    timestep: Fraction


@dataclass(frozen=True, slots=True)
class Plan:
    """A master's execution of a configuration."""

    master: MasterName
    #: Chosen for the file's format (libcosim for OSP-IS), not named by the user:
    #: the format it is the default for.
    default_for: str | None
    steps: tuple[ModelStep, ...]
    exchange: Literal["every-step", "common-steps"]
    #: The base step the master runs at (seconds).
    base: Fraction
    #: ``(component, output)`` -> the value its consumers read before its first step,
    #: when the master imposes one (FMPy's 0.0).
    initial: Mapping[tuple[str, str], float]
    warnings: tuple[Diagnostic, ...]
    #: The mapping file's header: the master's rule in a few comment lines.
    comment: tuple[str, ...]

    @property
    def label(self) -> str:
        """``ecos``, or ``libcosim (the default for OSP-IS)``: for summaries."""
        if self.default_for is None:
            return self.master
        return f"{self.master} (the default for {self.default_for})"

    def timesteps(self) -> tuple[Timing, ...]:
        """The processors' timesteps, for choosing a time unit that holds them."""
        return tuple(Timing(s.timestep, s.period.span, "base step") for s in self.steps)

    def with_initial(self, model: Model) -> Model:
        """``model`` with the initial values the master imposes on its outputs."""
        values = {port: value for (name, port), value in self.initial.items() if name == model.name}
        if not values:
            return model
        return replace(model, initial=MappingProxyType({**model.initial, **values}))

    def applied(self, structure: Structure) -> Structure:
        """``structure`` with every component at the master's period (no offset: masters
        step every FMU from the start time)."""
        by_name = {s.name: s for s in self.steps}
        components = tuple(
            replace(c, period=by_name[c.name].period, fmu_period=None, offset=None)
            for c in structure.components
        )
        return replace(structure, components=components)

    def sea(self, unit: str, report: Reporter) -> Sea | None:
        """The SEA the master executes, one processor per component; None (E126 in
        ``report``) when a timestep is not a whole number of ``unit``."""
        processors = []
        for s in self.steps:
            ticks = to_ticks(s.timestep, unit)
            if ticks is None or ticks <= 0:
                report.error(
                    "E126",
                    f"the base step of {self.master}, {show(s.timestep)}, is not a whole number"
                    f" of `{unit}`",
                    s.period.span,
                    "not representable",
                    help="choose a finer `time_unit`, or a base step in whole units",
                )
                return None
            processors.append(Processor(s.name, (s.name,), ticks, timestep_given=True))
        description = " ".join(line.removeprefix("# ") for line in self.comment)
        return Sea(self.master, tuple(processors), description=description, exchange=self.exchange)


def merged(structure: Structure, plan: Plan) -> tuple[Diagnostic, ...]:
    """The reader's warnings and the plan's, a plan's W411 replacing the W404 it explains."""
    explained = {d.span for d in plan.warnings if d.code == "W411"}
    kept = (d for d in structure.warnings if not (d.code == "W404" and d.span in explained))
    return (*kept, *plan.warnings)


def own_step(structure: Structure, c: Component) -> Timing | None:
    """The step the file asks of ``c`` itself (OSP ``stepSize``, SSP ``StepSizeHint``).

    A component that asks for none carries the base step, written at the base
    step's element: that is not a request of its own.
    """
    base = structure.base_step
    if c.period is None or (base is not None and c.period.span == base.span):
        return None
    return c.period


def step_warning(message: str, span: Span, label: str, help_text: str) -> Diagnostic:
    """W406: the master steps a component at another period than the file asks."""
    return Diagnostic("W406", message, Severity.WARNING, Label(span, label), help=help_text)


def warning(code: str, message: str, span: Span | None, label: str, help_text: str) -> Diagnostic:
    return Diagnostic(
        code, message, Severity.WARNING, Label(span, label) if span else None, help=help_text
    )


def unused_fmu_step(master: str, c: Component, period: Fraction) -> Diagnostic | None:
    """W406 when ``c``'s FMU suggests a step the master does not use (it asks none itself)."""
    fmu = c.fmu_period
    if fmu is None or fmu.seconds == period:
        return None
    return step_warning(
        f"{master} steps `{c.name}` every {show(period)}: the file asks no step of its own,"
        f" and the {fmu.origin} ({show(fmu.seconds)}) is not used",
        fmu.span,
        "not used",
        "give the component its step in the configuration",
    )


def refuse(report: Reporter, structure: Structure, message: str, help_text: str) -> None:
    """E128: the master cannot run this configuration as given."""
    span = structure.components[0].span if structure.components else Span.point(structure.file)
    report.error("E128", message, span, "not runnable", help=help_text)
