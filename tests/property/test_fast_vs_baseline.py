"""The fast ``from:`` evaluation equals enumeration on small random systems.

The baseline enumerates every simple path (:func:`sla_sea.analysis.graph.simple_paths`)
and traces each one (:class:`sla_sea.analysis.latency.Chain`) at every consumer
instance: slow, but obviously the contract. Laws, on dense graphs with cycles,
self-loops and reconvergent paths:

- the factorisation counts exactly the enumerated simple paths, and its models
  are exactly the models those paths visit;
- at every consumer instance of the steady window, the set of distinct origins
  is the one enumeration finds;
- every witness is one of the enumerated simple paths (so it obeys ``inputs``),
  and tracing it at that instance gives the claimed origin;
- the verdict, violation and instance counts, spread and warm-up end are equal;
- the first violation has one trace per distinct origin, oldest first.
"""

from __future__ import annotations

from math import lcm

import pytest
from hypothesis import given, settings

from sla_sea.analysis.coincidence import check_coincidence
from sla_sea.analysis.graph import simple_paths
from sla_sea.analysis.origins import OriginPropagator
from sla_sea.analysis.pathdag import path_dag
from sla_sea.model import (
    CoincidenceConstraint,
    Dataflow,
    Model,
    Path,
    Port,
    Processor,
    Sea,
    Sla,
)
from sla_sea.semantics.chain import Chain
from sla_sea.semantics.clock import hyperperiod
from tests.property.budget import examples
from tests.property.strategies import loopy_systems

EXAMPLES = examples(150)

pytestmark = pytest.mark.property


def _baseline(
    sla: Sla, sea: Sea, group: CoincidenceConstraint
) -> tuple[list[Path], int, int, list[tuple[int, set[int]]]]:
    """(paths, window, steady_from, [(t, distinct origins)]) by enumeration."""
    assert group.source is not None
    paths = list(simple_paths(sla, group.source, group.consumer, inputs=group.inputs))
    consumer = sla.model(group.consumer)
    tracers = [Chain.of(sla, sea, p) for p in paths]
    window = consumer.period
    for tr in tracers:
        window = lcm(window, tr.window)
    steady = max((tr.steady_from for tr in tracers), default=consumer.offset)
    rows: list[tuple[int, set[int]]] = []
    for k in range(window // consumer.period):
        t = steady + k * consumer.period
        origins = {tr.origin(t) for tr in tracers}
        assert None not in origins
        rows.append((t, {o for o in origins if o is not None}))
    return paths, window, steady, rows


class TestFromGroupMatchesEnumeration:
    """Origin propagation gives what enumerating simple paths gives."""

    @settings(max_examples=EXAMPLES, deadline=None)
    @given(loopy_systems())
    def test_origins_and_witnesses(self, system: tuple[Sla, Sea, CoincidenceConstraint]) -> None:
        """Per consumer instance: same distinct origins, and each witness is a real simple path."""
        sla, sea, group = system
        assert group.source is not None
        paths, _, steady, rows = _baseline(sla, sea, group)
        dag = path_dag(sla, group.source, group.consumer, inputs=group.inputs)
        assert dag.count == len(paths)
        assert dag.models == {m for p in paths for m in p.models}
        if not paths:
            return
        prop = OriginPropagator(sla, sea, dag)
        assert prop.steady_from(sla) == steady
        by_hops = {p.hops: p for p in paths}
        for t, expected in rows:
            got = prop.origins(t)
            assert set(got) == expected, t
            for o in got:
                w = prop.witness(t, o)
                assert w.path.hops in by_hops
                assert w.origin.time == o
                assert w == Chain.of(sla, sea, w.path).trace(t)

    @settings(max_examples=EXAMPLES, deadline=None)
    @given(loopy_systems())
    def test_verdict(self, system: tuple[Sla, Sea, CoincidenceConstraint]) -> None:
        """Verdict, counts, spread, warm-up and the first violation match enumeration."""
        sla, sea, group = system
        h = hyperperiod(sla, sea)
        paths, window, steady, rows = _baseline(sla, sea, group)
        res = check_coincidence(sla, sea, group, hyperperiod=h)
        scale = h // window
        spreads = [max(o) - min(o) if o else 0 for _, o in rows]
        bad = [i for i, s in enumerate(spreads) if s > group.tolerance]
        assert res.path_count == len(paths)
        assert res.instances == len(rows) * scale
        assert res.steady_from == steady
        assert res.violations == len(bad) * scale
        assert res.ok == (not bad)
        assert res.max_spread == max(spreads, default=0)
        if not bad:
            assert res.first is None
            return
        assert res.first is not None
        t, origins = rows[bad[0]]
        assert res.first.consumer.time == t
        assert [tr.origin.time for tr in res.first.traces] == sorted(origins)
        assert res.first.spread == spreads[bad[0]]
        assert {p.hops for p in res.paths} <= {p.hops for p in paths}


class TestFromGroupUnderCommonSteps:
    """The same laws on libcosim-shaped SEAs: one processor per model at its period,
    values exchanged at common step boundaries (non-harmonic pairs read older data)."""

    @settings(max_examples=EXAMPLES // 3, deadline=None)
    @given(loopy_systems())
    def test_origins_and_verdict(self, system: tuple[Sla, Sea, CoincidenceConstraint]) -> None:
        sla, _, group = system
        procs = tuple(Processor(m.name, (m.name,), m.period, True) for m in sla.models)
        sea = Sea("simulators", procs, exchange="common-steps")
        laws = TestFromGroupMatchesEnumeration()
        laws.test_origins_and_witnesses.hypothesis.inner_test(laws, (sla, sea, group))  # type: ignore[attr-defined]
        laws.test_verdict.hypothesis.inner_test(laws, (sla, sea, group))  # type: ignore[attr-defined]


def _model(name: str, period: int, ins: int) -> Model:
    return Model(name, period, 0, tuple(Port(f"i{k}") for k in range(ins)), (Port("o"),))


class TestPathDagByHand:
    """Known factorisations, worked by hand."""

    def test_cycle_between_source_and_consumer(self) -> None:
        """`S -> A <-> B -> C` has one simple path, not the infinitely many walks round the loop."""
        flows = (
            Dataflow("S", "o", "A", "i0"),
            Dataflow("A", "o", "B", "i0"),
            Dataflow("B", "o", "A", "i1"),
            Dataflow("B", "o", "C", "i0"),
        )
        models = (_model("S", 10, 0), _model("A", 10, 2), _model("B", 10, 1), _model("C", 10, 1))
        sla = Sla("loop", "ms", models, flows)
        dag = path_dag(sla, "S", "C")
        assert dag.count == 1
        assert dag.models == {"S", "A", "B", "C"}

    def test_mesh_count(self) -> None:
        """A 3-wide, 4-deep full mesh has 3**4 = 81 paths, 27 of them into `C.i0`."""
        width, depth = 3, 4
        models = [_model("S", 10, 0)]
        flows: list[Dataflow] = []
        prev = ["S"]
        for layer in range(depth):
            cur = [f"L{layer}_{k}" for k in range(width)]
            for c in cur:
                models.append(_model(c, 10, len(prev)))
                flows.extend(Dataflow(p, "o", c, f"i{j}") for j, p in enumerate(prev))
            prev = cur
        models.append(_model("C", 10, width))
        flows.extend(Dataflow(p, "o", "C", f"i{j}") for j, p in enumerate(prev))
        sla = Sla("mesh", "ms", tuple(models), tuple(flows))
        assert path_dag(sla, "S", "C").count == 81
        assert path_dag(sla, "S", "C", inputs=("i0",)).count == 27
