"""The importers (SSP, OSP-IS, FMU), the `structure:` key, `sla import`, and the
libcosim exchange rule (`exchange: common-steps`)."""

from __future__ import annotations

import io
import subprocess
import sys
import zipfile
from fractions import Fraction
from pathlib import Path as FsPath

import pytest

from sla_sea.analysis.checker import check
from sla_sea.cli import main
from sla_sea.diagnostics import LoadError
from sla_sea.engines.inprocess import simulate
from sla_sea.importers import read_structure
from sla_sea.importers.units import coarsest_unit, parse_seconds
from sla_sea.loader import LoadLimits, load_sea, load_sea_text, load_sla, load_sla_text
from sla_sea.loading.reporter import Reporter
from sla_sea.masters import plan
from sla_sea.model import Sla
from sla_sea.semantics.readrule import read_rule

ROOT = FsPath(__file__).resolve().parents[1]
EX = ROOT / "examples"
MAPPINGS = sorted((EX / "rrosace/mappings").glob("*.yaml"))

_PC = """sla: x
time_unit: ms
models:
  P: {{period: {p}, outputs: [t]}}
  C: {{period: {c}, inputs: [a]}}
dataflows: [P.t -> C.a]
"""


class _Stamp:
    """Outputs the start time of the step that produced it."""

    def step(self, t: int, inputs: object) -> dict[str, int]:
        return {"t": t}


class TestLibcosimRule:
    @pytest.mark.parametrize(
        ("p", "c", "every", "common"),
        [(20, 50, (20, 30), (20, 70)), (50, 20, (50, 90), (50, 130)), (10, 50, (10, 10), (10, 10))],
    )
    def test_hand_worked_latencies(
        self, p: int, c: int, every: tuple[int, int], common: tuple[int, int]
    ) -> None:
        """Producer 20 ms / consumer 50 ms: common boundaries every 100 ms; C@100 reads P@80
        (20), C@150 still P@80 (70). 50/20: C@100..180 read P@50, so 50..130. 10/50 is
        harmonic: both rules agree."""
        sla = load_sla_text(_PC.format(p=p, c=c))
        got = []
        for ex in ("every-step", "common-steps"):
            sea = load_sea_text(f"sea: s\nexchange: {ex}\nprocessors: {{a: [P], b: [C]}}\n", sla)
            rule = read_rule(sla, sea, sla.dataflows[0])
            got.append((rule.latency_min, rule.latency_max))
        assert got == [every, common]

    @pytest.mark.parametrize(("p", "c"), [(20, 50), (50, 20), (30, 20), (15, 10), (10, 30)])
    def test_executor_observes_the_predicted_reads(self, p: int, c: int) -> None:
        """The executor (its own implementation of common-step exchange) reads, at every
        consumer step, the producer instant that the read rule predicts."""
        sla = load_sla_text(_PC.format(p=p, c=c))
        sea = load_sea_text("sea: s\nexchange: common-steps\nprocessors: {a: [P], b: [C]}\n", sla)
        rule = read_rule(sla, sea, sla.dataflows[0])
        impls = {"P": _Stamp(), "C": _Stamp()}
        run = simulate(sla, sea, impls, duration=12 * p * c, provenance=True)  # type: ignore[arg-type]
        assert run.reads
        assert [(r.time, r.source) for r in run.reads] == [
            (r.time, rule.read(r.time)) for r in run.reads
        ]

    def test_non_harmonic_connection_is_warned(self) -> None:
        sla = load_sla_text(_PC.format(p=20, c=50))
        sea = load_sea_text("sea: s\nexchange: common-steps\nprocessors: {a: [P], b: [C]}\n", sla)
        (w,) = check(sla, sea).diagnostics
        assert (w.code, "40 ms older" in w.message) == ("W403", True)


class TestUnits:
    def test_exact_seconds(self) -> None:
        """0.1 s has no binary float; 1e-4 s is 100 us exactly."""
        assert parse_seconds("0.1") * 1000 == 100
        assert coarsest_unit([parse_seconds("1e-4"), parse_seconds("0.02")]) == "us"  # type: ignore[list-item]
        assert coarsest_unit([parse_seconds("1e-10")]) is None  # type: ignore[list-item]


@pytest.mark.parametrize(
    ("folder", "config"),
    [("rrosace-osp", "OspSystemStructure.xml"), ("rrosace-ssp", "SystemStructure.ssd")],
)
def test_rrosace_configurations_give_the_same_verdicts(folder: str, config: str) -> None:
    """R-ROSACE imported from OSP-IS and SSP: the models, dataflows and every constraint's
    verdict under every mapping are those of the hand-written examples/rrosace."""
    ref = load_sla(EX / "rrosace/model.yaml")
    sla = load_sla(EX / folder / "model.yaml")
    assert {(m.name, m.period, m.offset) for m in sla.models} == {
        (m.name, m.period, m.offset) for m in ref.models
    }
    assert {d.label for d in sla.dataflows} == {d.label for d in ref.dataflows}
    verdicts = set()
    for mapping in MAPPINGS:
        a = check(ref, load_sea(mapping, ref))
        b = check(sla, load_sea(mapping, sla))
        assert [(r.constraint.name, r.ok) for r in a.constraints] == [
            (r.constraint.name, r.ok) for r in b.constraints
        ]
        verdicts.add(a.ok)
    assert verdicts == {True, False}  # the mappings do differ


