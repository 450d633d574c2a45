"""The mosaik engine gives the in-process executor's results, read for read.

Laws:
- for R-ROSACE scenario 1 on the centralized, fcc-reverse-order and distributed
  mappings, and for hundreds of random SLAs/SEAs, ``Run.times``, ``Run.traces``
  and the observed provenance ``Run.reads`` equal ``inprocess.simulate``'s;
- a value produced at ``t`` on processor A is read on another processor from
  ``t + ts_A`` on, never earlier (formalism 4), in both directions of a cycle;
- processors already running at loopback addresses (mosaik's ``connect``) give
  the same answers as processors started by the engine.

A mosaik world costs a process per processor and a round trip per step, so the
default run starts few of them: most hand-worked systems and the random ones
share one world (:func:`shared_world`; each process hosts processor ``k`` of
every system, systems are not connected, and each LP applies the read rule
itself, so sharing changes no read), the random ones over one hyperperiod after
the warm-up (:func:`short_duration`). The same cases over three hyperperiods,
each random system with one process per processor, and R-ROSACE's 15-process
mapping are marked ``deep`` (``.ci/run`` runs them); all 100 s of R-ROSACE
under ``-m slow``.
"""

from __future__ import annotations

import random
import socket
import subprocess
import sys
import time
from dataclasses import dataclass
from math import gcd
from pathlib import Path as FsPath

import pytest

pytest.importorskip("mosaik")

from sla_sea.engines import ENGINES
from sla_sea.engines.implementation import build_implementations, load_module
from sla_sea.engines.inprocess import Run, simulate
from sla_sea.engines.mosaik_engine import (
    PROCESSOR_MODULE,
    MosaikJob,
    lp_strides,
    run_jobs,
    simulate_mosaik,
)
from sla_sea.engines.mosaik_processor import next_step
from sla_sea.engines.mosaik_wire import system_from_spec, system_spec
from sla_sea.model import Dataflow, Model, Port, Processor, Sea, Sla
from sla_sea.semantics.clock import hyperperiod

ROOT = FsPath(__file__).resolve().parents[1]
MODELS = str(ROOT / "tests" / "mosaik_models.py")
RROSACE = ROOT / "examples" / "rrosace"
PERIODS = (1, 2, 3, 4, 5, 6, 10, 12, 15, 20)


def random_system(rng: random.Random, index: int, phases: bool = False) -> tuple[Sla, Sea]:
    """A random SLA/SEA: mixed periods, offsets, fan-in/out, cycles, self-loops, timesteps.

    With ``phases``, each processor steps at its first model's offset modulo its timestep.
    """
    n = rng.randint(1, 6)
    periods = [rng.choice(PERIODS) for _ in range(n)]
    offsets = [rng.randrange(p) if rng.random() < 0.5 else 0 for p in periods]
    inputs: dict[int, list[str]] = {i: [] for i in range(n)}
    dataflows: list[Dataflow] = []
    for _ in range(rng.randint(0, 3 * n)):
        a, b = rng.randrange(n), rng.randrange(n)
        port = f"i{len(inputs[b])}"
        inputs[b].append(port)
        dataflows.append(Dataflow(f"m{a}", "o", f"m{b}", port))
    models = tuple(
        Model(
            f"m{i}",
            periods[i],
            offsets[i],
            inputs=tuple(Port(p) for p in inputs[i]),
            outputs=(Port("o"),),
            initial={"o": float(-1 - i)} if rng.random() < 0.5 else {},
        )
        for i in range(n)
    )
    sla = Sla(f"random{index}", "ms", models, tuple(dataflows))
    k = rng.randint(1, 4)
    names = list(sla.model_names)
    rng.shuffle(names)
    procs: list[Processor] = []
    assign = [rng.randrange(k) for _ in names]
    for p in range(k):
        members = tuple(m for m, a in zip(names, assign, strict=True) if a == p)
        if not members:
            continue
        g = 0
        base = sla.model(members[0]).offset if phases else 0
        for m in members:
            g = gcd(g, sla.model(m).period)
            g = gcd(g, abs(sla.model(m).offset - base))
        ts = rng.choice([d for d in range(1, g + 1) if g % d == 0]) if rng.random() < 0.5 else g
        procs.append(Processor(f"lp{p}", members, ts, phase=base % ts))
    return sla, Sea(f"random{index}", tuple(procs))


