"""Distributed execution on mosaik: one OS process per logical processor.

Every processor of the SEA becomes a mosaik simulator (:mod:`.mosaik_processor`)
in its own process, started by the engine (:mod:`.mosaik_guard`, which also
stops the run at the first failure) or already running at an address. Every
inter-processor dataflow becomes a mosaik connection
``time_shifted=ts_producer``; values carry the instant of the producer
instance, and the receiving processor applies the read rule of
``docs/semantics.md`` section 4 itself, in the step it shares with the
in-process engine (:mod:`.lpstep`). The results equal
:func:`sla_sea.engines.inprocess.simulate`'s, read for read (``docs/distributed.md``
gives the mapping and its limits); the traces are sampled on the in-process
engine's clock. Like every module of ``engines/``, this one imports nothing from
:mod:`sla_sea.semantics`, so that the engines stay an independent oracle.

mosaik is optional: it is imported only inside these functions, and its
absence raises :class:`MosaikMissingError`.
"""

from __future__ import annotations

import heapq
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass
from math import lcm
from operator import attrgetter
from pathlib import Path as FsPath
from types import ModuleType
from typing import Any

from sla_sea.engines import lpstep
from sla_sea.engines.inprocess import (
    Run,
    default_sample_period,
    sample_times,
)
from sla_sea.engines.lpstep import DEFAULT_INITIAL, ObservedRead
from sla_sea.engines.mosaik_wire import decode_value, system_spec
from sla_sea.engines.mosaik_world import PROCESSOR_MODULE, WorldSpec, run_world, slot
from sla_sea.model import Sea, Sla, Value
from sla_sea.optional import MissingDependencyError, require

#: The error for a missing mosaik (the name predates :mod:`sla_sea.optional`).
MosaikMissingError = MissingDependencyError

__all__ = ["PROCESSOR_MODULE", "MosaikJob", "lp_strides", "run_jobs", "simulate_mosaik"]


def require_mosaik() -> ModuleType:
    """Import mosaik, or raise :class:`MosaikMissingError` with the install hint."""
    # mosaik is an optional extra: imported here, never at module level.
    mosaik = require("mosaik", purpose="the mosaik engine", extra="mosaik")
    require("mosaik_api_v3", purpose="the mosaik engine", extra="mosaik")
    return mosaik


# --- the orchestrator ----------------------------------------------------------


@dataclass(frozen=True, slots=True)
class MosaikJob:
    """One system to run: the objects, how processes get them, and what to record.

    With ``files`` (model, mapping), every process loads them with
    :mod:`sla_sea.loader`; without, the SLA/SEA travel inline in ``init``.
    """

    sla: Sla
    sea: Sea
    models: str
    duration: int
    scenario: int | None = None
    record: tuple[str, ...] = ()
    provenance: bool = False
    sample_period: int | None = None
    #: Passed to the models module's ``build(sla, scenario=..., faults=...)``.
    faults: Mapping[str, tuple[int, float]] | None = None
    files: tuple[str, str] | None = None
    #: Model -> FMU file (absolute); each process loads those of its own models.
    fmus: Mapping[str, str] | None = None
    #: Model -> {FMU variable: start value}.
    start_values: Mapping[str, Mapping[str, Value]] | None = None


