"""Drawing laid-out timeline panels with matplotlib: steps, boxes, arrows, axes, legends.

Called by :mod:`sla_sea.pictures.plot` only, once matplotlib is known to be
importable; every matplotlib import goes through :func:`mpl`, to keep the
checker free of it. It uses the object-oriented API with the Agg canvas, never
``pyplot``, so no display and no global backend state are involved.

A picture is a title, then one panel per highlighted violation (or one for
everything), each with its legend above it: the constraint and what is wrong,
then one line per arrow style, every line at most
:data:`~sla_sea.pictures.highlights.LEGEND_CHARS` characters; then the time
axis label and the legend every panel shares, with the order of every lane
whose boxes are not all named.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from typing import TYPE_CHECKING, Any

from sla_sea.optional import require
from sla_sea.pictures.fonts import DPI, text_px
from sla_sea.pictures.highlights import VIOLATION, Highlight, order_note, wrap
from sla_sea.pictures.layout import LEFT_IN, RIGHT_IN, Layout
from sla_sea.semantics.chain import Instance

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from sla_sea.pictures.panels import Panel
    from sla_sea.pictures.timeline import Step, Timeline

#: Font sizes (points): title, legends and axis labels, lane labels, ticks and names.
TITLE_PT = 11.0
LEGEND_PT = 9.0
LANE_PT = 9.0
TICK_PT = 8.0
#: Inches: a box's height, from one lane to the next (room for the arrows between
#: two lanes), and a line of legend text.
BOX_H_IN = 0.32
PITCH_IN = 0.72
LINE_IN = 0.165
#: Lane pitches above the top lane and below the bottom one (room for the arcs
#: between two instances of one lane).
Y_TOP = 0.7
Y_BOTTOM = 0.85


def mpl(module: str) -> Any:
    """``matplotlib.<module>`` through the one guard of optional imports (``sla_sea.optional``)."""
    return require(f"matplotlib.{module}", purpose="plotting", extra="plot")


def legend_lines(h: Highlight) -> tuple[list[str], list[tuple[str, list[str]]]]:
    """A highlight's header lines and, per entry, its style and lines (all wrapped)."""
    return wrap(h.label), [(e.style, wrap(e.text)) for e in h.entries]


def _legend_height(panel: Panel) -> float:
    lines = 0
    entries = 0
    for h in panel.highlights:
        head, rows = legend_lines(h)
        lines += len(head) + sum(len(r) for _, r in rows)
        entries += len(rows)
    return lines * LINE_IN + entries * 0.05 + 0.12


def _plot_height(panel: Panel) -> float:
    return PITCH_IN * (len(panel.lanes) - 1 + Y_TOP + Y_BOTTOM)


# Patches are added with `add_artist`, not `add_patch`: the limits are set by hand, and
# updating them for each patch took half of the drawing time.


def draw_steps(ax: Any, lay: Layout, box_h: float) -> None:
    rectangle = mpl("patches").Rectangle

    gap = 2 * lay.per_inch / DPI  # two pixels between consecutive steps
    for proc, left, right, parity in lay.steps:
        y = lay.lanes[proc]
        ax.add_artist(
            rectangle(
                (left + gap / 2, y - box_h * 0.62),
                max(right - left - gap, gap),
                box_h * 1.24,
                facecolor="#F2F2F2" if parity % 2 == 0 else "#E6E6E6",
                edgecolor="#9A9A9A",
                linewidth=0.6,
                zorder=0,
            )
        )


