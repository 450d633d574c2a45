"""Drawing a laid-out timeline with matplotlib: steps, boxes, arrows, axis, legend.

Called by :mod:`sla_sea.pictures.plot` only, once matplotlib is known to be importable;
every matplotlib import is local to keep the checker free of it.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from typing import TYPE_CHECKING, Any

from sla_sea.optional import require
from sla_sea.pictures.layout import DPI, Highlight, Layout
from sla_sea.semantics.chain import Instance

if TYPE_CHECKING:
    from sla_sea.pictures.timeline import Step, Timeline

#: Latency violations and the first violating instances.
VIOLATION = "#C00000"


def mpl(module: str) -> Any:
    """``matplotlib.<module>`` through the one guard of optional imports (``sla_sea.optional``)."""
    return require(f"matplotlib.{module}", purpose="plotting", extra="plot")


def draw_steps(ax: Any, lay: Layout, box_h: float) -> None:
    rectangle = mpl("patches").Rectangle

    gap = 2 * lay.per_inch / DPI  # two pixels between consecutive steps
    for proc, left, right, parity in lay.steps:
        y = lay.lanes[proc]
        ax.add_patch(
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
    ax: Any,
    lay: Layout,
    steps: Sequence[Step],
    *,
    box_h: float,
    focus: Collection[Instance],
    named: Collection[Instance],
) -> None:
    fancy_box = mpl("patches").FancyBboxPatch

    rotation = 0 if lay.across else 90
    for s in steps:
        for job in s.jobs:
            x, y, w = lay.boxes[job.instance]
            hot = job.instance in focus
            pad = min(0.08 * w, lay.per_inch / DPI)
            ax.add_patch(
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
            if job.instance in named:
                ax.text(
                    x + w / 2,
                    y,
                    job.model,
                    rotation=rotation,
                    ha="center",
                    va="center",
                    fontsize=lay.name_pt,
                    zorder=3,
                    color="#102030",
                )


def draw_arrows(
    ax: Any, lay: Layout, highlights: Sequence[Highlight], *, box_h: float
) -> list[Any]:
    """One arrow per edge of each highlight; the legend handles of those drawn."""
    line = mpl("lines").Line2D
    arrow = mpl("patches").FancyArrowPatch

    handles: list[Any] = []
    # Several arrows may end at one box: spread their heads along its edge.
    arriving: dict[Instance, int] = {}
    for h in highlights:
        for _, dst in dict.fromkeys(h.edges):
            arriving[dst] = arriving.get(dst, 0) + 1
    slot: dict[Instance, int] = {}
    for h in highlights:
        width = 2.0 if h.bold else 0.9
        drawn = 0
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
                style = "arc3,rad=0.08"
            ax.add_patch(
                arrow(
                    a,
                    b,
                    connectionstyle=style,
                    arrowstyle="-|>",
                    mutation_scale=11 if h.bold else 8,
                    linewidth=width,
                    linestyle=(0, (4, 2)) if (src, dst) in dashed else "-",
                    color=h.color,
                    alpha=0.95 if h.bold else 0.7,
                    zorder=4 if h.bold else 1.5,
                    shrinkA=1,
                    shrinkB=1,
                )
            )
            drawn += 1
        if drawn:
            handles.append(line([], [], color=h.color, linewidth=width, label=h.label))
    return handles


def draw_axis(ax: Any, lay: Layout, timeline: Timeline, handles: list[Any], *, focus: bool) -> None:
    """Lane labels, time ticks, axis breaks, the axis label and the legend."""
    patch = mpl("patches").Patch

    handles = [
        *handles,
        patch(facecolor="#F2F2F2", edgecolor="#9A9A9A", label="one processor step (its timestep)"),
    ]
    if focus:
        handles.append(
            patch(
                facecolor="#FFFFFF",
                edgecolor=VIOLATION,
                linewidth=2,
                label="first violating instance",
            )
        )
    procs = [p for p in timeline.sea.processors if p.name in lay.lanes]
    ax.set_yticks(
        [lay.lanes[p.name] for p in procs],
        [f"{p.name}\nts={p.timestep}" + (f", phase={p.phase}" if p.phase else "") for p in procs],
    )
    ax.set_xticks([x for x, _ in lay.ticks], [t for _, t in lay.ticks])
    ax.tick_params(axis="x", labelsize=8)
    ax.tick_params(axis="y", labelsize=9, length=0)
    unit = timeline.sla.time_unit
    if lay.compressed:
        label = (
            f"logical time ({unit}), compressed: one column per step instant, not to scale "
            "(each // is a break); boxes run left to right within a step"
        )
        for x in lay.breaks:
            ax.text(
                x,
                0,
                "//",
                transform=ax.get_xaxis_transform(),
                ha="center",
                va="center",
                fontsize=7,
                color="#606060",
                clip_on=False,
            )
    else:
        label = f"logical time ({unit}); boxes run left to right from each step's start"
    if lay.sparse_names:
        label += "; models named on the drawn instances only"
    ax.set_xlabel(label, fontsize=9)
    for side in ("top", "right", "left"):
        ax.spines[side].set_visible(False)
    fig = ax.figure
    fig.legend(
        handles=handles,
        loc="lower left",
        bbox_to_anchor=(ax.get_position().x0, 0.05 / fig.get_figheight()),
        fontsize=8,
        frameon=False,
        ncol=1,
    )
