"""One logical processor and its step: the code both engines run (``docs/semantics.md`` 3, 4).

The in-process engine (:mod:`.inprocess`) and the mosaik processor process
(:mod:`.mosaik_processor`) differ only in how they schedule processors and
carry values between them; what a processor does at one of its instants is
written here, once:

1. take, on every remote input, the newest value that has become visible: a
   value its producer wrote at ``t_m`` is visible from ``t_m + ts_producer`` on
   (under ``exchange: common-steps``, only at the shared step boundaries);
2. run the processor's models that have an instance at ``t``, in the mapping's
   order: a local input reads shared memory (what the producer last wrote,
   earlier in this step or before), a remote input the value taken in 1;
3. write each output into shared memory and hand ``(t, value)`` to each of the
   output's sinks: a consumer's channel, a message to another process, a trace.

A model whose code raises stops the step: it raises
:class:`~sla_sea.engines.faults.ModelError` (the model, its processor, the
instant and the place in the user's code), which both engines let through.

Every value carries the instant of the producer instance that wrote it, so
each read is recorded with the instance it actually got (observed provenance).
This module is part of the independent operational oracle that the property
tests compare with :mod:`sla_sea.semantics`: it imports nothing from there.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, MutableSequence
from dataclasses import dataclass, field
from math import lcm

from sla_sea.engines.faults import ModelError
from sla_sea.engines.implementation import Implementation
from sla_sea.model import Dataflow, Processor, Sea, Sla, Value

#: What a port without a declared initial value holds before its producer runs.
DEFAULT_INITIAL: Value = 0.0

#: Where a produced ``(t_m, value)`` goes: a channel's pending values, a trace...
Sink = MutableSequence[tuple[int, Value]]

#: Output ``(model, port)`` -> (value, instant of the instance that wrote it;
#: None while it holds its initial value).
Memory = dict[tuple[str, str], tuple[Value, int | None]]


@dataclass(frozen=True, slots=True)
class ObservedRead:
    """One read: ``consumer.input`` at ``time`` got the value of the producer at ``source``."""

    consumer: str
    input: str
    time: int
    source: int | None  # None: the port's initial value


@dataclass(frozen=True, slots=True)
class Input:
    """One input port of a job: where it reads, and its index among the recorded read ports."""

    port: str
    producer: str
    output: str
    #: The producer runs on another processor: read the channel, not memory.
    remote: bool
    index: int


@dataclass(slots=True)
class Channel:
    """A remote input: values received and not yet visible, and the current one."""

    #: The producer's timestep: a value written at ``t_m`` is visible from ``t_m + delay``.
    delay: int
    value: Value
    source: int | None = None
    #: ``(t_m, value)`` in increasing ``t_m``, appended by the producer's side.
    pending: deque[tuple[int, Value]] = field(default_factory=deque)
    #: Under ``exchange: common-steps``: values are taken only at multiples of this.
    every: int = 1


@dataclass(slots=True)
class Job:
    """One model on its processor: its clock, its code, its inputs and its outputs' sinks."""

    name: str
    period: int
    offset: int
    impl: Implementation
    inputs: tuple[Input, ...]
    #: One entry per declared output port, in declaration order, with its sinks.
    sinks: dict[str, list[Sink]]


@dataclass(slots=True)
class LogicalProcessor:
    """The state of one logical processor: its jobs in order, its remote inputs, its memory."""

    name: str
    timestep: int
    jobs: list[Job]
    #: ``(consumer, input)`` -> channel, for each remote input of this processor.
    channels: dict[tuple[str, str], Channel]
    #: Shared memory; processors may share one dict, since a processor reads
    #: from it only the outputs of its own models.
    memory: Memory
    #: Flat ``[port index, t, source, ...]``, or None when reads are not recorded.
    reads: list[int | None] | None
    #: The SLA's time unit, to say when a model failed.
    time_unit: str = "s"


