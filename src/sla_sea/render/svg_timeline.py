"""The timeline of a violation as inline SVG, drawn without matplotlib.

The same picture as ``sla plot`` (the paper's Figs. 14 and 15), placed by the
same pure layout (:mod:`sla_sea.pictures.layout`) and highlighting the same
arrows (:mod:`sla_sea.pictures.highlights`): one lane per processor, a linear
time axis on which a step spans its processor's timestep (phased processors at
their real instants), one box per model instance in its order inside the step,
names written across the boxes wide enough for them, and arrows from each
read to the producer instance it reads. The picture is laid out for the width
of the report's column (:data:`WIDTH_PX`) and scales down with it.

Only what explains a violation is drawn: the lanes of the processors the
traces touch, the steps of the window they span and, when that window still
holds more than ``max_boxes`` instances (a large system), only the instances
on the traces. When the boxes of that window would be too narrow to read
(a trace spanning a long time), the axis is compressed instead: one column
per step instant, drawn as a broken axis. Every box carries a ``<title>``
(the browser's tooltip) naming the instance, what each of its inputs read and
from which instance.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass
from html import escape
from math import ceil

from sla_sea.pictures.density import arithmetic_count
from sla_sea.pictures.fonts import DPI
from sla_sea.pictures.highlights import Highlight
from sla_sea.pictures.layout import LEFT_IN, MIN_BOX_PX, RIGHT_IN, Layout, layout
from sla_sea.pictures.panels import traced_steps
from sla_sea.pictures.timeline import Job, Step, Timeline
from sla_sea.semantics.chain import Instance
from sla_sea.semantics.clock import base_step

#: Above this many instances in the window, only the instances on the traces are drawn.
MAX_BOXES = 120
#: Reads listed one by one in a box's tooltip.
MAX_TOOLTIP_READS = 12
#: The picture's width: the report's column (1280 px page, margins and borders).
WIDTH_PX = 1190.0
PX_PER_PT = DPI / 72
BOX_H = 30.0  # px: one line of names
LANE_GAP = 62.0  # px between the steps of two lanes: room for the arrows
TOP = 40.0
AXIS_H = 44.0


@dataclass(frozen=True, slots=True)
class Picture:
    """An SVG drawing and what the reader needs beside it."""

    svg: str
    arrows: tuple[Highlight, ...]
    shown: int
    hidden: int  # instances of the window left out (large systems)
    #: Lanes with unnamed boxes (too narrow for their names).
    unnamed_lanes: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class _Px:
    """The layout's data units turned into SVG pixels."""

    lay: Layout
    left: float  # x of the time axis origin
    scale: float  # px per time unit
    lanes: dict[str, float]  # lane centre y
    ys: dict[float, float]  # the layout's lane y -> lane centre y
    box_h: float
    font: float  # px of the names in the boxes

    def x(self, t: float) -> float:
        return self.left + (t - self.lay.x_min) * self.scale

    def box(self, i: Instance) -> tuple[float, float, float]:
        """Left x, centre y and width of ``i``'s box."""
        x, lane, w = self.lay.boxes[i]
        return self.x(x), self.ys[lane], w * self.scale


def _pixels(lay: Layout, lanes: Sequence[str], label_w: float) -> _Px:
    box_h = BOX_H
    pitch = 1.24 * box_h + LANE_GAP
    lane_y = {p: TOP + 0.62 * box_h + 6 + i * pitch for i, p in enumerate(lanes)}
    scale = DPI / lay.per_inch
    ys = {lay.lanes[p]: y for p, y in lane_y.items()}
    return _Px(lay, label_w, scale, lane_y, ys, box_h, lay.name_pt * PX_PER_PT)


