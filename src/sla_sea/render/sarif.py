"""SARIF 2.1.0: one result per violated constraint or input error.

The log holds one run of the ``sla-check`` driver. Its ``rules`` are the
diagnostic codes that occur (id ``E303``, name ``coincidence-violated``), each
result points at the YAML region of its primary label and lists the secondary
labels (e.g. the mapping entries that cause a delay) as ``relatedLocations``.
Columns are Unicode code points, 1-based, with an exclusive end column, as
:class:`sla_sea.source.Span` already is. GitHub code scanning accepts this file
through ``github/codeql-action/upload-sarif``.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import PurePath
from typing import Any
from urllib.parse import quote

from sla_sea.codes import CODES
from sla_sea.diagnostics import Diagnostic, Severity
from sla_sea.outcome import Outcome
from sla_sea.render.protocol import DEFAULT, RenderOptions
from sla_sea.source import Span

SCHEMA_URI = "https://json.schemastore.org/sarif-2.1.0.json"
# No helpUri / informationUri: the project has no published address to point at,
# and an invented one would send a reader to a page that does not exist.

_LEVEL = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.NOTE: "note"}

_DESCRIPTIONS = {
    "E1": "the YAML text or the shape of an input file is invalid",
    "E2": "an input file refers to something that does not exist or is inconsistent",
    "E3": "a constraint of the SLA does not hold under the mapping",
    "W": "the analysis found something suspicious",
}


def artifact_uri(file: str) -> str:
    """A ``uri-reference`` for ``file``: relative paths stay relative (to the repository)."""
    path = PurePath(file)
    if path.is_absolute():
        return path.as_uri() if hasattr(path, "as_uri") else quote(path.as_posix())
    return quote(path.as_posix())


def _region(span: Span) -> dict[str, int]:
    end_line = max(span.end_line, span.line)
    end_col = span.end_column
    if end_line == span.line:
        end_col = max(end_col, span.column)
    return {
        "startLine": max(span.line, 1),
        "startColumn": max(span.column, 1),
        "endLine": max(end_line, 1),
        "endColumn": max(end_col, 1),
    }


def _location(span: Span, text: str | None = None, ident: int | None = None) -> dict[str, Any]:
    loc: dict[str, Any] = {
        "physicalLocation": {
            "artifactLocation": {"uri": artifact_uri(span.file)},
            "region": _region(span),
        }
    }
    if ident is not None:
        loc["id"] = ident
    if text:
        loc["message"] = {"text": text}
    return loc


def _rule(code: str) -> dict[str, Any]:
    name = CODES.get(code, code.lower())
    short = _DESCRIPTIONS.get(code[:2], _DESCRIPTIONS.get(code[:1], "diagnostic"))
    level = "warning" if code.startswith("W") else "error"
    return {
        "id": code,
        "name": name,
        "shortDescription": {"text": f"{name.replace('-', ' ')}: {short}"},
        "defaultConfiguration": {"level": level},
    }


def _result(d: Diagnostic, outcome: Outcome, rule_index: int) -> dict[str, Any]:
    text = d.message
    if d.span is None or d.span.file != outcome.mapping_file:
        text += f" (mapping {outcome.mapping_file})"
    lines = [text, *(f"note: {n}" for n in d.notes)]
    if d.help:
        lines.append(f"help: {d.help}")
    res: dict[str, Any] = {
        "ruleId": d.code,
        "ruleIndex": rule_index,
        "level": _LEVEL[d.severity],
        "message": {"text": "\n".join(lines)},
        "locations": [_location(d.span)] if d.span is not None else [],
        "properties": {"model": outcome.model_file, "mapping": outcome.mapping_file},
    }
    related: list[dict[str, Any]] = []
    seen: set[tuple[Span, str]] = set()
    for lab in d.secondary:
        if (lab.span, lab.text) in seen:
            continue
        seen.add((lab.span, lab.text))
        related.append(_location(lab.span, lab.text, len(related) + 1))
    if related:
        res["relatedLocations"] = related
    return res


def sarif_log(outcomes: Sequence[Outcome]) -> dict[str, Any]:
    """The SARIF log as a JSON-ready dict."""
    from sla_sea import __version__  # noqa: PLC0415 - the package imports this module lazily

    pairs = [(d, o) for o in outcomes for d in o.diagnostics]
    codes = sorted({d.code for d, _ in pairs})
    index = {c: i for i, c in enumerate(codes)}
    files = sorted({f for o in outcomes for f in (o.model_file, o.mapping_file)})
    return {
        "$schema": SCHEMA_URI,
        "version": "2.1.0",
        "runs": [
            {
                "tool": {
                    "driver": {
                        "name": "sla-check",
                        "fullName": "sla_sea constraint checker",
                        "version": __version__,
                        "semanticVersion": __version__,
                        "rules": [_rule(c) for c in codes],
                    }
                },
                "artifacts": [{"location": {"uri": artifact_uri(f)}} for f in files],
                "columnKind": "unicodeCodePoints",
                "results": [_result(d, o, index[d.code]) for d, o in pairs],
            }
        ],
    }


def render(
    outcomes: Sequence[Outcome], sources: Mapping[str, str], options: RenderOptions = DEFAULT
) -> str:
    """The SARIF 2.1.0 log of every outcome, as JSON text."""
    del options  # nothing to choose in this format
    del sources  # SARIF viewers read the files themselves
    return json.dumps(sarif_log(outcomes), indent=2) + "\n"
