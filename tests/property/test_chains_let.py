"""Chain figures on random LET-shaped systems, against the LET identities and a simulation.

A LET-shaped system: every task alone on a processor whose timestep is its
period and whose phase is its offset, so that it reads at its release and its
output becomes visible one period later. Periods are drawn from the automotive
shares of Kramer et al. (1, 2, 5, 10, 20, 50, 100, 200, 1000 ms); chains have
2 to 8 tasks and random phases.

Laws, with ``L`` the path latency over the steady window, ``T_1`` and ``T_E``
the first and last periods:

- max reduced data age = L_max + T_E, min reduced data age = L_min + T_E,
  max data age = L_max + 2 T_E, max reaction time = max data age,
  max reduced reaction time = L_max + 2 T_E - T_1 (independent LET analyses);
- the data ages and the maximum reaction time equal those of a brute-force,
  event-by-event simulation of the LET tasks written here (writes at an
  instant before reads; no read rule of ``sla_sea`` involved), and the
  witness chains have the lengths they claim;
- on arbitrary random SEAs (not LET-shaped), max reaction time = max data age
  and max reduced reaction time = max reaction time - T_1 (Günzel et al. 2023);
- on random chains under random SEAs with phases, the data ages and the maximum
  reaction time equal those observed in an execution by the in-process executor
  (each job passes on the read instant of the first job its data came from).
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Mapping
from math import lcm

from hypothesis import given, settings
from hypothesis import strategies as st

from sla_sea.analysis.chains import chain_metrics
from sla_sea.analysis.latency import path_latency
from sla_sea.engines.inprocess import simulate
from sla_sea.model import Dataflow, Model, Path, Port, Processor, Sea, Sla, Value
from tests.property.budget import examples
from tests.property.strategies import PERIODS as SMALL_PERIODS
from tests.property.strategies import seas, systems

EXAMPLES = examples(60)
PERIODS = (1, 2, 5, 10, 20, 50, 100, 200, 1000)


@st.composite
def let_chains(draw: st.DrawFn) -> tuple[Sla, Sea, Path]:
    n = draw(st.integers(2, 8))
    periods = [draw(st.sampled_from(PERIODS)) for _ in range(n)]
    offsets = [draw(st.integers(0, p - 1)) for p in periods]
    hops = tuple(Dataflow(f"t{i}", "o", f"t{i + 1}", "i") for i in range(n - 1))
    models = tuple(
        Model(
            f"t{i}", periods[i], offsets[i], inputs=(Port("i"),) if i else (), outputs=(Port("o"),)
        )
        for i in range(n)
    )
    sla = Sla("let", "ms", models, hops)
    procs = tuple(
        Processor(f"p{i}", (f"t{i}",), periods[i], timestep_given=True, phase=offsets[i])
        for i in range(n)
    )
    return sla, Sea("let", procs), Path(hops)


def simulate_let(periods: list[int], offsets: list[int], horizon: int) -> list[tuple[int, int]]:
    """(write time, stamp) of every last-task write before ``horizon``.

    Event by event: at each instant the writes (of jobs released one period
    earlier) happen before the reads (of jobs released now). A first-task job
    stamps its data with its release (it has seen every event up to then); any
    other job takes the stamp of the latest value written by its predecessor.
    """
    n = len(periods)
    events: list[tuple[int, int, int, int]] = []  # (time, 0 write | 1 read, task, release)
    for i, (p, o) in enumerate(zip(periods, offsets, strict=True)):
        for r in range(o, horizon, p):
            events.append((r, 1, i, r))
            if r + p < horizon:
                events.append((r + p, 0, i, r))
    events.sort()
    buffer: list[int | None] = [None] * n  # latest stamp written by each task
    stamp_of: dict[tuple[int, int], int | None] = {}
    out: list[tuple[int, int]] = []
    for time, kind, i, r in events:
        if kind == 1:
            stamp_of[(i, r)] = r if i == 0 else buffer[i - 1]
        else:
            s = stamp_of[(i, r)]
            buffer[i] = s
            if i == n - 1 and s is not None:
                out.append((time, s))
    return out


def brute_force(sla: Sla) -> tuple[int, int, int, int]:
    """Max data age, max and min reduced data age, max reaction time, by simulation."""
    periods = [m.period for m in sla.models]
    offsets = [m.offset for m in sla.models]
    window = 1
    for p in periods:
        window = lcm(window, p)
    settle = max(offsets) + 2 * sum(periods)  # every chain is defined from here on
    horizon = settle + 2 * window + 4 * sum(periods) + 2 * max(periods)
    writes = simulate_let(periods, offsets, horizon)
    times = [w for w, _ in writes]
    stamps = [s for _, s in writes]
    # Data ages: last-task writes in one window after the warm-up, each with the next one.
    k0 = bisect_right(times, settle + periods[-1])
    ages = [
        (times[k + 1] - stamps[k], times[k] - stamps[k])
        for k in range(k0, len(writes) - 1)
        if times[k] < settle + periods[-1] + window + 1
    ]
    # Reaction: an event just after instant z reaches the first write stamped after z.
    reactions = []
    for z in range(settle, settle + window):
        k = bisect_right(stamps, z)
        reactions.append(times[k] - z)
    return (
        max(a for a, _ in ages),
        max(r for _, r in ages),
        min(r for _, r in ages),
        max(reactions),
    )


class TestLetIdentities:
    """LET-shaped chains: the identities of independent LET analyses hold."""

    @settings(max_examples=EXAMPLES, deadline=None)
    @given(let_chains())
    def test_identities_and_simulation(self, system: tuple[Sla, Sea, Path]) -> None:
        """The figures satisfy the LET identities and equal the event-by-event simulation."""
        sla, sea, path = system
        m = chain_metrics(sla, sea, path)
        lat = path_latency(sla, sea, path)
        t1, te = sla.models[0].period, sla.models[-1].period
        assert m.max_reduced_data_age == lat.max + te
        assert m.min_reduced_data_age == lat.min + te
        assert m.max_data_age == lat.max + 2 * te
        assert m.max_reaction_time == m.max_data_age
        assert m.max_reduced_reaction_time == lat.max + 2 * te - t1
        got = (m.max_data_age, m.max_reduced_data_age, m.min_reduced_data_age, m.max_reaction_time)
        assert got == brute_force(sla)
        for name, w in m.witnesses.items():
            assert w.length == getattr(m, name)
            assert [j.model for j in w.jobs] == list(path.models)


class TestAnySea:
    """Arbitrary SEAs: maximum reaction time equals maximum data age."""

    @settings(max_examples=EXAMPLES, deadline=None)
    @given(systems(phases=True))
    def test_reaction_equals_data_age(self, system: tuple[Sla, Sea]) -> None:
        """MRT = MDA and MRRT = MRT - T_1 on every latency path of a random system."""
        sla, sea = system
        for c in sla.constraints:
            path = c.path  # type: ignore[union-attr]
            m = chain_metrics(sla, sea, path)
            assert m.max_reaction_time == m.max_data_age
            t1 = sla.model(path.source).period
            assert m.max_reduced_reaction_time == m.max_reaction_time - t1
            assert m.min_reduced_data_age <= m.max_reduced_data_age < m.max_data_age


class Stamp:
    """Passes on the stamp of its chain input; the first model stamps its own instant."""

    def __init__(self, port: str | None, log: list[tuple[int, float]] | None = None) -> None:
        self.port = port
        self.log = log

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        v = float(t) if self.port is None else inputs[self.port]
        if self.log is not None:
            self.log.append((t, float(v)))  # type: ignore[arg-type]
        return {"o": v}


@st.composite
def chains_on_any_sea(draw: st.DrawFn) -> tuple[Sla, Sea, Path]:
    n = draw(st.integers(2, 5))
    periods = [draw(st.sampled_from(SMALL_PERIODS)) for _ in range(n)]
    offsets = [draw(st.integers(0, p - 1)) if draw(st.booleans()) else 0 for p in periods]
    hops = tuple(Dataflow(f"m{i}", "o", f"m{i + 1}", "i") for i in range(n - 1))
    models = tuple(
        Model(
            f"m{i}",
            periods[i],
            offsets[i],
            inputs=(Port("i"),) if i else (),
            outputs=(Port("o"),),
            initial={"o": -1.0},
        )
        for i in range(n)
    )
    sla = Sla("chain", "ms", models, hops)
    return sla, draw(seas(sla, 3, phases=True)), Path(hops)


def observed(sla: Sla, sea: Sea, path: Path) -> tuple[int, int, int, int]:
    """Max data age, max and min reduced data age, max reaction time, from an execution."""
    last = sla.model(path.consumer)
    ts_last = sea.processor_of(last.name).timestep
    window = 1
    for m in sla.models:
        window = lcm(window, m.period)
    settle = max(m.offset for m in sla.models) + sum(
        2 * m.period + sea.processor_of(m.name).timestep for m in sla.models
    )
    duration = settle + 3 * window + settle
    log: list[tuple[int, float]] = []
    impls = {
        m.name: Stamp(None if i == 0 else "i", log if m.name == last.name else None)
        for i, m in enumerate(sla.models)
    }
    simulate(sla, sea, impls, duration=duration)
    # The last model's jobs with produced data: (write instant, stamp).
    writes = [(t + ts_last, int(v)) for t, v in log if v >= 0]
    times = [w for w, _ in writes]
    stamps = [s for _, s in writes]
    ages = [
        (times[k + 1] - stamps[k], times[k] - stamps[k])
        for k in range(len(writes) - 1)
        if settle <= times[k] < settle + window
    ]
    reactions = [times[bisect_right(stamps, z)] - z for z in range(settle, settle + window)]
    return (
        max(a for a, _ in ages),
        max(r for _, r in ages),
        min(r for _, r in ages),
        max(reactions),
    )


class TestAgainstExecutor:
    """Any SEA (phases, shared processors, any order): the figures of an execution."""

    @settings(max_examples=EXAMPLES, deadline=None)
    @given(chains_on_any_sea())
    def test_figures_as_executed(self, system: tuple[Sla, Sea, Path]) -> None:
        """Data ages and max reaction time equal those of the executor's run."""
        sla, sea, path = system
        m = chain_metrics(sla, sea, path)
        got = (m.max_data_age, m.max_reduced_data_age, m.min_reduced_data_age, m.max_reaction_time)
        assert got == observed(sla, sea, path)
