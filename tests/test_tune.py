"""Choosing step sizes (``sla allocate --tune-steps``), on hand-worked systems.

The example of ``examples/tune-steps``: ``p`` (20 ms) and ``q`` (30 ms) feed ``c``
(50 ms), base step 10 ms, libcosim's rule. ``p.t -> c.in1`` takes 20..70 ms and
``q.t -> c.in2`` 30..130 ms (values cross only at the common boundaries, every 100
and 150 ms). With both bounded by 40 ms and the ranges p 10..20, q 10..30, c
20..60, every simulator at the top of its range (p 20, q 30, c 60) is both the
cheapest cost ``1/20 + 1/30 + 1/60 = 1/10`` per ms that any steps could have and
feasible: 20 and 30 divide 60, so c reads each producer's previous step, 20 and
30 ms old. So the answer changes one value, c 50 -> 60 ms.
"""

from __future__ import annotations

import shutil
from fractions import Fraction
from pathlib import Path

import pytest

from sla_sea.cli import main
from sla_sea.loader import load_sea, load_sla

pytest.importorskip("cvxpy")

from sla_sea.allocator.tune import TuneError, tune_steps

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "tune-steps"


@pytest.fixture
def example(tmp_path: Path) -> Path:
    for name in ("model.yaml", "OspSystemStructure.xml"):
        shutil.copy(EXAMPLE / name, tmp_path / name)
    return tmp_path


def _run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


