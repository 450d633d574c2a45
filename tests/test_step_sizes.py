"""Step sizes: every source the tools write, their precedence, and libcosim's rounding.

SSP itself has no step size; each one here is a tool's annotation, written the
way the public files write it (OMSimulator 2.x and 3.x, libcosim's OSP
annotation, the 2018 drafts), in files of our own. The expected periods are
worked out by hand from the tools' sources as the FMI page quotes them.
"""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path as FsPath

import pytest

from sla_sea.cli import main
from sla_sea.diagnostics import LoadError
from sla_sea.importers import Timing
from sla_sea.loader import load_sla
from sla_sea.source import Span
from tests.xmlconfigs import (
    codes,
    component,
    connection,
    connector,
    fmu,
    oms_annotation,
    osp,
    read,
    simulator,
    ssd,
    system,
)

IN, OUT = connector("u", "input"), connector("y", "output")
FIXED_5MS = '<oms:FixedStepMaster description="oms-ma" stepSize="0.005" relativeTolerance="1e-4"/>'
CVODE = (
    '<oms:VariableStepSolver description="cvode" relativeTolerance="1e-4"'
    ' minimumStepSize="1e-6" maximumStepSize="0.001" initialStepSize="1e-5"/>'
)


def periods(structure: object) -> dict[str, Fraction | None]:
    return {
        c.name: (c.period.seconds if c.period else None)
        for c in structure.components  # type: ignore[attr-defined]
    }


def _ab(annotation: str = "", **kw: object) -> str:
    root = system(
        "root",
        component("A", OUT) + component("B", IN),
        connection("A", "y", "B", "u"),
        annotation=annotation,
    )
    return ssd(root, **kw)  # type: ignore[arg-type]


class TestOMSimulator:
    @pytest.mark.parametrize("wrapper", [True, False], ids=["oms-Annotations", "older-form"])
    def test_root_fixed_step_master(self, tmp_path: FsPath, wrapper: bool) -> None:
        """`oms:FixedStepMaster stepSize="0.005"` on the root: every component steps every
        5 ms; the older form without the `oms:Annotations` wrapper reads the same."""
        s = read(tmp_path, _ab(oms_annotation(FIXED_5MS, wrapper=wrapper), base=None))
        assert periods(s) == {"A": Fraction(1, 200), "B": Fraction(1, 200)}
        assert s.base_step is None  # only `osp:FixedStepAlgorithm` names libcosim the master
        assert codes(s) == []

    def test_nested_variable_step_solver_exchanges_at_the_root_step(self, tmp_path: FsPath) -> None:
        """A nested SC system (cvode, max 1 ms) under the 5 ms root master: its component
        exchanges with the rest every 5 ms (OMSimulator's `SystemWC` steps the nested
        system `stepUntil(tNext)` at the root's steps); one W420 names that assumption."""
        sc = system(
            "SC", component("B", IN), connection(None, "u", "B", "u"),
            connector("u", "input"), annotation=oms_annotation(CVODE),
        )  # fmt: skip
        root = system(
            "root", component("A", OUT) + sc, connection("A", "y", "SC", "u"),
            annotation=oms_annotation(FIXED_5MS),
        )  # fmt: skip
        s = read(tmp_path, ssd(root, base=None))
        assert periods(s) == {"A": Fraction(1, 200), "SC.B": Fraction(1, 200)}
        (w,) = s.warnings
        assert w.code == "W420"
        assert "system `SC` is integrated by a variable-step solver" in w.message
        assert "0.005 s" in w.message and "cvode" in w.message

    def test_variable_step_master_is_read_as_its_largest_step(self, tmp_path: FsPath) -> None:
        master = (
            '<oms:VariableStepMaster description="oms-mav" minimumStepSize="1e-4"'
            ' maximumStepSize="0.02" initialStepSize="1e-3"/>'
        )
        s = read(tmp_path, _ab(oms_annotation(master), base=None))
        assert periods(s) == {"A": Fraction(1, 50), "B": Fraction(1, 50)}
        (w,) = s.warnings
        assert w.code == "W420" and "`maximumStepSize`" in w.message

    @pytest.mark.parametrize(("solver", "warned"), [("euler", False), ("cvode", True)])
    def test_root_solver(self, tmp_path: FsPath, solver: str, warned: bool) -> None:
        """A root SC system: `euler` steps exactly at `maximumStepSize`; cvode adapts (W420)."""
        text = CVODE.replace('"cvode"', f'"{solver}"')
        s = read(tmp_path, _ab(oms_annotation(text), base=None))
        assert periods(s) == {"A": Fraction(1, 1000), "B": Fraction(1, 1000)}
        assert codes(s) == (["W420"] if warned else [])

    def test_named_solvers_of_omsimulator_3(self, tmp_path: FsPath) -> None:
        """3.x: the root names `s1` (oms_ma, 10 ms); `A` refers to it, `B` refers to none."""
        root_info = (
            '<ssd:Annotations><ssc:Annotation type="org.openmodelica"><oms:Annotations>'
            '<oms:SimulationInformation name="s1" method="oms_ma" fixedStepSize="0.01"/>'
            "</oms:Annotations></ssc:Annotation></ssd:Annotations>"
        )
        ref = (
            '<ssd:Annotations><ssc:Annotation type="org.openmodelica"><oms:Annotations>'
            '<oms:SimulationInformation name="s1"/></oms:Annotations></ssc:Annotation>'
            "</ssd:Annotations>"
        )
        root = system(
            "root", component("A", OUT, extra=ref) + component("B", IN),
            connection("A", "y", "B", "u"), annotation=root_info,
        )  # fmt: skip
        s = read(tmp_path, ssd(root, base=None))
        assert periods(s) == {"A": Fraction(1, 100), "B": None}
        (tmp_path / "model.yaml").write_text("sla: x\nstructure: SystemStructure.ssd\n")
        with pytest.raises(LoadError) as exc:  # nothing gives `B` a step
            load_sla(tmp_path / "model.yaml")
        assert [d.code for d in exc.value.diagnostics] == ["E125"]


