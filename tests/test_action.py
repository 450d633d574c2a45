"""The composite GitHub Action (``action.yml``), run here step by step.

``tests/action_runner.py`` runs the action's own shell steps as a runner does
(expressions substituted, inputs through ``env``, ``GITHUB_OUTPUT`` and
``GITHUB_PATH``); the ``uses:`` steps (setup-python, upload-artifact) are not
run, but their inputs are asserted. The default run uses the ``sla-check`` of
this environment (``install: none``); among the ``deep`` cases (run by CI), one
installs the action's own copy into a fresh venv, as on GitHub.
"""

from __future__ import annotations

import os
import re
import shutil
import stat
import sys
from pathlib import Path

import pytest
import yaml

from sla_sea import __version__
from tests.action_runner import Context, Result, run_action

ROOT = Path(__file__).resolve().parent.parent
ACTION = yaml.safe_load((ROOT / "action.yml").read_text(encoding="utf-8"))
RR = "examples/rrosace"
FIG9 = "examples/fig9"


@pytest.fixture
def workspace(tmp_path: Path) -> Path:
    """A checkout with two of the repository's examples; reports are written here."""
    for name in ("rrosace", "fig9"):
        shutil.copytree(ROOT / "examples" / name, tmp_path / "ws" / "examples" / name)
    return tmp_path / "ws"


@pytest.fixture
def shim(tmp_path: Path) -> dict[str, str]:
    """An environment whose ``sla-check`` is this interpreter's sla_sea."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    exe = bin_dir / "sla-check"
    entry = "from sla_sea.cli import entry_check; entry_check()"
    exe.write_text(f'#!/bin/sh\nexec "{sys.executable}" -c "{entry}" "$@"\n', "utf-8")
    exe.chmod(exe.stat().st_mode | stat.S_IXUSR)
    env = dict(os.environ)
    env["PATH"] = f"{bin_dir}{os.pathsep}{env['PATH']}"
    env.pop("NO_COLOR", None)
    return env


def _run(workspace: Path, env: dict[str, str], **inputs: str) -> Result:
    return run_action(
        ROOT,
        {"install": "none", **inputs},
        workspace=workspace,
        temp=workspace.parent / "runner-temp",
        env=env,
    )


def _upload(result: Result) -> dict[str, str]:
    step = next(s for s in result.steps if s.uses == "actions/upload-artifact@v4")
    assert step.outcome == "success"
    return step.inputs


def test_violated_constraints_fail_the_job_and_the_report_is_uploaded(
    workspace: Path, shim: dict[str, str]
) -> None:
    """R-ROSACE's five mappings: exit 1, annotations in the log, the HTML page as the artifact."""
    result = _run(workspace, shim, model=f"{RR}/model.yaml", mappings=f"{RR}/mappings/*.yaml")
    assert result.code == 1
    assert result.outputs["exit-code"] == "1"
    assert result.step("Verdict").outcome == "failure"
    report = workspace / "sla-check.html"
    assert result.outputs["report"] == str(report)
    page = report.read_text(encoding="utf-8")
    assert page.startswith("<!DOCTYPE html>")
    assert all(m in page for m in ("centralized", "distributed", "fcc-reverse-order"))
    # The log carries the annotations of the github format (the default).
    assert re.search(r"^::error file=examples/rrosace/model\.yaml,line=\d+", result.log, re.M)
    assert _upload(result) == {
        "name": "sla-check-report",
        "path": str(report),
        "if-no-files-found": "warn",
    }
    assert result.summary.startswith("sla-check: exit 1, a constraint is violated")
    # No Python set up unless asked for: the step is skipped.
    assert result.step("Set up Python").outcome == "skipped"


def test_holding_constraints_pass(workspace: Path, shim: dict[str, str]) -> None:
    """Two mappings that keep every constraint, given on two lines: exit 0, report written."""
    mappings = f"{RR}/mappings/centralized.yaml\n{RR}/mappings/fcc-in-order.yaml\n"
    result = _run(
        workspace,
        shim,
        model=f"{RR}/model.yaml",
        mappings=mappings,
        format="text",
        report="out/report.html",
        **{"artifact-name": "gate", "python-version": "3.12"},
    )
    assert result.code == 0, result.log
    assert result.outputs["exit-code"] == "0"
    # The folder `out` is made for the report.
    assert (workspace / "out" / "report.html").is_file()
    assert "16 constraints hold" in result.log and "::error" not in result.log
    setup = next(s for s in result.steps if s.uses == "actions/setup-python@v5")
    assert setup.inputs == {"python-version": "3.12"}
    assert _upload(result)["name"] == "gate"


def test_a_report_that_cannot_be_written_fails_the_job(
    workspace: Path, shim: dict[str, str]
) -> None:
    """The gate passes, but the page cannot be written: exit 2, and the log says why."""
    (workspace / "taken").write_text("a file, not a folder", encoding="utf-8")
    result = _run(
        workspace,
        shim,
        model=f"{FIG9}/model.yaml",
        mappings=f"{FIG9}/partition-1.yaml",
        report="taken/report.html",
    )
    assert result.code == 2
    assert "taken/report.html" in result.step("Check the constraints").stderr
    assert result.step("Verdict").code == 2


