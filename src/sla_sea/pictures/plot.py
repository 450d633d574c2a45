"""Timeline pictures: the predicted execution drawn like the paper's Figs. 14 and 15.

One lane per processor, one box per model instance in its order inside the
step, shaded steps (a step lasts the processor's timestep), and arrows from
each read to the producer instance it reads. By default every violated
constraint is drawn at its first violating instance
(:mod:`sla_sea.pictures.highlights`): one constraint alone in one panel with
every processor; several in one panel each, stacked on one time axis, each
with the processors its arrows touch, so that the arrows of two constraints
never share a box. When everything holds the title says so.

The picture is estimated before anything is enumerated or drawn
(:mod:`sla_sea.pictures.density`): too many boxes, or boxes too narrow to
read, raise :class:`PlotError` with the options that would draw a readable one.

The time axis is linear (see :mod:`sla_sea.pictures.layout`); an idle-time
compression is an explicit option, drawn as a broken axis. Drawing is
:mod:`sla_sea.pictures.draw`'s, the only module that imports matplotlib.
"""

from __future__ import annotations

import io
from collections.abc import Iterator, Sequence
from dataclasses import replace
from math import ceil
from typing import TYPE_CHECKING, Any

from sla_sea.analysis.contract import constraint_to_dict
from sla_sea.analysis.report import Report
from sla_sea.analysis.verdicts import LatencyResult
from sla_sea.model import Path
from sla_sea.optional import require
from sla_sea.pictures.draw import draw_figure, mpl
from sla_sea.pictures.highlights import PALETTE, violation_highlight
from sla_sea.pictures.layout import MAX_WIDTH_PX
from sla_sea.pictures.panels import MAX_COLUMNS, Drawn, Planner, Window

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from sla_sea.pictures.timeline import Timeline

__all__ = [
    "MAX_COLUMNS",
    "MAX_PANELS",
    "PlotError",
    "default_constraints",
    "figure_bytes",
    "plot_timeline",
    "render_timeline",
]

#: The most panels of one picture (one per violated constraint).
MAX_PANELS = 12
#: The last instant a picture places exactly: its coordinates are doubles, whose
#: spacing stays below 1/1024 of a tick up to here (past 2**53 boxes collapse).
MAX_TIME = 2**42


class PlotError(ValueError):
    """The picture cannot be drawn as asked (unknown constraint, empty or unreadable window)."""


def _report(timeline: Timeline) -> Report:
    if timeline.report is not None:
        return timeline.report
    from sla_sea.analysis.checker import check  # noqa: PLC0415 - only when a constraint is drawn

    return check(timeline.sla, timeline.sea)


def default_constraints(report: Report) -> list[str]:
    """Every violated constraint, in the order of the SLA."""
    return [r.constraint.name for r in report.constraints if not r.ok]


def _collect(
    report: Report | None, names: Sequence[str], paths: Sequence[Path], colors: Iterator[str]
) -> Drawn:
    drawn = Drawn([], [], [])
    for name in names:
        assert report is not None
        r = next((r for r in report.constraints if r.constraint.name == name), None)
        if r is None:
            known = ", ".join(f"`{r.constraint.name}`" for r in report.constraints) or "none"
            msg = f"no constraint `{name}` was checked (known: {known})"
            raise PlotError(msg)
        if isinstance(r, LatencyResult):
            got = None if r.ok else violation_highlight(constraint_to_dict(r))
            kept, steady = [r.constraint.path], r.latency.steady_from
        else:
            got = (
                None
                if r.first is None
                else violation_highlight(constraint_to_dict(r), next(colors))
            )
            kept, steady = list(r.paths), r.steady_from
        if got is not None:
            drawn.bold.append(got)
        else:
            drawn.lazy.extend(
                (p, f"{name}: reads along {p.label} (holds)", next(colors)) for p in kept
            )
            drawn.steady.append(steady)
    if len(drawn.bold) > MAX_PANELS:
        drawn.left_out = len(drawn.bold) - MAX_PANELS
        drawn.bold = drawn.bold[:MAX_PANELS]
    drawn.lazy.extend((p, f"reads along {p.label}", next(colors)) for p in paths)
    return drawn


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


