"""Where a timeline picture puts things: time axis, lanes, boxes, ticks, names.

Pure arithmetic, no matplotlib; ``sla plot`` and the HTML report's SVG both
place their pictures here. The default axis is linear: a step of a processor
spans its timestep and the instances it runs are boxes placed left to right
from the step's start. Each lane's boxes share one width, its timestep over
the most jobs one of its steps runs, so that a busy step fills its timestep
and a lightly loaded processor gets wide boxes.

Names are written across their box, never upwards, and only where the box is
wide enough for them. When a lane is too busy for every name, the instances
the drawn arrows touch (the *emphasis*) get boxes as wide as their names, the
other boxes of the lane narrow to make room (unnamed: the picture lists the
lane's order beside it), if the picture stays within its width; else every
box keeps its lane's width and names stay where they fit. The axis ends at the
window's end, or as far past it as an emphasised box reaches (drawn whole);
any other box is cut there, like its step.

With ``compress=True`` every instant at which some processor steps gets a
column as wide as its busiest step instead, which keeps boxes legible over
long, mostly idle windows; the picture then marks every column boundary as an
axis break, since equal widths no longer mean equal durations.

:attr:`Layout.narrowest_px` is the width of the narrowest box: below
:data:`MIN_BOX_PX` the boxes merge into bars and the picture is not drawn
(:mod:`sla_sea.pictures.density` says so before any drawing).
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from sla_sea.pictures.fonts import DPI, NAME_PT, name_px
from sla_sea.semantics.chain import Instance
from sla_sea.semantics.clock import gcd_of

if TYPE_CHECKING:
    from sla_sea.pictures.timeline import Step

#: The widest picture drawn, in pixels (at :data:`~sla_sea.pictures.fonts.DPI`).
MAX_WIDTH_PX = 2000
#: Wanted width of one box when names cannot all be written, and the fewest pixels
#: between tick labels.
BOX_PX = 16.0
TICK_GAP_PX = 48.0
#: A box narrower than this is not readable (boxes merge into a bar).
MIN_BOX_PX = 4.0
#: Width of the unnamed boxes a busy lane narrows to make room for the named ones.
THIN_PX = 5.0
#: Inches outside the time axis: lane labels on the left, a margin on the right.
LEFT_IN = 1.3
RIGHT_IN = 0.3
MIN_AXIS_IN = 4.5


@dataclass(frozen=True, slots=True)
class Layout:
    """Positions in data units (time for a linear axis, columns for a compressed one)."""

    start: int
    stop: int
    x_min: float
    x_max: float
    lanes: dict[str, float]
    #: Left x, lane y and width of every instance drawn.
    boxes: dict[Instance, tuple[float, float, float]]
    #: Processor, left x, right x and parity (for alternate shading) of every step.
    steps: tuple[tuple[str, float, float, int], ...]
    ticks: tuple[tuple[float, str], ...]
    #: x of the axis breaks (compressed axis only).
    breaks: tuple[float, ...]
    #: Data units per inch of the time axis, and the axis width in inches.
    per_inch: float
    axis_in: float
    #: The instances whose boxes carry their model's name (written across).
    named: frozenset[Instance]
    #: Lanes with at least one unnamed box (the picture lists their order).
    unnamed_lanes: tuple[str, ...]
    #: Pixels of the narrowest box.
    narrowest_px: float
    compressed: bool

    @property
    def px_per_unit(self) -> float:
        return DPI / self.per_inch

    @property
    def name_pt(self) -> float:
        return NAME_PT


def base_step(steps: Sequence[Step], timesteps: dict[str, int]) -> int:
    """The gcd of the drawn steps' timesteps and instants (phased processors included)."""
    return gcd_of(v for s in steps for v in (timesteps[s.processor], s.time))


def axis_px(width_px: float = MAX_WIDTH_PX) -> float:
    """Pixels of the time axis in a picture ``width_px`` wide."""
    return width_px - (LEFT_IN + RIGHT_IN) * DPI


def lane_slots(steps: Sequence[Step], timesteps: dict[str, int]) -> dict[str, float]:
    """Each lane's box width in time units: its timestep over its busiest step's jobs."""
    slot: dict[str, float] = {}
    for s in steps:
        w = timesteps[s.processor] / max(len(s.jobs), 1)
        slot[s.processor] = min(slot.get(s.processor, w), w)
    return slot


def _thin(budget: float, wide: Sequence[float], n: int) -> float:
    """The width of the ``n - len(wide)`` other boxes of a step of ``budget`` pixels
    whose named boxes need ``wide`` pixels (a named box never narrower than the others)."""
    need = sorted(wide, reverse=True)
    for m in range(len(need) + 1):
        if m == n:
            return float("inf")
        u = (budget - sum(need[:m])) / (n - m)
        if m == len(need) or need[m] <= u:
            return u
    return 0.0  # unreachable: the last m returns


