"""The report for people: violations first, rustc-style, then compact tables."""

from __future__ import annotations

import functools
from collections.abc import Iterable, Mapping, Sequence

from sla_sea.analysis.report import Report
from sla_sea.analysis.verdicts import LatencyResult
from sla_sea.diagnostics import Diagnostic, Label
from sla_sea.outcome import Outcome
from sla_sea.render.chains import chain_table
from sla_sea.render.protocol import DEFAULT, RenderOptions


class Style:
    """ANSI colours, or none (``--no-color``, ``NO_COLOR``, not a terminal)."""

    def __init__(self, *, color: bool) -> None:
        self.color = color

    def _wrap(self, code: str, text: str) -> str:
        return f"\x1b[{code}m{text}\x1b[0m" if self.color else text

    def error(self, text: str) -> str:
        return self._wrap("1;31", text)

    def warning(self, text: str) -> str:
        return self._wrap("1;33", text)

    def ok(self, text: str) -> str:
        return self._wrap("1;32", text)

    def bold(self, text: str) -> str:
        return self._wrap("1", text)

    def dim(self, text: str) -> str:
        return self._wrap("2", text)

    def blue(self, text: str) -> str:
        return self._wrap("1;34", text)


PLAIN = Style(color=False)


@functools.lru_cache(maxsize=8)
def _lines(text: str) -> list[str]:
    """A source's lines, split once for all its diagnostics (a file can have thousands)."""
    return text.splitlines()


#: Longest source line shown whole; a longer one (a 100,000-digit number) is cut around
#: the column.
_MAX_SHOWN = 160


def _snippet(label: Label, sources: Mapping[str, str], style: Style, width: int) -> list[str]:
    text = sources.get(label.span.file)
    if text is None:
        return []
    lines = _lines(text)
    n = label.span.line
    if not 1 <= n <= len(lines):
        return []
    src = lines[n - 1].rstrip("\r")
    col = max(label.span.column, 1)
    if label.span.end_line == n and label.span.end_column > col:
        length = label.span.end_column - col
    else:
        length = max(len(src) - col + 1, 1)
    length = max(1, min(length, max(len(src) - col + 1, 1)))
    if len(src) > _MAX_SHOWN:
        start = max(col - 1 - 40, 0)
        shown = src[start : start + _MAX_SHOWN]
        src = ("..." if start else "") + shown + "..."
        col = col - start + (3 if start else 0)
        length = min(length, len(shown) - (col - 1 - (3 if start else 0)))
        length = max(length, 1)
    gutter = " " * width
    return [
        f"{gutter} {style.blue('|')}",
        f"{style.blue(str(n).rjust(width))} {style.blue('|')} {src}",
        f"{gutter} {style.blue('|')} {' ' * (col - 1)}{'^' * length} {label.text}".rstrip(),
    ]


def render_diagnostic(d: Diagnostic, sources: Mapping[str, str], style: Style = PLAIN) -> str:
    """One diagnostic: header, location, snippets, notes and help."""
    sev = d.severity.value
    head = style.error if sev == "error" else style.warning
    lines = [f"{head(f'{sev}[{d.code}]')}{style.bold(': ' + d.message)}"]
    labels = [lab for lab in (d.primary, *d.secondary) if lab is not None]
    width = max((len(str(lab.span.line)) for lab in labels), default=1)
    for i, lab in enumerate(labels):
        arrow = "-->" if i == 0 else ":::"
        lines.append(f"{' ' * width}{style.blue(arrow)} {lab.span}")
        lines.extend(_snippet(lab, sources, style, width))
    for note in d.notes:
        lines.append(f"{' ' * width} {style.blue('=')} {style.bold('note')}: {note}")
    if d.help:
        lines.append(f"{' ' * width} {style.blue('=')} {style.bold('help')}: {d.help}")
    return "\n".join(lines)


