"""Hostile numbers and sizes in configuration files: exit 2, located, in bounded resources.

Each case was a hang, an internal error or a silent overwrite before: exact
arithmetic on ``1e-99999999`` took minutes, a 100,000-digit step size tripped
Python's integer-conversion guard (exit 3), a file of a million ``<Simulator>``
elements took a minute and 1.6 GB. Both routes are tried: ``sla import`` and a
model file's ``structure:``. No timing is asserted (``benchmarks/bench_hostile.py``
measures); generous timeouts only guard against a hang, and the child processes run
under a 1 GiB address-space limit.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
from fractions import Fraction
from pathlib import Path as FsPath

import pytest

from sla_sea.cli import main
from sla_sea.diagnostics import LoadError
from sla_sea.importers.units import MAX_DIGITS, parse_time
from sla_sea.loader import LoadLimits, load_sla
from tests.fuzz.harness import assert_located, deadline
from tests.xmlconfigs import OSP_NS, component, connector, fmu, osp, simulator, ssd, system

HUGE_DIGITS = "0." + "1" * 100_000
#: Hang guard for a child process (each case takes about a second).
CHILD_TIMEOUT = 300


@pytest.mark.parametrize(
    "text",
    ["1e-99999999", "1e999999999", HUGE_DIGITS, "9" * 5000, "1e+0000000000000000000000099",
     "-" + HUGE_DIGITS, "1" * (MAX_DIGITS + 1), "1e65", "1e19"],
)  # fmt: skip
def test_times_are_refused_on_their_text(text: str) -> None:
    """Digits and exponents are checked on the text, before any arithmetic."""
    with deadline(5):
        reason = parse_time(text)
    assert isinstance(reason, str) and reason


def test_times_a_tool_writes_are_exact() -> None:
    assert parse_time("0.001000") == Fraction(1, 1000)
    assert parse_time("2.03E-4") == Fraction(203, 10**6)
    assert parse_time("1.051732E7") == 10_517_320
    assert parse_time("0.033333333333333333") == Fraction(33333333333333333, 10**18)
    assert parse_time("0." + "1" * (MAX_DIGITS - 1)) == Fraction(
        int("1" * (MAX_DIGITS - 1)), 10 ** (MAX_DIGITS - 1)
    )


def _both_routes(tmp_path: FsPath, name: str, text: str) -> list[str]:
    """The error codes of `structure:` and of `sla import` (which must exit 2)."""
    (tmp_path / name).write_text(text)
    (tmp_path / "model.yaml").write_text(f"sla: x\nstructure: {name}\n")
    with deadline(30), pytest.raises(LoadError) as exc:
        load_sla(tmp_path / "model.yaml")
    assert_located(exc.value.diagnostics)
    with deadline(30):
        assert main(["import", str(tmp_path / name), "-o", str(tmp_path / "m.yaml")]) == 2
    assert not (tmp_path / "m.yaml").exists()
    return [d.code for d in exc.value.diagnostics if d.severity.value == "error"]


@pytest.mark.parametrize(
    ("name", "text"),
    [
        ("OspSystemStructure.xml", osp(simulator("A"), base="1e-99999999")),
        ("OspSystemStructure.xml", osp(simulator("A", "1e999999999"))),
        ("OspSystemStructure.xml", osp(simulator("A", HUGE_DIGITS))),
        ("SystemStructure.ssd", ssd(system("r", component("A")), base="1e-99999999")),
        (
            "SystemStructure.ssd",
            ssd(system("r", component("A", extra=(
                '<ssd:Annotations><ssc:Annotation type="com.opensimulationplatform">'
                f'<osp:StepSizeHint value="{HUGE_DIGITS}"/></ssc:Annotation></ssd:Annotations>'
            )))),
        ),
        (
            "SystemStructure.ssd",
            ssd(system("r", component("A"), annotation=(
                '<ssd:Annotations><ssc:Annotation type="org.openmodelica"><oms:Annotations>'
                '<oms:SimulationInformation><oms:FixedStepMaster stepSize="1e999999999"/>'
                "</oms:SimulationInformation></oms:Annotations></ssc:Annotation></ssd:Annotations>"
            )), base=None),
        ),
    ],
    ids=["BaseStepSize", "stepSize-exponent", "stepSize-digits", "baseStepSize", "StepSizeHint",
         "FixedStepMaster"],
)  # fmt: skip
def test_hostile_step_sizes_exit_2_located(tmp_path: FsPath, name: str, text: str) -> None:
    assert _both_routes(tmp_path, name, text) == ["E124"]


def test_a_hostile_fmu_clock_is_refused_and_an_unused_step_ignored(tmp_path: FsPath) -> None:
    """An FMI 3 clock interval of 100,000 digits is E124; a hostile `DefaultExperiment
    stepSize` is only a W402 (no configuration master reads it) when the file gives the
    step itself."""
    clock = (
        '<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="x">'
        '<ModelVariables><Clock name="c" valueReference="1" causality="input"'
        f' intervalVariability="constant" intervalDecimal="{HUGE_DIGITS}"/></ModelVariables>'
        "</fmiModelDescription>"
    )
    import io
    import zipfile

    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        zf.writestr("modelDescription.xml", clock)
    (tmp_path / "A.fmu").write_bytes(buf.getvalue())
    assert _both_routes(tmp_path, "OspSystemStructure.xml", osp(simulator("A"))) == ["E124"]
    (tmp_path / "A.fmu").write_bytes(fmu({"y": "output"}, step="1e-99999999"))
    (tmp_path / "model.yaml").write_text("sla: x\nstructure: OspSystemStructure.xml\n")
    with deadline(30):
        sla = load_sla(tmp_path / "model.yaml")
    assert [m.period for m in sla.models] == [10]
    assert [d.code for d in sla.warnings] == ["W402"]


def _limited() -> None:
    """In the child: at most 1 GiB of address space."""
    resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))


def _run(argv: list[str], cwd: FsPath) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(FsPath(__file__).resolve().parents[1] / "src")}
    return subprocess.run(
        [sys.executable, "-m", "sla_sea", *argv],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=CHILD_TIMEOUT,
        preexec_fn=_limited,
        env=env,
        check=False,
    )


def test_a_huge_element_count_is_refused_in_bounded_memory(tmp_path: FsPath) -> None:
    """250,000 `<Simulator>` elements (11 MB, well under the byte limit): E108 at the
    200,001st element, located, with the hint to raise the limit; in a child limited to
    1 GiB, by both routes. The million-element file is measured by the benchmark."""
    big = tmp_path / "OspSystemStructure.xml"
    with big.open("w") as out:
        out.write(f"<OspSystemStructure {OSP_NS}>\n<BaseStepSize>0.01</BaseStepSize>\n")
        out.write("<Simulators>\n")
        out.writelines(f'<Simulator name="s{i}"/>\n' for i in range(250_000))
        out.write("</Simulators>\n</OspSystemStructure>\n")
    (tmp_path / "model.yaml").write_text("sla: x\nstructure: OspSystemStructure.xml\n")
    (tmp_path / "mapping.yaml").write_text("sea: s\nprocessors: {lp1: [s0]}\n")
    for argv in (
        ["import", str(big), "-o", str(tmp_path / "m.yaml")],
        ["check", str(tmp_path / "model.yaml"), str(tmp_path / "mapping.yaml")],
    ):
        done = _run(argv, tmp_path)
        output = done.stdout + done.stderr
        assert done.returncode == 2, output[-2000:]
        assert "error[E108]: the document has more than 200000 elements" in output
        assert f"{big}:200001:" in output  # the root, BaseStepSize, Simulators, 199,998 more
        assert "`--max-elements N`" in output


def test_the_element_limit_is_an_option(tmp_path: FsPath) -> None:
    text = osp("".join(simulator(f"s{i}", "0.01") for i in range(50)))
    (tmp_path / "OspSystemStructure.xml").write_text(text)
    (tmp_path / "model.yaml").write_text("sla: x\nstructure: OspSystemStructure.xml\n")
    with pytest.raises(LoadError) as exc:
        load_sla(tmp_path / "model.yaml", limits=LoadLimits(max_elements=20))
    assert [d.code for d in exc.value.diagnostics] == ["E108"]
    out = tmp_path / "m.yaml"
    assert main(["import", str(tmp_path / "OspSystemStructure.xml"), "-o", str(out)]) == 0
    argv = ["import", str(tmp_path / "OspSystemStructure.xml"), "-o", str(out)]
    assert main([*argv, "--max-elements", "20"]) == 2


def test_a_100000_digit_step_is_exit_2_not_an_internal_error(tmp_path: FsPath) -> None:
    """Through the real command line (it was exit 3: "Exceeds the limit (4300 digits)")."""
    (tmp_path / "OspSystemStructure.xml").write_text(osp(simulator("A", HUGE_DIGITS)))
    done = _run(["import", "OspSystemStructure.xml", "-o", "m.yaml"], tmp_path)
    assert done.returncode == 2, done.stderr[-2000:]
    assert "OspSystemStructure.xml:5:1: error" not in done.stderr  # the rustc form, below
    assert "--> OspSystemStructure.xml:5:1" in done.stderr
    assert "it has 100001 digits" in done.stderr
    assert max(len(line) for line in done.stderr.splitlines()) < 400  # the snippet is cut


class TestOutputs:
    def _config(self, tmp_path: FsPath) -> FsPath:
        root = system(
            "r", component("A", connector("y", "output")) + component("B", connector("u", "input")),
            '<ssd:Connection startElement="A" startConnector="y" endElement="B"'
            ' endConnector="u"/>\n',
        )  # fmt: skip
        path = tmp_path / "SystemStructure.ssd"
        path.write_text(ssd(root))
        return path

    def test_model_and_mapping_to_one_file_is_refused(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        config, out = self._config(tmp_path), tmp_path / "same.yaml"
        code = main(["import", str(config), "-o", str(out), "--mapping-out", str(out)])
        assert code == 2 and not out.exists()
        assert "name the same file" in capsys.readouterr().err
        alias = tmp_path / "sub"
        alias.mkdir()
        link = alias / "link.yaml"
        link.symlink_to(out)
        code = main(["import", str(config), "-o", str(out), "--mapping-out", str(link)])
        assert code == 2 and not out.exists()

    @pytest.mark.parametrize("flag", ["-o", "--mapping-out"])
    def test_an_output_that_is_the_configuration_is_refused(
        self, tmp_path: FsPath, flag: str, capsys: pytest.CaptureFixture[str]
    ) -> None:
        config = self._config(tmp_path)
        before = config.read_text()
        argv = ["import", str(config), "-o", str(tmp_path / "m.yaml"), flag, str(config)]
        if flag == "-o":
            argv = ["import", str(config), "-o", str(config)]
        assert main(argv) == 2
        assert config.read_text() == before
        assert "which the import reads" in capsys.readouterr().err

    def test_an_output_that_is_an_fmu_read_is_refused(self, tmp_path: FsPath) -> None:
        config = self._config(tmp_path)
        (tmp_path / "A.fmu").write_bytes(fmu({"y": "output"}))
        before = (tmp_path / "A.fmu").read_bytes()
        assert main(["import", str(config), "-o", str(tmp_path / "A.fmu")]) == 2
        assert (tmp_path / "A.fmu").read_bytes() == before

    @pytest.mark.parametrize(
        "value",
        ["0", "-5ms", "1e-99999999", "ten", HUGE_DIGITS],
        ids=["zero", "negative", "exponent", "word", "digits"],
    )
    @pytest.mark.parametrize("option", ["--step-size", "--base-step"])
    def test_a_bad_step_size_option_is_a_usage_error(
        self, tmp_path: FsPath, value: str, option: str, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """Both options read a time as the files' times are read: bounded on the text (a
        100,000-digit `--base-step` was accepted, then could not be printed: exit 3)."""
        config = self._config(tmp_path)
        with deadline(10):
            argv = ["import", str(config), "-o", str(tmp_path / "m.yaml"), f"{option}={value}"]
            assert main([*argv, "--master", "fmpy"]) == 2
        assert f"argument {option}: expected a positive time" in capsys.readouterr().err
        assert not (tmp_path / "m.yaml").exists()
