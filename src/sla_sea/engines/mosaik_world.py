"""One mosaik world of processor processes, built and run under the guard.

:mod:`.mosaik_engine` says what to run (the systems, each processor's
``init`` entry, its stride); this module builds the mosaik world for it (a
simulator per processor process, an entity per hosted processor, a
time-shifted connection per inter-processor dataflow), runs it, fetches every
processor's results, and leaves no process behind. Every step goes through
:class:`~sla_sea.engines.mosaik_guard.Guard`, so that the first failure of a
processor stops the run at once and is raised.

mosaik is imported inside the functions only, as in every module of the engine.
"""

from __future__ import annotations

import asyncio
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from sla_sea.engines.faults import DEFAULT_TIMEOUT
from sla_sea.engines.mosaik_wire import attr_name
from sla_sea.model import TICKS_PER_SECOND, Sea, Sla
from sla_sea.optional import require

#: The module of a processor process (``python -m ... HOST:PORT``).
PROCESSOR_MODULE = "sla_sea.engines.mosaik_processor"

#: One processor's results (reads and recorded history), by (system, processor).
Results = dict[tuple[int, int], Any]


@dataclass(frozen=True, slots=True)
class WorldSpec:
    """What one world runs: the systems, and what each simulator process hosts."""

    systems: Sequence[tuple[Sla, Sea]]
    #: Per system, the logical time each processor covers per mosaik step.
    strides: Sequence[Sequence[int]]
    #: Simulator name -> the ``init`` entry of each processor it hosts.
    entries: Mapping[str, list[dict[str, Any]]]
    #: Simulator name -> ``host:port`` of a processor already running there.
    addresses: Mapping[str, str]
    #: Process ``k`` hosts processor ``k`` of every system (else one per processor).
    shared: bool


def slot(sea: Sea, i: int, *, shared: bool) -> str:
    """The simulator that hosts processor ``i`` of ``sea``."""
    return f"slot{i}" if shared else sea.processors[i].name


def run_world(spec: WorldSpec, until: int, timeout: float | None) -> Results:
    """Run ``spec`` for ``until`` ticks; every process it started has exited on return.

    Raises:
        ModelError, ProcessorLostError: a processor failed (see :mod:`.mosaik_guard`).
    """
    return asyncio.run(_run(spec, until, timeout))


async def _run(spec: WorldSpec, until: int, timeout: float | None) -> Results:
    mosaik = require("mosaik", purpose="the mosaik engine", extra="mosaik")
    from sla_sea.engines import mosaik_guard  # noqa: PLC0415 (it imports mosaik)

    unit = spec.systems[0][0].time_unit
    limit = DEFAULT_TIMEOUT if timeout is None else timeout
    guard = mosaik_guard.Guard(timeout=limit, time_unit=unit)
    try:
        for name, address in spec.addresses.items():
            guard.reach(name, address)
        owned = [name for name in spec.entries if name not in spec.addresses]
        command = [sys.executable, "-m", PROCESSOR_MODULE]
        await guard.watch(guard.spawn(owned, command))
        guard.world = world = mosaik.AsyncWorld(
            # The guard times every request: mosaik's own limit on `init`
            # must not cut in first.
            mosaik_config={"start_timeout": 10 * limit + mosaik_guard.START_TIMEOUT},
            time_resolution=1 / TICKS_PER_SECOND.get(unit, 1),
            skip_greetings=True,
            configure_logging=False,
            # Pushed delivery: a value sent at t over a connection shifted by d is
            # handed over at the first step >= t + d, never dropped (see docs).
            cache=False,
        )
        results = await _build_and_run(spec, world, guard, until)
        await guard.finish()
    except BaseException:
        await guard.abort()
        raise
    return results


async def _build_and_run(spec: WorldSpec, world: Any, guard: Any, until: int) -> Results:
    factories: dict[str, Any] = {}
    for name, entries in spec.entries.items():
        factories[name] = await guard.watch(
            world.start(guard.starter(name), sim_id=name, entities=entries)
        )
    entity: dict[tuple[int, int], Any] = {}
    for j, (_, sea) in enumerate(spec.systems):
        for i, _ in enumerate(sea.processors):
            factory = factories[slot(sea, i, shared=spec.shared)]
            entity[(j, i)] = await guard.watch(factory.Processor(key=str(j)))
    for j, (sla, sea) in enumerate(spec.systems):
        _connect(world, j, (sla, sea), entity, spec.strides[j])
    await guard.watch(world.run(until=until, print_progress=False))
    results: Results = {}
    for j, i in entity:
        factory = factories[slot(spec.systems[j][1], i, shared=spec.shared)]
        results[(j, i)] = await guard.watch(factory.call.results(str(j)))
    return results


def _connect(
    world: Any,
    j: int,
    system: tuple[Sla, Sea],
    entity: Mapping[tuple[int, int], Any],
    strides: Sequence[int],
) -> None:
    """One mosaik connection per inter-processor dataflow of system ``j``."""
    sla, sea = system
    index = {p.name: i for i, p in enumerate(sea.processors)}
    for df in sla.dataflows:
        a = sea.processor_of(df.producer)
        b = sea.processor_of(df.consumer)
        if a.name == b.name:
            continue
        src = attr_name(str(j), df.producer, df.output)
        world.connect(
            entity[(j, index[a.name])],
            entity[(j, index[b.name])],
            (src, attr_name(str(j), df.consumer, df.input)),
            # The producer's stride is its lookahead (see lp_strides).
            time_shifted=strides[index[a.name]],
            # mosaik needs a first value on a shifted connection;
            # None leaves the port's initial value in place.
            initial_data={src: None},
        )