def draw_boxes(
    ax: Any, lay: Layout, steps: Sequence[Step], *, box_h: float, focus: Collection[Instance]
) -> None:
    fancy_box = mpl("patches").FancyBboxPatch

    for s in steps:
        for job in s.jobs:
            if job.instance not in lay.boxes:
                continue  # after the window's end
            x, y, w = lay.boxes[job.instance]
            hot = job.instance in focus
            pad = min(0.08 * w, lay.per_inch / DPI)
            ax.add_artist(
                fancy_box(
                    (x + pad, y - box_h / 2),
                    w - 2 * pad,
                    box_h,
                    boxstyle="round,pad=0,rounding_size=0",
                    facecolor="#FFFFFF" if hot else "#DCE9F5",
                    edgecolor=VIOLATION if hot else "#4A6A8A",
                    linewidth=2.2 if hot else 0.7,
                    zorder=2,
                )
            )
            if job.instance in lay.named:
                ax.text(
                    x + w / 2,
                    y,
                    job.model,
                    ha="center",
                    va="center",
                    fontsize=lay.name_pt,
                    zorder=3,
                    color="#102030",
                )


def draw_arrows(
    ax: Any, lay: Layout, highlights: Sequence[Highlight], *, box_h: float, lane_per_in: float
) -> int:
    """One arrow per edge of each highlight; how many were drawn.

    ``box_h`` and ``lane_per_in`` are in lane units (the y axis).
    """
    arrow = mpl("patches").FancyArrowPatch

    # Several arrows may end at one box: spread their heads along its edge.
    arriving: dict[Instance, int] = {}
    for h in highlights:
        for _, dst in dict.fromkeys(h.edges):
            arriving[dst] = arriving.get(dst, 0) + 1
    slot: dict[Instance, int] = {}
    drawn = 0
    for h in highlights:
        dashed = set(h.dashed)
        for src, dst in dict.fromkeys(h.edges):
            if src not in lay.boxes or dst not in lay.boxes:
                continue
            (xs, ys, ws), (xd, yd, wd) = lay.boxes[src], lay.boxes[dst]
            k = slot.get(dst, 0)
            slot[dst] = k + 1
            n = arriving[dst]
            dx_head = (k - (n - 1) / 2) * wd * min(0.18, 0.7 / n)
            if ys == yd:
                # Arc on the lane's outer side for the top lane, else below it:
                # arrows between lanes use the gap above, so the two never cross.
                side = 1.0 if ys == 0.0 else -1.0
                a = (xs + ws / 2, ys + side * box_h / 2)
                b = (xd + wd / 2 + dx_head, yd + side * box_h / 2)
                dist_in = max(abs(xd - xs) / lay.per_inch, 1e-6)
                rise_in = 0.25 + 0.04 * k
                style = f"arc3,rad={-side * min(0.6, rise_in / dist_in):.3f}"
            else:
                down = yd < ys
                a = (xs + ws / 2, ys - box_h / 2 if down else ys + box_h / 2)
                b = (xd + wd / 2 + dx_head, yd + box_h / 2 if down else yd - box_h / 2)
                # A slight bow, flatter for a long arrow, which then keeps to the middle
                # of the gap between the lanes instead of running along a lane's edge.
                slope = abs(b[1] - a[1]) / max(abs(b[0] - a[0]) / lay.per_inch * lane_per_in, 1e-6)
                style = f"arc3,rad={0.08 * min(1.0, 1.5 * slope):.3f}"
            ax.add_artist(
                arrow(
                    a,
                    b,
                    connectionstyle=style,
                    arrowstyle="-|>",
                    mutation_scale=11 if h.bold else 8,
                    linewidth=2.0 if h.bold else 0.9,
                    linestyle=(0, (4, 2)) if (src, dst) in dashed else "-",
                    color=h.color,
                    alpha=0.95 if h.bold else 0.7,
                    zorder=4 if h.bold else 1.5,
                    shrinkA=1,
                    shrinkB=1,
                )
            )
            drawn += 1
    return drawn


