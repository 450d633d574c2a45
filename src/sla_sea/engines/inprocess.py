"""The in-process engine: runs model implementations under an SEA (``docs/semantics.md`` 3, 4, 7).

It is the independent operational oracle of the semantics: it steps logical
processors and moves values, and never asks :mod:`sla_sea.semantics` which
instance a read gets (it imports nothing from there, not even the clock). The
property tests compare what it observes with what :mod:`sla_sea.semantics`
predicts; two implementations that agree are the evidence that both are right.

What one processor does at one instant is :func:`sla_sea.engines.lpstep.step`,
which the mosaik processor process runs too; this module schedules the
processors and carries values between them, in one process. Processors run
one after another at each logical instant, which gives the results of the
concurrent execution the semantics defines: a value written at ``t`` on one
processor becomes visible on another at ``t + ts`` at the earliest, strictly
after ``t``, so no processor can see what another produced at the same instant,
whatever order they are stepped in. An inter-processor dataflow is the
consumer's channel, which the producer's output feeds directly.

Every value carries the instant of the producer instance that wrote it, so the
executor records, for each read, which instance it actually got (observed
provenance): the differential tests compare that with
:mod:`sla_sea.semantics.readrule`.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass, field
from math import gcd

from sla_sea.engines import lpstep, watchdog
from sla_sea.engines.faults import ProcessorLostError, user_place
from sla_sea.engines.implementation import Implementation
from sla_sea.engines.lpstep import DEFAULT_INITIAL, LogicalProcessor, Memory, ObservedRead
from sla_sea.model import TICKS_PER_SECOND, Sea, Sla, Value

# DEFAULT_INITIAL and ObservedRead live in lpstep, TICKS_PER_SECOND in the model;
# they stay importable from here.
__all__ = [
    "DEFAULT_INITIAL",
    "TICKS_PER_SECOND",
    "ObservedRead",
    "Run",
    "base_step",
    "default_sample_period",
    "sample_times",
    "simulate",
]


@dataclass(slots=True)
class Run:
    """What an execution produced: sampled output traces and observed provenance."""

    time_unit: str
    sample_period: int
    times: list[int] = field(default_factory=list)
    traces: dict[str, list[Value]] = field(default_factory=dict)
    reads: list[ObservedRead] | None = None

    def __repr__(self) -> str:
        reads = "" if self.reads is None else f", {len(self.reads)} reads observed"
        return (
            f"<Run {len(self.times)} samples every {self.sample_period} {self.time_unit}, "
            f"{len(self.traces)} traces{reads}>"
        )

    def seconds(self) -> list[float]:
        per = TICKS_PER_SECOND[self.time_unit]
        return [t / per for t in self.times]

    def to_csv(self) -> str:
        """Header ``t,model.port,...``; ``t`` in seconds; one row per sample."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        cols = list(self.traces)
        w.writerow(["t", *cols])
        per = TICKS_PER_SECOND[self.time_unit]
        for i, t in enumerate(self.times):
            w.writerow([repr(t / per), *(_cell(self.traces[c][i]) for c in cols)])
        return buf.getvalue()


def _cell(v: Value) -> str:
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def simulate(
    sla: Sla,
    sea: Sea,
    implementations: Mapping[str, Implementation],
    *,
    duration: int,
    record: Collection[str] = (),
    provenance: bool = False,
    sample_period: int | None = None,
    on_step: Callable[[int], None] | None = None,
    timeout: float | None = None,
) -> Run:
    """Run every model under ``sea`` for ``duration`` ticks (``0 <= t < duration``).

    ``record`` names outputs (``model.port``) to sample every ``sample_period``
    ticks (default: the gcd of the periods, e.g. R-ROSACE's 5 ms base step); a
    sample holds the value the model last produced at or before that instant.
    With ``provenance``, every read is recorded as an :class:`ObservedRead`.
    With ``timeout`` (seconds; in the main thread only, see
    :mod:`.watchdog`), a processor step that has not finished by then stops
    the run.

    Raises:
        ModelError: a model raised (the run stops at that instant).
        ProcessorLostError: a step did not finish within ``timeout``.
    """
    memory: Memory = {}
    read_ports: list[tuple[str, str]] = []
    flat: list[int | None] | None = [] if provenance else None
    lps = [
        lpstep.build(sla, sea, p, implementations, memory=memory, read_ports=read_ports, reads=flat)
        for p in sea.processors
    ]
    _connect(sla, sea, lps)
    base = base_step(sea)
    sample = sample_period or default_sample_period(sla)
    run = Run(time_unit=sla.time_unit, sample_period=sample)
    recorded: list[tuple[str, str]] = []
    for r in record:
        model, _, port = r.partition(".")
        recorded.append((model, port))
    for key in recorded:
        if key not in memory:
            msg = f"cannot record `{'.'.join(key)}`: no such output"
            raise ValueError(msg)
        run.traces[".".join(key)] = []
    procs = list(zip(sea.processors, lps, strict=True))
    t = 0
    progress = watchdog.Progress()
    with watchdog.deadline(timeout, progress):
        try:
            while t < duration:
                for proc, lp in procs:
                    if proc.steps_at(t):
                        lpstep.step(lp, t)
                        progress.steps += 1
                if t % sample == 0:
                    run.times.append(t)
                    for key in recorded:
                        run.traces[".".join(key)].append(memory[key][0])
                if on_step is not None:
                    on_step(t)
                t += base
        except watchdog.StepTimeout as exc:
            raise _hung(exc, timeout or 0.0, sla.time_unit) from None
    run.reads = None if flat is None else lpstep.observed(read_ports, flat)
    return run


def _hung(exc: watchdog.StepTimeout, timeout: float, unit: str) -> ProcessorLostError:
    """The step that did not finish: its processor, instant and model, read from the stack."""
    name, t, model = "?", None, None
    tb = exc.__traceback__
    while tb is not None:
        frame = tb.tb_frame
        if frame.f_code is lpstep.step.__code__:
            job = frame.f_locals.get("job")
            name, t = frame.f_locals["lp"].name, frame.f_locals["t"]
            model = getattr(job, "name", None)
        tb = tb.tb_next
    return ProcessorLostError(
        name,
        f"did not answer within {timeout:g} s",
        time=t,
        during=True,
        time_unit=unit,
        complete_until=t,
        model=model,
        place=user_place(exc.__traceback__),
    )


def _connect(sla: Sla, sea: Sea, lps: list[LogicalProcessor]) -> None:
    """Each inter-processor dataflow: the producer's output feeds the consumer's channel."""
    by_name = {lp.name: lp for lp in lps}
    jobs = {job.name: job for lp in lps for job in lp.jobs}
    for df in sla.dataflows:
        consumer = by_name[sea.processor_of(df.consumer).name]
        ch = consumer.channels.get((df.consumer, df.input))
        if ch is not None:
            jobs[df.producer].sinks[df.output].append(ch.pending)


def base_step(sea: Sea) -> int:
    """The oracle's own clock: the gcd of every timestep and phase."""
    return gcd(0, *(v for p in sea.processors for v in (p.timestep, p.phase))) or 1


def default_sample_period(sla: Sla) -> int:
    """The default sampling of a trace: the gcd of the periods."""
    return gcd(0, *(m.period for m in sla.models)) or 1


def sample_times(sla: Sla, sea: Sea, duration: int, sample_period: int | None) -> list[int]:
    """The instants :func:`simulate` samples: base steps in ``[0, duration)`` on the sampling."""
    sample = sample_period or default_sample_period(sla)
    return [t for t in range(0, duration, base_step(sea)) if t % sample == 0]
