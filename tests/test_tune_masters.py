"""The step search under each master: its steps, its read rule, its one step for all.

One SSP for the first cases: ``p`` (20 ms) and ``q`` (30 ms) feed ``c`` (50 ms) through
``osp:StepSizeHint``, base step 10 ms; ``p.stamp -> c.in0`` at most 20 ms old,
``q.stamp -> c.in1`` at most 25 ms; ``q`` may take 10..30 ms, ``c`` 20..50 ms.
Worked out by hand:

- **Ecos** (a step at ``t`` reads the latest producer step started strictly before
  ``t``): ``p`` 20 -> ``c`` 50 reads 10..20 ms old at any ``c``; ``q`` 30 reads a
  30 ms old step whenever ``t`` is a multiple of 30 (at ``t = 150``), so ``q`` must be
  at most 20 ms: ``q`` 30 -> 20 ms is the one change (cost 1/20 + 1/20 + 1/50 per ms;
  ``c`` keeps its largest step, 50).
- **libcosim** (values cross at common step boundaries only): ``p`` 20 -> ``c`` 50 is
  20..70 ms old; only a ``c`` harmonic with ``p`` holds, 20 or 40 ms, and ``q`` must
  then divide it too: ``c`` 50 -> 40 and ``q`` 30 -> 20 (latencies 20 and 20 ms).

Ecos itself (ecospy, nobody here's code) runs the file the search writes, with the
stamp FMUs, and every read of ``c`` is the one predicted.
"""

from __future__ import annotations

import contextlib
import io
import shutil
from fractions import Fraction
from pathlib import Path

import pytest

pytest.importorskip("cvxpy")

from sla_sea.allocator.tune import tune_steps
from sla_sea.cli import main
from sla_sea.diagnostics import LoadError
from sla_sea.loader import load_sea, load_sla
from sla_sea.masters.steps import rule
from tests.master_cosim import HintSystem, ssd_xml
from tests.stamp_cosim import Connection

SYSTEM = HintSystem(
    {"p": 20, "q": 30, "c": 50},
    (Connection("p", "stamp", "c", 0), Connection("q", "stamp", "c", 1)),
    base=10,
)

MODEL = """sla: tune-{master}
time_unit: ms
structure: {config}
master: {master}
base_step: 0.01
constraints:
  - {{name: p-fresh, latency: p.stamp -> c.in0, max: 20}}
  - {{name: q-fresh, latency: q.stamp -> c.in1, max: 25}}
tune:
  q: {{min: 10, max: 30}}
  c: {{min: 20, max: 50}}
"""