def _lane_times(timeline: Timeline, lanes: Sequence[str], start: int, stop: int) -> list[int]:
    times: set[int] = set()
    for p in lanes:
        proc = timeline.sea.processor(p)
        first = proc.phase + -((proc.phase - start) // proc.timestep) * proc.timestep
        times.update(range(first, stop, proc.timestep))
    return sorted(times)


def _count(timeline: Timeline, lanes: Sequence[str], start: int, stop: int) -> int:
    """Instances of the lanes' models in ``[start, stop)``, counted without enumerating them."""
    return sum(
        arithmetic_count(m.offset, m.period, start, stop)
        for p in lanes
        for m in (timeline.sla.model(name) for name in timeline.sea.processor(p).order)
    )


#: Steps already computed, by instant and processor (the violations of one page share them).
StepCache = dict[tuple[int, str], Step]


def _steps(
    timeline: Timeline, lanes: Sequence[str], times: Sequence[int], cache: StepCache
) -> list[Step]:
    # One instant at a time: a wide window of a large system would step every processor.
    out: list[Step] = []
    for t in times:
        missing = {p for p in lanes if (t, p) not in cache}
        if missing:
            for st in timeline.steps(t, t + 1, processors=missing):
                cache[(t, st.processor)] = st
        out.extend(cache[(t, p)] for p in lanes if (t, p) in cache)
    return out


def _steps_svg(px: _Px) -> list[str]:
    out: list[str] = []
    h = 1.24 * px.box_h
    for proc, left, right, parity in px.lay.steps:
        x0, x1 = px.x(left) + 1, px.x(right) - 1
        shade = "s0" if parity % 2 == 0 else "s1"
        out.append(
            f'<rect class="{shade}" x="{x0:.1f}" y="{px.lanes[proc] - h / 2:.1f}" '
            f'width="{max(x1 - x0, 1):.1f}" height="{h:.1f}"/>'
        )
    return out


def _tooltip(job: Job, timeline: Timeline) -> str:
    proc = timeline.sea.processor(job.processor)
    phase = f", phase {proc.phase}" if proc.phase else ""
    step = f"step {job.time}, timestep {proc.timestep}{phase}"
    lines = [f"{job.instance} on {job.processor} ({step})"]
    lines.append(f"position {job.rank + 1} in the step")
    if job.reads:
        lines.append("reads:")
    for rd in job.reads[:MAX_TOOLTIP_READS]:
        src = "initial value" if rd.time is None else f"{rd.producer}.{rd.output}@{rd.time}"
        lines.append(f"  {rd.input} \u2190 {src}")
    if len(job.reads) > MAX_TOOLTIP_READS:
        lines.append(f"  ... and {len(job.reads) - MAX_TOOLTIP_READS} more inputs")
    return escape("\n".join(lines))


def _boxes_svg(
    timeline: Timeline, px: _Px, jobs: Sequence[Job], focus: set[Instance], names: set[Instance]
) -> list[str]:
    out: list[str] = []
    for j in jobs:
        if j.instance not in px.lay.boxes:
            continue  # after the window's end
        x, y, w = px.box(j.instance)
        pad = min(0.08 * w, 1.5)
        cls = "job hot" if j.instance in focus else "job"
        label = _label(px, x + w / 2, y, j.model) if j.instance in names else ""
        out.append(
            f'<g class="{cls}"><title>{_tooltip(j, timeline)}</title>'
            f'<rect x="{x + pad:.1f}" y="{y - px.box_h / 2:.1f}" width="{w - 2 * pad:.1f}" '
            f'height="{px.box_h:.1f}" rx="2"/>{label}</g>'
        )
    return out


def _label(px: _Px, cx: float, y: float, name: str) -> str:
    size = f'style="font-size:{px.font:.1f}px"'
    return f'<text {size} x="{cx:.1f}" y="{y + px.font * 0.35:.1f}">{escape(name)}</text>'


def _arrow_path(px: _Px, src: Instance, dst: Instance, k: int, n: int) -> str:
    (xs, ys, ws), (xd, yd, wd) = px.box(src), px.box(dst)
    a_x = xs + ws / 2
    b_x = xd + wd / 2 + (k - (n - 1) / 2) * wd * min(0.18, 0.7 / max(n, 1))
    if ys == yd:
        # Arcs over the top lane, under the others: lane-to-lane arrows use the gap above.
        side = -1.0 if ys == min(px.lanes.values()) else 1.0
        y = ys + side * px.box_h / 2
        rise = side * min(24 + 5 * k, 0.3 * abs(b_x - a_x) + 14)
        mid = (a_x + b_x) / 2
        return f"M{a_x:.1f},{y:.1f} Q{mid:.1f},{y + 2 * rise:.1f} {b_x:.1f},{y:.1f}"
    down = yd > ys
    a_y = ys + px.box_h / 2 if down else ys - px.box_h / 2
    b_y = yd - px.box_h / 2 if down else yd + px.box_h / 2
    dy = (b_y - a_y) * 0.55
    return (
        f"M{a_x:.1f},{a_y:.1f} C{a_x:.1f},{a_y + dy:.1f} "
        f"{b_x:.1f},{b_y - dy:.1f} {b_x:.1f},{b_y:.1f}"
    )


def _arrows_svg(px: _Px, arrows: Sequence[Highlight], uid: str) -> list[str]:
    out: list[str] = []
    arriving: dict[Instance, int] = {}
    for a in arrows:
        for _, dst in dict.fromkeys(a.edges):
            arriving[dst] = arriving.get(dst, 0) + 1
    slot: dict[Instance, int] = {}
    for i, a in enumerate(arrows):
        marker = f"{uid}-a{i}"
        out.append(
            f'<marker id="{marker}" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="4.5" '
            f'markerHeight="4.5" orient="auto-start-reverse"><path d="M0,0L10,5L0,10z" '
            f'fill="{a.color}"/></marker>'
        )
        dashed = set(a.dashed)
        for src, dst in dict.fromkeys(a.edges):
            if src not in px.lay.boxes or dst not in px.lay.boxes:
                continue
            k = slot.get(dst, 0)
            slot[dst] = k + 1
            d = _arrow_path(px, src, dst, k, arriving[dst])
            dash = ' stroke-dasharray="7 4"' if (src, dst) in dashed else ""
            tip = escape(f"{dst} reads {src}\n{a.label}")
            out.append(
                f'<path class="read" d="{d}" stroke="{a.color}"{dash} '
                f'marker-end="url(#{marker})"><title>{tip}</title></path>'
            )
    return out


def _caption(timeline: Timeline, lay: Layout) -> str:
    unit = timeline.sla.time_unit
    if lay.compressed:
        return (
            f"logical time ({unit}), compressed: one column per step instant, not to scale "
            "(each // is a break); boxes run left to right within a step"
        )
    return (
        f"logical time ({unit}); a step spans its timestep, boxes run left to right from its start"
    )


def _lane_note(timeline: Timeline, lane: str) -> str:
    """The timestep (and phase) written under the lane's name."""
    proc = timeline.sea.processor(lane)
    return f"ts={proc.timestep}" + (f", phase={proc.phase}" if proc.phase else "")


def _axis_svg(timeline: Timeline, px: _Px, lanes: Sequence[str], bottom: float) -> list[str]:
    lay = px.lay
    out = [
        f'<line class="axis" x1="{px.left:.1f}" y1="{bottom:.1f}" '
        f'x2="{px.x(lay.x_max):.1f}" y2="{bottom:.1f}"/>'
    ]
    for x, t in lay.ticks:
        out.append(
            f'<line class="axis" x1="{px.x(x):.1f}" y1="{bottom:.1f}" x2="{px.x(x):.1f}" '
            f'y2="{bottom + 4:.1f}"/><text class="tick" x="{px.x(x):.1f}" y="{bottom + 16:.1f}" '
            f'text-anchor="middle">{escape(t)}</text>'
        )
    out.extend(
        f'<text class="tick" x="{px.x(x):.1f}" y="{bottom + 4:.1f}" text-anchor="middle">//</text>'
        for x in lay.breaks
    )
    out.append(
        f'<text class="tick" x="{px.left:.1f}" y="{bottom + 34:.1f}">'
        f"{escape(_caption(timeline, lay))}</text>"
    )
    for p in lanes:
        ts = _lane_note(timeline, p)
        y = px.lanes[p]
        out.append(
            f'<text class="lane" x="{px.left - 10:.1f}" y="{y - 2:.1f}">{escape(p)}</text>'
            f'<text class="lane ts" x="{px.left - 10:.1f}" y="{y + 12:.1f}">{escape(ts)}</text>'
        )
    return out


def _window(timeline: Timeline, touched: Collection[Instance]) -> tuple[int, int]:
    base = base_step(timeline.sea)
    start = min(i.time for i in touched) // base * base
    return start, (max(i.time for i in touched) // base + 1) * base


def _layout(
    steps: Sequence[Step], timeline: Timeline, lanes: Sequence[str], window: tuple[int, int],
    touched: Collection[Instance],
) -> Layout:  # fmt: skip
    """The linear layout at the column's width; compressed when its boxes would be too narrow."""
    timesteps = {p.name: p.timestep for p in timeline.sea.processors}
    start, stop = window
    chars = max(max(len(p), len(_lane_note(timeline, p))) for p in lanes)
    # The layout's margins are sla plot's; the SVG's lane labels take label_w instead.
    width = WIDTH_PX - _label_width(chars) + LEFT_IN * DPI
    for compress in (False, True):
        lay = layout(
            steps, timesteps, lanes, start=start, stop=stop, compress=compress,
            emphasis=touched, width_px=width, min_width_px=width,
        )  # fmt: skip
        if lay.narrowest_px >= MIN_BOX_PX:
            break
    return lay


def _label_width(chars: int) -> float:
    return min(max(chars * 7.2 + 24, 80.0), 240.0)


def timeline_svg(
    timeline: Timeline,
    arrows: Sequence[Highlight],
    focus: Sequence[Instance],
    *,
    uid: str = "t",
    max_boxes: int = MAX_BOXES,
    cache: StepCache | None = None,
) -> Picture | None:
    """The SVG of the steps around ``arrows`` and ``focus`` (None when nothing to draw).

    ``uid`` prefixes the SVG's ids (several pictures share a page); ``cache``
    keeps computed steps for the next picture of the same timeline.
    """
    cache = {} if cache is None else cache
    touched = {i for a in arrows for e in a.edges for i in e} | set(focus)
    if not touched:
        return None
    start, stop = _window(timeline, touched)
    procs = {timeline.sea.processor_of(i.model).name for i in touched}
    lanes = [p.name for p in timeline.sea.processors if p.name in procs]
    for _ in range(2):
        total = _count(timeline, lanes, start, stop)
        if total > max_boxes:
            # Too many to read: only the instances on the traces, in the steps that run them.
            full = _steps(timeline, lanes, sorted({i.time for i in touched}), cache)
            steps = traced_steps(full, touched)
        else:
            times = _lane_times(timeline, lanes, start, stop)
            full = steps = _steps(timeline, lanes, times, cache)
        lay = _layout(steps, timeline, lanes, (start, stop), touched)
        if lay.compressed or lay.x_max <= stop:
            break
        # The traced boxes reach past the window: let every lane reach as far.
        base = base_step(timeline.sea)
        stop = ceil(lay.x_max / base) * base
    # Tooltips tell each instance's place in its real step, whatever the picture keeps.
    jobs = [j for st in full for j in st.jobs if j.instance in touched or full is steps]
    chars = max(max(len(p), len(_lane_note(timeline, p))) for p in lanes)
    label_w = _label_width(chars)
    px = _pixels(lay, lanes, label_w)
    bottom = max(px.lanes.values()) + 0.62 * px.box_h + 12
    shown_stop = stop if lay.compressed else max(stop, ceil(lay.x_max))
    title = (
        f"{timeline.sla.name} on {timeline.sea.name}: predicted execution "
        f"[{start}, {shown_stop}) {timeline.sla.time_unit}"
    )
    width = max(px.x(lay.x_max) + RIGHT_IN * DPI, WIDTH_PX)
    height = bottom + AXIS_H
    body = [
        *_steps_svg(px),
        *_boxes_svg(timeline, px, jobs, set(focus), set(lay.named)),
        *_arrows_svg(px, arrows, uid),
        *_axis_svg(timeline, px, lanes, bottom),
    ]
    svg = (
        f'<svg class="timeline" xmlns="http://www.w3.org/2000/svg" role="img" '
        f'width="{width:.0f}" height="{height:.0f}" '
        f'viewBox="0 0 {width:.0f} {height:.0f}">'
        f"<title>{escape(title)}</title>"
        f'<text class="stitle" x="{label_w:.1f}" y="18">{escape(title)}</text>'
        + "".join(body)
        + "</svg>"
    )
    return Picture(svg, tuple(arrows), len(jobs), max(total - len(jobs), 0), lay.unnamed_lanes)
