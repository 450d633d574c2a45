"""The command line's parser: argparse's behaviour, without its start-up tax.

``cli/parser.py`` reads the terminal's width as ``shutil.get_terminal_size`` does
(so help wraps at the same column), and the console entry points keep the
cyclic collector off while the command's modules are imported.
"""

from __future__ import annotations

import gc
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from sla_sea.cli import main
from sla_sea.cli.parser import ArgumentParser, terminal_columns

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("columns", ["120", "50", "0", "-3", "wide", None])
def test_the_width_is_shutils(monkeypatch: pytest.MonkeyPatch, columns: str | None) -> None:
    if columns is None:
        monkeypatch.delenv("COLUMNS", raising=False)
    else:
        monkeypatch.setenv("COLUMNS", columns)
    assert terminal_columns() == shutil.get_terminal_size().columns


def test_help_wraps_where_argparse_would(monkeypatch: pytest.MonkeyPatch) -> None:
    import argparse

    monkeypatch.setenv("COLUMNS", "60")

    def build(cls: type[argparse.ArgumentParser]) -> str:
        p = cls(prog="x", description="word " * 40)
        p.add_argument("--an-option-with-a-long-name", help="help " * 30)
        return p.format_help()

    assert build(ArgumentParser) == build(argparse.ArgumentParser)


def test_a_check_imports_no_shutil_nor_pathlib() -> None:
    """Measured in a clean environment: nothing of `site` may have loaded them already."""
    code = (
        "import sys\n"
        "pre = {'shutil', 'pathlib'} & set(sys.modules)\n"
        "from sla_sea.cli import check_main\n"
        "check_main(['examples/rrosace/model.yaml',"
        " 'examples/rrosace/mappings/centralized.yaml', '-q'])\n"
        "print(sorted(({'shutil', 'pathlib'} & set(sys.modules)) - pre))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "GITHUB_ACTIONS"}
    done = subprocess.run(
        [sys.executable, "-c", code],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.stdout.strip().splitlines()[-1] == "[]", done.stdout + done.stderr


def test_the_entry_point_collects_again_once_the_command_runs() -> None:
    code = (
        "import gc, sys\n"
        "import sla_sea.cli.check as c\n"
        "real = c.run\n"
        "def spy(args):\n"
        "    print('enabled while running:', gc.isenabled(), file=sys.stderr)\n"
        "    return real(args)\n"
        "c.run = spy\n"
        "sys.argv = ['sla-check', 'examples/rrosace/model.yaml',"
        " 'examples/rrosace/mappings/centralized.yaml', '-q']\n"
        "from sla_sea.cli import entry_check\n"
        "entry_check()\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert "enabled while running: True" in done.stderr


def test_main_as_a_library_call_leaves_the_collector_alone() -> None:
    assert gc.isenabled()
    frozen = gc.get_freeze_count()
    code = main(
        ["check", "examples/rrosace/model.yaml", "examples/rrosace/mappings/centralized.yaml", "-q"]
    )
    assert code == 0
    assert gc.isenabled()
    assert gc.get_freeze_count() == frozen
