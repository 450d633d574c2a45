"""Without the optional packages, every entry point says which extra to install.

Each case runs in a fresh interpreter whose import system refuses the
optional packages (a meta-path hook, as if they were not installed), and
asserts exit code 2, no traceback, and the extra's name in the one line.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path as FsPath

import pytest

ROOT = FsPath(__file__).resolve().parent.parent
FIG9 = ["examples/fig9/model.yaml", "examples/fig9/partition-2.yaml"]
RROSACE = ["examples/rrosace/model.yaml", "examples/rrosace/mappings/fcc-reverse-order.yaml"]
BLOCKED = ("matplotlib", "numpy", "scipy", "cvxpy", "highspy", "mosaik", "mosaik_api_v3", "pandas")


def hook(blocked: tuple[str, ...]) -> str:
    """Code run first in a subprocess: the ``blocked`` packages cannot be imported."""
    return textwrap.dedent(
        f"""
        import sys
        class _Blocker:
            def find_spec(self, name, path=None, target=None):
                if name.partition(".")[0] in {blocked!r}:
                    raise ModuleNotFoundError(f"No module named {{name!r}}", name=name)
                return None
        sys.meta_path.insert(0, _Blocker())
        """
    )


def _run(code: str, blocked: tuple[str, ...] = BLOCKED) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", hook(blocked) + textwrap.dedent(code)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )


def _cli(argv: list[str], blocked: tuple[str, ...] = BLOCKED) -> subprocess.CompletedProcess[str]:
    code = f"import sys; sys.argv = {argv!r}\nfrom sla_sea.cli import entry_sla\nentry_sla()"
    return _run(code, blocked)


#: (what the user runs, the extra its message must name).
CLI_CASES = [
    (["sla", "plot", *RROSACE, "-o", "x.png"], "plot"),
    (["sla", "allocate", "examples/rrosace/model.yaml", "--processors", "3", "-o", "m.yaml"],
     "allocate"),
    (["sla", "allocate", "examples/fig9/model.yaml", "--near", FIG9[1]], "allocate"),
    (["sla", "simulate", *RROSACE, "--models", "examples/rrosace/models.py", "--engine",
      "mosaik", "--duration", "0.1"], "mosaik"),
]  # fmt: skip


@pytest.mark.parametrize(("argv", "extra"), CLI_CASES, ids=lambda v: " ".join(v[:2]))
def test_cli_names_the_extra(argv: list[str], extra: str, tmp_path: FsPath) -> None:
    """Each command that needs an extra exits 2 with one line naming it, before any work."""
    done = _cli(argv)
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr + done.stdout
    assert f"pip install 'sla_sea[{extra}]'" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    assert not (ROOT / "x.png").exists() and not (ROOT / "m.yaml").exists()


def test_checker_needs_no_extra() -> None:
    """The gate itself runs with every optional package missing (exit 1: fig9 part. 2 fails)."""
    done = _run(
        f"import sys; sys.argv = ['sla-check', *{FIG9!r}]\n"
        "from sla_sea.cli import entry_check\nentry_check()"
    )
    assert done.returncode == 1, done.stderr
    assert "FAIL: fig9 on fig9-partition-2" in done.stdout


def test_api_entries_raise_missing_dependency() -> None:
    """``plot_timeline``, ``to_dataframe``, ``allocate``, mosaik."""
    done = _run(
        f"""
        import sla_sea
        from sla_sea.optional import MissingDependencyError
        sla = sla_sea.load_sla({FIG9[0]!r})
        sea = sla_sea.load_sea({FIG9[1]!r}, sla)
        report = sla_sea.check(sla, sea)

        def mosaik():
            from sla_sea.engines import ENGINES
            ENGINES["mosaik"]({RROSACE[0]!r}, {RROSACE[1]!r}, "examples/rrosace/models.py",
                              scenario=None, duration=10, record=(), provenance=False)

        entries = {{
            "plot_timeline": lambda: sla_sea.plot_timeline(sla_sea.predict(sla, sea)),
            "plot_timeline(report=)": lambda: sla_sea.plot_timeline(
                sla_sea.Timeline(sla, sea, report=report)
            ),
            "Report.to_dataframe": lambda: report.to_dataframe(),
            "sla_sea.allocate": lambda: sla_sea.allocate(sla, processors=2),
            "mosaik engine": mosaik,
        }}
        for name, call in entries.items():
            try:
                call()
            except MissingDependencyError as exc:
                print(name, "|", exc.extra, "|", exc)
            else:
                print(name, "| no error")
        """
    )
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    rows = {
        line.split(" | ")[0]: line.split(" | ")[1:] for line in done.stdout.strip().splitlines()
    }
    expected = {
        "plot_timeline": "plot",
        "plot_timeline(report=)": "plot",
        "Report.to_dataframe": "dataframe",
        "sla_sea.allocate": "allocate",
        "mosaik engine": "mosaik",
    }
    assert {name: row[0] for name, row in rows.items()} == expected
    for name, (extra, message) in rows.items():
        assert f"pip install 'sla_sea[{extra}]'" in message, name


@pytest.mark.parametrize("missing", ["cvxpy", "highspy"])
def test_allocate_names_the_one_missing_package(missing: str) -> None:
    """With only one solver package absent, the message names that package and its extra."""
    done = _cli(["sla", "allocate", FIG9[0], "--processors", "2"], blocked=(missing,))
    assert done.returncode == 2, done.stderr
    assert done.stderr == (
        f"error: `sla allocate` needs the optional package `{missing}`: "
        "install it with `pip install 'sla_sea[allocate]'`\n"
    )


def test_processor_process_started_by_hand() -> None:
    """`python -m sla_sea.engines.mosaik_processor HOST:PORT --remote` without mosaik."""
    done = _run(
        "import runpy, sys\n"
        "sys.argv = ['mosaik_processor', '127.0.0.1:5555', '--remote']\n"
        "runpy.run_module('sla_sea.engines.mosaik_processor', run_name='__main__')\n"
    )
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    assert "pip install 'sla_sea[mosaik]'" in done.stderr
