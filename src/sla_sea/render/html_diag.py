"""One diagnostic in HTML: the text report's explanation with the YAML it points at.

Works on the JSON form of a diagnostic (:func:`sla_sea.render.json.diagnostic_to_dict`),
so that what a pipeline reads and what a person reads say the same. Each
position is quoted from the checked files with the lines nested under it (the
whole constraint entry, the whole processor entry), the pointed text marked.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from html import escape
from typing import Any

#: Lines quoted below a pointed line when they are nested under it.
CONTEXT_LINES = 6
#: Characters quoted of one line (around the pointed text).
MAX_WIDTH = 140
#: The YAML token at a point: a quoted scalar whole (a name may hold `]`, `:`, `#`), else a word.
_TOKEN = re.compile(r"""'(?:[^']|'')*'|"(?:[^"\\]|\\.)*"|[^\s,\[\]{}:#]+""")
_QUOTED = re.compile(r"`([^`]+)`")


def prose(text: object) -> str:
    """A message, note or help as HTML: escaped, its `quoted` names set as code.

    The text report quotes names with backticks, which a browser would show as
    they are (`fcc1_com`); here they are what they mean.
    """
    return _QUOTED.sub(r"<code>\1</code>", escape(str(text)))


def _lead(line: str) -> int:
    return len(line) - len(line.lstrip(" "))


def _block(lines: list[str], n: int) -> range:
    """The 1-based line numbers of line ``n`` and the lines nested under it."""
    own = _lead(lines[n - 1])
    item = lines[n - 1].lstrip(" ").startswith("- ")
    end = n
    while end < len(lines) and end - n < CONTEXT_LINES:
        nxt = lines[end]
        if nxt.strip():
            # A list item's children are indented past its dash; a mapping key's, past the key.
            nested = _lead(nxt) >= own + 2 if item else _lead(nxt) > own
            if not nested:
                break
        end += 1
    while end > n and not lines[end - 1].strip():
        end -= 1
    return range(n, end + 1)


def _clip(src: str, a: int, length: int) -> tuple[str, int]:
    """``src`` cut to about ``MAX_WIDTH`` characters around ``src[a:a+length]``, and the new ``a``.

    A processor of a large system lists hundreds of models on one line.
    """
    if len(src) <= MAX_WIDTH:
        return src, a
    lo = max(0, a - MAX_WIDTH // 2)
    hi = min(len(src), max(a + length, lo) + MAX_WIDTH // 2)
    head = "\u2026" if lo > 0 else ""
    return head + src[lo:hi] + ("\u2026" if hi < len(src) else ""), a - lo + len(head)


def snippet(
    sources: Mapping[str, str],
    file: str | None,
    line: int | None,
    column: int | None,
    *,
    end_column: int | None = None,
    label: str = "",
) -> str:
    """A ``<pre>`` quoting ``file`` at ``line``, or "" when the file was not read."""
    text = sources.get(file or "")
    if text is None or line is None:
        return ""
    lines = text.splitlines()
    if not 1 <= line <= len(lines):
        return ""
    width = len(str(min(line + CONTEXT_LINES, len(lines))))
    col = max(column or 1, 1)
    out: list[str] = []
    for k in _block(lines, line):
        src = lines[k - 1].rstrip("\r")
        num = f'<span class="ln">{str(k).rjust(width)} | </span>'
        if k != line:
            out.append(num + escape(_clip(src, 0, 0)[0]))
            continue
        length = (end_column - col) if end_column and end_column > col else 0
        if length <= 0:
            m = _TOKEN.match(src, col - 1)
            length = len(m.group(0)) if m else max(len(src) - col + 1, 1)
        src, a = _clip(src, col - 1, length)
        b = a + length
        marked = f"{escape(src[:a])}<mark>{escape(src[a:b])}</mark>{escape(src[b:])}"
        out.append(num + marked)
        caret = " " * (width + 3 + a) + "^" * max(length, 1)
        out.append(f'<span class="car">{caret} {escape(label)}</span>')
    return '<pre class="src">' + "\n".join(out) + "</pre>"


def _where(file: Any, line: Any, column: Any) -> str:
    if not file:
        return ""
    pos = f"{file}:{line}:{column}" if line is not None else str(file)
    return f'<div class="loc">--&gt; {escape(pos)}</div>'


def diagnostic_html(d: Mapping[str, Any], sources: Mapping[str, str], *, title: bool = True) -> str:
    """The diagnostic ``d`` (JSON form): message, quoted positions, notes and help."""
    parts: list[str] = []
    if title:
        parts.append(
            f'<p><span class="code">{escape(str(d.get("severity", "error")))}'
            f"[{escape(str(d.get('code', '')))}]</span> "
            f'<span class="msg">{prose(d.get("message", ""))}</span></p>'
        )
    parts.append(_where(d.get("file"), d.get("line"), d.get("column")))
    parts.append(
        snippet(
            sources,
            d.get("file"),
            d.get("line"),
            d.get("column"),
            end_column=d.get("end_column") if d.get("end_line") == d.get("line") else None,
            label="constraint declared here" if str(d.get("code", ""))[:2] in ("E3", "W4") else "",
        )
    )
    for rel in d.get("related", ()):
        parts.append(_where(rel.get("file"), rel.get("line"), rel.get("column")))
        parts.append(
            snippet(
                sources,
                rel.get("file"),
                rel.get("line"),
                rel.get("column"),
                label=str(rel.get("message", "")),
            )
        )
    notes = d.get("notes", ())
    if notes:
        parts.append(
            '<ul class="notes">' + "".join(f"<li>{prose(n)}</li>" for n in notes) + "</ul>"
        )
    if d.get("help"):
        parts.append(f'<div class="help"><b>help:</b> {prose(d["help"])}</div>')
    return "".join(parts)
