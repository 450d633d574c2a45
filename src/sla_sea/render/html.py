"""The HTML report: one self-contained page per gate run (``--format html``).

Violations first: a summary card per mapping, a constraint x mapping table when
several mappings are checked, then one section per violated constraint with
the text report's explanation, the YAML it points at in both files and the
timeline of its first violating instance (inline SVG, :mod:`.svg_timeline`),
then sortable, filterable, paged tables of every figure.

The page is built from the JSON report (:func:`sla_sea.render.json.outcome_to_dict`)
so that a figure added to the JSON contract shows up here without HTML work:
keys this module does not know are listed under "more figures". Only the
timeline needs the report objects. Every string from the input is escaped; a
Content-Security-Policy allows no network access and no script but the page's
own (by hash), so a name such as ``<script>`` stays text even if escaping failed.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from sla_sea.analysis.report import Report
from sla_sea.outcome import Outcome, outcome_code
from sla_sea.pictures.highlights import VIOLATION, order_note, violation_highlight
from sla_sea.pictures.timeline import Timeline
from sla_sea.render.html_assets import CSS, JS, script_hash
from sla_sea.render.html_diag import diagnostic_html
from sla_sea.render.html_sections import (
    Entry,
    card,
    chain,
    esc,
    figure,
    matrix,
    more,
    tables,
)
from sla_sea.render.json import outcome_to_dict
from sla_sea.render.protocol import DEFAULT, RenderOptions
from sla_sea.render.svg_timeline import Picture, StepCache, timeline_svg

#: Timelines drawn per mapping (a large system may violate hundreds of constraints).
MAX_TIMELINES = 40
#: Source files read for snippets when the caller did not pass them (notebooks).
MAX_SOURCE_BYTES = 4_000_000

#: A mapping's timeline and the steps its pictures computed so far.
_Drawing = tuple[Timeline, StepCache]


def _diag_for(c: Mapping[str, Any], diags: Sequence[Mapping[str, Any]]) -> Mapping[str, Any] | None:
    # The explanation of a violation points at the constraint's own declaration.
    for g in diags:
        explains = str(g.get("code", "")).startswith("E30") and g.get("code") != "E304"
        if explains and c.get("file") and (g.get("file"), g.get("line")) == (c["file"], c["line"]):
            return g
    for g in diags:
        if f"`{c['name']}`" in str(g.get("message", "")) + " ".join(g.get("notes", ())):
            return g
    return None


def _legend(pic: Picture, timeline: Timeline) -> str:
    """The picture's legend as a table: per highlight its header, then a row per arrow style."""
    rows: list[str] = []
    for a in pic.arrows:
        rows.append(f'<tr><th colspan="2">{esc(a.label)}</th></tr>')
        for e in a.entries:
            cls = {"solid": "sw", "dashed": "sw dash"}.get(e.style)
            sw = f'<span class="{cls}" style="color:{a.color}"></span>' if cls else ""
            text = "<br>".join(esc(line.strip()) for line in e.text.split("\n"))
            rows.append(f"<tr><td>{sw}</td><td>{text}</td></tr>")
    rows.append(
        f'<tr><td><span class="sw box" style="border-color:{VIOLATION}"></span></td>'
        "<td>first violating instance</td></tr>"
    )
    for lane in pic.unnamed_lanes:
        note = order_note(lane, timeline.sea.processor(lane).order)
        if note is not None:
            rows.append(f"<tr><td></td><td>{esc(note)} (hover a box for its name)</td></tr>")
    return f'<table class="legend"><tbody>{"".join(rows)}</tbody></table>'


def _timeline(en: Entry, c: Mapping[str, Any], j: int, timeline: _Drawing | None) -> str:
    got = violation_highlight(c)
    if timeline is None or got is None:
        return ""
    tl, cache = timeline
    arrows, focus = got
    pic = timeline_svg(tl, [arrows], [focus], uid=f"m{en.index}c{j}", cache=cache)
    if pic is None:
        return ""
    hidden = (
        f"<p class='muted'>Only the {pic.shown} instances on the traces are drawn; "
        f"{pic.hidden} other instances of this window are left out.</p>"
        if pic.hidden
        else ""
    )
    return (
        "<h3>Timeline of the first violating instance "
        "<span class='muted'>(hover a box: the instance and what it read)</span></h3>"
        f'<div class="tl-wrap">{pic.svg}</div>{_legend(pic, tl)}{hidden}'
    )


