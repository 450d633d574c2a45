"""Every path name a report prints loads back as the path it names; explanations
do not depend on the order of an explicit group's paths.

Random SLAs with parallel dataflows (``m0.o -> m1.i0`` and ``m0.o -> m1.i1``)
go through the loader as YAML, with latency constraints and explicit
coincidence groups written as lists of dataflows and a ``from:`` group; each
path of the report (constraints, group paths, witnesses, first violations)
is parsed back from its printed name and must select the same dataflows.
"""

from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sla_sea import check, load_sla_text
from sla_sea.analysis.coincidence import CoincidenceResult
from sla_sea.analysis.graph import simple_paths
from sla_sea.analysis.report import Report
from sla_sea.analysis.verdicts import LatencyResult
from sla_sea.loader import parse_path
from sla_sea.model import (
    CoincidenceConstraint,
    Dataflow,
    LatencyConstraint,
    Model,
    Path,
    Port,
    Sea,
    Sla,
)
from sla_sea.source import Span
from tests.property.strategies import seas, slas

pytestmark = pytest.mark.property


def _yaml(sla: Sla) -> str:
    """``sla``'s models and dataflows, with constraints on its parallel paths."""
    lines = ["sla: random", "time_unit: ms", "models:"]
    for m in sla.models:
        ins = ", ".join(p.name for p in m.inputs)
        lines.append(
            f"  {m.name}: {{period: {m.period}, offset: {m.offset}, inputs: [{ins}],"
            " outputs: [o], initial: {o: 0}}"
        )
    lines.append("dataflows:")
    lines.extend(f"  - {df.label}" for df in sla.dataflows)
    lines.append("constraints:")
    for k, df in enumerate(sla.dataflows):
        lines += [f"  - name: lat{k}", f"    latency: [{df.label}]", "    max: 5"]
    first, last = sla.models[0].name, sla.models[-1].name
    paths = list(simple_paths(sla, first, last))[:4] if first != last else []
    for k, p in enumerate(paths):
        lines += [f"  - name: path{k}", f"    latency: [{', '.join(h.label for h in p.hops)}]"]
        lines.append("    max: 5")
    if len(paths) > 1:
        group = ", ".join("[" + ", ".join(h.label for h in p.hops) + "]" for p in paths)
        lines += ["  - name: listed", f"    coincidence: {last}", f"    paths: [{group}]"]
    if paths:
        lines += ["  - name: grouped", f"    coincidence: {last}", f"    from: {first}"]
    return "\n".join(lines) + "\n"


def _reported(report: Report) -> list[Path]:
    out = [p.path for p in report.paths]
    for r in report.constraints:
        if isinstance(r, LatencyResult):
            out.append(r.latency.path)
            out.extend(t.path for t in (r.latency.witness_min, r.latency.witness_max, r.first) if t)
        else:
            assert isinstance(r, CoincidenceResult)
            out.extend(r.paths)
            if r.first is not None:
                out.extend(t.path for t in r.first.traces)
    return out


@st.composite
def parallel_systems(draw: st.DrawFn) -> tuple[Sla, Sea]:
    sla = draw(slas(max_models=4))
    a, b = sla.models[0].name, sla.models[-1].name
    # Force two parallel dataflows between the first and the last model.
    extra = [Dataflow(a, "o", b, f"p{k}") for k in range(2)]
    models = tuple(
        m
        if m.name != b
        else type(m)(
            m.name,
            m.period,
            m.offset,
            inputs=(*m.inputs, *(type(m.outputs[0])(df.input) for df in extra)),
            outputs=m.outputs,
        )
        for m in sla.models
    )
    sla = Sla(sla.name, sla.time_unit, models, (*sla.dataflows, *extra))
    return sla, draw(seas(sla))


class TestPathNamesRoundTrip:
    @settings(max_examples=40, deadline=None)
    @given(parallel_systems())
    def test_every_reported_name_loads_back(self, system: tuple[Sla, Sea]) -> None:
        base, sea = system
        sla = load_sla_text(_yaml(base), "model.yaml")
        report = check(sla, sea)
        paths = _reported(report)
        assert paths
        for p in paths:
            back = parse_path(p.label, sla, Span.point("report"))
            assert back.hops == p.hops, p.label
        named = [p.label for p in paths if len(p.hops) == 1 and p.hops[0] in _parallel(sla)]
        assert all("." in name for name in named)

    @settings(max_examples=40, deadline=None)
    @given(parallel_systems())
    def test_paths_built_in_python_are_named_too(self, system: tuple[Sla, Sea]) -> None:
        """An SLA built with the API (paths without text) gets the same names."""
        sla, sea = system
        extra = [df for df in sla.dataflows if df.producer == sla.models[0].name]
        sla = Sla(
            sla.name,
            sla.time_unit,
            sla.models,
            sla.dataflows,
            tuple(LatencyConstraint(f"api{k}", Path((df,)), max=5) for k, df in enumerate(extra)),
        )
        for p in _reported(check(sla, sea)):
            assert parse_path(p.label, sla, Span.point("report")).hops == p.hops, p.label


def test_a_port_both_input_and_output_is_named_in_the_list_form() -> None:
    """``B.x`` is an input and an output of B (the loader refuses that, E205; the API
    does not): ``A -> B.x -> C`` would not parse, so the name is the list form."""
    flows = (
        Dataflow("A", "t", "B", "x"),
        Dataflow("A", "t", "B", "w"),
        Dataflow("B", "x", "C", "c"),
    )
    models = (
        Model("A", 10, outputs=(Port("t"),)),
        Model("B", 10, inputs=(Port("x"), Port("w")), outputs=(Port("x"),)),
        Model("C", 10, inputs=(Port("c"),)),
    )
    path = Path((flows[0], flows[2]))
    sla = Sla("s", "ms", models, flows, (LatencyConstraint("l", path, max=50),))
    (c,) = sla.constraints
    assert isinstance(c, LatencyConstraint)
    assert c.path.label == "[A.t -> B.x, B.x -> C.c]"


def _parallel(sla: Sla) -> set[Dataflow]:
    pairs = [(df.producer, df.consumer) for df in sla.dataflows]
    return {df for df in sla.dataflows if pairs.count((df.producer, df.consumer)) > 1}


class TestExplanationIgnoresPathOrder:
    """An explicit group's divergence hop and help do not depend on the order of `paths:`."""

    @settings(max_examples=40, deadline=None)
    @given(parallel_systems(), st.randoms(use_true_random=False))
    def test_same_divergence_and_help_in_any_order(
        self, system: tuple[Sla, Sea], rnd: random.Random
    ) -> None:
        sla, sea = system
        last = sla.models[-1].name
        paths = [p for m in sla.models[:-1] for p in list(simple_paths(sla, m.name, last))[:3]][:6]
        if len(paths) < 2:
            return
        shuffled = paths[:]
        rnd.shuffle(shuffled)
        answers = []
        for order in (paths, shuffled):
            group = CoincidenceConstraint("g", last, paths=tuple(order))
            report = check(Sla(sla.name, sla.time_unit, sla.models, sla.dataflows, (group,)), sea)
            (r,) = report.constraints
            assert isinstance(r, CoincidenceResult)
            d = r.first.divergence if r.first is not None else None
            helps = [x.help for x in report.diagnostics if x.code == "E303"]
            answers.append((r.ok, d, helps))
        assert answers[0] == answers[1]