def duration_of(sla: Sla, sea: Sea) -> int:
    return 3 * hyperperiod(sla, sea) + max(m.offset for m in sla.models) + 1


def short_duration(sla: Sla, sea: Sea) -> int:
    """The warm-up (every model has run and its value crossed: largest offset plus
    largest timestep), then one hyperperiod ``H``.

    A read at ``t`` gets the newest instance ``t_m`` with ``t_m + ts_producer <=
    t`` (under common steps, taken at multiples of the two timesteps' lcm), so
    after the warm-up the reads repeat with period ``H``: one hyperperiod sees
    every steady-state read pattern once, and the warm-up every initial-value
    read. A batch is the lcm of the timesteps (see ``lp_strides``), which divides
    ``H``, and the shorter run leaves every stride as it is
    (:meth:`TestStrides.test_short_prefix_keeps_the_strides`).
    """
    warm = max(m.offset for m in sla.models) + max(p.timestep for p in sea.processors)
    return warm + hyperperiod(sla, sea) + 1


def random_jobs(seed: int, count: int, *, phases: bool = False, short: bool) -> list[MosaikJob]:
    rng = random.Random(seed)
    jobs = [job_for(*random_system(rng, i, phases=phases)) for i in range(count)]
    if short:
        jobs = [job_for(j.sla, j.sea, short_duration(j.sla, j.sea)) for j in jobs]
    return jobs


def reference(job: MosaikJob) -> Run:
    impls = build_implementations(load_module(MODELS), job.sla)
    return simulate(
        job.sla,
        job.sea,
        impls,
        duration=job.duration,
        record=job.record,
        provenance=job.provenance,
        sample_period=job.sample_period,
    )


def assert_same(got: Run, want: Run) -> None:
    assert got.times == want.times
    assert got.traces == want.traces
    assert got.reads is not None and want.reads is not None
    assert sorted(got.reads, key=repr) == sorted(want.reads, key=repr)


def job_for(sla: Sla, sea: Sea, duration: int | None = None) -> MosaikJob:
    return MosaikJob(
        sla,
        sea,
        MODELS,
        duration_of(sla, sea) if duration is None else duration,
        record=tuple(f"{m}.o" for m in sla.model_names),
        provenance=True,
    )


def fig9() -> Sla:
    """The paper's Fig. 9 plus a cycle back from C to A (both directions cross LPs)."""
    return Sla(
        "fig9",
        "ms",
        (
            Model("A", 10, inputs=(Port("x"),), outputs=(Port("o"),)),
            Model("B", 10, outputs=(Port("o"),)),
            Model("C", 10, inputs=(Port("a"), Port("b")), outputs=(Port("o"),)),
        ),
        (
            Dataflow("A", "o", "C", "a"),
            Dataflow("B", "o", "C", "b"),
            Dataflow("C", "o", "A", "x"),
        ),
    )


def hand_worked() -> dict[str, MosaikJob]:
    """The hand-worked systems of :class:`TestReadRule` and :class:`TestStrides`."""
    sla = fig9()
    first = Sea(
        "p1",
        (
            Processor("lp_a", ("A",), 10),
            Processor("lp_b", ("B",), 10),
            Processor("lp_c", ("C",), 10),
        ),
    )
    second = Sea("p2", (Processor("lp1", ("A", "C"), 10), Processor("lp2", ("B",), 10)))
    slow_fast = Sla(
        "slow-fast",
        "ms",
        (
            Model("P", 5, outputs=(Port("o"),)),
            Model("Q", 1, inputs=(Port("i0"),), outputs=(Port("o"),)),
        ),
        (Dataflow("P", "o", "Q", "i0"),),
    )
    fast_slow = Sla(
        "fast-slow",
        "ms",
        (
            Model("P", 4, inputs=(Port("i0"),), outputs=(Port("o"),)),
            Model("Q", 6, inputs=(Port("i0"),), outputs=(Port("o"),)),
        ),
        (Dataflow("P", "o", "Q", "i0"), Dataflow("Q", "o", "P", "i0")),
    )
    return {
        "fig9-first": job_for(sla, first, 40),
        "fig9-second": job_for(sla, second, 40),
        "slow-fast": job_for(
            slow_fast, Sea("s", (Processor("lp0", ("P",), 5), Processor("lp1", ("Q",), 1))), 16
        ),
        "fast-slow": job_for(
            fast_slow, Sea("s", (Processor("lp0", ("P",), 4), Processor("lp1", ("Q",), 6))), 25
        ),
        "batched-cycle": job_for(*TestStrides.pair(1, 2), 12),
    }


