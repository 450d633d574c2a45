"""Every option refuses a bad value with exit 2 and a message that names it.

``BAD_VALUES`` is one row per case: the command line after ``sla``, and the
text the message must contain (the option's name, unless the row says
otherwise). Add a row for every new option. The cases run in-process through
``sla_sea.cli.main``; none reaches a solver or a simulation.

Also: every option that ``--help`` lists is documented in ``docs/cli.md``.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path as FsPath

import pytest

from sla_sea.cli import COMMANDS, main
from sla_sea.cli.errors import add_debug_option

ROOT = FsPath(__file__).resolve().parent.parent
FIG9 = str(ROOT / "examples/fig9/model.yaml")
FIG9_P2 = str(ROOT / "examples/fig9/partition-2.yaml")
RR = str(ROOT / "examples/rrosace/model.yaml")
RR_MAP = str(ROOT / "examples/rrosace/mappings/fcc-reverse-order.yaml")
RR_MODELS = str(ROOT / "examples/rrosace/models.py")
OSP = str(ROOT / "examples/rrosace-osp/OspSystemStructure.xml")

CHECK = ["check", FIG9, FIG9_P2]
ALLOC = ["allocate", FIG9, "--processors", "2"]
SIM = ["simulate", RR, RR_MAP, "--models", RR_MODELS]
PLOT = ["plot", FIG9, FIG9_P2, "-o", "x.svg"]

#: (argv after `sla`, text the message must contain).
BAD_VALUES: list[tuple[list[str], str]] = [
    # sla check / sla-check
    ([*CHECK, "--format", "yaml"], "--format"),
    ([*CHECK, "--max-instances", "-1"], "--max-instances"),
    ([*CHECK, "--max-instances", "many"], "--max-instances"),
    ([*CHECK, "--max-paths", "-5"], "--max-paths"),
    ([*CHECK, "--max-paths", "1.5"], "--max-paths"),
    ([*CHECK, "--max-bytes", "-1"], "--max-bytes"),
    ([*CHECK, "--max-bytes", "1e6"], "--max-bytes"),
    ([*CHECK, "--max-bytes", "10"], "--max-bytes N"),
    ([*CHECK, "--max-nodes", "3"], "--max-nodes N"),
    ([*CHECK, "--max-nodes", "x"], "--max-nodes"),
    ([*CHECK, "--max-depth", "1"], "--max-depth N"),
    ([*CHECK, "--max-depth", "-1"], "--max-depth"),
    ([*CHECK, "-o", "/nonexistent-dir/report.json"], "/nonexistent-dir/report.json"),
    (["check", FIG9], "mapping"),
    ([*CHECK, "--chains", "A -> Z"], "--chains"),
    ([*CHECK, "--chains", "A ->"], "--chains"),
    ([*CHECK, "--chains", "A"], "--chains"),
    ([*CHECK, "--format", "html", "-o", "/nonexistent-dir/r.html"], "/nonexistent-dir/r.html"),
    # sla allocate
    ([*ALLOC[:2], "--processors", "0"], "--processors"),
    ([*ALLOC[:2], "--processors", "-1"], "--processors"),
    ([*ALLOC[:2], "--processors", "three"], "--processors"),
    ([*ALLOC, "--objective", "speed"], "--objective"),
    ([*ALLOC, "--load-bound", "0"], "--load-bound"),
    ([*ALLOC, "--load-bound", "-1"], "--load-bound"),
    ([*ALLOC, "--load-bound", "nan"], "--load-bound"),
    ([*ALLOC, "--pin", "A"], "--pin"),
    ([*ALLOC, "--pin", "=lp1"], "--pin"),
    ([*ALLOC, "--together", "A"], "--together"),
    ([*ALLOC, "--together", "A,A"], "--together"),
    ([*ALLOC, "--apart", "A,"], "--apart"),
    ([*ALLOC, "--timestep", "lp1=abc"], "--timestep"),
    ([*ALLOC, "--timestep", "lp1=0"], "--timestep"),
    ([*ALLOC, "--timestep", "lp1=-10"], "--timestep"),
    ([*ALLOC, "--timestep", "lp1"], "--timestep"),
    ([*ALLOC, "--timestep-rule", "lcm"], "--timestep-rule"),
    ([*ALLOC, "--time-limit", "-3"], "--time-limit"),
    ([*ALLOC, "--time-limit", "0"], "--time-limit"),
    ([*ALLOC, "--time-limit", "soon"], "--time-limit"),
    ([*ALLOC, "--time-limit", "inf"], "--time-limit"),
    ([*ALLOC, "--sdp-bound", "maybe"], "--sdp-bound"),
    # sla simulate
    ([*SIM, "--duration", "0"], "--duration"),
    ([*SIM, "--duration", "-1"], "--duration"),
    ([*SIM, "--duration", "ten"], "--duration"),
    ([*SIM, "--duration", "1e-9"], "--duration"),
    # Scenario 3's altitude step is at 50 s: a 40 s run would measure nothing.
    ([*SIM, "--scenario", "3", "--duration", "40"], "--duration 40`: scenario 3's step is at 50 s"),
    ([*SIM, "--scenario", "9"], "--scenario"),
    ([*SIM, "--scenario", "one"], "--scenario"),
    ([*SIM, "--record", "fcc1_com"], "--record"),
    ([*SIM, "--record", "fcc1_com.nope"], "--record"),
    ([*SIM, "--engine", "fast"], "--engine"),
    ([*SIM, "--engine", "mosaik", "--address", "lp1"], "--address"),
    ([*SIM, "--engine", "mosaik", "--address", "lp1=localhost"], "--address"),
    ([*SIM, "--engine", "mosaik", "--address", "lp1=localhost:0"], "--address"),
    ([*SIM, "--engine", "mosaik", "--address", "lp9=localhost:5000"], "--address"),
    (["simulate", RR, RR_MAP, "--models", "no-such-models.py"], "no-such-models.py"),
    (["simulate", RR, RR_MAP], "--models"),
    # sla plot
    ([*PLOT, "--from", "-1"], "--from"),
    ([*PLOT, "--from", "start"], "--from"),
    ([*PLOT, "--to", "-1"], "--to"),
    ([*PLOT, "--from", "50", "--to", "10"], "--to"),
    ([*PLOT, "--to", "0"], "--to"),
    ([*PLOT, "--constraint", "nope"], "nope"),
    ([*PLOT, "--path", "A -> Z"], "--path"),
    (["plot", FIG9, FIG9_P2, "-o", "timeline.txt"], "timeline.txt"),
    (["plot", FIG9, FIG9_P2], "--output"),
    # sla import
    # without -o the model file goes to stdout (a result, not a usage error)
    (["import", OSP, "--mapping-out", "/nonexistent-dir/m.yaml"], "/nonexistent-dir/m.yaml"),
    (["import", OSP, "-o", "/nonexistent-dir/model.yaml"], "/nonexistent-dir/model.yaml"),
    (["import", "no-such-config.xml", "-o", "x.yaml"], "no-such-config.xml"),
    (["import", FIG9, "-o", "x.yaml"], "model.yaml"),
    # sla itself
    (["frobnicate"], "frobnicate"),
    ([], "COMMAND"),
]


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out + out.err


@pytest.mark.parametrize(("argv", "expected"), BAD_VALUES, ids=lambda v: " ".join(v)[-60:])
def test_bad_option_value(
    argv: list[str],
    expected: str,
    capsys: pytest.CaptureFixture[str],
    tmp_path: FsPath,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Exit 2, the option named, no traceback, nothing written."""
    monkeypatch.chdir(tmp_path)
    code, text = _run(argv, capsys)
    assert code == 2, text
    assert expected in text
    assert "Traceback" not in text
    assert list(tmp_path.iterdir()) == []


