"""The R-ROSACE case study: the paper's verdicts, its figures, and the executor.

Expected verdicts come from the paper (Section VII-C, Figs. 12-16) and
``docs/semantics.md`` section 7; the scenario 1 figures are those measured with the
public C implementation of ROSACE (the R-ROSACE specification, "the spec", section 6).
"""

from __future__ import annotations

import csv
import importlib.util
import sys
from pathlib import Path as FsPath
from types import ModuleType

import pytest

from sla_sea import check, load_sea, load_sla
from sla_sea.analysis.coincidence import CoincidenceResult
from sla_sea.cli import check_main, main
from sla_sea.engines.implementation import build_implementations
from sla_sea.engines.inprocess import simulate
from sla_sea.engines.metrics import evaluate
from sla_sea.semantics.readrule import read_rule

ROOT = FsPath(__file__).resolve().parent.parent
EX = ROOT / "examples" / "rrosace"
MODEL = str(EX / "model.yaml")
MAPPINGS = EX / "mappings"


def mapping(name: str) -> str:
    return str(MAPPINGS / f"{name}.yaml")


def models_module() -> ModuleType:
    spec = importlib.util.spec_from_file_location("rrosace_models_under_test", EX / "models.py")
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def violated(name: str) -> set[str]:
    sla = load_sla(MODEL)
    report = check(sla, load_sea(mapping(name), sla))
    return {r.constraint.name for r in report.violated}


SENSORS = ("h", "vz", "va", "q", "az")


class TestSla:
    """The SLA file follows the spec's section 4 (summarised in docs/rrosace.md)."""

    def test_models_and_periods(self) -> None:
        """15 models with the spec's periods (h filter at 20 ms, other filters at 10 ms)."""
        sla = load_sla(MODEL)
        periods = {m.name: m.period for m in sla.models}
        assert periods == {
            "engine": 5,
            "elevator": 5,
            "flight_dynamics": 5,
            "h_filter": 20,
            "vz_filter": 10,
            "va_filter": 10,
            "q_filter": 10,
            "az_filter": 10,
            "flight_mode": 20,
            "fcu": 20,
            "fcc1_com": 20,
            "fcc1_mon": 20,
            "fcc2_com": 20,
            "fcc2_mon": 20,
            "cables": 5,
        }

    def test_dataflows(self) -> None:
        """59 dataflows: the spec's table plus the two assumed master-flag cross-wirings."""
        sla = load_sla(MODEL)
        labels = {d.label for d in sla.dataflows}
        assert len(sla.dataflows) == 59
        assert "fcc2_mon.master_in_law -> fcc1_mon.other_master_in_law" in labels
        assert "fcc1_mon.master_in_law -> fcc2_mon.other_master_in_law" in labels
        assert "fcc1_com.delta_e_c -> fcc1_mon.delta_e_c_monitored" in labels

    def test_initial_values_match_the_implementations(self) -> None:
        """The SLA's `initial:` entries are the models module's INITIAL_VALUES (spec 3.6)."""
        sla = load_sla(MODEL)
        expected = models_module().INITIAL_VALUES
        for m in sla.models:
            for port, value in expected[m.name].items():
                assert m.initial[port] == pytest.approx(value), (m.name, port)


