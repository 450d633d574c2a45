"""GitHub Actions workflow commands: annotations on the YAML lines.

Each diagnostic becomes ``::error file=…,line=…,col=…,endLine=…,endColumn=…,title=…::…``
(``::warning`` and ``::notice`` for the lower severities), escaped as the
Actions runner expects: ``%``, CR and LF in the message, and additionally ``:``
and ``,`` in the properties (see ``actions/toolkit``, ``packages/core/src/command.ts``).
A plain summary line per mapping follows, for the log reader.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence

from sla_sea.codes import CODES
from sla_sea.diagnostics import Diagnostic, Severity
from sla_sea.outcome import Outcome
from sla_sea.render.protocol import DEFAULT, RenderOptions
from sla_sea.render.text import summaries

_COMMAND = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.NOTE: "notice"}


def escape_data(text: str) -> str:
    """Escape a command's message (after ``::``)."""
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def escape_property(text: str) -> str:
    """Escape a command property value (``file=``, ``title=``...)."""
    return escape_data(text).replace(":", "%3A").replace(",", "%2C")


def command(d: Diagnostic, mapping: str | None = None) -> str:
    """One workflow command for ``d``; ``mapping`` names the SEA the verdict is about."""
    props: list[tuple[str, str]] = []
    if d.span is not None:
        s = d.span
        props += [("file", s.file), ("line", str(s.line)), ("col", str(s.column))]
        if s.end_line >= s.line:
            props += [("endLine", str(s.end_line))]
            if s.end_line == s.line and s.end_column > s.column:
                props += [("endColumn", str(s.end_column))]
    name = CODES.get(d.code)
    props.append(("title", f"{d.code} {name}" if name else d.code))
    body = [d.message]
    if mapping is not None and (d.span is None or d.span.file != mapping):
        body[0] += f" (mapping {mapping})"
    body += [f"note: {n}" for n in d.notes]
    if d.help:
        body.append(f"help: {d.help}")
    head = ",".join(f"{k}={escape_property(v)}" for k, v in props)
    return f"::{_COMMAND[d.severity]} {head}::{escape_data(chr(10).join(body))}"


def render(
    outcomes: Sequence[Outcome], sources: Mapping[str, str], options: RenderOptions = DEFAULT
) -> str:
    """Annotations for every diagnostic, then one summary line per mapping."""
    del options  # nothing to choose in this format
    del sources  # annotations point at lines; GitHub shows the file itself
    lines: list[str] = []
    shown: set[tuple[Diagnostic, ...]] = set()
    for o in outcomes:
        if o.model_failed:
            # A broken model stops every mapping with the same errors: annotate them once.
            if o.errors in shown:
                continue
            shown.add(o.errors)
            lines += [command(d, None) for d in o.errors]
            continue
        lines += [command(d, o.mapping_file) for d in o.diagnostics]
    return "\n".join(lines) + "\n" + log_lines(summaries(outcomes))


def log_lines(text: str) -> str:
    """``text`` as plain log lines, none of which the runner takes for a command.

    The runner reads every line that starts with ``::`` (after blanks; lines end at CR or
    LF) as a workflow command, so a line of a summary that does (an SLA named
    ``s\\n::error::x``, a file name starting with ``::``) is prefixed.
    """
    parts = re.split(r"(\r\n|\r|\n)", text)
    return "".join(f"sla-check: {p}" if p.lstrip().startswith("::") else p for p in parts)