def test_rrosace_as_an_ssp_archive(tmp_path: FsPath) -> None:
    """examples/rrosace-ssp's .ssd zipped into an .ssp (as a tool ships it): same verdicts."""
    with zipfile.ZipFile(tmp_path / "r-rosace.ssp", "w", zipfile.ZIP_DEFLATED) as zf:
        zf.write(EX / "rrosace-ssp/SystemStructure.ssd", "SystemStructure.ssd")
    text = (EX / "rrosace-ssp/model.yaml").read_text()
    (tmp_path / "model.yaml").write_text(
        text.replace("structure: SystemStructure.ssd", "structure: r-rosace.ssp")
    )
    ref = load_sla(EX / "rrosace/model.yaml")
    sla = load_sla(tmp_path / "model.yaml")
    assert sla.dataflows[0].span is not None
    assert sla.dataflows[0].span.file == f"{tmp_path / 'r-rosace.ssp'}!SystemStructure.ssd"
    for mapping in MAPPINGS:
        a, b = check(ref, load_sea(mapping, ref)), check(sla, load_sea(mapping, sla))
        assert [r.ok for r in a.constraints] == [r.ok for r in b.constraints]


def _ssp(tmp_path: FsPath, ssd: str, members: dict[str, bytes] | None = None) -> FsPath:
    path = tmp_path / "system.ssp"
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr("SystemStructure.ssd", ssd)
        for name, data in (members or {}).items():
            zf.writestr(name, data)
    return path


_NESTED = """<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
  xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
  xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" name="n" version="2.0">
 <ssd:System name="top">
  <ssd:Elements>
   <ssd:Component name="src" source="resources/src.fmu"/>
   <ssd:System name="sub">
    <ssd:Connectors><ssd:Connector name="in" kind="input"/></ssd:Connectors>
    <ssd:Elements>
     <ssd:Component name="dst" source="dst.fmu">
      <ssd:Connectors>
       <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
       <ssd:Connector name="k" kind="parameter"><ssc:Real/></ssd:Connector>
      </ssd:Connectors>
      <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
       <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters/></ssv:ParameterSet>
      </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
     </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
     <ssd:Connection startConnector="in" endElement="dst" endConnector="u"/>
    </ssd:Connections>
   </ssd:System>
  </ssd:Elements>
  <ssd:Connections>
   <ssd:Connection startElement="src" startConnector="y" endElement="sub" endConnector="in">
    <ssc:LinearTransformation factor="1" offset="0"/>
   </ssd:Connection>
  </ssd:Connections>
  <ssd:Annotations><ssc:Annotation type="org.example"><x/></ssc:Annotation></ssd:Annotations>
 </ssd:System>
</ssd:SystemStructureDescription>
"""

_FMU2 = """<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="src" guid="x">
 <CoSimulation modelIdentifier="src"/>
 <DefaultExperiment startTime="0" stepSize="0.025"/>
 <ModelVariables>
  <ScalarVariable name="y" valueReference="1" causality="output"><Real/></ScalarVariable>
  <ScalarVariable name="g" valueReference="2" causality="parameter"><Real/></ScalarVariable>
 </ModelVariables>
</fmiModelDescription>
"""


def _fmu(md: str) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        zf.writestr("modelDescription.xml", md)
    return buf.getvalue()