class TestDrafts:
    def test_osp_draft_simulation_information(self, tmp_path: FsPath) -> None:
        """The OSP 2018 draft (no namespace declared at all, `type="org.open-simulation-
        platform"`): `FixedStepMaster stepSize="0.1"` gives every component 100 ms."""
        text = (
            '<ssd:SystemStructureDescription name="x" version="Draft20181214">\n'
            '<ssd:System name="config"><ssd:Annotations>'
            '<ssc:Annotation type="org.open-simulation-platform"><osp:SimulationInformation>'
            '<osp:FixedStepMaster description="FixedStepAlgorithm" stepSize="0.1"/>'
            "</osp:SimulationInformation></ssc:Annotation></ssd:Annotations><ssd:Elements>\n"
            '<ssd:Component name="A" source="A.fmu"/>\n</ssd:Elements></ssd:System>\n'
            "</ssd:SystemStructureDescription>\n"
        )
        s = read(tmp_path, text)
        assert periods(s) == {"A": Fraction(1, 10)}
        assert codes(s) == ["W402"]  # read without namespaces (undeclared prefix)

    def test_ssp_draft_simulation_information_child(self, tmp_path: FsPath) -> None:
        """The SSP draft `Draft20180219`: `ssd:SimulationInformation` as a child of the system."""
        info = (
            '<ssd:SimulationInformation><FixedStepMaster description="oms-ma"'
            ' stepSize="0.002"/></ssd:SimulationInformation>'
        )
        s = read(tmp_path, _ab(info, base=None))
        assert periods(s) == {"A": Fraction(1, 500), "B": Fraction(1, 500)}