def _outside(drawn: Drawn, start: int, stop: int) -> None:
    """A violation the chosen window leaves out says so, and where it is, in its legend.

    Its arrows and its red box are not drawn: the legend must not describe them as if
    they were there (`--from 100 --to 140` on Fig. 9 showed "C@10 combines ..." and no
    arrow). The violation repeats; leaving out the window draws the first one.
    """
    for k, (h, first) in enumerate(drawn.bold):
        if not any(start <= i.time < stop for i in h.instances | {first}):
            note = f" (not drawn: outside [{start}, {stop}); leave out --from/--to)"
            drawn.bold[k] = (replace(h, label=h.label + note), first)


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
    width_px: float = MAX_WIDTH_PX,
) -> Figure:
    """Draw ``timeline`` between logical times ``start`` and ``stop``.

    ``constraints`` names latency or coincidence constraints: a violated one
    is drawn at its first violating instance (a latency: its worst chain), a
    kept one as the reads along its paths. With ``constraints=None`` every
    violated constraint is drawn (none when ``paths`` are given); several
    violations are drawn in one panel each (at most :data:`MAX_PANELS`), on one
    time axis, each with only the processors it touches. ``paths`` draws, for
    every job of each path's models in the window, an arrow from the producer
    instance it reads. Without ``start``/``stop`` the window covers the drawn
    instances (or the first hyperperiod, at most ``MAX_COLUMNS`` base steps),
    and reaches as far as their boxes do. ``involved_only`` shows only the lanes
    that a drawn arrow touches; ``compress`` gives every step instant one
    column (a broken axis) instead of a linear time axis. ``width_px`` caps
    the picture's width.

    Raises:
        PlotError: an unknown constraint name, a window without any step, or a
            picture too dense to read (the message names the options that help).
    """
    mpl("figure")  # matplotlib only on demand, and a clear error without it
    names = constraints
    report = _report(timeline) if names is None or names else None
    if names is None:
        assert report is not None
        names = default_constraints(report) if not paths else []
    planner = Planner(timeline, _collect(report, names, paths, iter(PALETTE * 64)), width_px)
    lo, hi = planner.default_window()
    win = Window(
        lo if start is None else start, hi if stop is None else stop, compress, involved_only
    )
    if win.stop <= win.start:
        msg = f"empty window: --from {win.start} is not before --to {win.stop}"
        raise PlotError(msg)
    if win.stop > MAX_TIME:
        unit = timeline.sla.time_unit
        msg = (
            f"the window [{win.start}, {win.stop}) ends past {MAX_TIME} {unit}, the last"
            " instant a picture places exactly; the schedule repeats every hyperperiod, so"
            " an earlier window with the same phase shows the same steps"
        )
        raise PlotError(msg)
    if start is not None or stop is not None:
        _outside(planner.drawn, win.start, win.stop)
    got = planner.plan(win)
    if isinstance(got, str) and start is None and stop is None and not compress:
        # The window was ours to choose: the longest readable one, or, around
        # violations, the same window compressed or reduced to the traces.
        other = planner.fallback(win) if planner.drawn.bold else planner.shorter(win)
        if other is not None:
            win, got = other
    if isinstance(got, str):
        given = start is not None or stop is not None
        raise PlotError(planner.refusal(win, got, given=given))
    if stop is None:
        win, got = planner.reach(win, got)
    lay = got[0].layout
    shown_stop = win.stop if lay.compressed else max(win.stop, ceil(lay.x_max))
    text = title or _title(timeline, report, win.start, shown_stop)
    if planner.drawn.left_out:
        total = MAX_PANELS + planner.drawn.left_out
        text += (
            f" (the first {MAX_PANELS} of {total} violated constraints; "
            "--constraint NAME draws any other)"
        )
    return draw_figure(timeline, got, text)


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
        fig.savefig(buf, format=fmt, metadata=meta)
    return buf.getvalue()