class TestReaders:
    def test_nested_ssp_with_fmu_in_archive(self, tmp_path: FsPath) -> None:
        """`src.y` reaches `sub.dst.u` through the nested system's connector; the FMU in the
        archive gives `src` its port and its 25 ms DefaultExperiment step."""
        path = _ssp(tmp_path, _NESTED, {"resources/src.fmu": _fmu(_FMU2)})
        s = read_structure(path)
        assert [c.name for c in s.components] == ["src", "sub.dst"]
        assert [c.label for c in s.connections] == ['src.y -> "sub.dst".u']
        assert s.components[0].fmu_period is not None
        assert s.components[0].fmu_period.seconds * 1000 == 25
        assert any('parameter `"sub.dst".k`' in i for i in s.ignored)

    def test_constraints_quote_dotted_names(self, tmp_path: FsPath) -> None:
        _ssp(tmp_path, _NESTED, {"resources/src.fmu": _fmu(_FMU2)})
        (tmp_path / "model.yaml").write_text(
            "sla: n\ntime_unit: ms\nstructure: system.ssp\n"
            "models: {sub.dst: {period: 50}}\n"
            "constraints: [{name: c, latency: 'src.y -> \"sub.dst\".u', max: 100}]\n"
        )
        sla = load_sla(tmp_path / "model.yaml")
        sea = load_sea_text("sea: s\nprocessors: {a: [src], b: [sub.dst]}\n", sla)
        assert [m.period for m in sla.models] == [25, 50]
        assert check(sla, sea).ok

    def test_doctype_is_refused(self, tmp_path: FsPath) -> None:
        bomb = (
            '<?xml version="1.0"?><!DOCTYPE l [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;">]><l>&b;</l>'
        )
        (tmp_path / "OspSystemStructure.xml").write_text(bomb)
        with pytest.raises(LoadError) as exc:
            read_structure(tmp_path / "OspSystemStructure.xml")
        assert [d.code for d in exc.value.diagnostics] == ["E121"]

    def test_zip_bomb_refused_before_inflating(self, tmp_path: FsPath) -> None:
        path = _ssp(tmp_path, "<a/>" + " " * 5000)
        with pytest.raises(LoadError) as exc:
            read_structure(path, limits=LoadLimits(max_bytes=1000))
        (d,) = exc.value.diagnostics
        assert (d.code, str(d.span)) == ("E122", f"{path}!SystemStructure.ssd:1:1")

    def test_xml_error_inside_archive_is_located(self, tmp_path: FsPath) -> None:
        path = _ssp(tmp_path, "<a>\n  <b>\n</a>")
        with pytest.raises(LoadError) as exc:
            read_structure(path)
        (d,) = exc.value.diagnostics
        assert (d.code, str(d.span)) == ("E120", f"{path}!SystemStructure.ssd:3:3")

    def test_fmi3_periodic_clock_gives_the_period(self, tmp_path: FsPath) -> None:
        md = (
            '<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="x">'
            '<ModelVariables><Float64 name="u" valueReference="1" causality="input"/>'
            '<Int32 name="y" valueReference="2" causality="output"/>'
            '<Clock name="c" valueReference="3" causality="input" intervalVariability="constant"'
            ' intervalDecimal="0.004" shiftDecimal="0.001"/></ModelVariables></fmiModelDescription>'
        )
        (tmp_path / "m.fmu").write_bytes(_fmu(md))
        (c,) = read_structure(tmp_path / "m.fmu").components
        assert [(p.name, p.kind, p.type) for p in c.connectors] == [
            ("u", "input", "Float64"),
            ("y", "output", "Int32"),
        ]
        assert c.fmu_period is not None and c.offset is not None
        assert (c.fmu_period.seconds * 1000, c.offset.seconds * 1000) == (4, 1)


def test_sla_import_writes_what_libcosim_runs(
    tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
) -> None:
    """`sla import` of R-ROSACE's OSP-IS: the model file has the 15 models and 59 dataflows,
    and the mapping is libcosim's (one processor per simulator, common-step exchange)."""
    out, mapping = tmp_path / "m.yaml", tmp_path / "s.yaml"
    code = main(
        [
            "import",
            str(EX / "rrosace-osp/OspSystemStructure.xml"),
            "-o",
            str(out),
            "--mapping-out",
            str(mapping),
        ]
    )
    assert code == 0
    sla = load_sla(out)
    sea = load_sea(mapping, sla)
    assert (len(sla.models), len(sla.dataflows), len(sea.processors), sea.exchange) == (
        15,
        59,
        15,
        "common-steps",
    )
    assert "VariableConnection `engine.T -> flight_dynamics.T`" in out.read_text()


def _imported_modules(model: FsPath, mapping: FsPath) -> set[str]:
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "sla_sea", "check", str(model), str(mapping)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    return {
        line.split("|")[-1].strip()
        for line in proc.stderr.splitlines()
        if line.startswith("import time:") and "|" in line
    }


def test_check_of_a_structure_imports_no_fmi_package() -> None:
    """`sla-check` on a model file with `structure:` loads no fmpy, libcosimpy, numpy...;
    on a plain model file it does not even load the importers."""
    heavy = {"fmpy", "libcosimpy", "pythonfmu", "numpy", "cvxpy", "matplotlib", "mosaik"}
    modules = _imported_modules(EX / "rrosace-osp/model.yaml", EX / "rrosace-osp/mapping.yaml")
    assert "sla_sea.importers" in modules
    assert {m.split(".")[0] for m in modules} & heavy == set()
    plain = _imported_modules(EX / "rrosace/model.yaml", EX / "rrosace/mappings/centralized.yaml")
    assert "sla_sea.loader" in plain
    assert not any(m.startswith("sla_sea.importers") for m in plain)


_OSP_NS = 'xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure"'


