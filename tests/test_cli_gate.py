"""``sla-check`` as a CI gate: exit codes, summaries, formats, colours, -o, --strict.

Runs ``sla_sea.cli.main`` in-process and asserts the exit code and stdout
together. Fig. 9 (``examples/fig9``) is the known answer: partition 1 keeps
both constraints (exit 0), partition 2 violates ``c-coincident`` (exit 1).
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path as FsPath

import pytest

import sla_sea.app
from sla_sea import cli
from sla_sea.cli import check as cli_check
from sla_sea.diagnostics import Diagnostic, Severity

ROOT = FsPath(__file__).resolve().parent.parent
MODEL = "examples/fig9/model.yaml"
P1 = "examples/fig9/partition-1.yaml"
P2 = "examples/fig9/partition-2.yaml"
SUMMARY1 = f"{P1}: ok: fig9 on fig9-partition-1: 2 constraints hold"
SUMMARY2 = f"{P2}: FAIL: fig9 on fig9-partition-2: 1 of 2 constraints violated"


@pytest.fixture(autouse=True)
def _repo(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    monkeypatch.delenv("GITHUB_ACTIONS", raising=False)
    monkeypatch.delenv("NO_COLOR", raising=False)


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = cli.check_main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


class TestExitCodes:
    def test_kept_mapping_passes(self, capsys: pytest.CaptureFixture[str]) -> None:
        """A mapping that keeps every constraint exits 0 with an ok summary first."""
        code, out, _ = run(capsys, MODEL, P1)
        assert (code, out.splitlines()[0]) == (
            0,
            "ok: fig9 on fig9-partition-1: 2 constraints hold",
        )

    def test_several_mappings_one_summary_each_worst_code(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """Two mappings give one summary line each, last, and the worst exit code (1)."""
        code, out, _ = run(capsys, MODEL, P1, P2)
        assert (code, out.splitlines()[-2:]) == (1, [SUMMARY1, SUMMARY2])

    def test_input_error_is_exit_2(
        self, capsys: pytest.CaptureFixture[str], tmp_path: FsPath
    ) -> None:
        """A mapping naming an unknown model makes the run exit 2, worse than a violation."""
        bad = tmp_path / "bad.yaml"
        bad.write_text("sea: bad\nprocessors:\n  lp1: [A, B, C, D]\n")
        code, out, _ = run(capsys, MODEL, P2, str(bad))
        assert (code, out.splitlines()[-1]) == (2, f"ERROR: {bad}: 1 input error")

    def test_a_broken_model_is_named_first(
        self, capsys: pytest.CaptureFixture[str], tmp_path: FsPath
    ) -> None:
        """The summary names the model file and says the mappings were not checked."""
        typo = tmp_path / "typo.yaml"
        typo.write_text((ROOT / MODEL).read_text().replace("  - A.t -> C.a", "  - Aa.t -> C.a"))
        code, out, _ = run(capsys, str(typo), P1)
        assert (code, out.splitlines()[-1]) == (
            2,
            f"ERROR: {typo}: 1 input error in the model file; {P1} not checked",
        )
        code, out, _ = run(capsys, str(typo), P1, P2, "-q")
        assert (code, out) == (
            2,
            f"ERROR: {typo}: 1 input error in the model file; 2 mappings not checked: {P1}, {P2}\n",
        )

    @pytest.mark.parametrize("fmt", ["html", "json", "junit", "sarif", "github", "text"])
    def test_output_file_and_input_errors(
        self, fmt: str, capsys: pytest.CaptureFixture[str], tmp_path: FsPath
    ) -> None:
        """`--format html -o r.html` (any format): the located errors on stderr too."""
        typo = tmp_path / "typo.yaml"
        typo.write_text((ROOT / MODEL).read_text().replace("  - A.t -> C.a", "  - Aa.t -> C.a"))
        code, out, err = run(capsys, str(typo), P1, "--format", fmt, "-o", str(tmp_path / "r"))
        assert (code, out) == (2, "")
        assert err.startswith("error[E201]: unknown model `Aa` in dataflow `Aa.t -> C.a`\n")
        assert f"  --> {typo}:14:5\n" in err
        assert "= help: did you mean `A`?" in err
        assert err.endswith(f"ERROR: {typo}: 1 input error in the model file; {P1} not checked\n")

    def test_strict_fails_on_warnings(
        self, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
    ) -> None:
        """A warning leaves the exit code at 0, and makes it 1 under --strict."""
        real = sla_sea.app.check
        warn = Diagnostic("W401", "path `A -> C` never reaches steady state", Severity.WARNING)

        def with_warning(sla, sea, *, options=None):  # type: ignore[no-untyped-def]
            rep = real(sla, sea, options=options)
            return dataclasses.replace(rep, diagnostics=(*rep.diagnostics, warn))

        monkeypatch.setattr(sla_sea.app, "check", with_warning)
        assert run(capsys, MODEL, P1, "-q")[:2] == (0, SUMMARY1 + "\n")
        assert run(capsys, MODEL, P1, "-q", "--strict")[:2] == (1, SUMMARY1 + "\n")


class TestOutput:
    def test_quiet_prints_only_summaries(self, capsys: pytest.CaptureFixture[str]) -> None:
        """--quiet drops the explanations and keeps one summary line per mapping."""
        assert run(capsys, MODEL, P1, P2, "--quiet")[:2] == (1, f"{SUMMARY1}\n{SUMMARY2}\n")

    def test_quiet_text_does_not_verify_moves_it_never_prints(
        self, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
    ) -> None:
        """`-q` text shows verdicts only: no violation is explained, no `help:` move is
        re-checked, and the summaries and exit code are those of the full run; `-q -o`
        and other formats still explain and verify (the report they write shows it)."""
        from sla_sea.analysis.hints import MoveVetter

        vetted: list[str] = []
        real = MoveVetter.vet

        def spy(self: MoveVetter, move: object, target: str) -> object:
            vetted.append(target)
            return real(self, move, target)  # type: ignore[arg-type]

        monkeypatch.setattr(MoveVetter, "vet", spy)
        rrosace = ("examples/rrosace/model.yaml", "examples/rrosace/mappings/distributed.yaml")
        quiet = run(capsys, *rrosace, "-q")[:2]
        assert vetted == []
        full = run(capsys, *rrosace)[:2]
        assert vetted, "the full report verifies the moves it proposes"
        headline = full[1].splitlines()[0]  # one mapping: its summary heads the report
        assert (full[0], quiet) == (1, (1, f"{rrosace[1]}: {headline}\n"))
        # The same verdicts with --strict (the explanations are errors, not warnings).
        assert run(capsys, *rrosace, "-q", "--strict")[:2] == quiet
        vetted.clear()
        run(capsys, *rrosace, "-q", "--format", "json")
        assert vetted

    def test_output_file_gets_report_terminal_gets_summary(
        self, capsys: pytest.CaptureFixture[str], tmp_path: FsPath
    ) -> None:
        """-o writes the JUnit report to the file and only the summaries to the terminal.

        They go to stderr: stdout carries nothing but a result.
        """
        target = tmp_path / "report.xml"
        code, out, err = run(capsys, MODEL, P1, P2, "--format", "junit", "-o", str(target))
        assert (code, out, err) == (1, "", f"{SUMMARY1}\n{SUMMARY2}\n")
        root = ET.fromstring(target.read_text())
        assert root.get("failures") == "1"

    def test_github_is_the_default_under_actions(
        self, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
    ) -> None:
        """With GITHUB_ACTIONS=true the default format is workflow commands."""
        monkeypatch.setenv("GITHUB_ACTIONS", "true")
        code, out, _ = run(capsys, MODEL, P2)
        assert (code, out.splitlines()[0].split("::")[1]) == (
            1,
            "error file=examples/fig9/model.yaml,line=19,col=11,endLine=19,endColumn=23,"
            "title=E303 coincidence-violated",
        )

    def test_sarif_to_stdout(self, capsys: pytest.CaptureFixture[str]) -> None:
        """--format sarif prints one SARIF log whose single result is the E303 violation."""
        code, out, _ = run(capsys, MODEL, P1, P2, "--format", "sarif")
        log = json.loads(out)
        assert (code, [r["ruleId"] for r in log["runs"][0]["results"]]) == (1, ["E303"])


class TestColor:
    class _Tty:
        def isatty(self) -> bool:
            return True

    def _args(self, *extra: str) -> object:
        import argparse

        return argparse.Namespace(no_color="--no-color" in extra)

    def test_color_only_on_a_terminal(self) -> None:
        """Colour is on for a terminal and off for a pipe."""
        assert cli_check._use_color(self._args(), self._Tty()) is True  # type: ignore[arg-type]
        assert cli_check._use_color(self._args(), object()) is False  # type: ignore[arg-type]

    def test_no_color_flag_and_env(self, monkeypatch: pytest.MonkeyPatch) -> None:
        """--no-color and a non-empty NO_COLOR both switch colour off on a terminal."""
        assert cli_check._use_color(self._args("--no-color"), self._Tty()) is False  # type: ignore[arg-type]
        monkeypatch.setenv("NO_COLOR", "1")
        assert cli_check._use_color(self._args(), self._Tty()) is False  # type: ignore[arg-type]

    def test_piped_output_has_no_escape_codes(self, capsys: pytest.CaptureFixture[str]) -> None:
        """Captured (non-terminal) output contains no ANSI escape sequence."""
        code, out, _ = run(capsys, MODEL, P2)
        assert (code, "\x1b[" in out) == (1, False)


class TestLightImports:
    def test_check_imports_neither_matplotlib_nor_cvxpy(self) -> None:
        """`python -X importtime -m sla_sea check` loads no matplotlib, cvxpy or mosaik module."""
        proc = subprocess.run(
            [
                sys.executable,
                "-X",
                "importtime",
                "-m",
                "sla_sea",
                "check",
                MODEL,
                P2,
                "--format",
                "sarif",
            ],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
        modules = {
            line.split("|")[-1].strip().split(".")[0]
            for line in proc.stderr.splitlines()
            if line.startswith("import time:") and "|" in line
        }
        assert proc.returncode == 1
        assert "sla_sea" in modules and "yaml" in modules
        assert modules & {"matplotlib", "cvxpy", "mosaik", "numpy", "pandas"} == set()
        names = _imported(proc.stderr)
        assert not {m for m in names if m.startswith(HTML_MODULES)}, "HTML modules loaded"

    def test_html_format_loads_its_modules_and_no_matplotlib(self, tmp_path: FsPath) -> None:
        """`--format html` draws its SVG in Python: no matplotlib, numpy or pandas."""
        out = tmp_path / "r.html"
        argv = ["-m", "sla_sea", "check", MODEL, P2, "--format", "html", "-o", str(out)]
        proc = subprocess.run(
            [sys.executable, "-X", "importtime", *argv],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
        names = _imported(proc.stderr)
        assert proc.returncode == 1 and out.read_text().startswith("<!DOCTYPE html>")
        # (`import_module` itself is not logged, what the renderer imports is.)
        assert {"sla_sea.render.html_sections", "sla_sea.render.svg_timeline"} <= names
        assert {m.split(".")[0] for m in names} & {"matplotlib", "numpy", "pandas"} == set()


HTML_MODULES = ("sla_sea.render.html", "sla_sea.render.svg_timeline")


def _imported(importtime: str) -> set[str]:
    """Full names of the modules a ``-X importtime`` log shows."""
    return {
        line.split("|")[-1].strip()
        for line in importtime.splitlines()
        if line.startswith("import time:") and "|" in line
    }
