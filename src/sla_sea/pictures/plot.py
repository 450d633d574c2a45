"""Timeline pictures: the predicted execution drawn like the paper's Figs. 14 and 15.

One lane per processor, one box per model instance in its order inside the
step, shaded steps (a step lasts the processor's timestep), and arrows from
each read to the producer instance it reads. By default every violated
constraint is drawn at its first violating instance, one colour and one
legend entry per constraint: a coincidence as the reads that bring its oldest
data (solid) and its newest data (dashed), a latency as its worst chain, in
red, with the latency and the bound. When everything holds the title says so.

The time axis is linear (see :mod:`sla_sea.pictures.layout`); an idle-time
compression is an explicit option, drawn as a broken axis.

This is the only module that imports matplotlib; it uses the object-oriented
API with the Agg canvas, never ``pyplot``, so no display and no global backend
state are involved.
"""

from __future__ import annotations

import io
import textwrap
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, replace
from itertools import pairwise
from math import ceil
from typing import TYPE_CHECKING, Any

from sla_sea.analysis.coincidence import CoincidenceResult
from sla_sea.analysis.report import Report
from sla_sea.analysis.verdicts import LatencyResult
from sla_sea.model import Path
from sla_sea.optional import require
from sla_sea.pictures.draw import VIOLATION, draw_arrows, draw_axis, draw_boxes, draw_steps, mpl
from sla_sea.pictures.layout import DPI, LEFT_IN, RIGHT_IN, Highlight, Layout, layout, named
from sla_sea.semantics.chain import Instance, Trace
from sla_sea.semantics.clock import base_step

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from sla_sea.pictures.timeline import Timeline

#: Colours for constraints and paths (Okabe-Ito, distinguishable with colour blindness).
PALETTE = (
    "#0072B2",
    "#E69F00",
    "#009E73",
    "#CC79A7",
    "#56B4E9",
    "#D55E00",
    "#000000",
    "#8C564B",
    "#117733",
    "#882255",
    "#999933",
    "#44AA99",
)
#: Default window when nothing is drawn at a known instant: at most this many base steps.
MAX_COLUMNS = 64


class PlotError(ValueError):
    """The picture cannot be drawn as asked (unknown constraint, empty window)."""


def _coincidence_highlight(r: CoincidenceResult, color: str) -> Highlight:
    assert r.first is not None
    f = r.first
    lo = min(tr.origin.time for tr in f.traces)
    hi = max(tr.origin.time for tr in f.traces)
    # Paths through the same instances (e.g. two ports of one COM) draw the same
    # arrows: they are named together.
    merged: dict[tuple[Instance, ...], list[Trace]] = {}
    for tr in f.traces:
        merged.setdefault(tr.instances, []).append(tr)
    parts: list[str] = []
    solid: list[tuple[Instance, Instance]] = []
    dashed: list[tuple[Instance, Instance]] = []
    for instances, traces in merged.items():
        names = " | ".join(dict.fromkeys(tr.path.label for tr in traces))
        style = "solid" if instances[0].time == lo else "dashed" if instances[0].time == hi else ""
        tail = f", {style}" if style else ""
        parts.append(f"{instances[0]} via {names} (age {traces[0].latency}{tail})")
        if instances[0].time == lo:
            solid.extend(pairwise(instances))
        elif instances[0].time == hi:
            dashed.extend(pairwise(instances))
    label = (
        f"{r.constraint.name}: {f.consumer} reads "
        + "; ".join(parts)
        + f": spread {f.spread} > {r.constraint.tolerance}"
    )
    return Highlight(label, color, tuple(solid + dashed), bold=True, dashed=tuple(dashed))


def _latency_highlight(r: LatencyResult) -> Highlight:
    c = r.constraint
    too_long = c.max is not None and r.latency.max > c.max
    worst = r.latency.witness_max if too_long else r.latency.witness_min
    bound = f"> max {c.max}" if too_long else f"< min {c.min}"
    label = (
        f"{c.name}: {worst.path.label}, worst chain {worst.origin} -> {worst.consumer}: "
        f"latency {worst.latency} {bound}"
    )
    return Highlight(label, VIOLATION, tuple(pairwise(worst.instances)), bold=True)


def _path_highlight(
    timeline: Timeline, path: Path, color: str, *, start: int, stop: int, label: str
) -> Highlight:
    edges: list[tuple[Instance, Instance]] = []
    for job in timeline.jobs(start, stop):
        for hop in path.hops:
            if hop.consumer != job.model:
                continue
            for rd in job.reads:
                if rd.input == hop.input and rd.time is not None:
                    edges.append((Instance(hop.producer, rd.time), job.instance))
    return Highlight(label, color, tuple(edges))