@dataclass(frozen=True)
class World:
    """The runs of one shared mosaik world, by name and in generation order."""

    hand: dict[str, tuple[MosaikJob, Run]]
    random: list[tuple[MosaikJob, Run]]
    phased: list[tuple[MosaikJob, Run]]


@pytest.fixture(scope="module")
def shared_world() -> World:
    """One world: the hand-worked systems, 240 random and 80 phased ones (short prefixes).

    Each process hosts processor ``k`` of every system; the systems are not
    connected, so each runs as it would alone (the deep tests run the random
    ones in worlds of their own, over three hyperperiods).
    """
    hand = hand_worked()
    plain = random_jobs(8, 240, short=True)
    phased = random_jobs(17, 80, phases=True, short=True)
    jobs = [*hand.values(), *plain, *phased]
    runs = run_jobs(jobs, shared=True)
    pairs = list(zip(jobs, runs, strict=True))
    return World(
        hand=dict(zip(hand, pairs[: len(hand)], strict=True)),
        random=pairs[len(hand) : len(hand) + len(plain)],
        phased=pairs[len(hand) + len(plain) :],
    )


def sources(run: Run) -> dict[tuple[str, str, int], int | None]:
    assert run.reads is not None
    return {(r.consumer, r.input, r.time): r.source for r in run.reads}


class TestReadRule:
    """Delivery across processors follows formalism 4 exactly, on hand-worked cases."""

    def test_fig9_first_partition(self, shared_world: World) -> None:
        """Every model on its own LP (ts 10): each remote read at t gets the instance t - 10."""
        got = sources(shared_world.hand["fig9-first"][1])
        assert got[("C", "a", 0)] is None
        assert got[("C", "b", 0)] is None
        assert got[("C", "a", 10)] == 0
        assert got[("C", "b", 30)] == 20
        assert got[("A", "x", 10)] == 0
        assert got[("A", "x", 30)] == 20

    def test_fig9_second_partition(self, shared_world: World) -> None:
        """A before C on C's LP, B elsewhere: C at t reads A from t and B from t - 10."""
        got = sources(shared_world.hand["fig9-second"][1])
        assert [got[("C", "a", t)] for t in (0, 10, 20, 30)] == [0, 10, 20, 30]
        assert [got[("C", "b", t)] for t in (0, 10, 20, 30)] == [None, 0, 10, 20]
        # C's output reaches A, before it in the order, one step later.
        assert [got[("A", "x", t)] for t in (0, 10, 20, 30)] == [None, 0, 10, 20]

    def test_producer_timestep_sets_the_delay(self, shared_world: World) -> None:
        """A fast consumer (ts 1) reads a slow producer (period 5, ts 5) 5 ticks after each run."""
        run = shared_world.hand["slow-fast"][1]
        assert run.reads is not None
        got = [r.source for r in run.reads if r.consumer == "Q"]
        assert got == [None] * 5 + [0] * 5 + [5] * 5 + [10]

    def test_slow_consumer_gets_latest_due(self, shared_world: World) -> None:
        """A consumer at ts 6 reads a producer of ts 4: the latest t_m with t_m + 4 <= t."""
        run = shared_world.hand["fast-slow"][1]
        assert run.reads is not None
        q = [(r.time, r.source) for r in run.reads if r.consumer == "Q"]
        assert q == [(0, None), (6, 0), (12, 8), (18, 12), (24, 20)]
        p = [(r.time, r.source) for r in run.reads if r.consumer == "P"]
        assert p == [(0, None), (4, None), (8, 0), (12, 6), (16, 6), (20, 12), (24, 18)]

    def test_common_steps_exchange(self) -> None:
        """Under `exchange: common-steps` (libcosim's rule), producer step 20, consumer 50:
        values cross at multiples of 100 only, so the consumer at 100 and 150 reads the
        producer's step of 80, at 200 and 250 that of 180 (as the executor does).

        In a world of its own, one process per processor: its 300 ms would make the
        shared world three times as long (that world steps at the finest timestep).
        """
        sla = Sla(
            "libcosim",
            "ms",
            (
                Model("P", 20, outputs=(Port("o"),)),
                Model("Q", 50, inputs=(Port("i0"),), outputs=(Port("o"),)),
            ),
            (Dataflow("P", "o", "Q", "i0"),),
        )
        sea = Sea(
            "s",
            (Processor("lp0", ("P",), 20), Processor("lp1", ("Q",), 50)),
            exchange="common-steps",
        )
        job = job_for(sla, sea, 300)
        run = run_jobs([job])[0]
        assert run.reads is not None
        q = [(r.time, r.source) for r in run.reads if r.consumer == "Q"]
        assert q == [(0, None), (50, None), (100, 80), (150, 80), (200, 180), (250, 180)]
        assert_same(run, reference(job))