def _fmu2(name: str, inputs: list[str], outputs: list[str]) -> bytes:
    variables = "".join(
        f'<ScalarVariable name="{v}" valueReference="{i}" causality="{c}"><Real/></ScalarVariable>'
        for i, (v, c) in enumerate(
            [(v, "input") for v in inputs] + [(v, "output") for v in outputs]
        )
    )
    return _fmu(
        f'<fmiModelDescription fmiVersion="2.0" modelName="{name}" guid="g">'
        f"<ModelVariables>{variables}</ModelVariables></fmiModelDescription>"
    )


class TestThirdPartyConstructs:
    """Constructs seen in public OSP-IS and SSP files, in configurations of our own."""

    def test_variable_group_connection_pairs_like_libcosim(self, tmp_path: FsPath) -> None:
        """Two ports, each a force (one way) and a velocity (the other): nested groups are
        paired by position, variables by position, directions by the FMUs' causality."""
        (tmp_path / "Mass.fmu").write_bytes(_fmu2("Mass", ["f_in"], ["v_out"]))
        (tmp_path / "Spring.fmu").write_bytes(_fmu2("Spring", ["v_in"], ["f_out"]))
        for model, force, velocity in (("Mass", "f_in", "v_out"), ("Spring", "f_out", "v_in")):
            (tmp_path / f"{model}_OspModelDescription.xml").write_text(
                '<OspModelDescription xmlns="https://open-simulation-platform.com/'
                'OspModelDescription/1.0.1" version="1.0"><VariableGroups>'
                '<LinearMechanicalPort name="port">'
                f'<Force name="force"><Variable ref="{force}"/></Force>'
                f'<LinearVelocity name="velocity"><Variable ref="{velocity}"/></LinearVelocity>'
                "</LinearMechanicalPort></VariableGroups></OspModelDescription>"
            )
        (tmp_path / "OspSystemStructure.xml").write_text(
            f"<OspSystemStructure {_OSP_NS}><BaseStepSize>0.01</BaseStepSize><Simulators>"
            '<Simulator name="mass" source="Mass.fmu"/>'
            '<Simulator name="spring" source="Spring.fmu"/>'
            "</Simulators><Connections><VariableGroupConnection>"
            '<VariableGroup simulator="mass" name="port"/><VariableGroup simulator="spring"'
            ' name="port"/></VariableGroupConnection></Connections></OspSystemStructure>'
        )
        s = read_structure(tmp_path / "OspSystemStructure.xml")
        assert sorted(c.label for c in s.connections) == [
            "mass.v_out -> spring.v_in",
            "spring.f_out -> mass.f_in",
        ]
        assert s.warnings == ()

    def test_libcosim_rounds_step_sizes_down_to_base_steps(self, tmp_path: FsPath) -> None:
        """stepSize 2.03e-4 with BaseStepSize 1e-4: libcosim steps every 2 base steps."""
        (tmp_path / "OspSystemStructure.xml").write_text(
            f"<OspSystemStructure {_OSP_NS}><BaseStepSize>1e-4</BaseStepSize><Simulators>"
            '<Simulator name="a" source="a.fmu" stepSize="2.03e-4"/></Simulators>'
            "</OspSystemStructure>"
        )
        s = read_structure(tmp_path / "OspSystemStructure.xml")
        (a,) = s.components
        # The reader keeps the file's words; libcosim's profile rounds (sla_sea.masters).
        assert a.period is not None and a.period.seconds == Fraction(203, 1_000_000)
        planned = plan(s, None, None, Reporter())
        assert planned is not None and planned.master == "libcosim"
        assert planned.steps[0].period.seconds * 10_000 == 2
        assert [w.code for w in planned.warnings] == ["W406"]

    def test_legacy_scalar_connections_and_functions(self, tmp_path: FsPath) -> None:
        """The older `VariableConnections/ScalarConnection` form is read; functions and
        sum connections are reported, not dropped."""
        (tmp_path / "OspSystemStructure.xml").write_text(
            f"<OspSystemStructure {_OSP_NS}><BaseStepSize>0.1</BaseStepSize><Simulators>"
            '<Simulator name="a" source="a.fmu"/><Simulator name="b" source="b.fmu"/>'
            '</Simulators><Functions><Sum name="s" inputCount="2"/></Functions>'
            "<VariableConnections><ScalarConnection>"
            '<Source simulator="a" endpoint="y[1]"/><Target simulator="b" endpoint="u[1]"/>'
            "</ScalarConnection><SumConnection/></VariableConnections></OspSystemStructure>"
        )
        s = read_structure(tmp_path / "OspSystemStructure.xml")
        assert [c.label for c in s.connections] == ['a."y[1]" -> b."u[1]"']
        assert [w.code for w in s.warnings] == ["W402", "W402"]

    def test_undeclared_prefix_is_read_with_a_warning(self, tmp_path: FsPath) -> None:
        """An `osp:` prefix used but never declared (libcosim's parser accepts it)."""
        ssd = _NESTED.replace(
            "</ssd:SystemStructureDescription>",
            "<ssd:DefaultExperiment><ssd:Annotations>"
            '<ssc:Annotation type="com.opensimulationplatform">'
            '<osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="0.05"/></osp:Algorithm>'
            "</ssc:Annotation></ssd:Annotations></ssd:DefaultExperiment>"
            "</ssd:SystemStructureDescription>",
        )
        (tmp_path / "SystemStructure.ssd").write_text(ssd)
        s = read_structure(tmp_path / "SystemStructure.ssd")
        assert [c.period.seconds * 100 if c.period else None for c in s.components] == [5, 5]
        assert [w.code for w in s.warnings] == ["W402"]

    def test_signal_dictionary_routes_signals(self, tmp_path: FsPath) -> None:
        """A producer writes into a signal dictionary, two consumers read from it."""
        comp = (
            '<ssd:Component name="{n}" source="{n}.fmu"><ssd:Connectors>{c}</ssd:Connectors>'
            "</ssd:Component>"
        )
        out = '<ssd:Connector name="y" kind="output"/>'
        inp = '<ssd:Connector name="u" kind="input"/>'
        ssd = (
            '<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/'
            'SystemStructureDescription" name="d" version="1.0"><ssd:System name="top">'
            "<ssd:Elements>"
            + comp.format(n="a", c=out)
            + comp.format(n="b", c=inp)
            + comp.format(n="c", c=inp)
            + '<ssd:SignalDictionaryReference name="bus_in" dictionary="bus"/>'
            + '<ssd:SignalDictionaryReference name="bus_out" dictionary="bus"/>'
            + "</ssd:Elements><ssd:Connections>"
            + '<ssd:Connection startElement="a" startConnector="y" endElement="bus_in"'
            ' endConnector="speed"/>'
            + '<ssd:Connection startElement="bus_out" startConnector="speed" endElement="b"'
            ' endConnector="u"/>'
            + '<ssd:Connection startElement="bus_out" startConnector="speed" endElement="c"'
            ' endConnector="u"/>'
            + '</ssd:Connections><ssd:SignalDictionaries><ssd:SignalDictionary name="bus"/>'
            "</ssd:SignalDictionaries></ssd:System></ssd:SystemStructureDescription>"
        )
        (tmp_path / "SystemStructure.ssd").write_text(ssd)
        s = read_structure(tmp_path / "SystemStructure.ssd")
        assert sorted(c.label for c in s.connections) == ["a.y -> b.u", "a.y -> c.u"]

    def test_wiring_errors_are_located(self, tmp_path: FsPath) -> None:
        """Unknown component (with did-you-mean) and an input fed twice, each located."""
        (tmp_path / "OspSystemStructure.xml").write_text(
            f"<OspSystemStructure {_OSP_NS}>\n<BaseStepSize>0.1</BaseStepSize>\n<Simulators>\n"
            '<Simulator name="engine" source="e.fmu"/>\n<Simulator name="b" source="b.fmu"/>\n'
            "</Simulators>\n<Connections>\n"
            '<VariableConnection><Variable simulator="engin" name="y"/>'
            '<Variable simulator="b" name="u"/></VariableConnection>\n'
            '<VariableConnection><Variable simulator="engine" name="y"/>'
            '<Variable simulator="b" name="u"/></VariableConnection>\n'
            '<VariableConnection><Variable simulator="engine" name="z"/>'
            '<Variable simulator="b" name="u"/></VariableConnection>\n'
            "</Connections></OspSystemStructure>\n"
        )
        with pytest.raises(LoadError) as exc:
            read_structure(tmp_path / "OspSystemStructure.xml")
        got = [(d.code, d.span.line if d.span else 0) for d in exc.value.diagnostics]
        # Line 8: the first connection (after the root, BaseStepSize, 4 simulator lines, and
        # `<Connections>`); line 10: the third, a second feed of `b.u`.
        assert got == [("E201", 8), ("E206", 10)]
        assert exc.value.diagnostics[0].help == "did you mean `engine`?"


