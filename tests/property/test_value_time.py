"""Values from the future: which SEAs let a consumer read an FMU step that ends after it starts.

Laws (``docs/semantics.md``, value time):

- libcosim's rule (``exchange: common-steps``) and every-step SEAs with one
  processor per model whose timestep is its period (phases included) never
  read the future: every read's value age is >= 0, and the checker raises no W410;
- Ecos's SEA (from its profile: one processor per component at the base step
  ``b``, periods ``P = max(1, ceil(hint / b)) * b``) reads the future exactly at the
  consumer instants ``t > 0`` that are not multiples of the producer's period,
  by ``P_p - t mod P_p``; so a dataflow reads ahead iff ``P_p`` does not divide
  ``P_c`` (which needs ``P_p > b``), and the checker's W410 falls on exactly those.
"""

from __future__ import annotations

from fractions import Fraction

from hypothesis import given, settings
from hypothesis import strategies as st

from sla_sea.analysis.future import future_warnings
from sla_sea.importers.structure import Component, Connection, Connector, Structure, Timing
from sla_sea.importers.to_sla import choose_unit, dataflows, models, timings
from sla_sea.loading.reporter import Reporter
from sla_sea.masters import plan
from sla_sea.masters.plan import BaseStep
from sla_sea.model import Processor, Sea, Sla
from sla_sea.semantics.clock import hyperperiod
from sla_sea.semantics.readrule import read_rule
from sla_sea.semantics.valuetime import value_age, value_age_range
from sla_sea.source import Span
from tests.property.budget import examples
from tests.property.strategies import simulator_systems, slas

EXAMPLES = examples(150)


def _fmus(sla: Sla) -> Sla:
    return Sla(sla.name, sla.time_unit, sla.models, sla.dataflows, fmus=frozenset(sla.model_names))


def _ages(sla: Sla, sea: Sea) -> list[int]:
    """The value age of every read over three hyperperiods."""
    horizon = 3 * hyperperiod(sla, sea)
    ages = []
    for df in sla.dataflows:
        rule = read_rule(sla, sea, df)
        cons = sla.model(df.consumer)
        for t in range(cons.offset, horizon, cons.period):
            read = rule.read(t)
            if read is not None:
                ages.append(value_age(t, read, sla.model(df.producer).period))
        assert value_age_range(rule)[0] >= 0
    return ages


class TestNoFuture:
    @settings(max_examples=EXAMPLES, deadline=None)
    @given(slas(max_models=5))
    def test_every_step_one_processor_per_model_at_its_period(self, sla: Sla) -> None:
        """The LET pattern: each model alone, stepping at its period from its offset."""
        sea = Sea(
            "let",
            tuple(Processor(m.name, (m.name,), m.period, phase=m.offset) for m in sla.models),
        )
        assert all(age >= 0 for age in _ages(sla, sea))
        assert future_warnings(_fmus(sla), sea) == []

    @settings(max_examples=EXAMPLES, deadline=None)
    @given(simulator_systems())
    def test_libcosims_common_steps(self, system: tuple[Sla, Sea]) -> None:
        sla, sea = system
        assert all(age >= 0 for age in _ages(sla, sea))
        assert future_warnings(_fmus(sla), sea) == []


HINTS = (None, 3, 5, 10, 15, 20, 25, 30, 35, 40, 50, 60, 70, 140)


@st.composite
def ecos_systems(draw: st.DrawFn) -> tuple[Sla, Sea, int]:
    """A random SSP structure with hints (ms), through Ecos's profile at a 5 or 10 ms base."""
    n = draw(st.integers(2, 5))
    span = Span.point("random.ssd")
    hints = [draw(st.sampled_from(HINTS)) for _ in range(n)]
    edges = draw(
        st.lists(
            st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), min_size=1, max_size=2 * n
        )
    )
    inputs = {i: [f"i{k}" for k, (_, b) in enumerate(edges) if b == i] for i in range(n)}
    components = tuple(
        Component(
            f"m{i}",
            None,
            (
                *(Connector(p, "input", None, span) for p in inputs[i]),
                Connector("o", "output", None, span),
            ),
            span,
            period=None if h is None else Timing(Fraction(h, 1000), span, "hint"),
        )
        for i, h in enumerate(hints)
    )
    connections = tuple(
        Connection(f"m{a}", "o", f"m{b}", f"i{k}", span) for k, (a, b) in enumerate(edges)
    )
    structure = Structure("random.ssd", "ssp", components, connections)
    base = draw(st.sampled_from((5, 10)))
    report = Reporter()
    chosen = plan(structure, "ecos", BaseStep(Fraction(base, 1000), None, "base"), report)
    assert chosen is not None
    applied = chosen.applied(structure)
    unit = choose_unit(applied, report, chosen.timesteps())
    assert unit == "ms"
    timed = timings(applied, unit, {}, report)
    sla = Sla(
        "ecos",
        unit,
        tuple(models(applied, timed)),
        tuple(dataflows(applied)),
        fmus=frozenset(c.name for c in components),
    )
    sea = chosen.sea(unit, report)
    assert sea is not None and not report.diagnostics
    return sla, sea, base


class TestEcos:
    @settings(max_examples=EXAMPLES, deadline=None)
    @given(ecos_systems())
    def test_future_reads_exactly_where_predicted(self, system: tuple[Sla, Sea, int]) -> None:
        sla, sea, base = system
        ahead_flows = set()
        for df in sla.dataflows:
            rule = read_rule(sla, sea, df)
            pp, pc = sla.model(df.producer).period, sla.model(df.consumer).period
            for t in range(pc, 3 * hyperperiod(sla, sea), pc):
                read = rule.read(t)
                assert read is not None  # at t > 0 Ecos always has a step of p before t
                age = value_age(t, read, pp)
                if t % pp:
                    assert -age == pp - t % pp
                else:
                    assert age == 0
            reads_ahead = pc % pp != 0
            assert (value_age_range(rule)[0] < 0) == reads_ahead
            assert not reads_ahead or pp > base
            if reads_ahead:
                ahead_flows.add(df.label)
        warned = {d.message.split("`")[1] for d in future_warnings(sla, sea)}
        assert warned == ahead_flows
