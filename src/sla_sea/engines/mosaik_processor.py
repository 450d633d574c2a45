"""A mosaik simulator process that runs logical processors (``docs/semantics.md`` sections 3 and 7).

Started by the engine (``python -m sla_sea.engines.mosaik_processor
HOST:PORT``, which connects back to that address), or standalone and waiting
for mosaik's ``connect`` (``... HOST:PORT --remote``). What it runs arrives in
``init``: one entry per hosted logical processor, each naming its SLA/SEA
(files, read with :mod:`sla_sea.loader`, or an inline spec), the models
module, the scenario and the duration. Each hosted processor is one
mosaik entity; the simulator steps at the gcd of its processors' timesteps, and
a processor acts only at multiples of its own timestep (with one processor per
process, as ``sla simulate --engine mosaik`` starts them, that is its timestep).

What a processor does at one of its instants is :func:`sla_sea.engines.lpstep.step`,
the in-process engine's code; this module feeds it from mosaik and back. Every
published value travels as ``[source_time, value]``: the instant of the
producer instance that wrote it. The receiver buffers what arrives in the
input's channel, and the step accepts a value only once ``source_time +
ts_producer <= t`` (``docs/semantics.md`` section 4), so the read rule is applied
in this process, exactly, whatever mosaik's delivery time; the engine's
time-shifted connections only guarantee that nothing due at ``t`` is still in
flight when the consumer steps at ``t`` (``docs/distributed.md``). Like the
in-process engine, this module imports nothing from :mod:`sla_sea.semantics`.

A model that raises is reported as data (:class:`~.mosaik_wire.ReportedError`: the model,
the instant, the place in the user's code), since a traceback cannot cross to
the orchestrator; a failure while building a processor is reported at the
first request that can carry it (``create``).
"""

from __future__ import annotations

import contextlib
import ctypes
import signal
import sys
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from math import gcd
from types import ModuleType
from typing import TYPE_CHECKING, Any

from sla_sea.engines import lpstep
from sla_sea.engines.faults import ModelError
from sla_sea.engines.implementation import (
    Implementation,
    build_implementations,
    load_module,
)
from sla_sea.engines.lpstep import LogicalProcessor
from sla_sea.engines.mosaik_wire import (
    ReportedError,
    attr_name,
    decode_value,
    reported,
    system_from_spec,
)
from sla_sea.fmi.runtime import close_all, with_fmus
from sla_sea.model import Sea, Sla, Value
from sla_sea.optional import MissingDependencyError, require

if TYPE_CHECKING:
    import mosaik_api_v3
    from mosaik_api_v3.connection import EndOfRequests
else:
    # This module is the program of a processor process: mosaik is its reason to be.
    try:
        mosaik_api_v3 = require(
            "mosaik_api_v3", purpose="a mosaik processor process", extra="mosaik"
        )
        EndOfRequests = require(
            "mosaik_api_v3.connection", purpose="a mosaik processor process", extra="mosaik"
        ).EndOfRequests
    except MissingDependencyError as exc:
        if __name__ != "__main__":
            raise
        # Started by hand (`python -m ... HOST:PORT --remote`): one line, exit 2.
        sys.stderr.write(f"error: {exc}\n")
        raise SystemExit(2) from None

MODEL = "Processor"
#: ``prctl`` option: the signal a process gets when its parent dies (Linux).
_PR_SET_PDEATHSIG = 1


@dataclass(slots=True)
class _Hosted:
    """One hosted logical processor of one system, and what mosaik exchanges with it."""

    key: str
    lp: LogicalProcessor
    #: The processor's steps (and mosaik steps) are at ``phase + k * stride``.
    phase: int
    #: Logical time covered by one mosaik step: the timestep, or a batch of
    #: several LP steps when the engine found the lookahead to allow it.
    stride: int
    duration: int
    #: Output ports with a consumer on another processor.
    published: set[tuple[str, str]]
    #: Recorded ``model.port`` -> its ``(t_m, value)`` changes.
    history: dict[str, list[tuple[int, Value]]]
    #: Port index -> ``(consumer, input)``, for the flat reads (three ints a
    #: read keep the results message small and quick to decode).
    read_ports: list[tuple[str, str]]
    #: Published attribute -> ``(t_m, value)`` produced in this mosaik step.
    updated: dict[str, list[tuple[int, Value]]] = field(default_factory=dict)
    #: Input attribute name -> (channel key, newest ``t_m`` received).
    attr_in: dict[str, tuple[tuple[str, str], int]] = field(default_factory=dict)