def simulate_mosaik(
    model_path: str,
    mapping_path: str,
    models_spec: str,
    *,
    scenario: int | None,
    duration: int,
    record: Collection[str],
    provenance: bool,
    sample_period: int | None = None,
    addresses: Mapping[str, str] | None = None,
    timeout: float | None = None,
    faults: Mapping[str, tuple[int, float]] | None = None,
    fmus: Mapping[str, str] | None = None,
    start_values: Mapping[str, Mapping[str, Value]] | None = None,
    sla_override: Sla | None = None,
) -> Run:
    """Run the system of ``model_path``/``mapping_path`` with one mosaik process per processor.

    ``addresses`` maps a processor name to ``host:port`` where a processor process
    already waits (``python -m sla_sea.engines.mosaik_processor HOST:PORT --remote``);
    the others are started by the engine. ``timeout`` (seconds) is how long a
    processor may take to answer one request before the run stops as failed
    (default 30). ``faults`` (model -> (tick, bias)) is passed
    to the models module's ``build`` in every process. ``fmus`` (model -> FMU
    file) runs those models as FMUs; ``models_spec`` may then be empty when
    every model has one. ``sla_override`` replaces the loaded SLA (same models,
    other initial values). Results equal
    :func:`sla_sea.engines.inprocess.simulate`'s.

    Raises:
        MosaikMissingError: mosaik is not installed.
        ValueError: an unknown processor in ``addresses`` or an unknown recorded
            output.
        ModelError: a model raised (the run stops at that instant).
        ProcessorLostError: a processor process died, closed its connection or
            did not answer within ``timeout``.
    """
    require_mosaik()
    from sla_sea import loader  # noqa: PLC0415 (keeps this module light to import)

    sla = loader.load_sla(model_path)
    sea = loader.load_sea(mapping_path, sla)
    files: tuple[str, str] | None = (
        str(FsPath(model_path).resolve()),
        str(FsPath(mapping_path).resolve()),
    )
    if sla_override is not None:
        # Initial values found at run time (FMUs' initialised outputs) travel
        # inline: the processes cannot read them from the model file.
        sla, files = sla_override, None
    job = MosaikJob(
        sla,
        sea,
        _portable(models_spec),
        duration,
        scenario=scenario,
        record=tuple(record),
        provenance=provenance,
        sample_period=sample_period,
        faults=dict(faults) if faults else None,
        files=files,
        fmus={m: str(FsPath(f).resolve()) for m, f in (fmus or {}).items()} or None,
        start_values=start_values,
    )
    return run_jobs([job], addresses=addresses, timeout=timeout)[0]


def _portable(spec: str) -> str:
    """A models path that another process (another cwd) still finds."""
    path = FsPath(spec)
    if spec and (spec.endswith(".py") or path.exists()):
        return str(path.resolve())
    return spec


def run_jobs(
    jobs: Sequence[MosaikJob],
    *,
    addresses: Mapping[str, str] | None = None,
    shared: bool | None = None,
    timeout: float | None = None,
) -> list[Run]:
    """Run ``jobs`` in one mosaik world and return one :class:`Run` each.

    With one job (``shared`` false), each processor is its own simulator
    process, named after the processor. With ``shared``, the systems run side by
    side: process ``k`` hosts processor ``k`` of every system (independent
    entities, no connection between systems), which costs a few processes for
    hundreds of systems; the differential tests use it. ``timeout`` (seconds,
    default :data:`~.faults.DEFAULT_TIMEOUT`) is how long a processor may
    take to answer one request before it counts as stopped.

    Raises:
        ModelError: a model's code raised (in a processor process).
        ProcessorLostError: a processor process died, closed its connection or
            did not answer within ``timeout``; every process is stopped first.
    """
    require_mosaik()
    if shared is None:
        shared = len(jobs) > 1
    if not shared and len(jobs) != 1:
        msg = "without `shared`, a world runs exactly one system"
        raise ValueError(msg)
    for job in jobs:
        _check_record(job)
    runs = [_empty_run(job) for job in jobs]
    until = max((j.duration for j in jobs), default=0)
    if until <= 0:
        return runs
    strides = [lp_strides(job.sla, job.sea, job.duration) for job in jobs]
    entries = _entries(jobs, strides, shared=shared)
    addresses = dict(addresses or {})
    unknown = sorted(set(addresses) - set(entries))
    if unknown:
        msg = "no processor " + ", ".join(f"`{u}`" for u in unknown) + " to connect to"
        raise ValueError(msg)
    spec = WorldSpec(
        systems=[(job.sla, job.sea) for job in jobs],
        strides=strides,
        entries=entries,
        addresses=addresses,
        shared=shared,
    )
    results = run_world(spec, until, timeout)
    for j, job in enumerate(jobs):
        _fill_run(job, runs[j], [results[(j, i)] for i in range(len(job.sea.processors))])
    return runs


