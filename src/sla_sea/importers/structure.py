"""The neutral result of reading a configuration: components, ports, connections.

Whatever the source (SSP, OSP-IS, a list of FMUs), a reader produces a
:class:`Structure`. Times are exact :class:`~fractions.Fraction` seconds; the
conversion to the SLA's integer ticks happens once, when the structure becomes
an SLA. Every element keeps the span of the XML element it was read from.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Literal

from sla_sea.diagnostics import Diagnostic
from sla_sea.names import endpoint
from sla_sea.source import Span

Kind = Literal["input", "output"]


def flat_name(system: str, name: str) -> str:
    """The model name of element ``name`` of the nested system whose flat name is ``system``.

    The one flattening rule of both routes (``sla import`` and ``structure:``): the
    names joined with ``.``, as OMSimulator writes a nested element (``Sub.C``), each
    name kept as spelt. A root element named ``Sub.C`` then has the name of ``C`` in
    ``Sub``: :meth:`~sla_sea.importers.naming.Naming.claim` refuses that clash (E114).
    """
    return f"{system}.{name}" if system else name


@dataclass(frozen=True, slots=True)
class Connector:
    """An input or output variable of a component, as the configuration spells it."""

    name: str
    kind: Kind
    type: str | None
    span: Span


@dataclass(frozen=True, slots=True)
class Timing:
    """A period (or offset) in seconds and where it was written."""

    seconds: Fraction
    span: Span
    #: What gave it, for messages: "OSP `stepSize`", "FMU `DefaultExperiment`"...
    origin: str


@dataclass(frozen=True, slots=True)
class Component:
    """A simulator (OSP) or component (SSP): one SLA model."""

    name: str
    source: str | None
    connectors: tuple[Connector, ...]
    span: Span
    #: The configuration's own step size as written (OSP `stepSize`, else `BaseStepSize`;
    #: SSP `osp:StepSizeHint`, else the tools' system steps): a master rounds it.
    period: Timing | None = None
    #: The FMU's suggestion (FMI 3 periodic clock, else `DefaultExperiment stepSize`).
    fmu_period: Timing | None = None
    offset: Timing | None = None
    #: Start values the configuration gives to variables (OSP `InitialValues`).
    initial: tuple[tuple[str, str, Span], ...] = ()

    @property
    def inputs(self) -> tuple[Connector, ...]:
        return tuple(c for c in self.connectors if c.kind == "input")

    @property
    def outputs(self) -> tuple[Connector, ...]:
        return tuple(c for c in self.connectors if c.kind == "output")


@dataclass(frozen=True, slots=True)
class Connection:
    """``start.output -> end.input`` as the configuration writes it."""

    start: str
    output: str
    end: str
    input: str
    span: Span

    @property
    def label(self) -> str:
        return f"{endpoint(self.start, self.output)} -> {endpoint(self.end, self.input)}"


@dataclass(frozen=True, slots=True)
class Structure:
    """A configuration's models (components), ports and connections."""

    file: str
    format: Literal["osp", "ssp", "fmu"]
    components: tuple[Component, ...]
    connections: tuple[Connection, ...]
    warnings: tuple[Diagnostic, ...] = ()
    #: Ignored items (parameters, functions...) for `--verbose` listings.
    ignored: tuple[str, ...] = ()
    #: The FMUs the configuration names that are not there (ports from the configuration).
    absent_fmus: tuple[str, ...] = ()
    #: The master's base step (OSP `BaseStepSize`, SSP `osp:FixedStepAlgorithm`), if given.
    base_step: Timing | None = None
    #: How the source tool exchanges data between simulators: libcosim's
    #: fixed-step algorithm transfers values only at common step boundaries.
    exchange: Literal["every-step", "common-steps"] = "every-step"
    #: The text of every document read (the configuration, FMUs' model descriptions), by
    #: the file label its spans name: for diagnostics' snippets.
    sources: Mapping[str, str] = field(default_factory=dict, compare=False)
    _by_name: dict[str, Component] = field(
        init=False, repr=False, compare=False, default_factory=dict
    )

    def __post_init__(self) -> None:
        self._by_name.update((c.name, c) for c in self.components)

    def component(self, name: str) -> Component | None:
        return self._by_name.get(name)