_MODULES: dict[str, ModuleType] = {}


def _load_system(entry: Mapping[str, Any]) -> tuple[Sla, Sea]:
    if "spec" in entry:
        return system_from_spec(entry["spec"])
    from sla_sea import loader  # noqa: PLC0415 (only file-based runs need the loader)

    sla = loader.load_sla(entry["model"])
    return sla, loader.load_sea(entry["mapping"], sla)


def build_lp(entry: Mapping[str, Any]) -> _Hosted:
    """The state of one hosted processor, from its ``init`` entry."""
    sla, sea = _load_system(entry)
    key = str(entry["key"])
    proc = sea.processor(entry["processor"])
    spec = str(entry.get("models") or "")
    python: dict[str, Implementation] = {}
    if spec:
        module = _MODULES.get(spec)
        if module is None:
            module = _MODULES[spec] = load_module(spec)
        faults = entry.get("faults")
        python = build_implementations(
            module,
            sla,
            scenario=entry.get("scenario"),
            faults={m: tuple(f) for m, f in faults.items()} if faults else None,
        )
    # Each process loads the FMUs of its own models only.
    impls = with_fmus(
        sla,
        python,
        entry.get("fmus") or {},
        only=proc.order,
        start_values=entry.get("start_values"),
    )
    read_ports: list[tuple[str, str]] = []
    lp = lpstep.build(
        sla,
        sea,
        proc,
        impls,
        memory={},
        read_ports=read_ports,
        reads=[] if entry.get("provenance") else None,
    )
    mine = set(proc.order)
    hosted = _Hosted(
        key=key,
        lp=lp,
        phase=proc.phase,
        stride=int(entry.get("stride") or proc.timestep),
        duration=int(entry["duration"]),
        published={
            (df.producer, df.output)
            for df in sla.dataflows
            if df.producer in mine and df.consumer not in mine
        },
        history={},
        read_ports=read_ports,
    )
    for name, port in lp.channels:
        hosted.attr_in[attr_name(key, name, port)] = ((name, port), -1)
    _connect_sinks(hosted, entry.get("record", ()))
    return hosted


def _connect_sinks(hosted: _Hosted, record: Iterable[object]) -> None:
    """Published outputs feed this step's messages; recorded ones, their history."""
    recorded: set[tuple[str, str]] = set()
    for r in record:
        model, port = str(r).split(".", 1)
        recorded.add((model, port))
    for job in hosted.lp.jobs:
        for port, sinks in job.sinks.items():
            if (job.name, port) in hosted.published:
                updates: list[tuple[int, Value]] = []
                hosted.updated[attr_name(hosted.key, job.name, port)] = updates
                sinks.append(updates)
            if (job.name, port) in recorded:
                sinks.append(hosted.history.setdefault(f"{job.name}.{port}", []))


def step_lp(hosted: _Hosted, t: int, received: Mapping[str, Mapping[str, Any]]) -> None:
    """Buffer what arrived; if ``hosted`` acts at ``t``, run its steps in ``[t, t + stride)``."""
    for updates in hosted.updated.values():
        updates.clear()
    channels = hosted.lp.channels
    for attr, by_source in received.items():
        known = hosted.attr_in.get(attr)
        if known is None:
            continue
        key, last_seen = known
        ch = channels[key]
        for batch in by_source.values():
            # None is the initial data that mosaik requires on a
            # time-shifted connection: the port's initial value stands.
            if batch is None:
                continue
            for sent_raw, value in batch:
                sent = int(sent_raw)
                if sent > last_seen:
                    last_seen = sent
                    ch.pending.append((sent, decode_value(value)))
        hosted.attr_in[attr] = (key, last_seen)
    if t < hosted.phase or (t - hosted.phase) % hosted.stride or t >= hosted.duration:
        return
    for instant in range(t, min(t + hosted.stride, hosted.duration), hosted.lp.timestep):
        lpstep.step(hosted.lp, instant)


