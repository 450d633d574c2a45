"""The domain: an SLA (models, dataflows, constraints) and an SEA (processors).

These are the validated forms of ``model.yaml`` and ``mapping.yaml``
(``docs/semantics.md`` sections 2 and 3). The loader is the only producer of these
objects from text, and it guarantees their invariants: names are unique, every
reference resolves, every input port is fed by at most one dataflow, every
model is mapped exactly once, and every timestep divides the periods of its
models and their offsets minus its phase. Analyses therefore never re-check them.

All types are frozen; lookup tables, built in ``__post_init__``, are not compared.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence, Sized
from dataclasses import dataclass, field, replace
from math import gcd
from types import MappingProxyType
from typing import TYPE_CHECKING, Literal

from sla_sea.diagnostics import Diagnostic
from sla_sea.names import endpoint, quote
from sla_sea.source import Span

if TYPE_CHECKING:
    from fractions import Fraction

#: A value a port holds before its producer first runs (``docs/semantics.md`` section 4).
Value = float | int | bool | tuple[float, ...]

TIME_UNITS: tuple[str, ...] = ("s", "ms", "us", "ns")
#: Ticks per second for each time unit (a trace's ``t`` column is in seconds).
TICKS_PER_SECOND: dict[str, int] = {"s": 1, "ms": 1_000, "us": 1_000_000, "ns": 1_000_000_000}

#: How values cross between processors (``docs/semantics.md``): at every step of the consumer
#: (the paper's SEA), or only at step boundaries common to both (libcosim's fixed step).
EXCHANGES: tuple[str, ...] = ("every-step", "common-steps")


@dataclass(frozen=True, slots=True)
class Port:
    """A named input or output of a model."""

    name: str
    span: Span | None = None


@dataclass(frozen=True, slots=True)
class Model:
    """A simulation component: runs at ``offset + k * period`` for k = 0, 1, ..."""

    name: str
    period: int
    offset: int = 0
    inputs: tuple[Port, ...] = ()
    outputs: tuple[Port, ...] = ()
    #: Initial value of output ports, read by consumers before the first run.
    initial: Mapping[str, Value] = field(default_factory=lambda: MappingProxyType({}))
    cost: float | None = None
    kind: str | None = None
    description: str | None = None
    span: Span | None = None

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.inputs)

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.outputs)

    def runs_at(self, t: int) -> bool:
        """Whether an instance of this model runs at logical time ``t``."""
        return t >= self.offset and (t - self.offset) % self.period == 0


@dataclass(frozen=True, slots=True)
class Dataflow:
    """``producer.output -> consumer.input``: one output port feeding one input port."""

    producer: str
    output: str
    consumer: str
    input: str
    span: Span | None = None

    @property
    def label(self) -> str:
        """The canonical text form, ``producer.port -> consumer.port`` (names quoted as
        paths need: ``"Sub.C".u``)."""
        return f"{endpoint(self.producer, self.output)} -> {endpoint(self.consumer, self.input)}"

    def __str__(self) -> str:
        return self.label


@dataclass(frozen=True, slots=True)
class Path:
    """A sequence of dataflows, each feeding the producer of the next."""

    hops: tuple[Dataflow, ...]
    span: Span | None = None
    #: How the path was written (``A -> B.x -> C``), if it was; its display name.
    text: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if not self.hops:
            msg = "a path has at least one dataflow"
            raise ValueError(msg)

    @property
    def source(self) -> str:
        return self.hops[0].producer

    @property
    def consumer(self) -> str:
        return self.hops[-1].consumer

    @property
    def models(self) -> tuple[str, ...]:
        return (self.hops[0].producer, *(h.consumer for h in self.hops))

    @property
    def label(self) -> str:
        """The path as written, else ``A -> B -> C`` (see :meth:`full_label` for ports)."""
        return self.text if self.text is not None else " -> ".join(map(quote, self.models))

    @property
    def full_label(self) -> str:
        """Every hop with its ports: ``A.t -> B.a, B.x -> C.b``."""
        return ", ".join(h.label for h in self.hops)

    def __str__(self) -> str:
        return self.label


def path_name(
    hops: Sequence[Dataflow],
    parallel: Callable[[Dataflow], bool],
    both: Callable[[str, str], bool],
) -> str:
    """A path's name, which loads back as the same path: ``A -> B -> C``, with the input port
    on a hop that has a parallel dataflow (``B.x`` selects it); the list form
    ``[A.t -> B.x, B.y -> C.b]`` when a port inside is both an input and an output (``both``).
    """
    parts = [quote(hops[0].producer)]
    for i, hop in enumerate(hops):
        if not parallel(hop):
            parts.append(quote(hop.consumer))
        elif i < len(hops) - 1 and both(hop.consumer, hop.input):
            return "[" + ", ".join(h.label for h in hops) + "]"
        else:
            parts.append(endpoint(hop.consumer, hop.input))
    return " -> ".join(parts)


@dataclass(frozen=True, slots=True)
class LatencyConstraint:
    """``min <= latency(path) <= max`` at every steady-state instance (``docs/semantics.md`` 5)."""

    name: str
    path: Path
    min: int | None = None
    max: int | None = None
    description: str | None = None
    span: Span | None = None
    kind: Literal["latency"] = "latency"


@dataclass(frozen=True, slots=True)
class CoincidenceConstraint:
    """The paths ending at ``consumer`` carry data of one origin instant (``docs/semantics.md``
    6): ``paths`` given, or every simple path from ``source`` (into one of ``inputs``)."""

    name: str
    consumer: str
    paths: tuple[Path, ...] = ()
    source: str | None = None
    inputs: tuple[str, ...] | None = None
    tolerance: int = 0
    description: str | None = None
    span: Span | None = None
    kind: Literal["coincidence"] = "coincidence"


Constraint = LatencyConstraint | CoincidenceConstraint


@dataclass(frozen=True, slots=True)
class StepRange:
    """One step a search may change (``tune:``): ``steps``, those in ``low..high`` the master
    runs as written; ``members``, the simulators that take it (one attribute of the file,
    or FMPy's one step), ``model`` first; ``source``, what it is, for messages."""

    model: str
    low: int
    high: int
    steps: tuple[int, ...]
    span: Span | None = None
    members: tuple[str, ...] = ()
    source: str = ""


@dataclass(frozen=True, slots=True)
class Tuning:
    """The ``tune:`` section: its steps, the master that runs them with its base step
    (seconds), and the configuration the steps are written back to."""

    ranges: tuple[StepRange, ...]
    master: str = "libcosim"
    base: Fraction | None = None
    configuration: str | None = None


@dataclass(frozen=True, slots=True)
class Sla:
    """Simulation Logical Architecture: models, dataflows and constraints."""

    name: str
    time_unit: str
    models: tuple[Model, ...]
    dataflows: tuple[Dataflow, ...] = ()
    constraints: tuple[Constraint, ...] = ()
    description: str | None = None
    file: str = "<sla>"
    span: Span | None = None
    #: Warnings found while loading (an imported configuration's), reported by the checker.
    warnings: tuple[Diagnostic, ...] = field(default=(), compare=False)
    #: Texts of the imported configuration files, by name, for diagnostics' snippets.
    sources: Mapping[str, str] = field(default_factory=dict, compare=False)
    #: Models that step as FMUs (``structure:``): outputs are the state at a step's end.
    fmus: frozenset[str] = field(default=frozenset(), compare=False)
    #: The SEA the configuration's master executes: checked when no mapping is given.
    execution: Execution | None = field(default=None, compare=False)
    #: The step sizes a search may change (``tune:``), if the file says.
    tuning: Tuning | None = field(default=None, compare=False)
    _by_name: Mapping[str, Model] = field(init=False, repr=False, compare=False)
    _feeding: Mapping[tuple[str, str], Dataflow] = field(init=False, repr=False, compare=False)
    _into: Mapping[str, tuple[Dataflow, ...]] = field(init=False, repr=False, compare=False)
    _out_of: Mapping[str, tuple[Dataflow, ...]] = field(init=False, repr=False, compare=False)

    def __repr__(self) -> str:
        # One line in a REPL or notebook; the content stays in the attributes.
        return (
            f"<Sla {self.name!r}: {_count(self.models, 'model')}, "
            f"{_count(self.dataflows, 'dataflow')}, {_count(self.constraints, 'constraint')}, "
            f"time unit {self.time_unit}>"
        )

    def __post_init__(self) -> None:
        into: dict[str, list[Dataflow]] = {m.name: [] for m in self.models}
        out_of: dict[str, list[Dataflow]] = {m.name: [] for m in self.models}
        for df in self.dataflows:
            into.setdefault(df.consumer, []).append(df)
            out_of.setdefault(df.producer, []).append(df)
        object.__setattr__(self, "_by_name", {m.name: m for m in self.models})
        object.__setattr__(self, "_feeding", {(d.consumer, d.input): d for d in self.dataflows})
        object.__setattr__(self, "_into", {k: tuple(v) for k, v in into.items()})
        object.__setattr__(self, "_out_of", {k: tuple(v) for k, v in out_of.items()})
        if any(p.text is None for c in self.constraints for p in _paths_of(c)):
            object.__setattr__(self, "constraints", tuple(self._named(c) for c in self.constraints))

    def _named(self, c: Constraint) -> Constraint:
        """``c`` with a name on every path, so that reports print names that load back."""
        pairs: dict[tuple[str, str], int] = {}
        for d in self.dataflows:
            pairs[d.producer, d.consumer] = pairs.get((d.producer, d.consumer), 0) + 1

        def name(p: Path) -> Path:
            if p.text is not None:
                return p
            text = path_name(
                p.hops,
                lambda d: pairs.get((d.producer, d.consumer), 0) > 1,
                lambda m, port: m in self._by_name and port in self._by_name[m].output_names,
            )
            return replace(p, text=text)

        if isinstance(c, LatencyConstraint):
            return replace(c, path=name(c.path))
        return replace(c, paths=tuple(name(p) for p in c.paths))

    def model(self, name: str) -> Model:
        """The model called ``name``; ``KeyError`` if there is none."""
        return self._by_name[name]

    def has_model(self, name: str) -> bool:
        return name in self._by_name

    @property
    def model_names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.models)

    def feeding(self, consumer: str, port: str) -> Dataflow | None:
        """The dataflow that feeds ``consumer.port``, if any."""
        return self._feeding.get((consumer, port))

    def inputs_of(self, model: str) -> tuple[Dataflow, ...]:
        """Dataflows entering ``model``, in declaration order."""
        return self._into.get(model, ())

    def outputs_of(self, model: str) -> tuple[Dataflow, ...]:
        """Dataflows leaving ``model``, in declaration order."""
        return self._out_of.get(model, ())

    def initial_value(self, dataflow: Dataflow) -> Value | None:
        """What ``dataflow``'s consumer reads before the producer's first run."""
        return self.model(dataflow.producer).initial.get(dataflow.output)