def every(sea: Sea, df: Dataflow) -> int:
    """How often ``df``'s consumer takes what its producer published (libcosim's rule).

    Written without :mod:`sla_sea.semantics`, so that the property tests compare two
    implementations: under ``common-steps``, only at instants that are step
    boundaries of both processors.
    """
    if sea.exchange != "common-steps":
        return 1
    return lcm(sea.processor_of(df.producer).timestep, sea.processor_of(df.consumer).timestep)


def build(
    sla: Sla,
    sea: Sea,
    proc: Processor,
    implementations: Mapping[str, Implementation],
    *,
    memory: Memory,
    read_ports: list[tuple[str, str]],
    reads: list[int | None] | None,
) -> LogicalProcessor:
    """Processor ``proc`` of ``sea``, its outputs' initial values written into ``memory``.

    Each input port is appended to ``read_ports`` (its position is the port
    index of a recorded read). The outputs' sinks start empty: the engine
    connects them.
    """
    jobs: list[Job] = []
    channels: dict[tuple[str, str], Channel] = {}
    for name in proc.order:
        m = sla.model(name)
        for p in m.outputs:
            memory[(name, p.name)] = (m.initial.get(p.name, DEFAULT_INITIAL), None)
        inputs: list[Input] = []
        for df in sla.inputs_of(name):
            remote = sea.processor_of(df.producer).name != proc.name
            inputs.append(Input(df.input, df.producer, df.output, remote, len(read_ports)))
            read_ports.append((name, df.input))
            if remote:
                initial = sla.initial_value(df)
                channels[(name, df.input)] = Channel(
                    sea.processor_of(df.producer).timestep,
                    DEFAULT_INITIAL if initial is None else initial,
                    every=every(sea, df),
                )
        sinks: dict[str, list[Sink]] = {p: [] for p in m.output_names}
        jobs.append(Job(name, m.period, m.offset, implementations[name], tuple(inputs), sinks))
    return LogicalProcessor(
        proc.name, proc.timestep, jobs, channels, memory, reads, time_unit=sla.time_unit
    )


def step(lp: LogicalProcessor, t: int) -> None:
    """One step of ``lp`` at ``t``: take what became visible, then run its models in order."""
    # Before any model of this step runs: a value is visible to all of them or to none.
    for ch in lp.channels.values():
        if t % ch.every:
            continue
        pending = ch.pending
        while pending and pending[0][0] + ch.delay <= t:
            ch.source, ch.value = pending.popleft()
    memory = lp.memory
    channels = lp.channels
    reads = lp.reads
    for job in lp.jobs:
        if t < job.offset or (t - job.offset) % job.period:
            continue
        values: dict[str, Value] = {}
        for inp in job.inputs:
            src: int | None
            if inp.remote:
                ch = channels[(job.name, inp.port)]
                values[inp.port], src = ch.value, ch.source
            else:
                values[inp.port], src = memory[(inp.producer, inp.output)]
            if reads is not None:
                reads.extend((inp.index, t, src))
        try:
            outputs = job.impl.step(t, values)
        except Exception as exc:
            # The user's code failed: say which model, where and when; the run
            # stops here (a later value would be read from a stale producer).
            raise ModelError.of(
                exc, model=job.name, processor=lp.name, time=t, time_unit=lp.time_unit
            ) from exc
        # Every declared output; an undeclared one in ``outputs`` is never read.
        for port, sinks in job.sinks.items():
            v = outputs[port]
            memory[(job.name, port)] = (v, t)
            for sink in sinks:
                sink.append((t, v))


def observed(read_ports: list[tuple[str, str]], flat: list[int | None]) -> list[ObservedRead]:
    """The reads of a flat ``[port index, t, source, ...]`` list, in its order."""
    reads: list[ObservedRead] = []
    for k in range(0, len(flat), 3):
        index, t = flat[k], flat[k + 1]
        assert index is not None and t is not None  # only the source may be None
        consumer, port = read_ports[index]
        reads.append(ObservedRead(consumer, port, t, flat[k + 2]))
    return reads
