"""What a release is made of: the licence, the changelog, the sdist's and the wheel's files.

These are the cheap, static checks. ``.ci/wheel`` builds the sdist and the wheel,
checks them (``twine check``, ``.ci/check_dist.py``) and runs the gate from each,
installed alone in a fresh venv.
"""

from __future__ import annotations

import importlib.util
import re
import shutil
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest

import sla_sea

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    tomllib = pytest.importorskip("tomli")

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))


def _tracked(*paths: str) -> list[str]:
    """The files git does not ignore (tracked, or new): what a build of this tree takes."""
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout (an unpacked sdist): nothing to compare with")
    done = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard", "--", *paths],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    return done.stdout.splitlines()


def _setup() -> ModuleType:
    spec = importlib.util.spec_from_file_location("sla_sea_setup", ROOT / "setup.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # not as __main__: setup() does not run
    return module


def test_the_licence_is_the_declared_one() -> None:
    """pyproject.toml says MIT and ships LICENSE; LICENSE is the MIT text."""
    assert PYPROJECT["project"]["license"] == "MIT"
    assert PYPROJECT["project"]["license-files"] == ["LICENSE"]
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License\n\nCopyright (c) 2026 sla_sea developers\n")
    assert "Permission is hereby granted, free of charge," in text
    assert 'THE SOFTWARE IS PROVIDED "AS IS", WITHOUT WARRANTY OF ANY KIND' in text


def test_one_version() -> None:
    """The package's version is the distribution's."""
    assert PYPROJECT["project"]["version"] == sla_sea.__version__


def test_the_changelog_keeps_a_changelog() -> None:
    """Unreleased first, then dated versions, the current one among them; the standard sections."""
    text = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    versions = re.findall(r"^## \[([^\]]+)\](?: - (\d{4}-\d{2}-\d{2}))?$", text, re.M)
    assert versions[0] == ("Unreleased", "")
    assert all(date for _, date in versions[1:])
    assert sla_sea.__version__ in [v for v, _ in versions]
    sections = set(re.findall(r"^### (.+)$", text, re.M))
    assert sections <= {"Added", "Changed", "Deprecated", "Removed", "Fixed", "Security"}


def test_the_sdist_covers_every_tracked_file() -> None:
    """Each top-level file or folder git tracks is named by MANIFEST.in (.ci/wheel checks all)."""
    lines = (ROOT / "MANIFEST.in").read_text(encoding="utf-8").splitlines()
    covered: set[str] = set()
    for line in lines:
        words = line.split()
        if words and words[0] in ("include", "graft"):
            covered |= {w.split("/")[0] for w in words[1:]}
    tops = {p.split("/")[0] for p in _tracked()}
    assert sorted(tops - covered) == []


def test_the_wheel_bundles_every_example_file() -> None:
    """setup.py puts every tracked file of examples/ into the wheel, and nothing else."""
    chosen = sorted(p.as_posix() for p in _setup().example_files())
    tracked = sorted(p.removeprefix("examples/") for p in _tracked("examples"))
    assert chosen == tracked


def test_build_tools_in_the_dev_extra() -> None:
    """CI's build and twine come with the dev extra, with lower bounds; .ci/run runs .ci/wheel."""
    dev = PYPROJECT["project"]["optional-dependencies"]["dev"]
    assert any(re.fullmatch(r"build>=[\d.]+", d) for d in dev)
    assert any(re.fullmatch(r"twine>=[\d.]+", d) for d in dev)
    assert "bash .ci/wheel" in (ROOT / ".ci" / "run").read_text(encoding="utf-8")
