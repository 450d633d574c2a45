"""The processor processes of a mosaik run: started, watched and stopped by the engine.

mosaik's own ``cmd`` start stops a process with SIGTERM and one hard-coded
second of grace (then warns), and notices neither a process that dies with no
request in flight nor one that stops answering. So the engine owns them: it
starts every processor process itself (each connects back to a socket of its
own) and hands mosaik the connection (a ``Starter``), so that mosaik never
signals a process; :class:`GuardedProxy` watches every request (the user's
exception comes back as :class:`~sla_sea.engines.faults.ModelError`; no
answer within the timeout, an exit, a closed connection as
:class:`~sla_sea.engines.faults.ProcessorLostError`), and the first failure
stops the run (:meth:`Guard.watch`). A clean end sends mosaik's ``stop`` and
waits for every exit (:data:`EXIT_GRACE`); after a failure every connection is
closed (a healthy processor then exits by itself), the failed processor is
terminated, and what remains after :data:`FAULT_GRACE` is killed. Nothing it
started outlives the run (``docs/distributed.md``, *Failures*).
"""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import Awaitable, Callable, Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, TypeVar

from sla_sea.engines.faults import ProcessorLostError, exit_cause
from sla_sea.engines.mosaik_wire import received
from sla_sea.optional import require

if TYPE_CHECKING:
    from mosaik.proxies import BaseProxy, RemoteProxy
    from mosaik.simmanager import MosaikRemote
    from mosaik.starters import Starter
    from mosaik_api_v3.connection import Channel, RemoteException
else:
    _purpose = "the mosaik engine"
    RemoteProxy = require("mosaik.proxies", purpose=_purpose, extra="mosaik").RemoteProxy
    Starter = require("mosaik.starters", purpose=_purpose, extra="mosaik").Starter
    _connection = require("mosaik_api_v3.connection", purpose=_purpose, extra="mosaik")
    Channel, RemoteException = _connection.Channel, _connection.RemoteException

T = TypeVar("T")

#: How long a started process may take to connect (at least): starting 15
#: Python processes at once on two busy cores takes seconds.
START_TIMEOUT = 60.0
#: How long a processor may take to exit after a clean ``stop``.
EXIT_GRACE = 60.0
#: After a failure: how long the other processors get to exit by themselves,
#: and a terminated one before it is killed.
FAULT_GRACE = 5.0
#: How long a lost connection waits for its process's exit status.
LOST_GRACE = 5.0

@dataclass(eq=False)
class _Sim:
    """One processor process as the guard sees it."""

    name: str
    address: str | None = None
    process: asyncio.subprocess.Process | None = None
    server: asyncio.Server | None = None
    connected: asyncio.Future[tuple[asyncio.StreamReader, Any]] | None = None
    proxy: GuardedProxy | None = None
    #: Requests in flight: token -> when it was sent (the loop's clock).
    asked: dict[int, float] = field(default_factory=dict)
    #: The step in flight, the last one answered, and what that one returned
    #: (every instant before it is done).
    step_at: int | None = None
    last_step: int | None = None
    done_until: int = 0
    #: It is the processor that failed: it gets no ``stop`` and is terminated.
    failed: bool = False


class _Reader:
    """A stream whose end, or a reset connection, reads as mosaik's end of stream.

    mosaik's channel handles only a clean end of stream; a connection reset
    (the peer killed with data in flight) would stop its reader without
    failing the requests waiting for an answer, and they would wait for ever.
    """

    def __init__(self, reader: asyncio.StreamReader, on_lost: Callable[[], None]) -> None:
        self._reader = reader
        self._on_lost = on_lost

    async def readexactly(self, n: int) -> bytes:
        try:
            return await self._reader.readexactly(n)
        except (asyncio.IncompleteReadError, OSError) as exc:
            self._on_lost()
            raise asyncio.IncompleteReadError(b"", n) from exc


class GuardedProxy(RemoteProxy):
    """mosaik's proxy of a processor, with every request watched by the guard."""

    def __init__(
        self, channel: Channel, mosaik_remote: MosaikRemote, *, guard: Guard, sim: _Sim
    ) -> None:
        # No process handed to mosaik: it never terminates what the guard owns.
        super().__init__(channel, mosaik_remote)
        self.channel = channel
        self._guard = guard
        self._sim = sim

    async def send(self, request: Any) -> Any:
        guard, sim = self._guard, self._sim
        if guard.fault is not None:
            raise guard.fault
        step = request[0] == "step"
        if step:
            sim.step_at = int(request[1][0])
        token = guard.token()
        sim.asked[token] = guard.clock()
        try:
            reply = await self._channel.send(request)
        except RemoteException as exc:
            guard.fail(received(sim.name, exc.remote_type, exc.remote_msg))
            raise guard.fault or exc from None
        except (asyncio.IncompleteReadError, OSError) as exc:
            guard.lost(sim)
            raise guard.fault or ConnectionError(f"`{sim.name}` closed its connection") from exc
        finally:
            del sim.asked[token]
        if step:
            sim.step_at, sim.last_step = None, int(request[1][0])
            if isinstance(reply, int):
                sim.done_until = reply
        return reply

    async def stop(self) -> None:
        if self._guard.fault is None and not self._sim.failed:
            # A clean end: the processor leaves its loop, frees its models and
            # closes the connection, which ends this wait.
            with contextlib.suppress(asyncio.TimeoutError, asyncio.IncompleteReadError, OSError):
                await asyncio.wait_for(self._channel.send(["stop", [], {}]), FAULT_GRACE)
        with contextlib.suppress(OSError):
            await self._channel.close()  # type: ignore[no-untyped-call]
        self._reader_task.cancel()
        with contextlib.suppress(asyncio.CancelledError):
            await self._reader_task


