"""Where a timeline picture puts things: time axis, lanes, boxes, ticks.

Pure arithmetic, no matplotlib. The default axis is linear: a step of a
processor spans its timestep, and the instances it runs are boxes of one
common width placed left to right from the step's start. With
``compress=True`` every instant at which some processor steps gets a column
as wide as its busiest step instead, which keeps boxes legible over long,
mostly idle windows; the picture then marks every column boundary as an axis
break, since equal widths no longer mean equal durations.

The picture is at most :data:`MAX_WIDTH_PX` wide: when the boxes would be too
narrow for their names, the names are shrunk, then kept only on the instances
that a drawn arrow touches, and time ticks are thinned to stay apart.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from sla_sea.semantics.chain import Instance
from sla_sea.semantics.clock import gcd_of

if TYPE_CHECKING:
    from sla_sea.pictures.timeline import Step

#: Pixels per inch of the pictures, and the widest picture drawn.
DPI = 110
MAX_WIDTH_PX = 2000
#: Wanted width of one box (one model instance), and the fewest pixels between tick labels.
BOX_PX = 16.0
TICK_GAP_PX = 48.0
#: Font sizes (points) of the model names in boxes; below the least, names are omitted.
NAME_PT = 7.5
LEAST_NAME_PT = 5.0
#: Pixels per character of a name at NAME_PT, written across a box.
CHAR_PX = 6.2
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
    #: Font size of model names, whether only the touched instances are named,
    #: and whether names are written across the boxes (else upwards).
    name_pt: float
    sparse_names: bool
    across: bool
    compressed: bool


def base_step(steps: Sequence[Step], timesteps: dict[str, int]) -> int:
    """The gcd of the drawn steps' timesteps and instants (phased processors included)."""
    return gcd_of(v for s in steps for v in (timesteps[s.processor], s.time))


def layout(
    steps: Sequence[Step],
    timesteps: dict[str, int],
    lanes: Sequence[str],
    *,
    start: int,
    stop: int,
    compress: bool = False,
) -> Layout:
    """Place ``steps`` (already limited to the drawn ``lanes``) over ``[start, stop)``."""
    lane_y = {name: float(-i) for i, name in enumerate(lanes)}
    longest = max((len(j.model) for s in steps for j in s.jobs), default=1)
    if compress:
        return _compressed(steps, timesteps, lane_y, (start, stop), longest)
    slot = min(timesteps[s.processor] / max(len(s.jobs), 1) for s in steps)
    slot = min(slot, float(base_step(steps, timesteps)))
    boxes: dict[Instance, tuple[float, float, float]] = {}
    for s in steps:
        for j in s.jobs:
            boxes[j.instance] = (s.time + j.rank * slot, lane_y[s.processor], slot)
    # The axis reaches past `stop` if the last step's boxes do: they are drawn whole.
    x_min = float(start)
    x_max = max([float(stop), *(x + w for x, _, w in boxes.values())])
    per_px = _scale(slot, x_max - x_min, longest)
    rects: list[tuple[str, float, float, int]] = []
    for s in steps:
        ts = timesteps[s.processor]
        rects.append((s.processor, float(s.time), min(float(s.time + ts), x_max), s.time // ts))
    base = base_step(steps, timesteps)
    every = base
    for k in _nice():
        every = base * k
        if every / per_px >= TICK_GAP_PX + 6 * len(str(stop)):
            break
    first = -(-start // every) * every
    ticks = tuple((float(t), str(t)) for t in range(first, int(x_max) + 1, every))
    return _finish(
        (boxes, rects, lane_y),
        ticks,
        (),
        (start, stop, x_min, x_max),
        (per_px, slot),
        compressed=False,
        longest=longest,
    )


def _compressed(
    steps: Sequence[Step],
    timesteps: dict[str, int],
    lane_y: dict[str, float],
    window: tuple[int, int],
    longest: int,
) -> Layout:
    start, stop = window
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
    per_px = _scale(1.0, x, longest)
    keep = max(1, int(-(-TICK_GAP_PX * per_px // min(width[t] + gap for t in times))))
    ticks = tuple((x0[t], str(t)) for i, t in enumerate(times) if i % keep == 0)
    breaks = tuple(x0[t] - gap / 2 for t in times[1:])
    return _finish(
        (boxes, rects, lane_y),
        ticks,
        breaks,
        (start, stop, -gap / 2, x),
        (per_px, 1.0),
        compressed=True,
        longest=longest,
    )


def _nice() -> list[int]:
    return [k * m for m in (1, 10, 100, 1000, 10_000, 100_000) for k in (1, 2, 5)]


def _scale(slot: float, span: float, longest: int) -> float:
    """Data units per pixel: a box of ``slot`` is wide enough for a name written
    across it if the width cap allows, else :data:`BOX_PX` for a name written
    upwards, and narrower still over a long window (the cap wins).

    A short window is stretched to :data:`MIN_AXIS_IN` rather than drawn tiny.
    """
    axis_px = MAX_WIDTH_PX - (LEFT_IN + RIGHT_IN) * DPI
    across = _across_px(longest)
    want = across if span / slot * across <= axis_px else BOX_PX
    per_px = max(slot / want, span / axis_px)
    return min(per_px, span / (MIN_AXIS_IN * DPI))


def _across_px(longest: int) -> float:
    """Pixels a name of ``longest`` characters needs written across a box."""
    return longest * CHAR_PX + 8


_Placed = tuple[
    dict[Instance, tuple[float, float, float]],
    list[tuple[str, float, float, int]],
    dict[str, float],
]


def _finish(
    placed: _Placed,
    ticks: tuple[tuple[float, str], ...],
    breaks: tuple[float, ...],
    window: tuple[int, int, float, float],
    scale: tuple[float, float],
    *,
    compressed: bool,
    longest: int,
) -> Layout:
    boxes, rects, lane_y = placed
    per_px, slot = scale
    start, stop, x_min, x_max = window
    axis_in = (x_max - x_min) / (per_px * DPI)
    box_px = slot / per_px
    # A rotated name is about 2.1 px wide per point at DPI 110.
    name_pt = min(NAME_PT, (box_px - 2) / 2.1)
    sparse = name_pt < LEAST_NAME_PT
    across = box_px >= _across_px(longest)
    return Layout(
        start=start,
        stop=stop,
        x_min=x_min,
        x_max=x_max,
        lanes=lane_y,
        boxes=boxes,
        steps=tuple(rects),
        ticks=ticks,
        breaks=breaks,
        per_inch=per_px * DPI,
        axis_in=axis_in,
        name_pt=NAME_PT if across else max(name_pt, LEAST_NAME_PT),
        sparse_names=sparse and not across,
        across=across,
        compressed=compressed,
    )


def named(layout: Layout, touched: Collection[Instance]) -> set[Instance]:
    """The instances whose boxes carry their model's name."""
    if not layout.sparse_names:
        return set(layout.boxes)
    return {i for i in touched if i in layout.boxes}


@dataclass(frozen=True, slots=True)
class Highlight:
    """One legend entry: arrows in one colour, each a producer -> consumer instance pair."""

    label: str
    color: str
    edges: tuple[tuple[Instance, Instance], ...]
    bold: bool = False
    #: Edges drawn dashed (a coincidence's newest data).
    dashed: tuple[tuple[Instance, Instance], ...] = ()