def _report(timeline: Timeline) -> Report:
    if timeline.report is not None:
        return timeline.report
    from sla_sea.analysis.checker import check  # noqa: PLC0415 - only when a constraint is drawn

    return check(timeline.sla, timeline.sea)


def _result(report: Report, name: str) -> LatencyResult | CoincidenceResult:
    for r in report.constraints:
        if r.constraint.name == name:
            return r
    known = ", ".join(f"`{r.constraint.name}`" for r in report.constraints) or "none"
    msg = f"no constraint `{name}` was checked (known: {known})"
    raise PlotError(msg)


def default_constraints(report: Report) -> list[str]:
    """Every violated constraint, in the order of the SLA."""
    return [r.constraint.name for r in report.constraints if not r.ok]


@dataclass(slots=True)
class _Drawn:
    bold: list[Highlight]
    focus: list[Instance]
    lazy: list[tuple[Path, str]]
    #: First steady-state consumer instants of the kept constraints drawn.
    steady: list[int]


def _collect(
    report: Report | None, names: Sequence[str], paths: Sequence[Path], colors: Iterator[str]
) -> _Drawn:
    drawn = _Drawn([], [], [], [])
    for name in names:
        assert report is not None
        r = _result(report, name)
        if isinstance(r, CoincidenceResult) and r.first is not None:
            drawn.bold.append(_coincidence_highlight(r, next(colors)))
            drawn.focus.append(r.first.consumer)
        elif isinstance(r, LatencyResult) and not r.ok:
            h = _latency_highlight(r)
            drawn.bold.append(h)
            drawn.focus.append(h.edges[-1][1])
        elif isinstance(r, LatencyResult):
            p = r.constraint.path
            drawn.lazy.append((p, f"{name}: reads along {p.label} (holds)"))
            drawn.steady.append(r.latency.steady_from)
        else:
            drawn.lazy.extend((p, f"{name}: reads along {p.label} (holds)") for p in r.paths)
            drawn.steady.append(r.steady_from)
    drawn.lazy.extend((p, f"reads along {p.label}") for p in paths)
    return drawn