class TestLibcosim:
    def _hint(self, value: str) -> str:
        return (
            '<ssd:Annotations><ssc:Annotation type="com.opensimulationplatform">'
            f'<osp:StepSizeHint value="{value}"/></ssc:Annotation></ssd:Annotations>'
        )

    @pytest.mark.parametrize(
        ("hint", "period"),
        [("0.025", 20), ("0.004", 10), ("0.03", 30), ("0", 10)],
    )
    def test_step_size_hint_as_written_then_as_libcosim_runs_it(
        self, tmp_path: FsPath, hint: str, period: int
    ) -> None:
        """The reader keeps the hint as written, with its span (a zero hint is no step of
        its own: the base step). Under libcosim, the file's master (it has
        `osp:FixedStepAlgorithm`, 10 ms), a 25 ms hint steps every floor(2.5) = 2 base
        steps, 4 ms every max(1, 0) = 1, 30 ms exactly."""
        root = system(
            "root", component("A", OUT, extra=self._hint(hint)) + component("B", IN),
            connection("A", "y", "B", "u"),
        )  # fmt: skip
        s = read(tmp_path, ssd(root))
        a = s.component("A")
        assert a is not None and a.period is not None
        assert a.period.seconds == (Fraction(hint) or Fraction(1, 100))
        assert a.period.span.line == (4 if Fraction(hint) else s.base_step.span.line)  # type: ignore[union-attr]
        (tmp_path / "model.yaml").write_text("sla: x\nstructure: SystemStructure.ssd\n")
        sla = load_sla(tmp_path / "model.yaml")
        assert [m.period for m in sla.models] == [period, 10]

    def test_osp_step_size_zero_is_every_base_step(self, tmp_path: FsPath) -> None:
        """`stepSize="0.0"` (the OSP validator's valid files): libcosim reads it as
        `duration::zero()`, like an absent one: every base step; a located N501 says so."""
        s = read(tmp_path, osp(simulator("A", "0.0")), "OspSystemStructure.xml")
        (a,) = s.components
        assert a.period is not None and a.period.seconds == Fraction(1, 100)
        assert s.base_step is not None and a.period.span == s.base_step.span
        (n,) = s.warnings
        assert n.code == "N501" and n.span is not None and n.span.line == 5  # the Simulator
        (tmp_path / "model.yaml").write_text("sla: x\nstructure: OspSystemStructure.xml\n")
        assert [m.period for m in load_sla(tmp_path / "model.yaml").models] == [10]

    def test_osp_without_base_step_is_libcosims_default(self, tmp_path: FsPath) -> None:
        """No `BaseStepSize`: the reader gives none; libcosim's profile runs its 0.1 s
        (`osp_config_parser.cpp`): `B`'s 0.25 s is floor(2.5) = 2 base steps, 0.2 s."""
        text = osp(simulator("A") + simulator("B", "0.25"), base=None)
        s = read(tmp_path, text, "OspSystemStructure.xml")
        assert s.base_step is None and periods(s) == {"A": None, "B": Fraction(1, 4)}
        (tmp_path / "model.yaml").write_text("sla: x\nstructure: OspSystemStructure.xml\n")
        sla = load_sla(tmp_path / "model.yaml")
        assert sla.time_unit == "ms" and [m.period for m in sla.models] == [100, 200]

    def test_ecco_is_read_as_its_initial_step(self, tmp_path: FsPath) -> None:
        ecco = (
            "<Algorithm>ecco</Algorithm>\n<EccoConfiguration><StepSize>0.001</StepSize>"
            "<MinimumStepSize>1e-5</MinimumStepSize><MaximumStepSize>0.01</MaximumStepSize>"
            "</EccoConfiguration>\n"
        )
        s = read(
            tmp_path, osp(simulator("A", "0.05") + simulator("B"), base="0.0001", extra=ecco),
            "OspSystemStructure.xml",
        )  # fmt: skip
        assert periods(s) == {"A": Fraction(1, 1000), "B": Fraction(1, 1000)}
        (w,) = s.warnings
        assert w.code == "W420" and "between 0.00001 s and 0.01 s" in w.message

    def test_fixed_step_algorithm_step_size_attribute_is_warned(self, tmp_path: FsPath) -> None:
        """libcosim reads only `baseStepSize` (and refuses a file without it)."""
        text = _ab().replace('baseStepSize="0.01"', 'stepSize="0.01"')
        s = read(tmp_path, text)
        assert periods(s) == {"A": Fraction(1, 100), "B": Fraction(1, 100)}
        assert codes(s) == ["W402"]