def _panel_legend(ax: Any, panel: Panel) -> None:
    """The panel's highlights above it: a header per highlight, a line per arrow style."""
    line = mpl("lines").Line2D

    handles: list[Any] = []
    labels: list[str] = []
    for h in panel.highlights:
        head, rows = legend_lines(h)
        width = 2.0 if h.bold else 0.9
        if not rows:
            handles.append(line([], [], color=h.color, linewidth=width))
            labels.append("\n".join(head))
            continue
        handles.append(line([], [], linestyle="none"))
        labels.append("\n".join(head))
        for style, text in rows:
            ls = {"solid": "-", "dashed": (0, (4, 2))}.get(style, "none")
            handles.append(line([], [], color=h.color, linewidth=width, linestyle=ls))
            labels.append("\n".join(text))
    ax.legend(
        handles,
        labels,
        loc="lower left",
        bbox_to_anchor=(0.0, 1.0),
        borderaxespad=0.15,
        borderpad=0.1,
        fontsize=LEGEND_PT,
        frameon=False,
        handlelength=2.6,
        labelspacing=0.3,
    )


def _axes(ax: Any, lay: Layout, timeline: Timeline, lanes: Sequence[str]) -> None:
    procs = [timeline.sea.processor(p) for p in lanes]
    ax.set_yticks(
        [lay.lanes[p.name] for p in procs],
        [f"{p.name}\nts={p.timestep}" + (f", phase={p.phase}" if p.phase else "") for p in procs],
    )
    ax.set_xticks([x for x, _ in lay.ticks], [t for _, t in lay.ticks])
    ax.tick_params(axis="x", labelsize=TICK_PT)
    ax.tick_params(axis="y", labelsize=LANE_PT, length=0)
    if lay.compressed:
        for x in lay.breaks:
            ax.text(
                x,
                0,
                "//",
                transform=ax.get_xaxis_transform(),
                ha="center",
                va="center",
                fontsize=TICK_PT,
                color="#606060",
                clip_on=False,
            )
    for side in ("top", "right", "left"):
        ax.spines[side].set_visible(False)


def _xlabel(timeline: Timeline, panel: Panel) -> str:
    unit = timeline.sla.time_unit
    if panel.layout.compressed:
        text = (
            f"logical time ({unit}), compressed: one column per step instant, not to scale "
            "(each // is a break); boxes run left to right within a step"
        )
    else:
        text = f"logical time ({unit}); boxes run left to right from each step's start"
    if panel.traced_only:
        text += "; only the instances on the traces are drawn (the window holds too many)"
    return text


def common_legend(timeline: Timeline, panels: Sequence[Panel]) -> list[tuple[str, str]]:
    """The shared legend's entries: (kind, text) with kind ``step``, ``focus`` or ``order``."""
    out = [("step", "one processor step (its timestep)")]
    if any(p.focus for p in panels):
        out.append(("focus", "first violating instance"))
    unnamed = {lane for p in panels for lane in p.layout.unnamed_lanes}
    for proc in timeline.sea.processors:
        note = order_note(proc.name, proc.order) if proc.name in unnamed else None
        if note is not None:
            out.append(("order", note))
    return out


def _common_legend(fig: Any, timeline: Timeline, panels: Sequence[Panel], left: float) -> None:
    patch = mpl("patches").Patch
    line = mpl("lines").Line2D

    handles: list[Any] = []
    labels: list[str] = []
    for kind, text in common_legend(timeline, panels):
        if kind == "step":
            handles.append(patch(facecolor="#F2F2F2", edgecolor="#9A9A9A"))
        elif kind == "focus":
            handles.append(patch(facecolor="#FFFFFF", edgecolor=VIOLATION, linewidth=2))
        else:
            handles.append(line([], [], linestyle="none"))
        labels.append("\n".join(wrap(text)))
    fig.legend(
        handles,
        labels,
        loc="lower left",
        bbox_to_anchor=(left, 0.05 / fig.get_figheight()),
        fontsize=LEGEND_PT,
        frameon=False,
        handlelength=2.6,
        labelspacing=0.3,
    )


