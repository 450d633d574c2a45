"""``sla example``: the bundled examples written where the user runs them.

The wheel's bundle is ``examples/`` copied into the package (``setup.py``); a
source tree has none. Here the command reads the repository's ``examples/`` as
its bundle (the same files); ``.ci/wheel`` runs it from an installed wheel.
"""

from __future__ import annotations

import filecmp
from pathlib import Path

import pytest

from sla_sea.cli import example, main

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def bundled(monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setattr(example, "bundle", lambda: ROOT / "examples")
    return ROOT / "examples"


def _same_tree(a: Path, b: Path) -> bool:
    files_a = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    files_b = sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
    return files_a == files_b and all(filecmp.cmp(a / f, b / f, shallow=False) for f in files_a)


def test_every_example_is_listed(bundled: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Without NAME: one line per example on stdout; the list is the repository's folders."""
    assert main(["example"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == list(example.EXAMPLES)
    assert sorted(example.EXAMPLES) == sorted(p.name for p in bundled.iterdir() if p.is_dir())


def test_rrosace_into_a_folder_then_checked(
    bundled: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    """`sla example rrosace DIR` writes the files; the command it suggests gives exit 1."""
    monkeypatch.chdir(tmp_path)
    assert main(["example", "rrosace", "rr"]) == 0
    err = capsys.readouterr().err
    assert _same_tree(tmp_path / "rr", bundled / "rrosace")
    assert err.splitlines() == [
        "wrote 8 files of `rrosace` into rr/",
        "  try: sla-check rr/model.yaml rr/mappings/*.yaml",
    ]
    mappings = sorted(str(p) for p in (tmp_path / "rr" / "mappings").glob("*.yaml"))
    assert main(["check", "rr/model.yaml", *mappings, "--quiet"]) == 1
    assert main(["check", "rr/model.yaml", "rr/mappings/centralized.yaml", "--quiet"]) == 0


def test_default_folder_is_the_repository_layout(
    bundled: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """`sla example all` gives examples/<NAME> for each, so the README's paths hold."""
    monkeypatch.chdir(tmp_path)
    assert main(["example", "all"]) == 0
    assert _same_tree(tmp_path / "examples", bundled)
    assert main(["check", "examples/fig9/model.yaml", "examples/fig9/partition-2.yaml"]) == 1


def test_existing_files_are_kept_unless_forced(
    bundled: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    """A file in the way: nothing written, exit 2; --force overwrites."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "f").mkdir()
    (tmp_path / "f" / "model.yaml").write_text("mine\n", encoding="utf-8")
    assert main(["example", "fig9", "f"]) == 2
    assert capsys.readouterr().err == (
        "error: `f/model.yaml` exists; nothing written (--force overwrites)\n"
    )
    assert sorted(p.name for p in (tmp_path / "f").iterdir()) == ["model.yaml"]
    assert main(["example", "fig9", "f", "--force"]) == 0
    assert _same_tree(tmp_path / "f", bundled / "fig9")


def test_an_unknown_name(bundled: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A misspelt name: exit 2, did you mean, and the names."""
    assert main(["example", "rosace"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: no example `rosace`; did you mean `rrosace`? (one of `rrosace`")
    assert "`all`)" in err


def test_an_unwritable_folder(
    bundled: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A folder that cannot be made: exit 2 and why, no traceback."""
    (tmp_path / "file").write_text("", encoding="utf-8")
    assert main(["example", "fig9", str(tmp_path / "file" / "sub")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: cannot create `{tmp_path / 'file' / 'sub'}`: ")


def test_a_source_tree_has_no_bundle(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Run from a source tree (no copy in the package): exit 2, pointing at examples/."""
    monkeypatch.setattr(example, "bundle", lambda: tmp_path / "absent")
    assert main(["example", "rrosace"]) == 2
    err = capsys.readouterr().err
    assert "has no bundled examples" in err and "`examples/` folder" in err


def test_what_pip_adds_is_not_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """An installed bundle has the `__pycache__` pip compiled for models.py: not an example file."""
    bundle = tmp_path / "bundle"
    (bundle / "fig9" / "__pycache__").mkdir(parents=True)
    (bundle / "fig9" / "model.yaml").write_text("sla: x\n", encoding="utf-8")
    (bundle / "fig9" / "__pycache__" / "models.cpython-311.pyc").write_bytes(b"\0")
    monkeypatch.setattr(example, "bundle", lambda: bundle)
    assert main(["example", "fig9", str(tmp_path / "out")]) == 0
    assert [p.name for p in (tmp_path / "out").rglob("*")] == ["model.yaml"]
    assert capsys.readouterr().err.startswith("wrote 1 file of `fig9`")
