"""Repair distance between two SEAs, and the edits an engineer would make.

Distance, compared lexicographically: first the models moved to another
processor, then the *order changes*: pairs of models that are on one processor
in both mappings and whose relative order differs.
"""

from __future__ import annotations

from dataclasses import dataclass

from sla_sea.model import Sea


@dataclass(frozen=True, slots=True)
class RepairDistance:
    moves: int
    flips: int


def distance(old: Sea, new: Sea) -> RepairDistance:
    """How far ``new`` is from ``old`` (moves, then order flips)."""
    moves = 0
    flips = 0
    for proc in old.processors:
        for m in proc.order:
            if new.processor_of(m).name != proc.name:
                moves += 1
        for i, a in enumerate(proc.order):
            for b in proc.order[i + 1 :]:
                if (
                    new.processor_of(a).name == proc.name
                    and new.processor_of(b).name == proc.name
                    and new.position(a) > new.position(b)
                ):
                    flips += 1
    return RepairDistance(moves, flips)


def moves(old: Sea, new: Sea) -> tuple[str, ...]:
    """The edits turning ``old`` into ``new``, as sentences (moves first, then reorderings)."""
    out: list[str] = []
    for proc in old.processors:
        for m in proc.order:
            dest = new.processor_of(m)
            if dest.name == proc.name:
                continue
            i = new.position(m)
            where = f"after `{dest.order[i - 1]}`" if i > 0 else "first"
            if i == 0 and len(dest.order) > 1:
                where = f"before `{dest.order[1]}`"
            out.append(f"move `{m}` from `{proc.name}` to `{dest.name}`, {where}")
    for proc in old.processors:
        for i, a in enumerate(proc.order):
            for b in proc.order[i + 1 :]:
                if (
                    new.processor_of(a).name == proc.name
                    and new.processor_of(b).name == proc.name
                    and new.position(a) > new.position(b)
                ):
                    out.append(f"put `{b}` before `{a}` on `{proc.name}`")
    return tuple(out)
