"""What a timeline picture highlights, and the words of its legend.

A violated constraint is drawn at its first violating instance, read from the
constraint's JSON form (:func:`sla_sea.analysis.contract.constraint_to_dict`),
so that ``sla plot`` and the HTML report draw and word it alike: a coincidence
in one colour, the reads bringing its oldest data solid and its newest data
dashed; a latency as its worst chain, in red, with its latency and the bound.

A legend entry is a short header (the constraint and what is wrong) and one
line per kind of arrow (what the solid and the dashed arrows bring), so that
no legend line carries the whole explanation. :func:`wrap` cuts the lines to
:data:`LEGEND_CHARS` characters.
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from itertools import pairwise
from typing import Any, Literal

from sla_sea.semantics.chain import Instance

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
#: Latency violations and the first violating instances.
VIOLATION = "#C00000"
#: The longest legend line, in characters (wrapped lines are indented).
LEGEND_CHARS = 96
#: The longest processor order a legend spells out for a lane's unnamed boxes.
MAX_ORDER_NOTE = 24

Edge = tuple[Instance, Instance]
Style = Literal["solid", "dashed", ""]


@dataclass(frozen=True, slots=True)
class Entry:
    """One line of a legend under its header: what arrows of one style bring.

    ``style`` is ``"solid"`` or ``"dashed"`` (the arrows it names), or ``""``
    for data no arrow draws (a coincidence's origins between the oldest and newest).
    """

    style: Style
    text: str


@dataclass(frozen=True, slots=True)
class Highlight:
    """Arrows in one colour, each a producer -> consumer instance pair, and their legend."""

    label: str
    color: str
    edges: tuple[Edge, ...]
    bold: bool = False
    #: Edges drawn dashed (a coincidence's newest data).
    dashed: tuple[Edge, ...] = ()
    entries: tuple[Entry, ...] = ()

    @property
    def instances(self) -> set[Instance]:
        return {i for e in self.edges for i in e}


def wrap(text: str, width: int = LEGEND_CHARS) -> list[str]:
    """``text``'s lines cut to ``width`` characters, continuations indented; never inside
    a name or an arrow (``->`` is no hyphen to break at)."""
    out: list[str] = []
    for line in text.split("\n"):
        lead = line[: len(line) - len(line.lstrip(" "))]
        out.extend(
            textwrap.wrap(
                line,
                width,
                subsequent_indent=lead + "    ",
                break_long_words=False,
                break_on_hyphens=False,
            )
            or [""]
        )
    return out


def order_note(processor: str, order: Sequence[str]) -> str | None:
    """The legend line naming, for a lane whose boxes are not all named, what its boxes
    are; None for an order too long to be a key to a box (:data:`MAX_ORDER_NOTE`)."""
    if len(order) > MAX_ORDER_NOTE:
        return None
    return f"order on {processor} (each step runs the models due): {', '.join(order)}"


def _instance(d: Mapping[str, Any]) -> Instance:
    return Instance(str(d["model"]), int(d["time"]))


def _chain(trace: Mapping[str, Any]) -> list[Instance]:
    return [_instance(i) for i in trace.get("instances", ())]


def _via(paths: Sequence[str]) -> str:
    return "via " + "\n  or ".join(paths)


def latency_highlight(constraint: Mapping[str, Any]) -> Highlight | None:
    """The worst chain: the longest if the maximum is broken, else the shortest."""
    fv = constraint.get("first_violation")
    if not isinstance(fv, Mapping) or not fv.get("instances"):
        return None
    hi, lo = constraint.get("bound_max"), constraint.get("bound_min")
    worst, bound = fv, ""
    if hi is not None and constraint.get("max") is not None and constraint["max"] > hi:
        worst, bound = constraint.get("witness_max") or fv, f" > max {hi}"
    elif lo is not None and constraint.get("min") is not None and constraint["min"] < lo:
        worst, bound = constraint.get("witness_min") or fv, f" < min {lo}"
    inst = _chain(worst)
    name = constraint.get("name", "")
    chain = " -> ".join(str(i) for i in inst)
    return Highlight(
        f"{name}: latency {worst.get('latency')}{bound}",
        VIOLATION,
        tuple(pairwise(inst)),
        bold=True,
        entries=(Entry("solid", f"worst chain {chain}, along {worst.get('path', '')}"),),
    )


def coincidence_highlight(constraint: Mapping[str, Any], color: str) -> Highlight | None:
    """The reads that bring the first violating instance its oldest and newest data."""
    fv = constraint.get("first_violation")
    if not isinstance(fv, Mapping) or not fv.get("origins"):
        return None
    origins = list(fv["origins"])
    times = [int(o["origin"]["time"]) for o in origins]
    lo, hi = min(times), max(times)
    # Paths through the same instances (two ports of one model) draw the same arrows.
    merged: dict[tuple[Instance, ...], list[Mapping[str, Any]]] = {}
    for o in origins:
        merged.setdefault(tuple(_chain(o["trace"])), []).append(o)
    entries: list[Entry] = []
    solid: list[Edge] = []
    dashed: list[Edge] = []
    for inst, group in sorted(merged.items(), key=lambda kv: kv[0][0].time if kv[0] else lo):
        paths = list(dict.fromkeys(str(o["path"]) for o in group))
        t = inst[0].time if inst else lo
        age = group[0]["trace"].get("latency")
        if t == lo:
            entries.append(Entry("solid", f"oldest data: {inst[0]} (age {age}) {_via(paths)}"))
            solid.extend(pairwise(inst))
        elif t == hi:
            entries.append(Entry("dashed", f"newest data: {inst[0]} (age {age}) {_via(paths)}"))
            dashed.extend(pairwise(inst))
        else:
            entries.append(Entry("", f"also {inst[0]} (age {age}, not drawn) {_via(paths)}"))
    consumer = Instance(str(constraint.get("consumer", "")), int(fv.get("time", 0)))
    label = (
        f"{constraint.get('name', '')}: {consumer} combines data whose origins spread "
        f"{fv.get('spread')} > tolerance {constraint.get('tolerance')}"
    )
    return Highlight(
        label, color, tuple(solid + dashed), bold=True, dashed=tuple(dashed), entries=tuple(entries)
    )


def violation_highlight(
    constraint: Mapping[str, Any], color: str = PALETTE[0]
) -> tuple[Highlight, Instance] | None:
    """The highlight of a violated constraint's JSON form, and its first violating instance."""
    if constraint.get("kind") == "latency":
        h = latency_highlight(constraint)
        if h is None:
            return None
        return h, h.edges[-1][1] if h.edges else _chain(constraint["first_violation"])[-1]
    h = coincidence_highlight(constraint, color)
    if h is None:
        return None
    fv = constraint["first_violation"]
    return h, Instance(str(constraint.get("consumer", "")), int(fv.get("time", 0)))