def _widths_in(
    timeline: Timeline, panels: Sequence[Panel], title: str, xlabel: Sequence[str]
) -> tuple[float, float, float]:
    """Inches: left of the axes (the lane labels), the axes, and the whole picture, wide
    enough for every text, so that the picture is drawn at its size (no second,
    "tight" drawing pass to find the text's extent)."""
    x_min = min(p.layout.x_min for p in panels)
    x_max = max(p.layout.x_max for p in panels)
    shared = not panels[0].layout.compressed
    axis_in = max(
        (x_max - x_min) / p.layout.per_inch if shared else p.layout.axis_in for p in panels
    )
    lanes = {lane for p in panels for lane in p.lanes}
    left_in = max(LEFT_IN, max(text_px(lane, LANE_PT) for lane in lanes) / DPI + 0.2)
    lines = [line for p in panels for h in p.highlights for line in _all_lines(h)]
    lines += [line for _, text in common_legend(timeline, panels) for line in wrap(text)]
    handle_in = 0.55  # a legend's handle and the gap after it
    legend_in = max(text_px(line, LEGEND_PT) for line in lines) / DPI + handle_in
    label_in = max(text_px(line.strip(), LEGEND_PT) for line in xlabel) / DPI
    width_in = max(
        left_in + axis_in + RIGHT_IN,
        left_in + text_px(title, TITLE_PT) / DPI + 0.2,
        left_in + legend_in + 0.2,
        left_in + axis_in / 2 + label_in / 2 + 0.15,
    )
    return left_in, axis_in, width_in


def _all_lines(h: Highlight) -> list[str]:
    head, rows = legend_lines(h)
    return [*head, *(line for _, r in rows for line in r)]


def draw_figure(timeline: Timeline, panels: Sequence[Panel], title: str) -> Figure:
    """The whole picture: the title, the panels top to bottom, the shared legend."""
    figure_cls = mpl("figure").Figure
    x_min = min(p.layout.x_min for p in panels)
    x_max = max(p.layout.x_max for p in panels)
    shared = not panels[0].layout.compressed
    common = common_legend(timeline, panels)
    xlabel = wrap(_xlabel(timeline, panels[-1]))
    left_in, axis_in, width_in = _widths_in(timeline, panels, title, xlabel)
    bottom_in = sum(len(wrap(t)) for _, t in common) * LINE_IN + len(common) * 0.05 + 0.2
    bottom_in += (len(xlabel) - 1) * LINE_IN
    heights = [(_legend_height(p), _plot_height(p)) for p in panels]
    height_in = 0.45 + sum(a + b + 0.45 for a, b in heights) + bottom_in
    fig = figure_cls(figsize=(width_in, height_in), dpi=DPI)
    fig.text(
        left_in / width_in, 1 - 0.12 / height_in, title, fontsize=TITLE_PT, va="top", gid="title"
    )
    top = height_in - 0.45
    for panel, (legend_in, plot_in) in zip(panels, heights, strict=True):
        top -= legend_in
        lay = panel.layout
        own_in = axis_in if shared else lay.axis_in
        ax = fig.add_axes(
            (
                left_in / width_in,
                (top - plot_in) / height_in,
                own_in / width_in,
                plot_in / height_in,
            )
        )
        n = len(panel.lanes)
        y_top, y_bottom = Y_TOP, -(n - 1) - Y_BOTTOM
        ax.set_xlim(x_min if shared else lay.x_min, x_max if shared else lay.x_max)
        ax.set_ylim(y_bottom, y_top)
        lane_per_in = (y_top - y_bottom) / plot_in
        box_h = BOX_H_IN * lane_per_in
        draw_steps(ax, lay, box_h)
        draw_boxes(ax, lay, panel.steps, box_h=box_h, focus=panel.focus)
        draw_arrows(ax, lay, panel.highlights, box_h=box_h, lane_per_in=lane_per_in)
        _axes(ax, lay, timeline, panel.lanes)
        _panel_legend(ax, panel)
        top -= plot_in + 0.45
    fig.axes[-1].set_xlabel("\n".join(line.strip() for line in xlabel), fontsize=LEGEND_PT)
    _common_legend(fig, timeline, panels, left_in / width_in - 0.01)
    out: Figure = fig
    return out