@dataclass(frozen=True, slots=True)
class _Need:
    """Pixels per time unit each way of writing the names needs."""

    every_name: float
    emphasis: float | None
    uniform: float


def _needs(
    steps: Sequence[Step],
    timesteps: dict[str, int],
    slot: dict[str, float],
    emph: Collection[Instance],
) -> _Need:
    every = max((name_px(j.model) / slot[s.processor] for s in steps for j in s.jobs), default=0.0)
    emphasis: float | None = None
    if emph:
        emphasis = 0.0
        for s in steps:
            wide = [max(name_px(j.model), THIN_PX) for j in s.jobs if j.instance in emph]
            px = sum(wide) + (len(s.jobs) - len(wide)) * THIN_PX
            emphasis = max(emphasis, px / timesteps[s.processor])
    uniform = BOX_PX / min(slot.values(), default=1.0)
    return _Need(every, emphasis, uniform)


def choose_scale(
    steps: Sequence[Step],
    timesteps: dict[str, int],
    span: float,
    *,
    emphasis: Collection[Instance] = (),
    width_px: float = MAX_WIDTH_PX,
    min_width_px: float | None = None,
) -> float:
    """Pixels per time unit of a linear axis over ``span``: every name written if the
    width allows, else the emphasised ones, else boxes of :data:`BOX_PX` (the width
    cap wins). A short window is stretched to ``min_width_px`` (default
    :data:`MIN_AXIS_IN`) rather than drawn tiny."""
    need = _needs(steps, timesteps, lane_slots(steps, timesteps), emphasis)
    cap = axis_px(width_px) / span
    floor = (MIN_AXIS_IN * DPI if min_width_px is None else axis_px(min_width_px)) / span
    if need.every_name <= cap:
        s = need.every_name
    elif need.emphasis is not None and need.emphasis <= cap:
        s = need.emphasis
    else:
        s = min(need.uniform, cap)
    return max(s, min(floor, cap))