#: Two components, `b.1` with no step size anywhere: an SSP without `osp:FixedStepAlgorithm`
#: names no master, so each component runs at its own period and the model file gives
#: the missing one.
_TWO = (
    '<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/'
    'SystemStructureDescription" xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"'
    ' xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations" name="t" version="1.0">'
    '<ssd:System name="t">\n<ssd:Elements>\n'
    '<ssd:Component name="a" source="a.fmu"><ssd:Connectors><ssd:Connector name="y"'
    ' kind="output"/></ssd:Connectors><ssd:Annotations><ssc:Annotation'
    ' type="com.opensimulationplatform"><osp:StepSizeHint value="0.01"/></ssc:Annotation>'
    "</ssd:Annotations></ssd:Component>\n"
    '<ssd:Component name="b.1" source="b.fmu"><ssd:Connectors><ssd:Connector name="u"'
    ' kind="input"/></ssd:Connectors></ssd:Component>\n</ssd:Elements>\n<ssd:Connections>\n'
    '<ssd:Connection startElement="a" startConnector="y" endElement="b.1" endConnector="u"/>\n'
    "</ssd:Connections></ssd:System></ssd:SystemStructureDescription>\n"
)


class TestStructureKey:
    def _load(self, tmp_path: FsPath, yaml_text: str) -> object:
        (tmp_path / "SystemStructure.ssd").write_text(_TWO)
        (tmp_path / "model.yaml").write_text(yaml_text)
        return load_sla(tmp_path / "model.yaml")

    def test_model_file_fills_a_missing_period_and_extends(self, tmp_path: FsPath) -> None:
        """`b.1` has no step size (no hint, no base step, no FMU): the model file
        gives it, adds an output port, a new model and a dataflow; the path keeps the
        configuration's spelling, quoted."""
        sla = self._load(
            tmp_path,
            "sla: x\ntime_unit: ms\nstructure: SystemStructure.ssd\n"
            "models:\n  b.1: {period: 20, offset: 5, outputs: [z]}\n"
            "  c: {period: 20, inputs: [i]}\n"
            "dataflows: ['\"b.1\".z -> c.i']\n"
            "constraints: [{name: p, latency: 'a.y -> \"b.1\".u', max: 30}]\n",
        )
        assert isinstance(sla, Sla)
        assert [(m.name, m.period, m.offset, m.output_names) for m in sla.models] == [
            ("a", 10, 0, ("y",)),
            ("b.1", 20, 5, ("z",)),
            ("c", 20, 0, ()),
        ]
        assert [d.label for d in sla.dataflows] == ['a.y -> "b.1".u', '"b.1".z -> c.i']
        assert sla.constraints[0].path.label == 'a.y -> "b.1".u'  # type: ignore[union-attr]

    def test_missing_period_names_the_options(self, tmp_path: FsPath) -> None:
        with pytest.raises(LoadError) as exc:
            self._load(tmp_path, "sla: x\ntime_unit: ms\nstructure: SystemStructure.ssd\n")
        (d,) = exc.value.diagnostics
        assert (d.code, d.span.line if d.span else 0) == ("E125", 4)
        assert d.help is not None and "`periods: {'b.1': 10}`" in d.help
        assert "`sla import --step-size 10ms`" in d.help

    def test_second_feed_is_located_in_both_files(self, tmp_path: FsPath) -> None:
        with pytest.raises(LoadError) as exc:
            self._load(
                tmp_path,
                "sla: x\ntime_unit: ms\nstructure: SystemStructure.ssd\n"
                "models: {b.1: {period: 10}, c: {period: 10, outputs: [o]}}\n"
                "dataflows: ['c.o -> \"b.1\".u']\n",
            )
        (d,) = exc.value.diagnostics
        assert d.code == "E206" and d.span is not None
        assert (d.span.file, d.span.line) == (str(tmp_path / "model.yaml"), 5)
        (first,) = d.secondary
        # Line 7 of `_TWO`: its `Connection`.
        assert (first.span.file, first.span.line) == (str(tmp_path / "SystemStructure.ssd"), 7)

    def test_redeclared_port_is_a_clash(self, tmp_path: FsPath) -> None:
        with pytest.raises(LoadError) as exc:
            self._load(
                tmp_path,
                "sla: x\ntime_unit: ms\nstructure: SystemStructure.ssd\n"
                "models: {b.1: {period: 10, inputs: [u]}}\n",
            )
        (d,) = exc.value.diagnostics
        assert d.code == "E127"
        assert d.secondary[0].span.file == str(tmp_path / "SystemStructure.ssd")


