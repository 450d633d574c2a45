"""The exit codes the pages list are the ones ``sla_sea.outcome`` defines, no more, no fewer."""

from __future__ import annotations

import re
from pathlib import Path as FsPath

from sla_sea.outcome import EXIT_CODES

ROOT = FsPath(__file__).resolve().parent.parent


def test_cli_table_lists_every_code() -> None:
    """docs/cli.md's "Exit codes" table: one row per code (130 and 141 share one)."""
    text = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
    section = text.split("## Exit codes", 1)[1].split("\n## ", 1)[0]
    rows = [line.split("|")[1] for line in section.splitlines() if re.match(r"\| \d", line)]
    listed = sorted(int(c) for row in rows for c in re.findall(r"\d+", row))
    assert listed == sorted(EXIT_CODES)


def test_readme_names_every_code() -> None:
    """The README's "Exit codes:" paragraph names each code once, as `N`."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    paragraph = text.split("Exit codes:", 1)[1].split("\n\n", 1)[0]
    listed = sorted(int(c) for c in re.findall(r"`(\d+)`", paragraph))
    assert listed == sorted(EXIT_CODES)