def _run(args: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(args)
    return code, out.getvalue(), err.getvalue()


def _folder(tmp_path: Path, master: str, ssd: str | None = None) -> Path:
    (tmp_path / "SystemStructure.ssd").write_text(ssd or ssd_xml(SYSTEM))
    model = tmp_path / "model.yaml"
    model.write_text(MODEL.format(master=master, config="SystemStructure.ssd"))
    return model


class TestPrediction:
    def test_ecos_changes_q_only(self, tmp_path: Path) -> None:
        result = tune_steps(load_sla(str(_folder(tmp_path, "ecos"))))
        assert result.status == "optimal" and result.master == "ecos"
        assert result.changes == (("q", 30, 20),)
        assert result.cost == Fraction(1, 20) + Fraction(1, 20) + Fraction(1, 50)
        assert result.sea is not None and result.sea.exchange == "every-step"
        # One processor per FMU at the base step, the models at their steps.
        assert {p.name: p.timestep for p in result.sea.processors} == {"p": 10, "q": 10, "c": 10}
        assert result.report is not None and result.report.ok
        spans = {d.dataflow.label: (d.min, d.max) for d in result.report.dataflows}
        assert spans == {"p.stamp -> c.in0": (10, 20), "q.stamp -> c.in1": (10, 20)}
        before = {d.dataflow.label: (d.min, d.max) for d in result.before.dataflows}
        assert before["q.stamp -> c.in1"] == (10, 30)

    def test_libcosim_changes_c_and_q(self, tmp_path: Path) -> None:
        result = tune_steps(load_sla(str(_folder(tmp_path, "libcosim"))))
        assert result.status == "optimal" and result.master == "libcosim"
        assert sorted(result.changes) == [("c", 50, 40), ("q", 30, 20)]
        assert result.sea is not None and result.sea.exchange == "common-steps"
        assert {p.name: p.timestep for p in result.sea.processors} == {"p": 20, "q": 20, "c": 40}

    def test_the_fixed_file_differs_in_the_hint_only(self, tmp_path: Path) -> None:
        model = _folder(tmp_path, "ecos")
        fixed = tmp_path / "fixed.ssd"
        code, out, err = _run(["allocate", str(model), "--tune-steps", "--config-out", str(fixed)])
        assert code == 0, err
        assert "steps under ecos, base step 0.01 s: q 10/20/30, c 20/30/40/50 ms" in err
        assert "q: 30 ms -> 20 ms\n  q.stamp -> c.in1: 10..30 ms -> 10..20 ms" in err
        original = (tmp_path / "SystemStructure.ssd").read_text()
        assert fixed.read_text() == original.replace(
            '<osp:StepSizeHint value="0.03"/>', '<osp:StepSizeHint value="0.02"/>'
        )
        assert "sea: ecos" in out and "  c: {order: [c], timestep: 10}" in out  # every-step


class TestStepsEachMasterRuns:
    def test_ecos_rounds_0_07_up_so_70_ms_is_not_a_step_it_runs(self) -> None:
        """0.07 / 0.01 is 7.000000000000001 in doubles: Ecos runs a 70 ms hint at 80 ms."""
        assert rule("ecos", "ms", Fraction(1, 100)).allowed(60, 80) == (60, 80)
        assert rule("ecos", "ms", Fraction(1, 100)).runs(70) == 80
        assert rule("libcosim", "ms", Fraction(1, 100)).allowed(60, 80) == (60, 70, 80)

    def test_libcosim_truncates_nanoseconds(self) -> None:
        """On a 0.1 ms base, 15.7 ms is 0.0157 s, which libcosim truncates to 15,699,999 ns:
        it runs 15.6 ms; 15.6 and 15.8 ms survive the conversion."""
        libcosim = rule("libcosim", "us", Fraction(1, 10_000))
        assert libcosim.runs(15_700) == 15_600
        assert libcosim.allowed(15_600, 15_800) == (15_600, 15_800)

    def test_fmpy_runs_any_step(self) -> None:
        fmpy = rule("fmpy", "ms", Fraction(1, 100))
        assert fmpy.shared and fmpy.grid == 1
        assert fmpy.allowed(18, 21) == (18, 19, 20, 21)

    def test_a_range_without_a_step_ecos_runs_is_located(self, tmp_path: Path) -> None:
        model = _folder(tmp_path, "ecos")
        model.write_text(
            model.read_text().replace("c: {min: 20, max: 50}", "c: {min: 70, max: 70}")
        )
        with pytest.raises(LoadError) as caught:
            load_sla(str(model))
        (d,) = caught.value.diagnostics
        assert d.code == "E218" and d.span is not None and d.span.line == 11
        assert "holds no step ecos runs" in d.message
        assert d.help == "widen it to 60 ms or 80 ms"


@pytest.fixture(scope="module")
def ecos() -> None:
    from tests.master_cosim import ecos_unavailable

    reason = ecos_unavailable()
    if reason:
        pytest.skip(reason)


@pytest.mark.usefixtures("ecos")
def test_ecos_runs_the_fixed_file_as_predicted(
    stamp_fmus: dict[int, Path], tmp_path: Path
) -> None:
    from tests.master_cosim import predict, run_ecos, seen_within, write_ssp

    tree, archive = write_ssp(SYSTEM, tmp_path, stamp_fmus)
    shutil.rmtree(tree)
    model = tmp_path / "model.yaml"
    model.write_text(MODEL.format(master="ecos", config="system.ssp"))
    fixed = tmp_path / "fixed.ssp"
    mapping = tmp_path / "mapping.yaml"
    code, _, err = _run(
        ["allocate", str(model), "--tune-steps", "-o", str(mapping), "--config-out", str(fixed)]
    )
    assert code == 0, err
    duration = 600
    tuned = HintSystem({"p": 20, "q": 20, "c": 50}, SYSTEM.connections, base=10)
    before = seen_within(run_ecos(archive, SYSTEM, 10, duration, tmp_path / "t1"), _sla(model), 600)
    after = seen_within(run_ecos(fixed, tuned, 10, duration, tmp_path / "t2"), _sla(model), 600)

    def ages(reads: dict[tuple[str, int, int], object], k: int) -> set[int]:
        return {t - v for (c, i, t), v in reads.items() if (c, i) == ("c", k) and type(v) is int}

    assert ages(before, 1) == {10, 20, 30}  # the failing gate is real: 30 > 25 ms
    assert ages(after, 0) == {10, 20} and ages(after, 1) == {10, 20}
    # Read for read: Ecos on the fixed file is the prediction of the mapping written.
    model.write_text(MODEL.format(master="ecos", config="fixed.ssp"))
    sla = load_sla(str(model))
    sea = load_sea(str(mapping), sla)
    expected = predict(tuned, sla, sea, duration)
    assert {k: after.get(k, "absent") for k in expected} == expected


def _sla(model: Path) -> object:
    return load_sla(str(model))


FMPY_MODEL = """sla: tune-fmpy
time_unit: ms
structure: SystemStructure.ssd
master: fmpy
base_step: 0.02
constraints:
  - {name: p-fresh, latency: p.stamp -> c.in0, max: 30}
tune:
  p: {min: 10, max: 25}
  c: {min: 10, max: 50}
"""


class TestFmpyOneStep:
    """FMPy steps every component at one ``step_size`` and a step at ``t`` reads the
    producer's step at ``t - h``: every latency is ``h``. Naming ``p`` and ``c`` makes
    ``h`` one decision in both ranges, 10..25 ms; ``h <= 30`` holds for all, the least
    cost is the largest: 20 -> 25 ms, for ``p``, ``q`` and ``c`` alike."""

    def test_one_decision_for_every_component(self, tmp_path: Path) -> None:
        (tmp_path / "SystemStructure.ssd").write_text(ssd_xml(SYSTEM))
        (tmp_path / "model.yaml").write_text(FMPY_MODEL)
        sla = load_sla(str(tmp_path / "model.yaml"))
        assert sla.tuning is not None
        (decision,) = sla.tuning.ranges
        assert decision.members == ("p", "q", "c") and (decision.low, decision.high) == (10, 25)
        result = tune_steps(sla)
        assert result.status == "optimal" and result.changes == (("p", 20, 25),)
        assert result.members["p"] == ("p", "q", "c")
        assert result.sla is not None and {m.period for m in result.sla.models} == {25}
        assert result.sea is not None
        assert {p.timestep for p in result.sea.processors} == {25}
        assert result.report is not None
        assert {(d.min, d.max) for d in result.report.dataflows} == {(25, 25)}

    def test_the_step_is_named_and_no_file_is_written(self, tmp_path: Path) -> None:
        (tmp_path / "SystemStructure.ssd").write_text(ssd_xml(SYSTEM))
        model = tmp_path / "model.yaml"
        model.write_text(FMPY_MODEL)
        code, _, err = _run(["allocate", str(model), "--tune-steps"])
        assert code == 0, err
        assert "p, q, c (FMPy's one `step_size`): 20 ms -> 25 ms" in err
        assert "run FMPy with `step_size=0.025` (`base_step: 0.025`" in err
        code, _, err = _run(
            ["allocate", str(model), "--tune-steps", "--config-out", str(tmp_path / "x.ssd")]
        )
        assert code == 2 and "FMPy reads no step size from the configuration" in err
        assert not (tmp_path / "x.ssd").exists()


OMS_MODEL = """sla: oms
time_unit: ms
structure: SystemStructure.ssd
master: libcosim
base_step: 0.01
constraints:
  - {name: fresh, latency: A.y -> B.u, max: 30}
tune:
  A: {min: 10, max: 40}
"""


def test_a_system_step_is_one_decision_written_once(tmp_path: Path) -> None:
    """OMSimulator's root ``oms:FixedStepMaster stepSize="2e-2"`` gives ``A`` and ``B`` one
    step (the profile takes it as theirs): naming ``A`` tunes both; with the two at one
    step ``s`` the hop is ``s`` old, so ``s <= 30``: 20 -> 30 ms, one attribute edited."""
    from tests.test_writeback import OMS_SSD

    (tmp_path / "SystemStructure.ssd").write_text(OMS_SSD)
    model = tmp_path / "model.yaml"
    model.write_text(OMS_MODEL)
    fixed = tmp_path / "fixed.ssd"
    code, _, err = _run(
        ["allocate", str(model), "--tune-steps", "-o", str(tmp_path / "m.yaml"), "--config-out",
         str(fixed)]
    )  # fmt: skip
    assert code == 0, err
    assert "A, B (OMSimulator `FixedStepMaster` (oms-ma) `stepSize`): 20 ms -> 30 ms" in err
    assert fixed.read_text() == OMS_SSD.replace('stepSize="2e-2"', 'stepSize="3e-2"')


def test_no_master_no_tuning(tmp_path: Path) -> None:
    """An SSP without `osp:FixedStepAlgorithm` and no `master:` names no master: E128."""
    ssd = ssd_xml(HintSystem(SYSTEM.hints, SYSTEM.connections, base=None))
    model = _folder(tmp_path, "ecos", ssd)
    model.write_text(model.read_text().replace("master: ecos\nbase_step: 0.01\n", ""))
    with pytest.raises(LoadError) as caught:
        load_sla(str(model))
    (d,) = caught.value.diagnostics
    assert d.code == "E128" and d.span is not None and d.span.line == 7  # `tune:`
    assert "`tune` chooses the step sizes a master runs" in d.message


def test_ecco_has_no_fixed_step_to_choose(tmp_path: Path) -> None:
    (tmp_path / "OspSystemStructure.xml").write_text(
        '<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure">\n'
        "<BaseStepSize>0.01</BaseStepSize>\n<Algorithm>ecco</Algorithm>\n"
        '<Simulators><Simulator name="A" source="a.fmu" stepSize="0.02"/></Simulators>\n'
        "</OspSystemStructure>\n"
    )
    (tmp_path / "model.yaml").write_text(
        "sla: e\ntime_unit: ms\nstructure: OspSystemStructure.xml\ntune: {A: {min: 10, max: 20}}\n"
    )
    with pytest.raises(LoadError) as caught:
        load_sla(str(tmp_path / "model.yaml"))
    (d,) = caught.value.diagnostics
    assert d.code == "E219" and "`ecco` algorithm adapts one common step" in d.message