def test_check_quotes_the_configuration_in_diagnostics(
    tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
) -> None:
    """A W403 located in the OSP-IS file is shown with its line and a caret under the
    `<VariableConnection>` start tag, as YAML diagnostics are."""
    (tmp_path / "OspSystemStructure.xml").write_text(
        f"<OspSystemStructure {_OSP_NS}><BaseStepSize>0.01</BaseStepSize>\n<Simulators>\n"
        '<Simulator name="p" source="p.fmu" stepSize="0.02"/>\n'
        '<Simulator name="c" source="c.fmu" stepSize="0.05"/>\n</Simulators>\n<Connections>\n'
        '  <VariableConnection><Variable simulator="p" name="t"/>'
        '<Variable simulator="c" name="a"/></VariableConnection>\n'
        "</Connections></OspSystemStructure>\n"
    )
    (tmp_path / "model.yaml").write_text("sla: x\nstructure: OspSystemStructure.xml\n")
    (tmp_path / "mapping.yaml").write_text(
        "sea: s\nexchange: common-steps\nprocessors: {p: [p], c: [c]}\n"
    )
    code = main(["check", str(tmp_path / "model.yaml"), str(tmp_path / "mapping.yaml")])
    out = capsys.readouterr().out
    assert code == 0
    assert f"--> {tmp_path / 'OspSystemStructure.xml'}:7:3" in out
    assert "7 |   <VariableConnection>" in out
    assert "|   ^^^^^^^^^^^^^^^^^^^^ non-harmonic connection" in out