class TestTheExample:
    def test_api_chooses_c_60(self, example: Path) -> None:
        result = tune_steps(load_sla(str(example / "model.yaml")))
        assert result.status == "optimal"
        assert result.steps == {"p": 20, "q": 30, "c": 60}
        assert result.changes == (("c", 50, 60),)
        assert result.cost == Fraction(1, 20) + Fraction(1, 30) + Fraction(1, 60)
        assert result.cost_before == Fraction(1, 20) + Fraction(1, 30) + Fraction(1, 50)
        assert result.gap == 0.0
        assert result.report is not None and result.report.ok
        latencies = {d.dataflow.label: (d.min, d.max) for d in result.report.dataflows}
        assert latencies == {"p.t -> c.in1": (20, 20), "q.t -> c.in2": (30, 30)}
        before = {d.dataflow.label: (d.min, d.max) for d in result.before.dataflows}
        assert before == {"p.t -> c.in1": (20, 70), "q.t -> c.in2": (30, 130)}

    def test_cli_writes_the_mapping_and_the_fixed_file(
        self, example: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        original = (example / "OspSystemStructure.xml").read_bytes()
        code, out, err = _run(
            [
                "allocate",
                str(example / "model.yaml"),
                "--tune-steps",
                "-o",
                str(example / "mapping.yaml"),
                "--config-out",
                str(example / "fixed.xml"),
            ],
            capsys,
        )
        assert code == 0, err
        assert out == ""  # the summary goes to stderr
        assert "c: 50 ms -> 60 ms" in err
        assert "p.t -> c.in1: 20..70 ms -> 20 ms" in err
        assert "q.t -> c.in2: 30..130 ms -> 30 ms" in err
        assert "constraints: 2 of 2 violated before, all hold after" in err
        assert (example / "OspSystemStructure.xml").read_bytes() == original
        fixed = (example / "fixed.xml").read_bytes()
        assert fixed == original.replace(b'stepSize="0.05"', b'stepSize="0.06"')
        assert fixed.count(b"0.06") == 1
        # The mapping is what libcosim runs on the fixed file, and the gate passes on it.
        (example / "fixed-model.yaml").write_text(
            (example / "model.yaml").read_text().replace("OspSystemStructure.xml", "fixed.xml")
        )
        sla = load_sla(str(example / "fixed-model.yaml"))
        assert sla.model("c").period == 60
        sea = load_sea(str(example / "mapping.yaml"), sla)
        assert sea.exchange == "common-steps"
        assert {p.name: p.timestep for p in sea.processors} == {"p": 20, "q": 30, "c": 60}
        code, _, _ = _run(
            ["check", str(example / "fixed-model.yaml"), str(example / "mapping.yaml")], capsys
        )
        assert code == 0

    def test_the_original_is_never_the_output(
        self, example: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        original = (example / "OspSystemStructure.xml").read_bytes()
        code, _, err = _run(
            [
                "allocate",
                str(example / "model.yaml"),
                "--tune-steps",
                "--config-out",
                str(example / "OspSystemStructure.xml"),
            ],
            capsys,
        )
        assert code == 2
        assert "is the configuration itself" in err
        assert (example / "OspSystemStructure.xml").read_bytes() == original

    def test_no_steps_names_the_conflict(
        self, example: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """A latency of at most 5 ms: every hop is at least the producer's step, 10 ms."""
        model = example / "model.yaml"
        model.write_text(model.read_text().replace("p.t -> c.in1, max: 40", "p.t -> c.in1, max: 5"))
        code, out, err = _run(["allocate", str(model), "--tune-steps"], capsys)
        assert code == 1
        assert out == ""
        assert "conflicting constraints: `p-fresh`" in err
        assert "`p-fresh` cannot hold even alone with steps in p 10/20, c 20/30/40/50/60 ms" in err

    def test_processor_options_are_refused(
        self, example: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        code, _, err = _run(
            ["allocate", str(example / "model.yaml"), "--tune-steps", "--processors", "2"],
            capsys,
        )
        assert code == 2
        assert "`--processors` chooses processors" in err
        code, _, err = _run(
            ["allocate", str(example / "model.yaml"), "--config-out", "x.xml", "-n", "1"], capsys
        )
        assert code == 2
        assert "give `--tune-steps`" in err


class TestTies:
    def test_a_free_step_stays_as_it_is(self, example: Path) -> None:
        """``c`` costs nothing and every step of it keeps the (loose) bounds: any c is as
        cheap as any other, and the fewest changes keep 50."""
        model = example / "model.yaml"
        text = model.read_text().replace("max: 40", "max: 130")
        model.write_text(text.replace("constraints:", "models: {c: {cost: 0}}\nconstraints:"))
        result = tune_steps(load_sla(str(model)))
        assert result.status == "optimal"
        assert result.changes == ()
        assert result.steps == {"p": 20, "q": 30, "c": 50}

    def test_explicit_ranges_and_costs(self, example: Path) -> None:
        """Through the API: q may only run at 10 or 20 ms, c at 40 or 60 ms. Every pair is
        harmonic with p (20) and with each other, so all four hold; the cheapest is the
        slowest, q 20 and c 60 (1/20 + 1/20 + 1/60 per ms): both steps change."""
        sla = load_sla(str(example / "model.yaml"))
        result = tune_steps(sla, {"q": (10, 20), "c": (40, 60)})
        assert result.steps == {"q": 20, "c": 60}
        assert result.changes == (("q", 30, 20), ("c", 50, 60))

    def test_bad_ranges_are_refused(self, example: Path) -> None:
        sla = load_sla(str(example / "model.yaml"))
        with pytest.raises(TuneError, match="`z` is not a model"):
            tune_steps(sla, {"z": (10,)})
        with pytest.raises(TuneError, match="positive integers"):
            tune_steps(sla, {"c": (0,)})
        with pytest.raises(TuneError, match="unknown master"):
            tune_steps(sla, master="nosuch")


SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription name="s" version="1.0"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations">
  <ssd:System name="top">
    <ssd:Elements>
{components}
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="p" startConnector="t" endElement="c" endConnector="in1"/>
      <ssd:Connection startElement="q" startConnector="t" endElement="c" endConnector="in2"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment>
    <ssd:Annotations>
      <ssc:Annotation type="com.opensimulationplatform">
        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="0.01"/></osp:Algorithm>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""
COMPONENT = """      <ssd:Component name="{name}" source="resources/{name}.fmu">
        <ssd:Connectors>
{ports}
        </ssd:Connectors>
        <ssd:Annotations>
          <ssc:Annotation type="com.opensimulationplatform">
            <osp:StepSizeHint value="{step}"/>
          </ssc:Annotation>
        </ssd:Annotations>
      </ssd:Component>"""


def _port(name: str, kind: str) -> str:
    return f'          <ssd:Connector name="{name}" kind="{kind}"><ssc:Real/></ssd:Connector>'


def test_an_ssp_archive_gets_the_step_size_hint(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The same example as an SSP archive: only `c`'s hint changes, in a new archive."""
    import zipfile

    components = "\n".join(
        [
            COMPONENT.format(name="p", step="0.02", ports=_port("t", "output")),
            COMPONENT.format(name="q", step="0.03", ports=_port("t", "output")),
            COMPONENT.format(
                name="c", step="0.05", ports=_port("in1", "input") + "\n" + _port("in2", "input")
            ),
        ]
    )
    ssd = SSD.format(components=components)
    with zipfile.ZipFile(tmp_path / "system.ssp", "w") as zf:
        zf.writestr("SystemStructure.ssd", ssd)
        zf.writestr("resources/readme.txt", "the FMUs go here")
    text = (EXAMPLE / "model.yaml").read_text().replace("OspSystemStructure.xml", "system.ssp")
    (tmp_path / "model.yaml").write_text(text)
    code, _, err = _run(
        [
            "allocate",
            str(tmp_path / "model.yaml"),
            "--tune-steps",
            "-o",
            str(tmp_path / "mapping.yaml"),
            "--config-out",
            str(tmp_path / "fixed.ssp"),
        ],
        capsys,
    )
    assert code == 0, err
    assert "c: 50 ms -> 60 ms" in err
    with zipfile.ZipFile(tmp_path / "fixed.ssp") as zf:
        assert zf.namelist() == ["SystemStructure.ssd", "resources/readme.txt"]
        assert zf.read("SystemStructure.ssd").decode() == ssd.replace(
            'value="0.05"', 'value="0.06"'
        )
        assert zf.read("resources/readme.txt") == b"the FMUs go here"


def test_without_a_tune_section(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    model = tmp_path / "model.yaml"
    model.write_text("sla: x\ntime_unit: ms\nmodels: {a: {period: 10}}\n")
    code, out, err = _run(["allocate", str(model), "--tune-steps"], capsys)
    assert code == 2
    assert out == ""
    assert "has no `tune:` section" in err
