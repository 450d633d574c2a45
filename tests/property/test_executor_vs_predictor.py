"""The executor and the predictor agree, read for read (formalism 9).

Laws:
- every read the executor observes is the producer instance the read rule predicts
  (or the initial value exactly when the rule predicts none), with processor phases too;
- the closed-form dataflow latency bounds contain every observed steady-state latency,
  and are reached;
- both laws hold under ``exchange: common-steps`` (libcosim's rule), where the bounds of
  non-harmonic dataflows come from one enumerated window.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

from hypothesis import given, settings

from sla_sea.analysis.latency import dataflow_latency
from sla_sea.engines.inprocess import simulate
from sla_sea.model import Sea, Sla, Value
from sla_sea.semantics.clock import hyperperiod
from sla_sea.semantics.readrule import read_rule
from tests.property.budget import examples
from tests.property.strategies import simulator_systems, systems

EXAMPLES = examples(150)


class Echo:
    """An implementation that outputs its own instant (like the paper's Fig. 9 models)."""

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        return {"o": float(t)}


def _run(sla: Sla, sea: Sea) -> tuple[int, list[object]]:
    h = hyperperiod(sla, sea)
    duration = 3 * h + max(m.offset for m in sla.models) + 1
    run = simulate(
        sla, sea, {m: Echo() for m in sla.model_names}, duration=duration, provenance=True
    )
    assert run.reads is not None
    return duration, list(run.reads)


class TestExecutorMatchesPredictor:
    """Observed provenance equals predicted provenance on random systems."""

    @settings(max_examples=EXAMPLES, deadline=None)
    @given(systems())
    def test_every_read(self, system: tuple[Sla, Sea]) -> None:
        """Every observed read is the instance the read rule predicts."""
        self._every_read(*system)

    @settings(max_examples=EXAMPLES // 2, deadline=None)
    @given(systems())
    def test_every_read_common_steps(self, system: tuple[Sla, Sea]) -> None:
        """The same under common-step exchange."""
        sla, sea = system
        self._every_read(sla, replace(sea, exchange="common-steps"))

    @settings(max_examples=EXAMPLES // 4, deadline=None)
    @given(systems())
    def test_latency_bounds_common_steps(self, system: tuple[Sla, Sea]) -> None:
        """Bounds under common-step exchange contain, and reach, the observed latencies."""
        sla, sea = system
        self._bounds(sla, replace(sea, exchange="common-steps"))

    @settings(max_examples=EXAMPLES // 2, deadline=None)
    @given(simulator_systems())
    def test_simulator_systems(self, system: tuple[Sla, Sea]) -> None:
        """One processor per model at its period (libcosim's shape), common-step exchange:
        reads and bounds, including the enumerated bounds of non-harmonic dataflows."""
        self._every_read(*system)
        self._bounds(*system)

    @staticmethod
    def _every_read(sla: Sla, sea: Sea) -> None:
        _, reads = _run(sla, sea)
        rules = {(df.consumer, df.input): read_rule(sla, sea, df) for df in sla.dataflows}
        for r in reads:
            assert r.source == rules[(r.consumer, r.input)].read(r.time), r  # type: ignore[attr-defined]

    @settings(max_examples=EXAMPLES // 2, deadline=None)
    @given(systems(phases=True))
    def test_every_read_with_phases(self, system: tuple[Sla, Sea]) -> None:
        """Processors stepping at ``phase + k * ts``: every read is still the predicted one."""
        sla, sea = system
        _, reads = _run(sla, sea)
        rules = {(df.consumer, df.input): read_rule(sla, sea, df) for df in sla.dataflows}
        for r in reads:
            assert r.source == rules[(r.consumer, r.input)].read(r.time), r  # type: ignore[attr-defined]

    @settings(max_examples=EXAMPLES // 2, deadline=None)
    @given(systems(phases=True))
    def test_latency_bounds(self, system: tuple[Sla, Sea]) -> None:
        """Closed-form min/max latencies bound the observed steady-state ones and are reached."""
        self._bounds(*system)

    @staticmethod
    def _bounds(sla: Sla, sea: Sea) -> None:
        _, reads = _run(sla, sea)
        for df in sla.dataflows:
            lat = dataflow_latency(sla, sea, df)
            seen = {
                r.time - r.source  # type: ignore[attr-defined]
                for r in reads
                if r.consumer == df.consumer and r.input == df.input and r.source is not None  # type: ignore[attr-defined]
            }
            if not seen:
                continue
            assert min(seen) >= lat.min
            assert max(seen) <= lat.max
            assert lat.min in seen
            assert lat.max in seen