@pytest.mark.deep
def test_extra_arguments_and_working_directory(workspace: Path, shim: dict[str, str]) -> None:
    """`args` reach both runs (a limit refuses the analyses: exit 2); names are from the folder."""
    result = _run(
        workspace,
        shim,
        model="model.yaml",
        mappings="mappings/distributed.yaml",
        args="--max-instances 1 --no-color",
        **{"working-directory": RR},
    )
    assert result.code == 2
    assert "E304" in result.log
    report = workspace / RR / "sla-check.html"
    assert result.outputs["report"] == str(report)
    assert "E304" in report.read_text(encoding="utf-8")


@pytest.mark.deep
def test_bad_input_is_exit_2(workspace: Path, shim: dict[str, str]) -> None:
    """A mapping that does not exist: exit 2, and the page still shows the input error."""
    result = _run(workspace, shim, model=f"{FIG9}/model.yaml", mappings=f"{FIG9}/nope.yaml")
    assert result.code == 2
    assert "nope.yaml" in (workspace / "sla-check.html").read_text(encoding="utf-8")
    assert result.summary.startswith("sla-check: exit 2, bad input")


def test_inputs_reach_scripts_only_through_env() -> None:
    """No `${{ }}` inside a `run:` script (script injection); every step's shell is bash."""
    runs = [s for s in ACTION["runs"]["steps"] if "run" in s]
    assert runs and all(s["shell"] == "bash" for s in runs)
    assert [s["name"] for s in runs if "${{" in s["run"]] == []
    assert ACTION["runs"]["using"] == "composite"
    assert {"model", "mappings", "format", "args", "python-version"} <= set(ACTION["inputs"])


def test_the_docs_use_only_declared_inputs() -> None:
    """Every `with:` key in docs/ci.md's uses of the action is an input of action.yml."""
    text = (ROOT / "docs" / "ci.md").read_text(encoding="utf-8")
    uses = []
    for block in re.findall(r"^```yaml\n(.*?)^```", text, re.M | re.S):
        for step in _steps(yaml.safe_load(block)):
            if str(step.get("uses", "")).split("@")[0].endswith("/sla_sea"):
                uses.append(step)
    assert uses, "docs/ci.md shows no use of the action"
    for step in uses:
        assert set(step.get("with", {})) <= set(ACTION["inputs"])
        assert {"model", "mappings"} <= set(step["with"])


def _steps(doc: object) -> list[dict[str, object]]:
    if isinstance(doc, list):
        return [s for item in doc for s in _steps(item)]
    if isinstance(doc, dict):
        found = [doc] if "uses" in doc else []
        return found + [s for v in doc.values() for s in _steps(v)]
    return []


def test_expressions_as_github_evaluates_them() -> None:
    """The runner's expressions: implicit success(), case-insensitive ==, null as ''."""
    ctx = Context({"inputs": {"a": "", "b": "X"}, "steps": {"s": {"outputs": {}}}})
    assert ctx.condition("inputs.a != ''") is False
    assert ctx.condition("inputs.b == 'x'") is True
    assert ctx.condition("always() && steps.s.outputs.r != ''") is False
    ctx.failed = True
    assert ctx.condition("inputs.b == 'x'") is False
    assert ctx.condition("${{ always() }}") is True
    assert ctx.substitute("[${{ inputs.b }}|${{ steps.s.outputs.r }}]") == "[X|]"
    with pytest.raises(ValueError, match="unsupported"):
        ctx.evaluate("format('{0}', inputs.a)")


@pytest.mark.deep
def test_the_action_installs_its_own_copy(tmp_path: Path, workspace: Path) -> None:
    """As on GitHub: a venv, pip install of the action's folder, then the gate (exit 1)."""
    action_dir = tmp_path / "action"
    keep = ("src", "examples", "pyproject.toml", "setup.py", "MANIFEST.in", "README.md")
    skip = shutil.ignore_patterns("*.egg-info", "__pycache__")
    action_dir.mkdir()
    for name in (*keep, "LICENSE", "action.yml"):
        source = ROOT / name
        if source.is_dir():
            shutil.copytree(source, action_dir / name, ignore=skip)
        else:
            shutil.copy(source, action_dir / name)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    result = run_action(
        action_dir,
        {"model": f"{RR}/model.yaml", "mappings": f"{RR}/mappings/*.yaml"},
        workspace=workspace,
        temp=tmp_path / "runner-temp",
        env=env,
    )
    install = result.step("Install sla_sea")
    assert install.outcome == "success", result.log
    venv_bin = tmp_path / "runner-temp" / "sla-sea-venv" / "bin"
    assert install.stdout.endswith(f"{venv_bin}/sla-check: sla_sea {__version__}\n")
    assert result.code == 1, result.log
    assert result.outputs["exit-code"] == "1"
    assert (workspace / "sla-check.html").is_file()