def _window(timeline: Timeline, drawn: _Drawn) -> tuple[int, int]:
    base = base_step(timeline.sea)
    instances = [i for h in drawn.bold for e in h.edges for i in e] + drawn.focus
    if instances:
        lo = min(i.time for i in instances)
        hi = max(i.time for i in instances)
        return (lo // base) * base, (hi // base + 1) * base
    stop = min(timeline.hyperperiod, MAX_COLUMNS * base)
    if drawn.steady:
        # Reach the first steady instance of each kept constraint: before it
        # some reads are of initial values, and draw no arrow.
        stop = max(stop, min((max(drawn.steady) // base + 1) * base, 4 * MAX_COLUMNS * base))
    return 0, stop


def _timesteps(timeline: Timeline) -> dict[str, int]:
    return {p.name: p.timestep for p in timeline.sea.processors}


def _title(timeline: Timeline, report: Report | None, start: int, stop: int) -> str:
    where = f"{timeline.sla.name} on {timeline.sea.name}"
    window = f"predicted execution [{start}, {stop}) {timeline.sla.time_unit}"
    if report is None:
        return f"{where}: {window}"
    n = len(report.constraints)
    bad = len(report.violated)
    if bad == 0:
        verdict = f"all {n} constraints hold" if n != 1 else "the constraint holds"
    else:
        verdict = f"{bad} of {n} constraints violated"
    return f"{where}: {verdict}; {window}"


def plot_timeline(
    timeline: Timeline,
    *,
    start: int | None = None,
    stop: int | None = None,
    paths: Sequence[Path] = (),
    constraints: Sequence[str] | None = None,
    title: str | None = None,
    involved_only: bool = False,
    compress: bool = False,
) -> Figure:
    """Draw ``timeline`` between logical times ``start`` and ``stop``.

    ``constraints`` names latency or coincidence constraints: a violated one
    is drawn at its first violating instance (a latency: its worst chain), a
    kept one as the reads along its paths. With ``constraints=None`` every
    violated constraint is drawn (none when ``paths`` are given). ``paths``
    draws, for every job of each path's models in the window, an arrow from
    the producer instance it reads. Without ``start``/``stop`` the window
    covers the drawn instances (or the first hyperperiod, at most
    ``MAX_COLUMNS`` base steps). ``involved_only`` shows only the lanes that a
    drawn arrow touches; ``compress`` gives every step instant one column
    (a broken axis) instead of a linear time axis.

    Raises:
        PlotError: an unknown constraint name, or a window without any step.
    """
    new_figure = mpl("figure").Figure  # matplotlib only on demand

    colors = iter(PALETTE * 64)
    names = constraints
    report = _report(timeline) if names is None or names else None
    if names is None:
        assert report is not None
        names = default_constraints(report) if not paths else []
    drawn = _collect(report, names, paths, colors)
    if start is None or stop is None:
        lo, hi = _window(timeline, drawn)
        start = lo if start is None else start
        stop = hi if stop is None else stop
    if stop <= start:
        msg = f"empty window: --from {start} is not before --to {stop}"
        raise PlotError(msg)
    highlights = drawn.bold + [
        _path_highlight(timeline, p, next(colors), start=start, stop=stop, label=label)
        for p, label in drawn.lazy
    ]
    touched = {i for h in highlights for e in h.edges for i in e} | set(drawn.focus)
    shown = [p.name for p in timeline.sea.processors]
    if involved_only:
        models = {i.model for i in touched}
        shown = [p.name for p in timeline.sea.processors if models & set(p.order)] or shown
    steps = [s for s in timeline.steps(start, stop) if s.processor in shown]
    if not steps:
        msg = f"no processor steps in [{start}, {stop})"
        raise PlotError(msg)
    lay = layout(steps, _timesteps(timeline), shown, start=start, stop=stop, compress=compress)
    # Legend lines no wider than the picture (8 pt text: about 5.6 px a character).
    chars = max(90, int((lay.axis_in + LEFT_IN) * DPI / 5.6))
    highlights = [
        replace(h, label=textwrap.fill(h.label, chars, subsequent_indent="    "))
        for h in highlights
    ]
    # Entries, and the extra lines of wrapped ones (set closer than entries).
    legend = (len(highlights) + 2, sum(h.label.count("\n") for h in highlights))
    fig, lane_per_in = _figure(new_figure, timeline, lay, legend)
    ax = fig.axes[0]
    box_h = _box_height(timeline, lay) * lane_per_in
    draw_steps(ax, lay, box_h)
    draw_boxes(ax, lay, steps, box_h=box_h, focus=drawn.focus, named=named(lay, touched))
    handles = draw_arrows(ax, lay, highlights, box_h=box_h)
    draw_axis(ax, lay, timeline, handles, focus=bool(drawn.focus))
    shown_stop = stop if lay.compressed else max(stop, ceil(lay.x_max))
    ax.set_title(title or _title(timeline, report, start, shown_stop), fontsize=11, loc="left")
    out: Figure = fig
    return out


def _box_height(timeline: Timeline, lay: Layout) -> float:
    """Inches: a name written across needs a line, one written upwards its length."""
    if lay.across:
        return 0.32
    longest = max(len(m.name) for m in timeline.sla.models)
    return max(0.45, 0.075 * longest * lay.name_pt / 7.5 + 0.2)


def _figure(
    figure_cls: Any, timeline: Timeline, lay: Layout, legend: tuple[int, int]
) -> tuple[Any, float]:
    """The figure and its time axes, sized in inches; and lane units per inch."""
    box_h_in = _box_height(timeline, lay)
    n_lanes = len(lay.lanes)
    legend_in = 0.2 * legend[0] + 0.135 * legend[1] + 0.1
    width_in = lay.axis_in + LEFT_IN + RIGHT_IN
    plot_h_in = box_h_in * 1.7 * n_lanes + 0.4
    height_in = plot_h_in + legend_in + 1.15
    fig = figure_cls(figsize=(width_in, height_in), dpi=DPI)
    ax = fig.add_axes(
        (
            LEFT_IN / width_in,
            (legend_in + 0.7) / height_in,
            lay.axis_in / width_in,
            plot_h_in / height_in,
        )
    )
    y_top, y_bottom = 0.95, -(n_lanes - 1) - 0.95
    ax.set_xlim(lay.x_min, lay.x_max)
    ax.set_ylim(y_bottom, y_top)
    return fig, (y_top - y_bottom) / plot_h_in


def render_timeline(timeline: Timeline, fmt: str = "png", **kwargs: Any) -> bytes:
    """The picture of :func:`plot_timeline` as ``png`` or ``svg`` bytes (reproducible)."""
    if fmt not in ("png", "svg"):
        msg = f"unknown picture format `{fmt}`: use png or svg"
        raise PlotError(msg)
    fig = plot_timeline(timeline, **kwargs)
    return figure_bytes(fig, fmt)


def figure_bytes(fig: Any, fmt: str) -> bytes:
    """``fig`` as png or svg bytes: no date, fixed SVG ids, the same bytes every time."""
    rc_context = require("matplotlib", purpose="plotting", extra="plot").rc_context
    mpl("backends.backend_agg").FigureCanvasAgg(fig)
    buf = io.BytesIO()
    meta: dict[str, Any] = {"Date": None} if fmt == "svg" else {"Software": None}
    with rc_context({"svg.hashsalt": "sla_sea", "svg.fonttype": "none"}):
        fig.savefig(buf, format=fmt, metadata=meta, bbox_inches="tight", pad_inches=0.15)
    return buf.getvalue()