class TestIdentityRandom:
    """Random systems: mosaik and the executor agree on traces and provenance."""

    def test_240_random_systems_shared_processes(self, shared_world: World) -> None:
        """240 random systems, run side by side in one world, equal the executor's runs.

        Over one hyperperiod after the warm-up (:func:`short_duration`); the deep
        test below runs three.
        """
        assert len(shared_world.random) == 240
        for job, got in shared_world.random:
            assert_same(got, reference(job))

    @pytest.mark.deep
    def test_240_random_systems_three_hyperperiods(self) -> None:
        """The same 240 systems over three hyperperiods, in a world of their own."""
        jobs = random_jobs(8, 240, short=False)
        for job, got in zip(jobs, run_jobs(jobs, shared=True), strict=True):
            assert_same(got, reference(job))

    @staticmethod
    def own_process_systems(seed: int, count: int, *, phases: bool = False) -> list[MosaikJob]:
        """Random systems with 2 or more LPs and a dataflow (with ``phases``, a phase)."""
        rng = random.Random(seed)
        if phases:  # the shared test drew its 80 systems from this generator first
            for i in range(80):
                random_system(rng, i, phases=True)
        jobs: list[MosaikJob] = []
        while len(jobs) < count:
            sla, sea = random_system(rng, len(jobs), phases=phases)
            if len(sea.processors) < 2 or not sla.dataflows:
                continue
            if phases and not any(p.phase for p in sea.processors):
                continue
            jobs.append(job_for(sla, sea))
        return jobs

    @pytest.mark.deep
    def test_random_systems_one_process_per_processor(self) -> None:
        """Random systems of 2-4 processors, each processor its own process, equal the executor.

        Six without phases and one with, a world each. The default run has one
        process per processor in the loopback test, the common-steps case and
        R-ROSACE's fcc-reverse-order mapping, and phases in the shared world.
        """
        jobs = [*self.own_process_systems(88, 6), *self.own_process_systems(17, 1, phases=True)]
        for job in jobs:
            assert_same(run_jobs([job])[0], reference(job))

    def test_random_phased_systems(self, shared_world: World) -> None:
        """Processors stepping at ``phase + k * ts``: 80 systems in the shared world, equal."""
        assert any(p.phase for job, _ in shared_world.phased for p in job.sea.processors)
        for job, got in shared_world.phased:
            assert_same(got, reference(job))

    @pytest.mark.deep
    def test_random_phased_systems_three_hyperperiods(self) -> None:
        jobs = random_jobs(17, 80, phases=True, short=False)
        for job, got in zip(jobs, run_jobs(jobs, shared=True), strict=True):
            assert_same(got, reference(job))

    def test_spec_round_trip(self) -> None:
        """The inline spec carries models, dataflows, initial values and processors unchanged."""
        sla, sea = random_system(random.Random(3), 0)
        sla2, sea2 = system_from_spec(system_spec(sla, sea))
        assert [
            (m.name, m.period, m.offset, m.input_names, dict(m.initial)) for m in sla2.models
        ] == [(m.name, m.period, m.offset, m.input_names, dict(m.initial)) for m in sla.models]
        assert [d.label for d in sla2.dataflows] == [d.label for d in sla.dataflows]
        assert [(p.name, p.order, p.timestep, p.phase) for p in sea2.processors] == [
            (p.name, p.order, p.timestep, p.phase) for p in sea.processors
        ]
        assert sea2.exchange == sea.exchange


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def listening(port: int) -> bool:
    table = FsPath("/proc/net/tcp").read_text().splitlines()[1:]
    for line in table:
        fields = line.split()
        if fields[1].endswith(f":{port:04X}") and fields[3] == "0A":
            return True
    return False


