"""Random SSP and OSP-IS documents load to the SLA of the equivalent hand-written YAML.

Law: a generator writes one random system three ways (an ``OspSystemStructure.xml``, a
``SystemStructure.ssd`` with the OSP step-size annotations, and a model file with
explicit ``models:`` and ``dataflows:``); the two model files that name the
configurations with ``structure:`` load to the same models, ports, periods and dataflows
as the hand-written one, and check to the same verdicts and latencies.
"""

from __future__ import annotations

import tempfile
from pathlib import Path as FsPath

from hypothesis import given, settings
from hypothesis import strategies as st

from sla_sea.analysis.checker import check
from sla_sea.loader import load_sea_text, load_sla
from sla_sea.model import Sla

STEPS_MS = (5, 10, 20, 25, 50)
System = tuple[list[int], list[tuple[int, int, int, int]]]


@st.composite
def systems(draw: st.DrawFn) -> System:
    """Periods of n components, and connections (producer, output, consumer, input)."""
    n = draw(st.integers(1, 6))
    periods = [draw(st.sampled_from(STEPS_MS)) for _ in range(n)]
    pairs = draw(
        st.lists(
            st.tuples(st.integers(0, n - 1), st.integers(0, 2), st.integers(0, n - 1)),
            max_size=3 * n,
        )
    )
    flows = [(p, out, c, k) for k, (p, out, c) in enumerate(pairs)]
    return periods, flows


def _seconds(ms: int) -> str:
    return f"{ms / 1000:g}" if ms % 5 == 0 else str(ms)


def _osp(periods: list[int], flows: list[tuple[int, int, int, int]]) -> str:
    sims = "".join(
        f'<Simulator name="m{i}" source="m{i}.fmu" stepSize="{_seconds(p)}"/>'
        for i, p in enumerate(periods)
    )
    conns = "".join(
        f'<VariableConnection><Variable simulator="m{p}" name="y{o}"/>'
        f'<Variable simulator="m{c}" name="u{k}"/></VariableConnection>'
        for p, o, c, k in flows
    )
    return (
        '<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure">'
        f"<BaseStepSize>0.005</BaseStepSize><Simulators>{sims}</Simulators>"
        f"<Connections>{conns}</Connections></OspSystemStructure>"
    )


def _ports(n: int, flows: list[tuple[int, int, int, int]]) -> list[tuple[list[str], list[str]]]:
    ports: list[tuple[list[str], list[str]]] = [([], []) for _ in range(n)]
    for p, o, c, k in flows:
        if f"y{o}" not in ports[p][1]:
            ports[p][1].append(f"y{o}")
        ports[c][0].append(f"u{k}")
    return ports


def _ssd(periods: list[int], flows: list[tuple[int, int, int, int]]) -> str:
    comps = []
    for i, (ins, outs) in enumerate(_ports(len(periods), flows)):
        conns = "".join(
            f'<ssd:Connector name="{name}" kind="{kind}"><ssc:Real/></ssd:Connector>'
            for kind, names in (("input", ins), ("output", outs))
            for name in names
        )
        comps.append(
            f'<ssd:Component name="m{i}" source="m{i}.fmu"><ssd:Connectors>{conns}'
            '</ssd:Connectors><ssd:Annotations><ssc:Annotation type="com.opensimulationplatform">'
            f'<osp:StepSizeHint value="{_seconds(periods[i])}"/></ssc:Annotation>'
            "</ssd:Annotations></ssd:Component>"
        )
    conns = "".join(
        f'<ssd:Connection startElement="m{p}" startConnector="y{o}" endElement="m{c}"'
        f' endConnector="u{k}"/>'
        for p, o, c, k in flows
    )
    return (
        '<ssd:SystemStructureDescription name="r" version="2.0"'
        ' xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"'
        ' xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"'
        ' xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations">'
        f'<ssd:System name="r"><ssd:Elements>{"".join(comps)}</ssd:Elements>'
        f"<ssd:Connections>{conns}</ssd:Connections></ssd:System>"
        "</ssd:SystemStructureDescription>"
    )


def _yaml(periods: list[int], flows: list[tuple[int, int, int, int]]) -> str:
    lines = ["sla: r", "time_unit: ms", "models:"]
    for i, (ins, outs) in enumerate(_ports(len(periods), flows)):
        lines.append(
            f"  m{i}: {{period: {periods[i]}, inputs: [{', '.join(ins)}],"
            f" outputs: [{', '.join(outs)}]}}"
        )
    lines.append("dataflows:" if flows else "dataflows: []")
    lines += [f"  - m{p}.y{o} -> m{c}.u{k}" for p, o, c, k in flows]
    lines.append(_constraints(flows))
    return "\n".join(lines) + "\n"


def _constraints(flows: list[tuple[int, int, int, int]]) -> str:
    # A constraint per dataflow between two models (a path never visits a model twice).
    items = [
        f"  - {{name: c{k}, latency: m{p}.y{o} -> m{c}.u{k}, max: 40}}"
        for p, o, c, k in flows
        if p != c
    ]
    return "constraints:\n" + "\n".join(items) if items else "constraints: []"


def _shape(sla: Sla) -> tuple[object, ...]:
    models = sorted(
        (m.name, m.period, m.offset, sorted(m.input_names), sorted(m.output_names))
        for m in sla.models
    )
    return (sla.time_unit, models, sorted(d.label for d in sla.dataflows))


@settings(max_examples=60, deadline=None)
@given(systems(), st.booleans())
def test_configurations_load_to_the_hand_written_sla(system: System, common: bool) -> None:
    periods, flows = system
    with tempfile.TemporaryDirectory() as tmp:
        folder = FsPath(tmp)
        (folder / "OspSystemStructure.xml").write_text(_osp(periods, flows))
        (folder / "SystemStructure.ssd").write_text(_ssd(periods, flows))
        (folder / "hand.yaml").write_text(_yaml(periods, flows))
        for config in ("OspSystemStructure.xml", "SystemStructure.ssd"):
            (folder / f"{config}.yaml").write_text(
                f"sla: r\ntime_unit: ms\nstructure: {config}\n{_constraints(flows)}\n"
            )
        hand = load_sla(folder / "hand.yaml")
        exchange = "common-steps" if common else "every-step"
        procs = ", ".join(f"m{i}: [m{i}]" for i in range(len(periods)))
        mapping = f"sea: s\nexchange: {exchange}\nprocessors: {{{procs}}}\n"
        expected = check(hand, load_sea_text(mapping, hand))
        for config in ("OspSystemStructure.xml", "SystemStructure.ssd"):
            sla = load_sla(folder / f"{config}.yaml")
            assert _shape(sla) == _shape(hand)
            got = check(sla, load_sea_text(mapping, sla))
            assert [(r.constraint.name, r.ok) for r in got.constraints] == [
                (r.constraint.name, r.ok) for r in expected.constraints
            ]
            assert [(d.dataflow.label, d.min, d.max) for d in got.dataflows] == [
                (d.dataflow.label, d.min, d.max) for d in expected.dataflows
            ]
