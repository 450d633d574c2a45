"""The master profiles by hand: each rounding rule, each warning, both routes, the CLI.

Known answers come from the masters' sources and runs (``docs/fmi.md``, the
table of the masters): Ecos's ``ceil`` in doubles (70 ms on a 10 ms base is
80 ms), libcosim's nanosecond truncation (0.0157 s is 15.6 ms on a 0.1 ms
base) and its 0.1 s default base step, FMPy's one step and 0.0 start values.
The facts that need a master are confirmed by running it on stamp FMUs.
"""

from __future__ import annotations

import contextlib
import io
import json
from fractions import Fraction
from pathlib import Path

import pytest

from sla_sea.cli import main as cli_main
from sla_sea.cli.options import MASTER_CHOICES
from sla_sea.diagnostics import LoadError
from sla_sea.importers import read_structure
from sla_sea.loader import load_sla
from sla_sea.loading.reporter import Reporter
from sla_sea.masters import MASTERS, ecos, libcosim, plan
from sla_sea.masters.basestep import parse_base_step
from tests.master_cosim import HintSystem, ssd_xml
from tests.stamp_cosim import Connection

MS = Fraction(1, 1000)


def _ssd(tmp_path: Path, hints: dict[str, int | None], base: int | None = None) -> Path:
    """p -> every other component (p's stamp), the hints in ms."""
    names = list(hints)
    conns = tuple(Connection(names[0], "stamp", c, 0) for c in names[1:])
    path = tmp_path / "SystemStructure.ssd"
    path.write_text(ssd_xml(HintSystem(hints, conns, base=base)))
    return path