class _Starter(Starter):
    """Hands mosaik the connection to a processor that the guard started or reached."""

    def __init__(self, guard: Guard, sim: _Sim) -> None:
        self.api_version = None
        self._guard = guard
        self._sim = sim

    async def start(
        self, sim_id: str, mosaik_remote: MosaikRemote, mosaik_config: Any
    ) -> BaseProxy:
        guard, sim = self._guard, self._sim
        reader, writer = await guard.connection(sim)
        channel = Channel(_Reader(reader, lambda: guard.lost(sim)), writer, name=sim_id)  # type: ignore[arg-type]
        sim.proxy = GuardedProxy(channel, mosaik_remote, guard=guard, sim=sim)
        return sim.proxy

    @classmethod
    def from_starter_config(cls, starter_config: Any) -> Starter | None:
        return None


class Guard:
    """The processors of one run: their processes, their requests, the first failure."""

    def __init__(self, *, timeout: float, time_unit: str) -> None:
        self.timeout = timeout
        self.time_unit = time_unit
        self.sims: dict[str, _Sim] = {}
        self.fault: BaseException | None = None
        self.failed = asyncio.Event()
        #: The run is over (or failed): exits and closed connections are expected.
        self.stopping = False
        self.world: Any = None
        self._world_down = False
        self._aborted = False
        self._loop = asyncio.get_running_loop()
        self._tokens = 0
        self._tasks: set[asyncio.Task[Any]] = set()
        self._spawn(self._watch_time())

    def clock(self) -> float:
        return self._loop.time()

    def token(self) -> int:
        self._tokens += 1
        return self._tokens

    def _spawn(self, coro: Awaitable[Any]) -> None:
        task = asyncio.ensure_future(coro)
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)

    def fail(self, fault: BaseException) -> None:
        """Record the run's first failure; the run then stops (:meth:`watch`)."""
        if self.fault is None and not self.stopping:
            self.fault = fault
            self.failed.set()

    def failure(self, sim: _Sim, cause: str) -> ProcessorLostError:
        during = sim.step_at is not None
        done = [s.done_until for s in self.sims.values()]
        return ProcessorLostError(
            sim.name,
            cause,
            time=sim.step_at if during else sim.last_step,
            during=during,
            time_unit=self.time_unit,
            complete_until=min(done) if done else None,
        )

    async def spawn(self, names: Iterable[str], command: list[str]) -> None:
        """Start one processor process per name, all at once; each connects back."""
        for name in names:
            sim = self.sims[name] = _Sim(name)
            sim.connected = self._loop.create_future()

            def on_connect(reader: asyncio.StreamReader, writer: Any, sim: _Sim = sim) -> None:
                assert sim.connected is not None
                if sim.connected.done():
                    writer.close()  # one connection per process: the first
                else:
                    sim.connected.set_result((reader, writer))

            sim.server = await asyncio.start_server(on_connect, "127.0.0.1", 0)
            host, port = sim.server.sockets[0].getsockname()[:2]
            sim.process = await asyncio.create_subprocess_exec(*command, f"{host}:{port}")
            self._spawn(self._watch_exit(sim))

    def reach(self, name: str, address: str) -> None:
        """A processor already running at ``address`` (``--address``)."""
        self.sims[name] = _Sim(name, address=address)

    def starter(self, name: str) -> Starter:
        return _Starter(self, self.sims[name])

    async def connection(self, sim: _Sim) -> tuple[asyncio.StreamReader, Any]:
        """The connection to ``sim``: accepted from its process, or opened to its address."""
        if sim.address is not None:
            host, _, port = sim.address.rpartition(":")
            try:
                return await asyncio.wait_for(
                    asyncio.open_connection(host, int(port)), self.timeout
                )
            except (OSError, asyncio.TimeoutError) as exc:
                why = str(exc) or "no answer"
                self.fail(self.failure(sim, f"could not be reached at {sim.address} ({why})"))
                raise self.fault from None  # type: ignore[misc]
        assert sim.connected is not None and sim.server is not None
        wait = max(self.timeout, START_TIMEOUT)
        try:
            return await asyncio.wait_for(asyncio.shield(sim.connected), wait)
        except asyncio.TimeoutError:
            self.fail(self.failure(sim, f"did not connect within {wait:g} s"))
            raise self.fault from None  # type: ignore[misc]
        finally:
            sim.server.close()

    async def _watch_exit(self, sim: _Sim) -> None:
        assert sim.process is not None
        code = await sim.process.wait()
        self.fail(self.failure(sim, exit_cause(code)))

    async def _watch_time(self) -> None:
        """A request unanswered for longer than the timeout: that processor stopped answering."""
        tick = min(1.0, self.timeout / 4)
        while not self.stopping:
            await asyncio.sleep(tick)
            limit = self.clock() - self.timeout
            late = {k for s in self.sims.values() for k, t in s.asked.items() if t < limit}
            if late:
                # An answer may sit unread while this process was starved of
                # CPU: let the loop read what arrived before calling anyone silent.
                await asyncio.sleep(tick / 2)
            for sim in self.sims.values():
                if late & sim.asked.keys():
                    sim.failed = True
                    self.fail(self.failure(sim, f"did not answer within {self.timeout:g} s"))

    def lost(self, sim: _Sim) -> None:
        """``sim``'s connection closed: its process's exit says why, if it has one."""
        if self.stopping or self.fault is not None:
            return
        sim.failed = True
        if sim.process is None:
            self.fail(self.failure(sim, "closed its connection"))
            return

        async def wait_exit(process: asyncio.subprocess.Process) -> None:
            with contextlib.suppress(asyncio.TimeoutError):
                code = await asyncio.wait_for(process.wait(), LOST_GRACE)
                self.fail(self.failure(sim, exit_cause(code)))
            self.fail(self.failure(sim, "closed its connection"))

        self._spawn(wait_exit(sim.process))

    async def watch(self, aw: Awaitable[T]) -> T:
        """``aw``'s result, unless a processor fails first: then the failure is raised."""
        task = asyncio.ensure_future(aw)
        alarm = asyncio.ensure_future(self.failed.wait())
        try:
            await asyncio.wait({task, alarm}, return_when=asyncio.FIRST_COMPLETED)
            if self.fault is None and task.done() and task.exception() is not None:
                # A lost connection fails the request before the exit status
                # that names the cause has arrived: give it a moment.
                with contextlib.suppress(asyncio.TimeoutError):
                    await asyncio.wait_for(asyncio.shield(alarm), LOST_GRACE)
        finally:
            alarm.cancel()
        if self.fault is not None:
            if not task.done():
                task.cancel()
                with contextlib.suppress(BaseException):
                    await task
            elif not task.cancelled():
                task.exception()  # retrieved: the failure says what happened
            raise self.fault
        return task.result()

    async def finish(self) -> None:
        """A clean end: ``stop`` to every processor, then wait for every process to exit."""
        self.stopping = True
        if self.world is not None:
            self._world_down = True
            await self.world.shutdown()
        await self._reap(EXIT_GRACE)

    async def abort(self) -> None:
        """After a failure (or an interruption): close everything, stop every process."""
        self.stopping = True
        if self._aborted:
            return
        self._aborted = True
        for sim in self.sims.values():
            if sim.proxy is not None:
                with contextlib.suppress(OSError, RuntimeError):
                    await sim.proxy.channel.close()  # type: ignore[no-untyped-call]
            elif sim.connected is not None and sim.connected.done():
                # Connected, but the run failed before mosaik took it over.
                sim.connected.result()[1].close()
            if sim.server is not None:
                sim.server.close()
        # mosaik's own tasks (one per simulator) may still wait on each other.
        current = asyncio.current_task()
        pending = [t for t in asyncio.all_tasks() if t is not current and t not in self._tasks]
        for task in pending:
            task.cancel()
        await asyncio.gather(*pending, return_exceptions=True)
        if self.world is not None and not self._world_down:
            self._world_down = True
            with contextlib.suppress(Exception):
                await self.world.shutdown()
        await self._reap(FAULT_GRACE)

    async def _reap(self, grace: float) -> None:
        """Wait ``grace`` for every process (a failed one terminated), then terminate, kill."""
        _signal([s.process for s in self.sims.values() if s.failed], "terminate")
        late = await _exits([s.process for s in self.sims.values()], grace)
        _signal(late, "terminate")  # SIGTERM unwinds a step, so the models are freed
        late = await _exits(late, FAULT_GRACE)
        _signal(late, "kill")
        await _exits(late, None)
        for task in list(self._tasks):
            task.cancel()
        await asyncio.gather(*self._tasks, return_exceptions=True)


def _signal(procs: Iterable[asyncio.subprocess.Process | None], how: str) -> None:
    for proc in procs:
        if proc is not None and proc.returncode is None:
            with contextlib.suppress(ProcessLookupError):
                getattr(proc, how)()


async def _exits(
    procs: Iterable[asyncio.subprocess.Process | None], grace: float | None
) -> list[asyncio.subprocess.Process]:
    """Wait up to ``grace`` s for ``procs`` to exit; those still running."""
    waited = [p for p in procs if p is not None]
    ends = await asyncio.gather(
        *(asyncio.wait_for(p.wait(), grace) for p in waited), return_exceptions=True
    )
    return [p for p, end in zip(waited, ends, strict=True) if isinstance(end, BaseException)]