def _violation(
    en: Entry,
    j: int,
    c: Mapping[str, Any],
    sources: Mapping[str, str],
    *,
    timeline: _Drawing | None,
    draw: bool,
) -> str:
    d = en.d
    g = _diag_for(c, d["diagnostics"])
    head = (
        f'<span class="code">{esc(g["code"])}</span> <span class="msg">{esc(g["message"])}</span>'
        if g
        else f'<span class="msg">{esc(c["kind"])} `{esc(c["name"])}` is violated</span>'
    )
    counts = (
        f"; {esc(c['violations'])} of {esc(c['instances'])} instances per hyperperiod violate it"
        if c["kind"] == "latency"
        else ""
    )
    parts = [
        f'<article class="v" id="m{en.index}-c{j}"><h3>{head}</h3>',
        f"<p class='sub'>{esc(c['kind'])} constraint <code>{esc(c['name'])}</code> on "
        f"<b>{esc(en.name)}</b>: {esc(figure(c))}{counts}.</p>",
    ]
    if g:
        parts.append(diagnostic_html(g, sources, title=False))
    parts.append(chain(c, str(d.get("time_unit", ""))))
    parts.append(more(c))
    if draw:
        parts.append(_timeline(en, c, j, timeline))
    parts.append("</article>")
    return "".join(parts)


def _errors_html(en: Entry, sources: Mapping[str, str]) -> str:
    return "".join(
        f'<article class="v{" w" if g.get("severity") != "error" else ""}">'
        + diagnostic_html(g, sources)
        + "</article>"
        for g in en.d["diagnostics"]
    )


def _mapping_section(en: Entry, sources: Mapping[str, str], shown: set[str]) -> str:
    """Violations (or input errors), other diagnostics, then the tables of one mapping."""
    d = en.d
    head = f'<h2 id="m{en.index}">{esc(d.get("sla") or en.outcome.model_file)} on {esc(en.name)}'
    if en.report is None:
        errors = json.dumps(d["diagnostics"], sort_keys=True)
        body = (
            "<p>The same input errors as above.</p>"
            if errors in shown
            else _errors_html(en, sources)
        )
        shown.add(errors)
        return f"{head} <span class='badge err'>input error</span></h2>{body}"
    badge = '<span class="badge">pass</span>' if d["ok"] else '<span class="badge bad">fail</span>'
    parts = [f"{head} {badge}</h2><div class='loc'>{esc(en.outcome.mapping_file)}</div>"]
    bad = [(j, c) for j, c in enumerate(d["constraints"]) if not c["ok"]]
    timeline: _Drawing | None = (Timeline(en.report.sla, en.report.sea), {}) if bad else None
    explained: set[int] = set()
    for k, (j, c) in enumerate(bad):
        g = _diag_for(c, d["diagnostics"])
        if g is not None:
            explained.add(id(g))
        parts.append(_violation(en, j, c, sources, timeline=timeline, draw=k < MAX_TIMELINES))
    if len(bad) > MAX_TIMELINES:
        parts.append(f"<p class='muted'>Timelines are drawn for the first {MAX_TIMELINES}.</p>")
    rest = [g for g in d["diagnostics"] if id(g) not in explained]
    if rest:
        parts.append("<h3>Other diagnostics</h3>")
        parts.extend(
            f'<article class="v{" w" if g.get("severity") != "error" else ""}">'
            f"{diagnostic_html(g, sources)}</article>"
            for g in rest
        )
    parts.append(tables(en))
    return "".join(parts)