def _import(*args: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli_main(["import", *args])
    return code, out.getvalue(), err.getvalue()


class TestRoundingRules:
    @pytest.mark.parametrize(
        ("hint", "base", "steps"),
        [
            # (hint ms, base ms, base steps per step): Ecos runs, E4 of docs/fmi.md.
            (25, 10, 3),
            (15, 10, 2),
            (70, 10, 8),  # 0.07 / 0.01 = 7.000000000000001
            (140, 10, 15),
            (35, 10, 4),
            (21, 10, 3),
            (3, 10, 1),
            (None, 10, 1),
            (7, 1, 7),
            (70, 5, 15),  # 75 ms
            (50, 10, 5),
        ],
    )
    def test_ecos_ceiling_in_doubles(self, hint: int | None, base: int, steps: int) -> None:
        assert ecos.factor(None if hint is None else hint * MS, base * MS) == steps

    @pytest.mark.parametrize(
        ("step", "base", "period_ns"),
        [
            ("0.025", "0.01", 20_000_000),  # floor: 2 base steps
            ("0.0157", "0.0001", 15_600_000),  # 15,699,999 ns // 100,000 ns = 156
            ("1.001", "0.001", 1_000_000_000),
            ("2.01", "0.01", 2_000_000_000),
            ("0.07", "0.01", 70_000_000),
            ("0.005", "0.01", 10_000_000),  # shorter than the base step: one base step
        ],
    )
    def test_libcosim_truncates_to_nanoseconds(self, step: str, base: str, period_ns: int) -> None:
        s, b = Fraction(step), Fraction(base)
        assert libcosim.decimation(s, b) * libcosim.to_ns(b) == period_ns

    def test_base_step_spellings(self) -> None:
        assert parse_base_step("0.01") == Fraction(1, 100)
        assert parse_base_step("1e-2") == Fraction(1, 100)
        assert parse_base_step("10ms") == parse_base_step("10 ms") == Fraction(1, 100)
        assert parse_base_step("500us") == Fraction(1, 2000)
        for bad in ("0", "-1", "ten", "10 min", "1e999999", "nan", "1e-13"):
            assert parse_base_step(bad) is None, bad

    def test_the_cli_spells_the_masters(self) -> None:
        assert MASTER_CHOICES == MASTERS


class TestProfiles:
    def test_ecos_rounds_up_and_warns_where_floating_point_bites(self, tmp_path: Path) -> None:
        s = read_structure(_ssd(tmp_path, {"p": 50, "q": 70, "r": 25}))
        base = plan(s, "ecos", _base("10ms"), Reporter())
        assert base is not None
        assert [(st.name, st.period.seconds / MS, st.timestep / MS) for st in base.steps] == [
            ("p", 50, 10),
            ("q", 80, 10),
            ("r", 30, 10),
        ]
        messages = {d.message for d in base.warnings if d.code == "W406"}
        assert any("0.07 / 0.01 = 7.000000000000001" in m for m in messages)
        assert any("`r`" in m and "rounds it up to 3 base steps" in m for m in messages)
        assert base.exchange == "every-step" and not base.initial

    def test_ecos_needs_a_base_step(self, tmp_path: Path) -> None:
        report = Reporter()
        assert plan(read_structure(_ssd(tmp_path, {"p": 50})), "ecos", None, report) is None
        assert [d.code for d in report.diagnostics] == ["E128"]

    def test_fmpy_one_step_and_zero_start_values(self, tmp_path: Path) -> None:
        s = read_structure(_ssd(tmp_path, {"p": 50, "c": 20}))
        base = plan(s, "fmpy", _base("0.01"), Reporter())
        assert base is not None
        assert {st.period.seconds for st in base.steps} == {Fraction(1, 100)}
        assert base.initial == {("p", "stamp"): 0.0}
        assert sorted(d.code for d in base.warnings) == ["W406", "W406", "W409"]

    def test_libcosim_is_the_default_of_an_ssp_with_its_algorithm(self, tmp_path: Path) -> None:
        s = read_structure(_ssd(tmp_path, {"p": 25, "c": None}, base=10))
        base = plan(s, None, None, Reporter())
        assert base is not None and base.master == "libcosim"
        assert base.default_for == "SSP with `osp:FixedStepAlgorithm`"
        assert [st.period.seconds / MS for st in base.steps] == [20, 10]
        assert base.exchange == "common-steps"
        # Without the algorithm, the file names no master.
        assert plan(read_structure(_ssd(tmp_path, {"p": 25})), None, None, Reporter()) is None

    def test_libcosim_runs_an_osp_file_without_base_step_at_a_tenth_of_a_second(
        self, tmp_path: Path
    ) -> None:
        (tmp_path / "OspSystemStructure.xml").write_text(
            '<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure">'
            '<Simulators><Simulator name="a" source="a.fmu" stepSize="0.01"/></Simulators>'
            "</OspSystemStructure>"
        )
        base = plan(read_structure(tmp_path / "OspSystemStructure.xml"), None, None, Reporter())
        assert base is not None and base.steps[0].period.seconds == Fraction(1, 10)
        first, second = base.warnings  # no BaseStepSize: 0.1 s; 0.01 s is shorter
        assert "no `BaseStepSize`" in first.message and "shorter than" in second.message

    @pytest.mark.parametrize("master", ["ecos", "fmpy"])
    def test_ecos_and_fmpy_run_no_osp_file(self, tmp_path: Path, master: str) -> None:
        (tmp_path / "OspSystemStructure.xml").write_text(
            '<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure">'
            '<Simulators><Simulator name="a" source="a.fmu" stepSize="0.01"/></Simulators>'
            "</OspSystemStructure>"
        )
        report = Reporter()
        structure = read_structure(tmp_path / "OspSystemStructure.xml")
        assert plan(structure, master, _base("0.01"), report) is None
        assert [d.code for d in report.diagnostics] == ["E128"]


def _base(text: str) -> object:
    from sla_sea.masters.plan import BaseStep

    seconds = parse_base_step(text)
    assert seconds is not None
    return BaseStep(seconds, None, text)


class TestImport:
    def test_ecos_mapping_and_summary(self, tmp_path: Path) -> None:
        ssd = _ssd(tmp_path, {"p": 50, "c": 20})
        code, _, err = _import(
            str(ssd),
            "-o",
            str(tmp_path / "m.yaml"),
            "--mapping-out",
            str(tmp_path / "s.yaml"),
            "--master",
            "ecos",
            "--base-step",
            "0.01",
        )
        assert code == 0
        assert "(master: ecos, base step 0.01 s)" in err  # the summary is a person's: stderr
        assert "warning[W410]: `p.stamp -> c.in0` reads values from its consumer's future" in err
        mapping = (tmp_path / "s.yaml").read_text()
        assert "p: {order: [p], timestep: 10}" in mapping and "exchange" not in mapping
        sla = load_sla(str(tmp_path / "m.yaml"))
        assert [(m.name, m.period) for m in sla.models] == [("p", 50), ("c", 20)]

    def test_the_default_is_named(self, tmp_path: Path) -> None:
        ssd = _ssd(tmp_path, {"p": 50, "c": 20}, base=10)
        code, _, err = _import(str(ssd), "-o", str(tmp_path / "m.yaml"))
        assert code == 0
        assert "(master: libcosim (the default for SSP with `osp:FixedStepAlgorithm`)" in err
        code, _, err = _import(str(_ssd(tmp_path, {"p": 50})), "-o", str(tmp_path / "m.yaml"))
        assert "(no master: one processor per component at its period" in err

    def test_fmpy_writes_initial_zero(self, tmp_path: Path) -> None:
        ssd = _ssd(tmp_path, {"p": 50, "c": 20})
        code, _, err = _import(str(ssd), "-o", str(tmp_path / "m.yaml"), "--master", "fmpy")
        assert code == 0
        assert "its default, 0.01 s" in err  # no --base-step: FMPy's own default
        sla = load_sla(str(tmp_path / "m.yaml"))
        assert dict(sla.model("p").initial) == {"stamp": 0.0}

    def test_base_step_without_a_master_is_refused(self, tmp_path: Path) -> None:
        code, _, err = _import(
            str(_ssd(tmp_path, {"p": 50})), "-o", str(tmp_path / "m.yaml"), "--base-step", "0.01"
        )
        assert code == 2 and "error[E128]" in err

    def test_bad_base_step_is_a_usage_error(self, tmp_path: Path) -> None:
        code, _, err = _import(str(_ssd(tmp_path, {"p": 50})), "-o", "x", "--base-step", "ten")
        assert code == 2 and "--base-step: expected a positive time" in err


class TestCheck:
    MODEL = (
        "sla: s\ntime_unit: ms\nstructure: SystemStructure.ssd\n{keys}constraints:\n"
        "  - {{name: fresh, latency: p -> c, max: 60}}\n"
    )

    def _check(self, tmp_path: Path, keys: str, *args: str) -> tuple[int, dict[str, object]]:
        _ssd(tmp_path, {"p": 50, "c": 20}, base=10)
        (tmp_path / "model.yaml").write_text(self.MODEL.format(keys=keys))
        out = io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
            code = cli_main(["check", str(tmp_path / "model.yaml"), *args, "-f", "json"])
        return code, json.loads(out.getvalue()) if out.getvalue() else {}

    def test_each_master_its_verdict(self, tmp_path: Path) -> None:
        """p 50 ms -> c 20 ms on a 10 ms base: libcosim 50..130 ms, Ecos 10..50, FMPy 10."""
        assert self._check(tmp_path, "")[0] == 1  # libcosim, the default
        assert self._check(tmp_path, "", "--master", "ecos")[0] == 0
        assert self._check(tmp_path, "master: ecos\n")[0] == 0
        assert self._check(tmp_path, "master: ecos\n", "--master", "libcosim")[0] == 1
        assert self._check(tmp_path, "", "--master", "fmpy", "--base-step", "10ms")[0] == 0

    def test_value_age_in_the_json_report(self, tmp_path: Path) -> None:
        code, report = self._check(tmp_path, "master: ecos\nbase_step: 10ms\n")
        assert code == 0
        (flow,) = report["dataflows"]  # type: ignore[index]
        assert flow["value_age"] == {"min": -40, "max": 0}
        codes = [d["code"] for d in report["diagnostics"]]  # type: ignore[index]
        assert "W410" in codes

    def test_a_mapping_file_is_checked_at_the_masters_periods(self, tmp_path: Path) -> None:
        """With a mapping, the master gives the periods; the mapping the execution."""
        (tmp_path / "mapping.yaml").write_text("sea: one\nprocessors: {lp: [p, c]}\n")
        code, report = self._check(
            tmp_path, "", str(tmp_path / "mapping.yaml"), "--master", "fmpy", "--base-step", "0.01"
        )
        assert code == 0
        (flow,) = report["dataflows"]  # type: ignore[index]
        # One processor, p before c: c reads p's step of the same instant, the state
        # 10 ms later (Gauss-Seidel): W410 too.
        assert (flow["min"], flow["max"], flow["value_age"]) == (0, 0, {"min": -10, "max": -10})

    def test_no_mapping_and_no_master(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        (tmp_path / "SystemStructure.ssd").write_text(
            ssd_xml(HintSystem({"p": 50, "c": 20}, (Connection("p", "stamp", "c", 0),)))
        )
        (tmp_path / "model.yaml").write_text(self.MODEL.format(keys=""))
        assert cli_main(["check", str(tmp_path / "model.yaml")]) == 2
        assert "error[E128]: no mapping file is given" in capsys.readouterr().out

    def test_master_needs_a_structure(self, tmp_path: Path) -> None:
        (tmp_path / "model.yaml").write_text("sla: x\ntime_unit: ms\nmodels: {A: {period: 10}}\n")
        with pytest.raises(LoadError) as exc:
            from sla_sea.masters.plan import MasterChoice

            load_sla(tmp_path / "model.yaml", master=MasterChoice("ecos"))
        assert [d.code for d in exc.value.diagnostics] == ["E128"]
        (tmp_path / "model.yaml").write_text(
            "sla: x\ntime_unit: ms\nmaster: ecos\nmodels: {A: {period: 10}}\n"
        )
        with pytest.raises(LoadError) as exc:
            load_sla(tmp_path / "model.yaml")
        assert [d.code for d in exc.value.diagnostics] == ["E103"]

    def test_periods_that_contradict_the_master(self, tmp_path: Path) -> None:
        _ssd(tmp_path, {"p": 70, "c": 20})
        (tmp_path / "model.yaml").write_text(
            "sla: s\nstructure: SystemStructure.ssd\nmaster: ecos\nbase_step: 0.01\n"
            "models: {p: {period: 70}}\n"
        )
        with pytest.raises(LoadError) as exc:
            load_sla(tmp_path / "model.yaml")
        (d,) = exc.value.diagnostics
        assert d.code == "E127" and "as Ecos rounds it is 0.08 s" in d.message