class TestPaperVerdicts:
    """`sla-check` reproduces the paper's predictions for each mapping."""

    @pytest.mark.parametrize(
        ("name", "code"),
        [
            ("centralized", 0),
            ("fcc-in-order", 0),
            ("fcc-partial-order", 1),
            ("fcc-reverse-order", 1),
            ("distributed", 1),
        ],
    )
    def test_exit_code(self, name: str, code: int, capsys: pytest.CaptureFixture[str]) -> None:
        """Each mapping's exit code is the one stated in the case study."""
        assert check_main([MODEL, mapping(name), "--quiet"]) == code
        capsys.readouterr()

    def test_partial_order_breaks_only_the_late_mon(self) -> None:
        """MON1 runs before COM1: exactly MON1's five coincidence constraints fail."""
        assert violated("fcc-partial-order") == {f"fcc1-mon-{s}-coincident" for s in SENSORS}

    def test_reverse_order_breaks_both_mons(self) -> None:
        """MON before COM for both FCCs: both MONs' coincidence constraints fail."""
        expected = {f"fcc{n}-mon-{s}-coincident" for n in (1, 2) for s in SENSORS}
        assert violated("fcc-reverse-order") == expected

    def test_distributed_breaks_coincidence_but_not_latency(self) -> None:
        """One LP per model: the latency requirements hold, but each MON sees COM 20 ms late."""
        expected = {f"fcc{n}-mon-{s}-coincident" for n in (1, 2) for s in SENSORS}
        assert violated("distributed") == expected

    def test_reverse_order_origins(self) -> None:
        """At fcc1_mon@40 the direct Vz sample is vz_filter@30, COM's is vz_filter@10.

        fcc1_mon (lp2, ts 20) reads vz_filter (lp1, ts 5) with t + 5 <= 40: the
        10 ms filter's instance at 30. It reads fcc1_com, which runs after it, from
        the previous step (20); fcc1_com@20 read vz_filter@10. Spread 20 ms.
        """
        sla = load_sla(MODEL)
        report = check(sla, load_sea(mapping("fcc-reverse-order"), sla))
        (res,) = [r for r in report.constraints if r.constraint.name == "fcc1-mon-vz-coincident"]
        assert isinstance(res, CoincidenceResult)
        assert res.first is not None
        assert res.first.consumer.time == 40
        origins = sorted({t.origin.time for t in res.first.traces})
        assert origins == [10, 30]
        assert res.first.divergence is not None
        assert res.first.divergence.dataflow.producer == "fcc1_com"
        assert (res.violations, res.instances) == (1, 1)

    def test_latency_requirements_hold_everywhere(self) -> None:
        """Every latency constraint holds in all five mappings (the paper, VII-C)."""
        sla = load_sla(MODEL)
        for name in ("centralized", "distributed", "fcc-in-order", "fcc-partial-order"):
            report = check(sla, load_sea(mapping(name), sla))
            latency = [r for r in report.constraints if r.constraint.kind == "latency"]
            assert latency and all(r.ok for r in latency), name