def _verdict(entries: Sequence[Entry]) -> str:
    codes = [outcome_code(en.outcome) for en in entries]
    bad, broken = codes.count(1), sum(1 for c in codes if c >= 2)
    if not bad and not broken:
        return '<span class="badge">all mappings pass</span>'
    of = f" of {len(entries)} mapping{'s' * (len(entries) != 1)}"
    verb = "fails" if bad == 1 else "fail"
    parts = [f'<span class="badge bad">{bad}{of} {verb}</span>'] if bad else []
    if broken:
        parts.append(f'<span class="badge err">{broken}{of} not checked (exit 2)</span>')
    return " ".join(parts)


def _body(entries: Sequence[Entry], sources: Mapping[str, str]) -> str:
    model = entries[0].outcome.model_file if entries else ""
    sla = next((en.d["sla"] for en in entries if en.d.get("sla")), model)
    nav = "".join(f'<a href="#m{en.index}">{esc(en.name)}</a>' for en in entries)
    order = sorted(entries, key=lambda en: outcome_code(en.outcome) == 0)  # violations first
    shown: set[str] = set()
    checked = [en for en in entries if en.report is not None]
    side_by_side = len(checked) > 1
    link = '<a href="#matrix">matrix</a>' if side_by_side else ""
    parts = [
        f"<h1>sla-check: {esc(sla)} {_verdict(entries)}</h1>",
        f"<p class='sub'>model <code>{esc(model)}</code> \u00b7 {len(entries)} mapping"
        f"{'s' * (len(entries) != 1)}</p>",
        f"<nav>{link}{nav}</nav>",
        '<h2 id="summary">Summary</h2><div class="cards">',
        *(card(en) for en in entries),
        "</div>",
        matrix(checked) if side_by_side else "",
        *(_mapping_section(en, sources, shown) for en in order),
    ]
    return "".join(parts)


def _page(title: str, body: str) -> str:
    csp = (
        f"default-src 'none'; style-src 'unsafe-inline'; img-src data:; script-src {script_hash()}"
    )
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f'<meta http-equiv="Content-Security-Policy" content="{csp}">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{esc(title)}</title><style>{CSS}</style></head>"
        f'<body><div class="slar">{body}'
        "<footer>Generated by sla-check (sla_sea). Self-contained: no network access.</footer>"
        f"</div><script>{JS}</script></body></html>\n"
    )


def _entries(outcomes: Sequence[Outcome]) -> list[Entry]:
    return [Entry(i, o, outcome_to_dict(o)) for i, o in enumerate(outcomes)]


def render(
    outcomes: Sequence[Outcome], sources: Mapping[str, str], options: RenderOptions = DEFAULT
) -> str:
    """The HTML page of a run: every mapping of ``outcomes``."""
    del options  # nothing to choose in this format
    entries = _entries(outcomes)
    bad = sum(1 for en in entries if outcome_code(en.outcome) != 0)
    sla = next((en.d["sla"] for en in entries if en.d.get("sla")), "sla-check")
    title = f"{sla}: {'FAIL' if bad else 'ok'} ({len(entries) - bad}/{len(entries)} pass)"
    return _page(title, _body(entries, sources))


def read_sources(report: Report) -> dict[str, str]:
    """The files a report's positions name, read back for snippets (best effort)."""
    files = {c.span.file for c in report.sla.constraints if c.span}
    files.update(s.file for p in report.sea.processors for m in p.order if (s := p.entry_span(m)))
    out: dict[str, str] = {}
    for f in files:
        path = Path(f)
        try:
            if path.is_file() and path.stat().st_size <= MAX_SOURCE_BYTES:
                out[f] = path.read_text(encoding="utf-8").removeprefix("\ufeff")
        except (OSError, UnicodeDecodeError):
            continue
    return out


def report_html(
    report: Report, sources: Mapping[str, str] | None = None, *, fragment: bool = False
) -> str:
    """One report as a page, or as a fragment for a notebook cell (``IPython.display.HTML``)."""
    src = read_sources(report) if sources is None else sources
    outcome = Outcome(report.sla.name, report.sea.name, report)
    body = _body(_entries([outcome]), src)
    if fragment:
        return f'<div class="slar"><style>{CSS}</style>{body}<script>{JS}</script></div>'
    return _page(f"{report.sla.name} on {report.sea.name}", body)
