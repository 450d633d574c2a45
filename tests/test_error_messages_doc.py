"""Every "Message:" of ``docs/errors.md`` is what the loader or the checker says for its example.

Each section of the catalogue shows an example (``model.yaml``, optionally
``with `mapping.yaml```) and the message in its compact form: ``str()`` of the
diagnostic, then its ``= help:`` line. The example is loaded (and checked, with
a mapping) under the limits its heading names, and the message must be that
of the first diagnostic with the section's code, word for word. Examples with
companion files (an ``OspSystemStructure.xml`` named by ``structure:``) are
written into a temporary folder and loaded from there.
"""

from __future__ import annotations

import re
import tempfile
from dataclasses import dataclass
from pathlib import Path as FsPath

import pytest

from sla_sea.analysis.checker import CheckOptions, check
from sla_sea.diagnostics import Diagnostic, LoadError
from sla_sea.loader import LoadLimits, load_sea, load_sea_text, load_sla, load_sla_text

DOC = FsPath(__file__).resolve().parent.parent / "docs" / "errors.md"
BLOCK = re.compile(r"^([^\n]*):\n\n```(\w+)\n(.*?)^```", re.MULTILINE | re.DOTALL)


@dataclass(frozen=True)
class Entry:
    code: str
    heading: str
    files: dict[str, str]
    message: str


def _entries() -> list[Entry]:
    out = []
    for section in re.split(r"^## ", DOC.read_text(encoding="utf-8"), flags=re.MULTILINE)[1:]:
        code = section.split()[0]
        files: dict[str, str] = {}
        message = heading = None
        for head, lang, body in BLOCK.findall(section):
            if head == "Message" and lang == "text":
                message = body.rstrip("\n")
            elif m := re.search(r"`([\w.-]+\.\w+)`", head):
                files[m.group(1)] = body
                if lang == "yaml":
                    heading = heading or head
        if message is not None and files:
            out.append(Entry(code, heading or "", files, message))
    return out


ENTRIES = _entries()


def _diagnostics(entry: Entry) -> list[Diagnostic]:
    limits = LoadLimits(
        **{k: int(v) for k, v in re.findall(r"LoadLimits\((\w+)=(\d+)\)", entry.heading)}
    )
    m = re.search(r"--max-instances (\d+)", entry.heading)
    options = CheckOptions(max_instances=int(m.group(1))) if m else CheckOptions()
    if set(entry.files) - {"model.yaml", "mapping.yaml"}:
        return _diagnostics_on_disk(entry, limits, options)
    try:
        sla = load_sla_text(entry.files["model.yaml"], "model.yaml", limits=limits)
        if "mapping.yaml" not in entry.files:
            return list(sla.warnings)
        sea = load_sea_text(entry.files["mapping.yaml"], sla, "mapping.yaml", limits=limits)
    except LoadError as exc:
        return list(exc.diagnostics)
    return list(sla.warnings) + list(check(sla, sea, options=options).diagnostics)


def _diagnostics_on_disk(
    entry: Entry, limits: LoadLimits, options: CheckOptions
) -> list[Diagnostic]:
    """Write the example's files into a folder and load them by their names."""
    import os

    with tempfile.TemporaryDirectory() as folder:
        for name, body in entry.files.items():
            FsPath(folder, name).write_text(body, encoding="utf-8")
        cwd = os.getcwd()
        os.chdir(folder)
        try:
            sla = load_sla("model.yaml", limits=limits)
            if "mapping.yaml" not in entry.files:
                return list(sla.warnings)
            sea = load_sea("mapping.yaml", sla, limits=limits)
        except LoadError as exc:
            return list(exc.diagnostics)
        finally:
            os.chdir(cwd)
    return list(sla.warnings) + list(check(sla, sea, options=options).diagnostics)


def compact(d: Diagnostic) -> str:
    """The catalogue's form of a diagnostic: ``file:line:col: severity[CODE]: message``."""
    return str(d) + (f"\n  = help: {d.help}" if d.help else "")


def test_catalogue_has_examples() -> None:
    """Most codes have an example with its message (a broken parser must not pass empty)."""
    assert len(ENTRIES) >= 30


@pytest.mark.parametrize("entry", ENTRIES, ids=lambda e: e.code)
def test_message_is_what_the_tool_says(entry: Entry) -> None:
    """The documented message is the tool's, for the documented example."""
    found = [compact(d) for d in _diagnostics(entry) if d.code == entry.code]
    assert found, f"{entry.code}: the example does not produce {entry.code}"
    assert found[0] == entry.message