def test_max_bytes_prints_a_sane_size(capsys: pytest.CaptureFixture[str]) -> None:
    """``--max-bytes 10``: the limit in bytes, no ``9.5e-06 MiB``, the option to raise."""
    code, text = _run([*CHECK, "--max-bytes", "10"], capsys)
    assert code == 2
    assert "larger than the limit of 10 bytes\n" in text
    assert "e-0" not in text and "MiB" not in text


def test_sla_check_version(capsys: pytest.CaptureFixture[str]) -> None:
    """``sla-check --version`` prints the version like ``sla --version``."""
    from sla_sea import __version__
    from sla_sea.cli import check_main

    assert check_main(["--version"]) == 0
    assert capsys.readouterr().out == f"sla_sea {__version__}\n"
    assert main(["--version"]) == 0
    assert capsys.readouterr().out == f"sla_sea {__version__}\n"


def _sections() -> dict[str, str]:
    """``docs/cli.md`` cut at its ``## `sla ...``` headings, by command."""
    text = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
    out: dict[str, str] = {}
    for part in re.split(r"^## ", text, flags=re.MULTILINE)[1:]:
        m = re.match(r"`sla(?:-check| (\w+))\b", part)
        if m:
            out[m.group(1) or "check"] = part
    return out


def _options(name: str) -> list[str]:
    parser = argparse.ArgumentParser(prog="sla")
    sub = parser.add_subparsers()
    from importlib import import_module

    import_module(COMMANDS[name]).add_parser(sub)
    add_debug_option(sub.choices[name])
    return [
        opt
        for action in sub.choices[name]._actions
        for opt in action.option_strings
        if opt not in ("-h", "--help")
    ]


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_option_is_documented(name: str) -> None:
    """Each option of ``sla NAME --help`` appears, as code, in that command's section."""
    section = _sections()[name]
    missing = [opt for opt in _options(name) if f"`{opt}" not in section]
    assert missing == []