def _paths_of(c: Constraint) -> tuple[Path, ...]:
    return (c.path,) if isinstance(c, LatencyConstraint) else c.paths


@dataclass(frozen=True, slots=True)
class Processor:
    """A logical processor (an HLA federate): runs ``order`` at every ``timestep``."""

    name: str
    order: tuple[str, ...]
    timestep: int
    #: Whether the timestep was written in the mapping (else: the gcd rule).
    timestep_given: bool = False
    span: Span | None = None
    #: Where each model of ``order`` is written in the mapping file.
    entry_spans: tuple[Span | None, ...] = ()
    #: Steps are at ``phase + k * timestep`` (``0 <= phase < timestep``).
    phase: int = 0

    def steps_at(self, t: int) -> bool:
        """Whether this processor takes a step at logical time ``t``."""
        return t >= self.phase and (t - self.phase) % self.timestep == 0

    def entry_span(self, model: str) -> Span | None:
        """Where ``model`` is listed in this processor's order, if known."""
        i = self.order.index(model) if model in self.order else len(self.entry_spans)
        return self.entry_spans[i] if i < len(self.entry_spans) else None


@dataclass(frozen=True, slots=True)
class Sea:
    """Simulation Execution Architecture: models partitioned over ordered processors."""

    name: str
    processors: tuple[Processor, ...]
    description: str | None = None
    file: str = "<sea>"
    span: Span | None = None
    #: One of :data:`EXCHANGES`: when a processor sees what another published.
    exchange: str = "every-step"
    _placement: Mapping[str, tuple[Processor, int]] = field(init=False, repr=False, compare=False)

    def __repr__(self) -> str:
        models = sum(len(p.order) for p in self.processors)
        return (
            f"<Sea {self.name!r}: {_count(self.processors, 'processor')}, "
            f"{models} model{'s' * (models != 1)}>"
        )

    def __post_init__(self) -> None:
        placement = {
            name: (proc, i) for proc in self.processors for i, name in enumerate(proc.order)
        }
        object.__setattr__(self, "_placement", placement)

    def processor_of(self, model: str) -> Processor:
        """The processor ``model`` runs on; ``KeyError`` if it is not mapped."""
        return self._placement[model][0]

    def position(self, model: str) -> int:
        """0-based rank of ``model`` in its processor's order."""
        return self._placement[model][1]

    def processor(self, name: str) -> Processor:
        found = next((p for p in self.processors if p.name == name), None)
        if found is None:
            raise KeyError(name)
        return found


@dataclass(frozen=True, slots=True)
class Execution:
    """What a co-simulation master (libcosim, Ecos, FMPy) executes for an imported SLA."""

    master: str
    sea: Sea
    #: For summaries: ``ecos``, ``libcosim (the default for OSP-IS)``.
    label: str


def default_timestep(periods_and_offsets: tuple[int, ...]) -> int:
    """The paper's Listing 1 rule: the gcd of the periods and non-zero offsets."""
    g = gcd(*periods_and_offsets)
    return g if g > 0 else 1


def _count(items: Sized, noun: str) -> str:
    """``3 models``, ``1 model``: the counts of one-line reprs."""
    n = len(items)
    return f"{n} {noun}{'s' * (n != 1)}"