def test_output_to_output_connection_is_e204(tmp_path: FsPath) -> None:
    """An SSP connection from an output to another component's output, located at it."""
    ssd = _SSD_TWO.replace('kind="input"', 'kind="output"')
    (tmp_path / "SystemStructure.ssd").write_text(ssd)
    with pytest.raises(LoadError) as exc:
        read_structure(tmp_path / "SystemStructure.ssd")
    (d,) = exc.value.diagnostics
    assert d.code == "E204"
    assert d.message == (
        "connection `a.y` - `b.u` joins the output `a.y` and the output `b.u`:"
        " no data can flow between them"
    )
    assert d.span is not None and d.span.line == 4


def test_import_verbose_lists_what_was_ignored(
    tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "SystemStructure.ssd").write_text(_SSD_TWO)
    code = main(
        [
            "import",
            str(tmp_path / "SystemStructure.ssd"),
            "-o",
            str(tmp_path / "m.yaml"),
            "--verbose",
        ]
    )
    err = capsys.readouterr().err
    assert code == 0
    assert "ignored: parameter `a.gain`" in err
    text = (tmp_path / "m.yaml").read_text()
    assert "period: 10" in text and "- a.y -> b.u" in text


_SSD_VERBOSE = """<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
  xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
  xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations" name="v" version="1.0">
 <ssd:System name="v">
  <ssd:Elements>
   <ssd:Component name="src" source="resources/src.fmu">
    <ssd:ElementGeometry x1="0" y1="0" x2="1" y2="1"/>
   </ssd:Component>
   <ssd:Component name="dst" source="resources/dst.fmu">
    <ssd:Connectors>
     <ssd:Connector name="u" kind="input"><ssc:Real/>
      <ssd:ConnectorGeometry x="0" y="0"/></ssd:Connector>
    </ssd:Connectors>
    <ssd:Annotations>
     <ssc:Annotation type="com.opensimulationplatform">
      <osp:StepSizeHint value="0.05"/></ssc:Annotation>
     <ssc:Annotation type="org.example.layout"><x/></ssc:Annotation>
    </ssd:Annotations>
   </ssd:Component>
  </ssd:Elements>
  <ssd:Connections>
   <ssd:Connection startElement="src" startConnector="y" endElement="dst" endConnector="u"/>
  </ssd:Connections>
 </ssd:System>
 <ssd:Units><ssc:Unit name="m"/></ssd:Units>
</ssd:SystemStructureDescription>
"""


def _listing(err: str) -> list[str]:
    """The `--verbose` listing of stderr, without the diagnostics (notes) before it."""
    return [
        line
        for line in err.splitlines()
        if line.startswith(("periods:", "ignored:", "not found:", "imported "))
    ]