def next_step(time: int, starts: list[tuple[int, int]], step_size: int) -> int:
    """The first instant after ``time`` at which a hosted processor acts.

    Without phases that is ``time + step_size`` (the gcd of the strides); a
    processor with phase ``phi`` acts at ``phi + k * stride``.
    """
    if not any(phase for phase, _ in starts):
        return time + step_size
    nxt = [
        phase if time < phase else phase + ((time - phase) // stride + 1) * stride
        for phase, stride in starts
    ]
    return min(nxt)


class ProcessorSim(mosaik_api_v3.Simulator):
    """mosaik's view of the hosted logical processors: one entity each."""

    def __init__(self) -> None:
        super().__init__(  # type: ignore[no-untyped-call]
            {
                "api_version": "3.0",
                "type": "time-based",
                "models": {},
                "extra_methods": ["results"],
            }
        )
        self.entries: dict[str, Mapping[str, Any]] = {}
        self.lps: dict[str, _Hosted] = {}
        self.step_size = 1
        self.starts: list[tuple[int, int]] = []
        self.finalizing = False
        #: Building a processor failed: said at the first request that can.
        self.broken: Exception | None = None

    def init(
        self,
        sid: str,
        time_resolution: float = 1.0,
        **sim_params: Any,
    ) -> Any:
        attrs: list[str] = []
        for entry in sim_params.get("entities") or []:
            try:
                lp = build_lp(entry)
            except Exception as exc:
                # mosaik_api_v3 cannot answer `init` with an error (the process
                # would die with a traceback): `create` gives it instead.
                self.broken = reported(exc) or exc
                break
            self.lps[lp.key] = lp
            self.starts.append((lp.phase, lp.stride))
            attrs.extend(lp.attr_in)
            attrs.extend(attr_name(lp.key, m, p) for m, p in sorted(lp.published))
        self.step_size = gcd(0, *(lp.stride for lp in self.lps.values())) or 1
        self.meta["models"][MODEL] = {
            "public": True,
            "params": ["key"],
            "attrs": sorted(set(attrs)),
        }
        return self.meta

    def create(self, num: int, model: str, **model_params: Any) -> Any:
        if self.broken is not None:
            raise self.broken
        key = str(model_params.get("key", ""))
        if num != 1 or key not in self.lps:
            msg = f"no hosted processor `{key}` (or more than one requested)"
            raise ValueError(msg)
        return [{"eid": key, "type": model}]

    def step(self, time: int, inputs: dict[str, Any], max_advance: int) -> int:
        try:
            for key, lp in self.lps.items():
                step_lp(lp, time, inputs.get(key, {}))
        except ModelError as failure:
            raise ReportedError(failure.to_wire()) from None
        nxt = next_step(time, self.starts, self.step_size)
        if all(nxt >= lp.duration for lp in self.lps.values()):
            # The last step: free the FMUs now (their files too), before
            # the results are fetched and the process is asked to stop.
            self._close_implementations()
        return nxt

    def get_data(self, outputs: dict[str, list[str]]) -> dict[str, Any]:
        data: dict[str, Any] = {}
        for eid, attrs in outputs.items():
            updated = self.lps[eid].updated
            # Copies: the lists are cleared at the next step.
            data[eid] = {a: list(updated[a]) for a in attrs if updated.get(a)}
        return data

    def _close_implementations(self) -> None:
        for lp in self.lps.values():
            close_all(job.impl for job in lp.lp.jobs)

    def finalize(self) -> None:
        """Free every implementation that holds resources (FMU instances); idempotent."""
        self.finalizing = True
        self._close_implementations()

    def results(self, key: str) -> dict[str, Any]:
        """What processor ``key`` observed: reads and the history of recorded outputs."""
        lp = self.lps[key]
        return {"reads": lp.lp.reads, "read_ports": lp.read_ports, "history": lp.history}


def _die_with_the_engine() -> None:
    """Linux: be killed when the process that started this one dies.

    The engine waits for every process it starts; this covers the engine
    itself being killed while a step hangs (a healthy processor leaves anyway,
    when its connection closes).
    """
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


def main() -> None:
    sim = ProcessorSim()
    remote = "--remote" in sys.argv[1:]
    if not remote:
        _die_with_the_engine()

    def terminate(signum: int, frame: object) -> None:
        # SIGTERM (the engine stopping a processor that failed, or a user):
        # unwind, so the FMUs are freed, unless they are already being closed.
        if not sim.finalizing:
            raise SystemExit(128 + signum)

    signal.signal(signal.SIGTERM, terminate)
    try:
        mosaik_api_v3.start_simulation(sim, "sla_sea logical processor", configure_logging=False)
    except EndOfRequests:
        # The orchestrator closed the connection without `stop`: it stopped
        # the run (another processor failed) or went away. Nothing to add for
        # a process it started; one started by hand says why it ends.
        if remote:
            sys.stderr.write("the orchestrator closed the connection: processor stopped\n")
    finally:
        # Also on Ctrl-C or a lost orchestrator: mosaik never calls finalize then.
        sim.finalize()


if __name__ == "__main__":
    main()