def render_diagnostics(
    diagnostics: Iterable[Diagnostic], sources: Mapping[str, str], style: Style = PLAIN
) -> str:
    return "\n\n".join(render_diagnostic(d, sources, style) for d in diagnostics)


def _table(rows: list[list[str]], indent: str = "  ") -> list[str]:
    if not rows:
        return []
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return [
        indent + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
        for r in rows
    ]


def summary_line(report: Report, style: Style = PLAIN) -> str:
    """One line: the verdict for this mapping; the counts add up to the SLA's constraints."""
    n = len(report.constraints)
    bad = len(report.violated)
    name = f"{report.sla.name} on {report.sea.name}"
    refused = len(report.sla.constraints) - n
    if refused:
        # Constraints an analysis limit refused (E304) are neither held nor violated.
        what = f"{bad} violated, {n - bad} hold, {refused} not analysed (E304)"
        return f"{style.error('FAIL')}: {name}: {what}"
    if report.ok:
        verb = "holds" if n == 1 else "hold"
        return f"{style.ok('ok')}: {name}: {n} constraint{'s' * (n != 1)} {verb}"
    errors = sum(1 for d in report.diagnostics if d.severity.value == "error")
    what = f"{bad} of {n} constraints violated" if bad else f"{errors} analysis error(s)"
    return f"{style.error('FAIL')}: {name}: {what}"


def render_text(
    report: Report,
    sources: Mapping[str, str],
    *,
    style: Style = PLAIN,
    tables: bool = True,
) -> str:
    """The full text report: summary, diagnostics, constraint and latency tables."""
    out = [summary_line(report, style)]
    if report.diagnostics:
        out.append("")
        out.append(render_diagnostics(report.diagnostics, sources, style))
    if not tables:
        return "\n".join(out) + "\n"
    unit = report.sla.time_unit
    out.append("")
    out.append(
        style.bold(f"constraints (times in {unit}, counts per hyperperiod {report.hyperperiod})")
    )
    rows = [["", "name", "kind", "figures"]]
    for r in sorted(report.constraints, key=lambda r: r.ok):
        mark = "ok" if r.ok else "FAIL"
        if isinstance(r, LatencyResult):
            c = r.constraint
            bounds = " and ".join(
                b
                for b in (
                    f">= {c.min}" if c.min is not None else "",
                    f"<= {c.max}" if c.max is not None else "",
                )
                if b
            )
            fig = f"`{c.path.label}` latency {r.latency.min}..{r.latency.max} (required {bounds})"
        else:
            fig = (
                f"at `{r.constraint.consumer}`: {r.violations}/{r.instances} instances violate, "
                f"max origin spread {r.max_spread} over {r.path_count} paths"
            )
        rows.append([mark, r.constraint.name, r.constraint.kind, fig])
    out.extend(_table(rows) if len(rows) > 1 else ["  (no constraints)"])
    out.append("")
    out.append(style.bold("dataflow latencies"))
    drows = [["dataflow", "min", "max", "placement", "steady from"]]
    # FMU configurations: also the age from the end of the producer's step (< 0: future).
    valued = any(d.value_age is not None for d in report.dataflows)
    if valued:
        drows[0].append("value age")
    for d in report.dataflows:
        row = [d.dataflow.label, str(d.min), str(d.max), d.rule.placement.value, str(d.steady_from)]
        if valued:
            row.append(f"{d.value_age[0]}..{d.value_age[1]}" if d.value_age else "-")
        drows.append(row)
    out.extend(_table(drows))
    if report.paths:
        out.append("")
        out.append(style.bold("path latencies"))
        prows = [["path", "min", "max", "worst case"]]
        for p in report.paths:
            prows.append([p.path.label, str(p.min), str(p.max), str(p.witness_max)])
        out.extend(_table(prows))
    chains = [
        (r.constraint.name, r.chain)
        for r in report.constraints
        if isinstance(r, LatencyResult) and r.chain is not None
    ]
    if chains:
        out.append("")
        out.append(style.bold("chain figures of the latency constraints (job chains [from, to])"))
        out.extend(chain_table(chains))
        out.extend(_two_measures(report))
    return "\n".join(out) + "\n"