def _entries(
    jobs: Sequence[MosaikJob], strides: list[list[int]], *, shared: bool
) -> dict[str, list[dict[str, Any]]]:
    """Simulator name -> the ``init`` entry of each processor it hosts."""
    entries: dict[str, list[dict[str, Any]]] = {}
    for j, job in enumerate(jobs):
        base: dict[str, Any] = {
            "models": job.models,
            "scenario": job.scenario,
            "duration": job.duration,
            "record": list(job.record),
            "provenance": job.provenance,
            "faults": {m: list(f) for m, f in (job.faults or {}).items()},
            "fmus": dict(job.fmus or {}),
            "start_values": {m: dict(v) for m, v in (job.start_values or {}).items()},
        }
        if job.files is not None:
            base["model"], base["mapping"] = job.files
        else:
            base["spec"] = system_spec(job.sla, job.sea)
        for i, proc in enumerate(job.sea.processors):
            entries.setdefault(slot(job.sea, i, shared=shared), []).append(
                {**base, "key": str(j), "processor": proc.name, "stride": strides[j][i]}
            )
    return entries


def lp_strides(sla: Sla, sea: Sea, duration: int) -> list[int]:
    """Logical time each processor covers per mosaik step (its synchronisation period).

    By default a processor synchronises at every step (``phase + k * ts``)
    and publishes with lookahead ``ts_A``. When a common batch ``B`` (a multiple of every
    timestep) is smaller than ``ts_A + ts_B`` for every inter-processor
    dataflow ``A -> B``, each processor can run ``B / ts`` LP steps per mosaik
    step instead: consumer ``B``'s last step in batch ``[T, T + B)``, at
    ``T + B - ts_B``, reads producer instances ``t_m <= T + B - ts_B - ts_A <
    T``, all in producer batches that ended by ``T`` and reach it over a
    connection shifted by ``B``. Without inter-processor dataflows one mosaik
    step runs the whole duration.
    """
    steps = [p.timestep for p in sea.processors]
    phased = any(p.phase for p in sea.processors)
    common = lcm(1, *steps)
    whole = max(common, -(-duration // common) * common)
    bound: int | None = None
    for df in sla.dataflows:
        a = sea.processor_of(df.producer)
        b = sea.processor_of(df.consumer)
        if a.name != b.name:
            pair = a.timestep + b.timestep
            bound = pair if bound is None else min(bound, pair)
    if bound is None:
        return [whole] * len(steps)
    # Batches of processors with different phases do not line up, and the
    # argument above needs them to: phased processors step one by one.
    if common >= bound or phased:
        return steps
    batch = min((bound - 1) // common * common, whole)
    return [batch] * len(steps)


def _check_record(job: MosaikJob) -> None:
    for r in job.record:
        model, _, port = r.partition(".")
        if not job.sla.has_model(model) or port not in job.sla.model(model).output_names:
            msg = f"cannot record `{r}`: no such output"
            raise ValueError(msg)


def _empty_run(job: MosaikJob) -> Run:
    sample = job.sample_period or default_sample_period(job.sla)
    return Run(time_unit=job.sla.time_unit, sample_period=sample)


def _fill_run(job: MosaikJob, run: Run, results: list[dict[str, Any]]) -> None:
    # The executor's sampling, so that the two runs compare sample for sample.
    run.times = sample_times(job.sla, job.sea, job.duration, job.sample_period)
    history: dict[str, list[Any]] = {}
    for res in results:
        history.update(res["history"])
    for r in job.record:
        model, port = r.split(".", 1)
        initial = job.sla.model(model).initial.get(port, DEFAULT_INITIAL)
        changes = history.get(r, [])
        trace: list[Value] = []
        k, current = 0, initial
        for t in run.times:
            while k < len(changes) and changes[k][0] <= t:
                current = decode_value(changes[k][1])
                k += 1
            trace.append(current)
        run.traces[r] = trace
    if job.provenance:
        # The executor's order: by instant, then processor, then model order.
        # Each processor's reads are already by instant, then model order, and
        # the merge keeps the processor order among equal instants.
        streams = [_reads_of(res) for res in results]
        if len(streams) == 1:
            run.reads = streams[0]
        else:
            run.reads = list(heapq.merge(*streams, key=attrgetter("time")))


def _reads_of(res: Mapping[str, Any]) -> list[ObservedRead]:
    """The reads of one processor, from their flat ``[port, t, source, ...]`` form."""
    ports = [(str(c), str(p)) for c, p in res["read_ports"]]
    return lpstep.observed(ports, res["reads"] or [])