def start_standalone(ports: list[int]) -> list[subprocess.Popen[bytes]]:
    """One processor process per port, started together, once each listens."""
    procs = [
        subprocess.Popen(
            [sys.executable, "-m", PROCESSOR_MODULE, f"127.0.0.1:{port}", "--remote"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        for port in ports
    ]
    # The process accepts exactly one connection (mosaik's), so readiness is
    # read from the kernel's socket table rather than probed by connecting.
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        if all(listening(port) for port in ports):
            return procs
        time.sleep(0.05)
    for proc in procs:
        proc.kill()
    pytest.fail(f"processor processes did not all listen on ports {ports}")


class TestAcrossHosts:
    """Processors already running at addresses are reached with mosaik's `connect`."""

    def test_two_processors_on_loopback(self) -> None:
        """Two standalone processor processes on 127.0.0.1 give the executor's answers."""
        sla = fig9()
        sea = Sea(
            "p3",
            (
                Processor("lp_a", ("A",), 5),
                Processor("lp_b", ("B",), 10),
                Processor("lp_c", ("C",), 10),
            ),
        )
        ports = [free_port(), free_port()]
        procs = start_standalone(ports)
        try:
            job = job_for(sla, sea, 200)
            run = run_jobs(
                [job], addresses={"lp_a": f"127.0.0.1:{ports[0]}", "lp_c": f"127.0.0.1:{ports[1]}"}
            )[0]
        finally:
            for p in procs:
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()
        assert_same(run, reference(job))
        assert [p.returncode for p in procs] == [0, 0]

    def test_unknown_processor_address(self) -> None:
        """An address for a processor the SEA does not have is refused before anything starts."""
        sla = fig9()
        sea = Sea("p", (Processor("lp1", ("A", "B", "C"), 10),))
        with pytest.raises(ValueError, match="no processor `lp9`"):
            run_jobs([job_for(sla, sea, 20)], addresses={"lp9": "127.0.0.1:1"})


RROSACE_CASES = [
    ("centralized", 1_000),
    ("fcc-reverse-order", 1_000),
    pytest.param("distributed", 3_000, marks=pytest.mark.deep),
]


def rrosace_pair(mapping: str, duration: int) -> tuple[Run, Run]:
    from sla_sea.loader import load_sea, load_sla

    model = str(RROSACE / "model.yaml")
    mapping_path = str(RROSACE / "mappings" / f"{mapping}.yaml")
    record = ["flight_dynamics.vz", "flight_dynamics.h", "elevator.delta_e"]
    sla = load_sla(model)
    sea = load_sea(mapping_path, sla)
    impls = build_implementations(load_module(str(RROSACE / "models.py")), sla, scenario=1)
    want = simulate(sla, sea, impls, duration=duration, record=record, provenance=True)
    got = simulate_mosaik(
        model,
        mapping_path,
        str(RROSACE / "models.py"),
        scenario=1,
        duration=duration,
        record=record,
        provenance=True,
    )
    return got, want


@pytest.mark.skipif(not (RROSACE / "models.py").exists(), reason="R-ROSACE models not present")
class TestIdentityRrosace:
    """R-ROSACE scenario 1: mosaik and the executor agree read for read."""

    @pytest.mark.parametrize(("mapping", "duration"), RROSACE_CASES)
    def test_scenario1_prefix(self, mapping: str, duration: int) -> None:
        """The first second of scenario 1 gives identical Vz/h traces and provenance.

        R-ROSACE's periods and timesteps are 5, 10 and 20 ms and no model has an
        offset, so its hyperperiod is 20 ms and its warm-up 20 ms: one second is
        49 hyperperiods after it. Centralized runs it in one mosaik step (its
        stride is the whole run), fcc-reverse-order in 50 batches of 20 ms over
        two processes. The 15 processes of the distributed mapping (3 s, each
        model its own process) are a ``deep`` case; all 100 s of the three
        mappings run under ``-m slow``.
        """
        got, want = rrosace_pair(mapping, duration)
        assert want.reads
        assert_same(got, want)

    @pytest.mark.slow
    @pytest.mark.parametrize("mapping", ["centralized", "fcc-reverse-order", "distributed"])
    def test_scenario1_full(self, mapping: str) -> None:
        """All 100 s of scenario 1 give identical traces and provenance."""
        got, want = rrosace_pair(mapping, 100_000)
        assert_same(got, want)


class TestStrides:
    """Several LP steps per mosaik step exactly when the lookahead allows it."""

    @staticmethod
    def pair(ts_a: int, ts_b: int, *, cycle: bool = True) -> tuple[Sla, Sea]:
        """A on one LP, B on another, A -> B (and B -> A with ``cycle``)."""
        flows = [Dataflow("A", "o", "B", "i")]
        if cycle:
            flows.append(Dataflow("B", "o", "A", "i"))
        sla = Sla(
            "pair",
            "ms",
            (
                Model("A", ts_a, inputs=(Port("i"),) if cycle else (), outputs=(Port("o"),)),
                Model("B", ts_b, inputs=(Port("i"),), outputs=(Port("o"),)),
            ),
            tuple(flows),
        )
        return sla, Sea("pair", (Processor("la", ("A",), ts_a), Processor("lb", ("B",), ts_b)))

    def test_hand_worked_strides(self) -> None:
        """lcm(ts) < ts_A + ts_B batches at the largest such multiple; otherwise per timestep."""
        # ts 1, 2: lcm 2 < 3, the largest multiple of 2 below 3 is 2.
        assert lp_strides(*self.pair(1, 2), 100) == [2, 2]
        # ts 5, 20 (R-ROSACE's two LPs): 20 < 25.
        assert lp_strides(*self.pair(5, 20), 100) == [20, 20]
        # ts 3, 3: multiples of 3 below 6: 3, i.e. one step each, as before.
        assert lp_strides(*self.pair(3, 3), 100) == [3, 3]
        # ts 2, 3: lcm 6 >= 5: no common batch, each LP at its timestep.
        assert lp_strides(*self.pair(2, 3), 100) == [2, 3]
        # No dataflow between the LPs: one mosaik step covers the run.
        sla, sea = self.pair(2, 3)
        alone = Sla("alone", "ms", sla.models, ())
        assert lp_strides(alone, sea, 100) == [102, 102]

    def test_phases_step_one_by_one(self) -> None:
        """ts 1, 2 would batch by 2; with a phase on one LP each steps at its own instants.

        A (period 1) on ``la`` and B (period 2, offset 1) on ``lb`` with phase 1:
        batches starting at 0 (A) and 1 (B) would not line up, so strides stay the
        timesteps. The processor process then steps at the next instant any hosted
        LP acts: with LPs (phase 3, stride 10) and (phase 0, stride 5), after 0
        comes 3, then 5, 10, 13, 15.
        """
        sla, sea = self.pair(1, 2)
        b = Model("B", 2, 1, inputs=(Port("i"),), outputs=(Port("o"),))
        sla = Sla("pair", "ms", (sla.models[0], b), sla.dataflows)
        sea = Sea("pair", (sea.processors[0], Processor("lb", ("B",), 2, phase=1)))
        assert lp_strides(sla, sea, 100) == [1, 2]
        starts = [(3, 10), (0, 5)]
        times = [0]
        for _ in range(5):
            times.append(next_step(times[-1], starts, 5))
        assert times == [0, 3, 5, 10, 13, 15]
        assert next_step(7, [(0, 5)], 5) == 12  # no phase: time + step_size, as before

    def test_rrosace_strides(self) -> None:
        """centralized runs in one step, fcc-reverse-order in 20 ms batches, distributed per ts."""
        from sla_sea.loader import load_sea, load_sla

        sla = load_sla(RROSACE / "model.yaml")
        strides = {
            m: lp_strides(sla, load_sea(RROSACE / "mappings" / f"{m}.yaml", sla), 100_000)
            for m in ("centralized", "fcc-reverse-order", "distributed")
        }
        assert strides["centralized"] == [100_000]
        assert strides["fcc-reverse-order"] == [20, 20]
        assert strides["distributed"] == [5, 5, 5, 20, 10, 10, 10, 10, 20, 20, 20, 20, 20, 20, 5]

    def test_batched_cycle_reads_in_executor_order(self, shared_world: World) -> None:
        """A 1 ms / 2 ms cycle run in 2 ms batches gives the executor's reads, in its order."""
        job, got = shared_world.hand["batched-cycle"]
        assert lp_strides(job.sla, job.sea, job.duration) == [2, 2]
        want = reference(job)
        assert got.traces == want.traces
        assert got.reads == want.reads
        # A (ts 1) sees B's instance at t_m only from t_m + 2 on.
        a = [(r.time, r.source) for r in got.reads or [] if r.consumer == "A"]
        assert a[:6] == [(0, None), (1, None), (2, 0), (3, 0), (4, 2), (5, 2)]

    def test_short_prefix_keeps_the_strides(self) -> None:
        """One hyperperiod after the warm-up batches every random system as three do.

        With an inter-processor dataflow, the strides are the same; without, one
        mosaik step covers the whole run, whatever its length.
        """
        crossing = 0
        for seed, count, phases in ((8, 240, False), (17, 80, True)):
            shorter = random_jobs(seed, count, phases=phases, short=True)
            longer = random_jobs(seed, count, phases=phases, short=False)
            for short, long in zip(shorter, longer, strict=True):
                assert short.duration < long.duration
                got = lp_strides(short.sla, short.sea, short.duration)
                sea = short.sea
                if any(
                    sea.processor_of(d.producer) != sea.processor_of(d.consumer)
                    for d in short.sla.dataflows
                ):
                    crossing += 1
                    assert got == lp_strides(long.sla, long.sea, long.duration)
                else:
                    assert min(got) >= short.duration
        assert crossing >= 100  # 150 of the 320 systems exchange values across processors

    def test_random_systems_exercise_batching(self) -> None:
        """Most of the 240 random systems of the identity test run batched on some LP."""
        rng = random.Random(8)
        batched = 0
        for i in range(240):
            sla, sea = random_system(rng, i)
            strides = lp_strides(sla, sea, duration_of(sla, sea))
            batched += any(s > p.timestep for s, p in zip(strides, sea.processors, strict=True))
        assert batched == 164


class TestPackaging:
    """mosaik is optional and reached only through this engine."""

    def test_registry(self) -> None:
        """The engine registry names the in-process executor and the mosaik engine."""
        assert ENGINES["inprocess"] is simulate
        assert set(ENGINES) == {"inprocess", "mosaik"}

    def test_missing_mosaik_message(self, monkeypatch: pytest.MonkeyPatch) -> None:
        """Without mosaik, the engine says how to install it."""
        from sla_sea.engines import mosaik_engine

        monkeypatch.setitem(sys.modules, "mosaik", None)
        with pytest.raises(
            mosaik_engine.MosaikMissingError, match=r"pip install 'sla_sea\[mosaik\]'"
        ):
            mosaik_engine.require_mosaik()

    def test_checker_does_not_import_mosaik(self) -> None:
        """Importing the checker and the engine registry leaves mosaik unimported."""
        code = (
            "import sys, sla_sea.analysis.checker, sla_sea.engines, sla_sea.cli.check;"
            "print('mosaik' in sys.modules)"
        )
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True
        )
        assert out.stdout.strip() == "False"