def _two_measures(report: Report) -> list[str]:
    """One line for the first latency 0..0 beside its non-zero data age: why both are right.

    A latency ends where the consumer reads; a data age where the last job's
    output is overwritten, which adds that model's period and its processor's
    timestep (docs/semantics.md, section 8).
    """
    for r in report.constraints:
        if not isinstance(r, LatencyResult) or r.chain is None or r.latency.max != 0:
            continue
        last = r.constraint.path.consumer
        period = report.sla.model(last).period
        step = report.sea.processor_of(last).timestep
        if r.chain.max_data_age != r.latency.max + period + step:
            continue
        return [
            f"  latency 0..0 but max data age {r.chain.max_data_age} (`{r.constraint.name}`): "
            "the latency ends when the last model reads the data, the data age when that "
            f"model's output is overwritten: 0 + {period} (period of `{last}`) + {step} "
            f"(its processor's timestep) = {r.chain.max_data_age}; see docs/semantics.md, "
            "section 8"
        ]
    return []


def render(
    outcomes: Sequence[Outcome], sources: Mapping[str, str], options: RenderOptions = DEFAULT
) -> str:
    """The text report of a run: each mapping's report, then one summary line per mapping.

    With one mapping the summary line heads its report and the tables follow;
    with several the tables are left out and the summaries close the output.
    """
    style = Style(color=options.color)
    parts: list[str] = []
    several = len(outcomes) > 1
    shown: set[tuple[Diagnostic, ...]] = set()
    for o in outcomes:
        if options.quiet:
            continue
        if o.report is None:
            # A broken model fails every mapping with the same errors: say them once.
            if o.errors not in shown:
                shown.add(o.errors)
                parts.append(render_diagnostics(o.errors, sources, style) + "\n")
        else:
            parts.append(render_text(o.report, sources, style=style, tables=not several))
    if several or options.quiet or any(o.report is None for o in outcomes):
        parts.append(summaries(outcomes, style))
    return "\n".join(parts)


def summaries(outcomes: Sequence[Outcome], style: Style = PLAIN) -> str:
    """One line per mapping: its verdict, or how many input errors stopped it.

    A broken model file stops every mapping before it is read: one line names
    the model file and says that the mappings were not checked.
    """
    lines = []
    unread = [o for o in outcomes if o.report is None and o.model_failed]
    if unread:
        lines.append(_model_failed(unread, style))
    for o in outcomes:
        if o.report is None and o.model_failed:
            continue
        if o.report is None:
            n = len(o.errors)
            files = sorted({d.span.file for d in o.errors if d.span} or {o.mapping_file})
            where = ", ".join(files)
            lines.append(
                f"{style.error('ERROR')}: {o.mapping_file}: {n} input error{'s' * (n != 1)}"
                + (f" in {where}" if files != [o.mapping_file] else "")
            )
        else:
            lines.append(f"{o.mapping_file}: {summary_line(o.report, style)}")
    return "\n".join(lines) + "\n"


def _model_failed(unread: Sequence[Outcome], style: Style) -> str:
    model = unread[0].model_file
    n = len(unread[0].errors)
    files = sorted({d.span.file for d in unread[0].errors if d.span})
    where = "the model file" if files in ([], [model]) else ", ".join(files)
    mappings = [o.mapping_file for o in unread]
    skipped = (
        f"{mappings[0]} not checked"
        if len(mappings) == 1
        else f"{len(mappings)} mappings not checked: {', '.join(mappings)}"
    )
    return f"{style.error('ERROR')}: {model}: {n} input error{'s' * (n != 1)} in {where}; {skipped}"