class TestPrecedence:
    def test_libcosim_before_omsimulator_with_a_warning(self, tmp_path: FsPath) -> None:
        s = read(tmp_path, _ab(oms_annotation(FIXED_5MS)))
        assert periods(s) == {"A": Fraction(1, 100), "B": Fraction(1, 100)}
        assert codes(s) == ["W422"]

    def test_an_unused_fmu_step_does_not_abort(self, tmp_path: FsPath) -> None:
        """The FMUs suggest 0.0333... s (no whole number of ns); the root master gives 1 ms,
        so the FMU's step is unused and the import succeeds, in both routes."""
        for name in ("A", "B"):
            (tmp_path / f"{name}.fmu").write_bytes(
                fmu({"y": "output", "u": "input"}, step="0.033333333333333333")
            )
        master = FIXED_5MS.replace("0.005", "0.001")
        s = read(tmp_path, _ab(oms_annotation(master), base=None))
        assert periods(s) == {"A": Fraction(1, 1000), "B": Fraction(1, 1000)}
        (tmp_path / "model.yaml").write_text("sla: x\nstructure: SystemStructure.ssd\n")
        sla = load_sla(tmp_path / "model.yaml")
        assert sla.time_unit == "ms" and [m.period for m in sla.models] == [1, 1]

    def test_the_model_files_period_replaces_an_unrepresentable_fmu_step(
        self, tmp_path: FsPath
    ) -> None:
        (tmp_path / "A.fmu").write_bytes(fmu({"y": "output"}, step="0.033333333333333333"))
        root = system("root", component("A"))
        (tmp_path / "SystemStructure.ssd").write_text(ssd(root, base=None))
        (tmp_path / "model.yaml").write_text(
            "sla: x\ntime_unit: ms\nstructure: SystemStructure.ssd\nperiods: {A: 40}\n"
        )
        assert [m.period for m in load_sla(tmp_path / "model.yaml").models] == [40]

    def test_the_fmu_step_is_the_last_resort_with_a_note(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        (tmp_path / "A.fmu").write_bytes(fmu({"y": "output"}, step="0.02"))
        (tmp_path / "SystemStructure.ssd").write_text(
            ssd(system("root", component("A")), base=None)
        )
        code = main(
            ["import", str(tmp_path / "SystemStructure.ssd"), "-o", str(tmp_path / "m.yaml")]
        )
        assert code == 0
        assert "note[N501]: 1 component(s) (`A` first) have no step size" in capsys.readouterr().err
        assert "period: 20" in (tmp_path / "m.yaml").read_text()

    def test_step_size_option_fills_a_file_without_steps(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """No step anywhere: refused, with the help naming `--step-size`; with
        `--step-size 10ms`, every component steps every 10 ms and a note says so."""
        (tmp_path / "SystemStructure.ssd").write_text(_ab(base=None))
        out = tmp_path / "m.yaml"
        assert main(["import", str(tmp_path / "SystemStructure.ssd"), "-o", str(out)]) == 2
        assert "`sla import --step-size 10ms`" in capsys.readouterr().err
        argv = ["import", str(tmp_path / "SystemStructure.ssd"), "-o", str(out)]
        assert main([*argv, "--step-size", "10ms"]) == 0
        assert "note[N501]: 2 component(s)" in capsys.readouterr().err
        text = out.read_text()
        assert "time_unit: ms" in text and text.count("period: 10") == 2

    def test_a_hint_without_a_master_is_the_period(self, tmp_path: FsPath) -> None:
        """No `osp:FixedStepAlgorithm`: no master rounds the 25 ms hint; `--step-size`
        gives `B`, which has none."""
        hint = TestLibcosim()._hint("0.025")
        root = system("root", component("A", extra=hint) + component("B"))
        step = Timing(Fraction(1, 100), Span.point("<command line>"), "`--step-size`")
        s = read(tmp_path, ssd(root, base=None), step_size=step)
        assert s.base_step is None
        assert periods(s) == {"A": Fraction(1, 40), "B": Fraction(1, 100)}

    def test_step_size_option_unused_for_osp(self, tmp_path: FsPath) -> None:
        step = Timing(Fraction(1, 100), Span.point("<command line>"), "`--step-size`")
        s = read(tmp_path, osp(simulator("A", "0.02")), "OspSystemStructure.xml", step_size=step)
        assert periods(s) == {"A": Fraction(1, 50)}
        assert codes(s) == ["N501"] and "is not used" in s.warnings[0].message


@pytest.mark.parametrize(
    "text",
    [
        osp(simulator("A"), base="1e-10"),
        osp(simulator("A", "1e-10")),
        ssd(system("root", component("A")), base="5e-10"),
        _ab(oms_annotation(FIXED_5MS.replace("0.005", "1e-12")), base=None),
    ],
    ids=["BaseStepSize", "stepSize", "baseStepSize", "FixedStepMaster"],
)
def test_a_step_below_a_nanosecond_is_one_rule_for_both_routes(tmp_path: FsPath, text: str) -> None:
    """Refused as the file is read (E126), so `sla import` and `structure:` say the same."""
    name = "OspSystemStructure.xml" if "OspSystemStructure" in text else "SystemStructure.ssd"
    (tmp_path / name).write_text(text)
    (tmp_path / "model.yaml").write_text(f"sla: x\nstructure: {name}\n")
    with pytest.raises(LoadError) as exc:
        load_sla(tmp_path / "model.yaml")
    assert [d.code for d in exc.value.diagnostics if d.severity.value == "error"] == ["E126"]
    assert main(["import", str(tmp_path / name), "-o", str(tmp_path / "m.yaml")]) == 2
    assert not (tmp_path / "m.yaml").exists()