class TestScenario1:
    """Scenario 1 (Vz 0 -> 2.5 m/s) on the centralized mapping, against the C implementation."""

    def test_figures(self) -> None:
        """P3 5.18 s, P2 3.82 %, P1 8.36 s, P4 -0.82 % on flight_dynamics.vz."""
        module = models_module()
        sla = load_sla(MODEL)
        sea = load_sea(mapping("centralized"), sla)
        impls = build_implementations(module, sla, scenario=1)
        run = simulate(sla, sea, impls, duration=100_000, record=["flight_dynamics.vz"])
        values = [float(v) for v in run.traces["flight_dynamics.vz"]]  # type: ignore[arg-type]
        m = evaluate(module.SCENARIOS[1], run.seconds(), values)
        assert m.rise_time is not None
        assert m.settling_time is not None
        assert f"{m.rise_time:.2f}" == "5.18"
        assert f"{m.overshoot:.2f}" == "3.82"
        assert f"{m.settling_time:.2f}" == "8.36"
        assert f"{m.steady_state_error:.2f}" == "-0.82"
        assert m.passed is True

    def test_simulate_command(self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]) -> None:
        """`sla simulate` prints P1-P4 with verdicts, exits 0, and writes the trace CSV."""
        trace = tmp_path / "vz.csv"
        code = main(
            [
                "simulate",
                MODEL,
                mapping("centralized"),
                "--models",
                str(EX / "models.py"),
                "--scenario",
                "1",
                "--duration",
                "20",
                "--trace",
                str(trace),
                "--record",
                "vz_filter.vz_f",
            ]
        )
        out = capsys.readouterr().out
        assert "P3 rise time" in out
        assert "5.18 s" in out
        with trace.open() as fh:
            rows = list(csv.reader(fh))
        assert rows[0] == ["t", "flight_dynamics.vz", "vz_filter.vz_f"]
        assert len(rows) == 1 + 20 * 200
        assert rows[2][0] == "0.005"
        # 20 s of a 100 s scenario: P3 (risen by 5.18 s) is measured and met; P1, P2 and P4
        # need the samples up to 100 s, so they are not measured and cannot fail the run.
        assert code == 0
        assert out.count("not measured: needs") == 3

    def test_a_short_run_measures_what_it_covers(self, capsys: pytest.CaptureFixture[str]) -> None:
        """`--duration 10`: P3 met; P1, P2 (0-100 s) and P4 (90-100 s) not measured; exit 0.

        Before, P4 was the mean of 0-10 s against the command (-49.86 %) and
        failed the run, P1 "met" although Vz may leave the band after 10 s.
        """
        argv = ["simulate", MODEL, mapping("centralized"), "--models", str(EX / "models.py")]
        code = main([*argv, "--scenario", "1", "--duration", "10"])
        out, err = capsys.readouterr()
        assert code == 0
        assert out.splitlines() == [
            "simulated 10 s of `r-rosace` on `centralized` (1 processor, engine inprocess)",
            "scenario 1 (vz-step, 100 s): COMMANDED mode, Vz_c = +2.5 m/s (a descent) from t = 0",
            "signal `flight_dynamics.vz`: 0.0 -> 2.5",
            "  P1 settling time (+-5 %)     n/a          not measured: needs 0-100 s "
            "(settling time (+-5 %) <= 10 s)",
            "  P2 overshoot                 n/a          not measured: needs 0-100 s "
            "(overshoot <= 10 %)",
            "  P3 rise time (10-90 %)       5.18 s       met (rise time (10-90 %) <= 6 s)",
            "  P4 steady-state error        n/a          not measured: needs 90-100 s "
            "(|steady-state error| <= 5 %)",
            "1 of 4 requirements measured, all met; the others need a run to 100 s",
        ]
        assert err == (
            "warning: the run (10 s) is shorter than scenario 1 (100 s): a requirement whose "
            "window it does not cover is not measured; leave `--duration` out to run the whole "
            "scenario\n"
        )

    def test_a_run_before_the_rise_measures_nothing(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """2 s: Vz has not reached 90 % yet, so not even P3 is measured; exit 0, said so."""
        argv = ["simulate", MODEL, mapping("centralized"), "--models", str(EX / "models.py")]
        assert main([*argv, "--duration", "2"]) == 0
        out = capsys.readouterr().out
        assert out.count("not measured: needs 0-100 s") == 3
        assert out.splitlines()[-1] == (
            "no requirement measured: the run is shorter than their windows"
        )

    def test_trace_defaults_to_every_output(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """Without --record, the trace holds every output of every model, in SLA order."""
        trace = tmp_path / "all.csv"
        main(
            [
                "simulate",
                MODEL,
                mapping("centralized"),
                "--models",
                str(EX / "models.py"),
                "--duration",
                "0.1",
                "--trace",
                str(trace),
            ]
        )
        capsys.readouterr()
        with trace.open() as fh:
            header = next(csv.reader(fh))
        sla = load_sla(MODEL)
        assert header == ["t"] + [f"{m.name}.{p.name}" for m in sla.models for p in m.outputs]


class TestExecutorMatchesPredictorOnRrosace:
    """Observed provenance equals the read rule's prediction for every paper mapping."""

    @pytest.mark.parametrize(
        "name",
        ["centralized", "distributed", "fcc-in-order", "fcc-partial-order", "fcc-reverse-order"],
    )
    def test_reads(self, name: str) -> None:
        """Every read of a 1 s run is the producer instance that the predictor names."""
        module = models_module()
        sla = load_sla(MODEL)
        sea = load_sea(mapping(name), sla)
        impls = build_implementations(module, sla, scenario=1)
        run = simulate(sla, sea, impls, duration=1000, provenance=True)
        assert run.reads is not None
        rules = {(d.consumer, d.input): read_rule(sla, sea, d) for d in sla.dataflows}
        assert len(run.reads) == 4950  # 1 s of every input of every instance
        for r in run.reads:
            assert r.source == rules[(r.consumer, r.input)].read(r.time), r