class TestImportVerbose:
    """`sla import --verbose` says where the periods came from, what it ignored, what is absent."""

    def test_each_ignored_element_and_the_absent_fmu(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """`src`'s FMU (in the archive) gives its port and its 25 ms step and has one parameter;
        `dst`'s FMU is absent. Geometry, units and the layout annotation are not timing."""
        path = _ssp(tmp_path, _SSD_VERBOSE, {"resources/src.fmu": _fmu(_FMU2)})
        assert main(["import", str(path), "-o", str(tmp_path / "m.yaml"), "--verbose"]) == 0
        err = _listing(capsys.readouterr().err)
        assert err[0] == (
            "periods: 1 from FMU `DefaultExperiment stepSize`, 1 from SSP `osp:StepSizeHint`"
        )
        assert err[1:-1] == [
            "ignored: `Units` of the SSD (line 26)",
            f"ignored: 1 parameter variable of `{path}!resources/src.fmu`",
            "ignored: `ElementGeometry` of component `src` (line 8)",
            "ignored: annotation `org.example.layout` of component `dst` (line 18)",
            "ignored: `ConnectorGeometry` of connector `dst.u` (line 13)",
            "not found: 1 FMU named by `source` (resources/dst.fmu): the connectors come from the"
            " SSD; the periods and start values of the FMUs are not read",
        ]

    def test_rrosace_osp(self, capsys: pytest.CaptureFixture[str]) -> None:
        """The bundled OSP-IS: `StartTime` is ignored; the 15 FMUs it names are not shipped."""
        config = str(EX / "rrosace-osp/OspSystemStructure.xml")
        assert main(["import", config, "--verbose"]) == 0
        err = _listing(capsys.readouterr().err)
        assert err[:2] == [
            "periods: 15 from OSP `stepSize`",
            "ignored: `StartTime` 0.0 (line 5): the SLA's time starts at 0",
        ]
        assert err[2].startswith(
            "not found: 15 FMUs named by `source` (fmus/engine.fmu, fmus/elevator.fmu,"
            " fmus/flight_dynamics.fmu and 12 more): the ports come from the connections"
        )

    def test_rrosace_ssp(self, capsys: pytest.CaptureFixture[str]) -> None:
        """The bundled SSD: every element it holds is read; its FMUs are not shipped."""
        config = str(EX / "rrosace-ssp/SystemStructure.ssd")
        assert main(["import", config, "--verbose"]) == 0
        err = _listing(capsys.readouterr().err)
        assert err[:2] == [
            "periods: 15 from SSP `osp:StepSizeHint`",
            "ignored: nothing (every element read is used)",
        ]
        assert err[2].startswith("not found: 15 FMUs named by `source` (resources/engine.fmu,")


_SSD_TWO = (
    '<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/'
    'SystemStructureDescription" name="t" version="1.0"><ssd:System name="t"><ssd:Elements>\n'
    '<ssd:Component name="a" source="a.fmu"><ssd:Connectors><ssd:Connector name="y"'
    ' kind="output"/><ssd:Connector name="gain" kind="parameter"/></ssd:Connectors>'
    "</ssd:Component>\n"
    '<ssd:Component name="b" source="b.fmu"><ssd:Connectors><ssd:Connector name="u"'
    ' kind="input"/></ssd:Connectors></ssd:Component>\n'
    '</ssd:Elements><ssd:Connections><ssd:Connection startElement="a" startConnector="y"'
    ' endElement="b" endConnector="u"/></ssd:Connections></ssd:System>\n'
    '<ssd:DefaultExperiment><ssd:Annotations><ssc:Annotation xmlns:ssc="http://ssp-standard.org/'
    'SSP1/SystemStructureCommon" type="com.opensimulationplatform"><osp:Algorithm'
    ' xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations"><osp:FixedStepAlgorithm'
    ' baseStepSize="0.01"/></osp:Algorithm></ssc:Annotation></ssd:Annotations>'
    "</ssd:DefaultExperiment></ssd:SystemStructureDescription>\n"
)


def test_structure_from_a_list_of_fmus(tmp_path: FsPath) -> None:
    """`structure: [src.fmu, m.fmu]`: one model per FMU (periods 25 ms from the FMI 2
    DefaultExperiment, 4 ms offset 1 from the FMI 3 clock), dataflows from the YAML."""
    (tmp_path / "src.fmu").write_bytes(_fmu(_FMU2))
    md = (
        '<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="x">'
        '<ModelVariables><Float64 name="u" valueReference="1" causality="input"/>'
        '<Clock name="c" valueReference="3" causality="input" intervalVariability="constant"'
        ' intervalDecimal="0.004" shiftDecimal="0.001"/></ModelVariables></fmiModelDescription>'
    )
    (tmp_path / "m.fmu").write_bytes(_fmu(md))
    (tmp_path / "model.yaml").write_text(
        "sla: f\nstructure: [src.fmu, m.fmu]\ndataflows: [src.y -> m.u]\n"
    )
    sla = load_sla(tmp_path / "model.yaml")
    assert sla.time_unit == "ms"
    assert [(m.name, m.period, m.offset) for m in sla.models] == [("src", 25, 0), ("m", 4, 1)]
    assert [d.label for d in sla.dataflows] == ["src.y -> m.u"]


def test_periods_key_fills_missing_periods(tmp_path: FsPath) -> None:
    """`periods:` gives `b.1` its period; naming a non-component is E201 with a hint."""
    (tmp_path / "SystemStructure.ssd").write_text(_TWO)
    (tmp_path / "model.yaml").write_text(
        "sla: x\ntime_unit: ms\nstructure: SystemStructure.ssd\nperiods: {b.1: 30}\n"
    )
    sla = load_sla(tmp_path / "model.yaml")
    assert [(m.name, m.period) for m in sla.models] == [("a", 10), ("b.1", 30)]
    (tmp_path / "model.yaml").write_text(
        "sla: x\ntime_unit: ms\nstructure: SystemStructure.ssd\nperiods: {b.2: 30}\n"
    )
    with pytest.raises(LoadError) as exc:
        load_sla(tmp_path / "model.yaml")
    by_code = {d.code: d for d in exc.value.diagnostics}
    assert sorted(by_code) == ["E125", "E201"]  # `b.1` still has no period
    assert by_code["E201"].help == "did you mean `b.1`?"


def test_element_spans_count_characters() -> None:
    """`<b x="ééé"/>` is 12 characters (15 bytes): `b` spans columns 1-12, `c` starts at 13."""
    from sla_sea.importers.xmlsafe import parse_xml

    root = parse_xml('<a>\n<b x="ééé"/><c/></a>'.encode(), "f.xml")
    assert [(e.tag, e.span.line, e.span.column, e.span.end_column) for e in root.children] == [
        ("b", 2, 1, 13),
        ("c", 2, 13, 17),
    ]