def layout(
    steps: Sequence[Step],
    timesteps: dict[str, int],
    lanes: Sequence[str],
    *,
    start: int,
    stop: int,
    compress: bool = False,
    emphasis: Collection[Instance] = (),
    scale: float | None = None,
    width_px: float = MAX_WIDTH_PX,
    min_width_px: float | None = None,
) -> Layout:
    """Place ``steps`` (already limited to the drawn ``lanes``) over ``[start, stop)``.

    ``emphasis`` names the instances to name first; ``scale`` (pixels per
    time unit) overrides :func:`choose_scale`, so that several panels share one axis.
    """
    lane_y = {name: float(-i) for i, name in enumerate(lanes)}
    if compress:
        return _compressed(steps, timesteps, lane_y, (start, stop), (width_px, min_width_px))
    slot = lane_slots(steps, timesteps)
    span = _reach(steps, slot, stop, emphasis) - start
    s_px = scale or choose_scale(
        steps, timesteps, span, emphasis=emphasis, width_px=width_px, min_width_px=min_width_px
    )
    need = _needs(steps, timesteps, slot, emphasis)
    emph = emphasis if need.emphasis is not None and s_px >= need.emphasis * 0.999 else ()
    widths = _widths(steps, timesteps, slot, s_px, emph)
    placed: dict[Instance, tuple[float, float, float]] = {}
    for s in steps:
        x = float(s.time)
        for j in s.jobs:
            w = widths[j.instance] / s_px
            placed[j.instance] = (x, lane_y[s.processor], w)
            x += w
    # The axis ends at `stop`, or past it as far as an emphasised box reaches (drawn
    # whole); the other boxes end with the axis, like the steps.
    x_min = float(start)
    x_max = max([float(stop), *(x + w for i, (x, _, w) in placed.items() if i in emphasis)])
    boxes = {i: (x, y, min(w, x_max - x)) for i, (x, y, w) in placed.items() if x < x_max}
    rects = tuple(
        (
            s.processor,
            float(s.time),
            min(float(s.time + timesteps[s.processor]), x_max),
            s.time // timesteps[s.processor],
        )
        for s in steps
    )
    base = base_step(steps, timesteps)
    every = base
    for k in _nice():
        every = base * k
        if every * s_px >= TICK_GAP_PX + 6 * len(str(stop)):
            break
    first = -(-start // every) * every
    ticks = tuple((float(t), str(t)) for t in range(first, int(x_max) + 1, every))
    window = (start, stop, x_min, x_max)
    # A box cut by the axis' end is no narrower for that: its width is its lane's.
    narrowest = min((placed[i][2] * s_px for i in boxes), default=float("inf"))
    return _finish(
        steps,
        (boxes, rects, lane_y),
        ticks,
        (),
        window,
        s_px=s_px,
        compressed=False,
        narrowest=narrowest,
    )


def _reach(
    steps: Sequence[Step], slot: dict[str, float], stop: int, emphasis: Collection[Instance]
) -> float:
    """How far the emphasised boxes reach at their lanes' widths (they are drawn whole)."""
    reach = float(stop)
    for s in steps:
        last = max((k for k, j in enumerate(s.jobs) if j.instance in emphasis), default=-1)
        reach = max(reach, s.time + (last + 1) * slot[s.processor])
    return reach


def _widths(
    steps: Sequence[Step],
    timesteps: dict[str, int],
    slot: dict[str, float],
    s_px: float,
    emphasis: Collection[Instance],
) -> dict[Instance, float]:
    """Pixels of every box: its lane's width, or, with an emphasis, named boxes as wide
    as their names and the lane's others as wide as its tightest step leaves them."""
    thin: dict[str, float] = {p: w * s_px for p, w in slot.items()}
    if emphasis:
        for s in steps:
            wide = [name_px(j.model) for j in s.jobs if j.instance in emphasis]
            u = _thin(timesteps[s.processor] * s_px, wide, len(s.jobs))
            thin[s.processor] = min(thin[s.processor], u)
    out: dict[Instance, float] = {}
    for s in steps:
        u = thin[s.processor]
        for j in s.jobs:
            out[j.instance] = max(name_px(j.model), u) if j.instance in emphasis else u
    return out


def _compressed(
    steps: Sequence[Step],
    timesteps: dict[str, int],
    lane_y: dict[str, float],
    window: tuple[int, int],
    widths: tuple[float, float | None],
) -> Layout:
    start, stop = window
    width_px, min_width_px = widths
    gap = 0.5  # columns between two instants
    width: dict[int, int] = {}
    for s in steps:
        width[s.time] = max(width.get(s.time, 1), len(s.jobs))
    times = sorted(width)
    x0: dict[int, float] = {}
    x = 0.0
    for t in times:
        x0[t] = x
        x += width[t] + gap
    boxes: dict[Instance, tuple[float, float, float]] = {}
    rects: list[tuple[str, float, float, int]] = []
    for s in steps:
        ts = timesteps[s.processor]
        later = [u for u in times if u >= s.time + ts]
        right = x0[later[0]] - gap / 2 if later else x - gap / 2
        rects.append((s.processor, x0[s.time], right, s.time // ts))
        for j in s.jobs:
            boxes[j.instance] = (x0[s.time] + j.rank, lane_y[s.processor], 1.0)
    # One column per box: every name if the width allows, else boxes of BOX_PX.
    every = max((name_px(j.model) for s in steps for j in s.jobs), default=BOX_PX)
    cap = axis_px(width_px) / x
    s_px = every if every <= cap else min(BOX_PX, cap)
    floor = MIN_AXIS_IN * DPI if min_width_px is None else axis_px(min_width_px)
    s_px = max(s_px, min(floor / x, cap))
    keep = max(1, int(-(-TICK_GAP_PX // (s_px * min(width[t] + gap for t in times)))))
    ticks = tuple((x0[t], str(t)) for i, t in enumerate(times) if i % keep == 0)
    breaks = tuple(x0[t] - gap / 2 for t in times[1:])
    return _finish(
        steps,
        (boxes, tuple(rects), lane_y),
        ticks,
        breaks,
        (start, stop, -gap / 2, x),
        s_px=s_px,
        compressed=True,
    )


def _nice() -> list[int]:
    return [k * m for m in (1, 10, 100, 1000, 10_000, 100_000, 1_000_000) for k in (1, 2, 5)]


_Placed = tuple[
    dict[Instance, tuple[float, float, float]],
    tuple[tuple[str, float, float, int], ...],
    dict[str, float],
]


def _finish(
    steps: Sequence[Step],
    placed: _Placed,
    ticks: tuple[tuple[float, str], ...],
    breaks: tuple[float, ...],
    window: tuple[int, int, float, float],
    *,
    s_px: float,
    compressed: bool,
    narrowest: float | None = None,
) -> Layout:
    boxes, rects, lane_y = placed
    start, stop, x_min, x_max = window
    job = {j.instance: (j.model, s.processor) for s in steps for j in s.jobs}
    named = frozenset(i for i, (_, _, w) in boxes.items() if w * s_px >= name_px(job[i][0]) - 0.01)
    unnamed = {job[i][1] for i in boxes if i not in named}
    return Layout(
        start=start,
        stop=stop,
        x_min=x_min,
        x_max=x_max,
        lanes=lane_y,
        boxes=boxes,
        steps=rects,
        ticks=ticks,
        breaks=breaks,
        per_inch=DPI / s_px,
        axis_in=(x_max - x_min) * s_px / DPI,
        named=named,
        unnamed_lanes=tuple(p for p in lane_y if p in unnamed),
        narrowest_px=(
            min((w * s_px for _, _, w in boxes.values()), default=float("inf"))
            if narrowest is None
            else narrowest
        ),
        compressed=compressed,
    )
