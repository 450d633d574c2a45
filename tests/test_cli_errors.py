"""A crash is never exit 1: an internal error exits 3 with one paragraph; --debug adds the trace.

The failure is injected (a function of the command raises); exit 1 stays
reserved for "a constraint is violated".
"""

from __future__ import annotations

import subprocess
import sys
from importlib import import_module
from pathlib import Path as FsPath

import pytest

from sla_sea import __version__
from sla_sea.cli import COMMANDS, check_main, main

ROOT = FsPath(__file__).resolve().parent.parent
FIG9 = [str(ROOT / "examples/fig9/model.yaml"), str(ROOT / "examples/fig9/partition-2.yaml")]
RR = [
    str(ROOT / "examples/rrosace/model.yaml"),
    str(ROOT / "examples/rrosace/mappings/centralized.yaml"),
]
PARAGRAPH = (
    f"internal error in sla_sea {__version__}: RuntimeError: injected failure; "
    "rerun with --debug for the traceback\n"
)

#: Command -> arguments that reach its `run`.
ARGS = {
    "check": FIG9,
    "allocate": [FIG9[0], "--processors", "2"],
    "simulate": [*RR, "--models", str(ROOT / "examples/rrosace/models.py")],
    "plot": [*FIG9, "-o", "x.svg"],
    "import": [str(ROOT / "examples/rrosace-osp/OspSystemStructure.xml"), "-o", "x.yaml"],
    "example": ["rrosace", "x"],
}


def _boom(*_args: object, **_kwargs: object) -> int:
    msg = "injected\nfailure"
    raise RuntimeError(msg)


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_command_maps_a_crash_to_exit_3(
    name: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """One paragraph on stderr, exit 3, no traceback; with --debug the traceback first."""
    monkeypatch.setattr(import_module(COMMANDS[name]), "run", _boom)
    assert main([name, *ARGS[name]]) == 3
    out = capsys.readouterr()
    assert out.err == PARAGRAPH and "Traceback" not in out.out
    assert main([name, *ARGS[name], "--debug"]) == 3
    err = capsys.readouterr().err
    assert err.startswith("Traceback (most recent call last):\n")
    assert err.endswith(
        f"RuntimeError: injected\nfailure\ninternal error in sla_sea {__version__}: "
        "RuntimeError: injected failure\n"
    )


def test_a_crash_deep_in_the_checker(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A failure inside the analysis of `sla-check` (not in the CLI) is exit 3 too."""
    import sla_sea.app

    monkeypatch.setattr(sla_sea.app, "check", _boom)
    assert check_main(FIG9) == 3
    assert capsys.readouterr().err == PARAGRAPH


def test_the_process_exit_code_is_3() -> None:
    """The installed entry point: the process exits 3, without a traceback."""
    code = (
        "import sla_sea.app as c, sys\n"
        "def boom(*a, **k): raise KeyError('lp9')\n"
        "c.check = boom\n"
        f"sys.argv = ['sla-check', *{FIG9!r}]\n"
        "from sla_sea.cli import entry_check\nentry_check()\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=False
    )
    assert done.returncode == 3
    assert done.stderr == (
        f"internal error in sla_sea {__version__}: KeyError: 'lp9'; "
        "rerun with --debug for the traceback\n"
    )


FAILING_MODELS = '''
class _Step:
    def step(self, t, inputs):
        if t >= 20:
            raise ValueError("negative altitude")
        return {p.name: 0 for p in self.outputs}


def build(sla, *, scenario=None):
    impls = {}
    for m in sla.models:
        impl = _Step()
        impl.outputs = m.outputs
        impls[m.name] = impl
    return impls
'''


def test_a_failure_in_user_models_is_said_as_such(
    tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
) -> None:
    """A model's `step` raising is the models' failure (exit 2, named), not sla_sea's (exit 3).

    The line names the model, its processor, the instant and the place; the run
    gives no verdict (``tests/test_faults.py`` has the same on mosaik).
    """
    models = tmp_path / "broken_models.py"
    models.write_text(FAILING_MODELS, encoding="utf-8")
    argv = ["simulate", *FIG9, "--models", str(models), "--duration", "1"]
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err == (
        "error: model `A` on processor `lp1` raised ValueError: negative altitude at t = 0.02 s "
        f"(in `_Step.step`, {models}, line 5)\n"
        "the run stopped: no verdict, no trace written\n"
    )


def test_a_failure_in_the_models_build_is_said_as_such(
    tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
) -> None:
    """`build` raising is the models' failure too: exit 2, its place, no instant."""
    models = tmp_path / "broken_build.py"
    models.write_text("def build(sla, *, scenario=None):\n    return {}[sla.name]\n", "utf-8")
    argv = ["simulate", *FIG9, "--models", str(models), "--duration", "1"]
    assert main(argv) == 2
    assert capsys.readouterr().err == (
        "error: the models module raised KeyError: 'fig9' "
        f"(in `build`, {models}, line 2)\n"
        "the run stopped: no verdict, no trace written\n"
    )


@pytest.mark.parametrize("name", ["plot", "simulate", "allocate"])
def test_bad_input_is_reported_alike_by_every_command(
    name: str, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
) -> None:
    """A typo in the model: the loader's message with its snippet, on stderr, exit 2."""
    model = tmp_path / "model.yaml"
    text = FsPath(FIG9[0]).read_text(encoding="utf-8").replace("period: 10", "periode: 10", 1)
    model.write_text(text, encoding="utf-8")
    args = {
        "plot": [str(model), FIG9[1], "-o", str(tmp_path / "x.svg")],
        "simulate": [str(model), FIG9[1], "--models", ARGS["simulate"][-1]],
        "allocate": [str(model), "--processors", "2"],
    }[name]
    assert main([name, *args]) == 2
    out = capsys.readouterr()
    assert out.out == ""
    assert "error[E103]: unknown key `periode`" in out.err
    assert f"--> {model}:9:" in out.err and "|   A: {periode: 10, outputs: [t]}" in out.err
