"""The repository stands alone: every file that ``src/`` and ``docs/`` name exists in it.

Checked: every ``*.md`` name, every Markdown link target, and every path that
starts with a top-level folder of the repository (``examples/``, ``docs/``...);
and no pointer to a text outside the repository ("style rule 21", "issue 8").
"""

from __future__ import annotations

import re
from pathlib import Path as FsPath

import pytest

ROOT = FsPath(__file__).resolve().parent.parent
TOP = ("examples", "docs", "src", "tests", "benchmarks", ".ci")
FILES = sorted([*(ROOT / "src").rglob("*.py"), *(ROOT / "docs").rglob("*.md"), ROOT / "README.md"])
#: Read by a contributor too: no pointer outside the repository there either.
OTHER_FILES = sorted(
    p
    for top in ("tests", "benchmarks", "examples")
    for p in (ROOT / top).rglob("*")
    if p.suffix in (".py", ".md", ".yaml", ".ipynb") and p != FsPath(__file__).resolve()
)

MD_NAME = re.compile(r"(?<![\w/.-])([\w./-]+\.md)\b")
LINK = re.compile(r"\]\(([^)\s#]+)(?:#[^)]*)?\)")
_TOPS = "|".join(re.escape(t) for t in TOP)
REPO_PATH = re.compile(rf"(?<![\w/.-])((?:{_TOPS})/[\w./*-]+)")
OUTSIDE = re.compile(r"\b(style rule \d+|issue \d+|rosace-spec|formalism\.md|seeds/)", re.I)


def _exists(name: str, where: FsPath) -> bool:
    name = name.rstrip(".,;:")
    if any(c in name for c in "*<>{}"):
        return True  # a pattern or a placeholder, not a file
    return any((base / name).exists() for base in (ROOT, where.parent, ROOT / "docs"))


def _references(path: FsPath) -> list[str]:
    text = path.read_text(encoding="utf-8")
    found = [*MD_NAME.findall(text), *REPO_PATH.findall(text)]
    if path.suffix == ".md":
        found += [t for t in LINK.findall(text) if not re.match(r"[a-z]+:", t)]
    return found


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_named_file_exists(path: FsPath) -> None:
    """Each file reference resolves from the repository root, the docs, or the file's folder."""
    missing = [ref for ref in _references(path) if not _exists(ref, path)]
    assert missing == []


@pytest.mark.parametrize("path", FILES + OTHER_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_pointer_outside_the_repository(path: FsPath) -> None:
    """No rule, issue or specification that only exists outside the repository."""
    assert OUTSIDE.findall(path.read_text(encoding="utf-8")) == []
