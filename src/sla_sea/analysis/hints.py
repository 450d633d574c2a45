"""The mapping changes that a ``help:`` proposes, and their verification.

A move that fixes one constraint can break another (a model moved next to a
consumer can leave its other readers one timestep late). Before the checker
prints a move it applies it to the mapping and re-checks every constraint the
move can change (the others keep their verdicts): the move is printed only if
the constraint it targets gets better and every constraint that held still
holds. A re-check takes milliseconds on real systems; a fixed budget of
re-checks per report keeps huge inputs fast.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace

from sla_sea.model import (
    Dataflow,
    LatencyConstraint,
    Processor,
    Sea,
    Sla,
    default_timestep,
)

#: Distinct moves re-checked per report; beyond it a move is not proposed.
MAX_VERIFIED = 8


@dataclass(frozen=True, slots=True)
class Move:
    """Put ``model`` just before (or after) ``anchor``, on ``anchor``'s processor."""

    model: str
    anchor: str
    before: bool = True

    def text(self, sea: Sea) -> str:
        """The move in the mapping's terms, as a ``help:`` prints it."""
        src = sea.processor_of(self.model).name
        dst = sea.processor_of(self.anchor).name
        side = "before" if self.before else "after"
        if src == dst:
            return f"put `{self.model}` {side} `{self.anchor}` on processor `{dst}`"
        return f"move `{self.model}` to processor `{dst}`, {side} `{self.anchor}`"


def apply_move(sla: Sla, sea: Sea, move: Move) -> Sea | None:
    """``sea`` with ``move`` done, or ``None`` if a written timestep no longer fits."""
    target = sea.processor_of(move.anchor).name
    procs: list[Processor] = []
    for p in sea.processors:
        order = [m for m in p.order if m != move.model]
        if p.name == target:
            i = order.index(move.anchor) + (0 if move.before else 1)
            order.insert(i, move.model)
        if tuple(order) == p.order:
            procs.append(p)
            continue
        times = tuple(v for m in order for v in (sla.model(m).period, sla.model(m).offset) if v)
        # An emptied processor keeps its timestep: it runs nothing either way.
        timestep = p.timestep if p.timestep_given or not order else default_timestep(times)
        if any(v % timestep for v in times):
            return None
        # Entry spans point into the original file: they no longer match the order.
        procs.append(replace(p, order=tuple(order), timestep=timestep, entry_spans=()))
    return replace(sea, processors=tuple(procs))


@dataclass(frozen=True, slots=True)
class Verdict:
    """What a move does to the system: accepted, or the constraints it breaks."""

    accepted: bool
    broken: tuple[str, ...] = ()
    #: Whether the move was re-checked at all (the budget may be spent).
    checked: bool = True
    #: Whether the mapping allows the move at all (a written timestep may not fit).
    possible: bool = True


#: Re-checks the named constraints under a mapping: the share of violating instances of each
#: one it could analyse (a constraint missing from the answer could not be).
Evaluate = Callable[[Sea, frozenset[str]], Mapping[str, float]]


def touched_dataflows(sla: Sla, old: Sea, new: Sea, model: str) -> set[Dataflow]:
    """The dataflows whose delay a move of ``model`` from ``old`` to ``new`` can change.

    A dataflow's delay depends on where its two ends run, their relative order
    and the producer's timestep: the moved model's own dataflows change, and
    every dataflow of a processor whose timestep changed (the gcd rule).
    Relative orders of the other models are kept by a move.
    """
    models = {model}
    for p in new.processors:
        if p.timestep != old.processor(p.name).timestep:
            models.update(p.order)
            models.update(old.processor(p.name).order)
    return {d for d in sla.dataflows if d.producer in models or d.consumer in models}


def _closure(sla: Sla, start: set[str], *, forward: bool) -> set[str]:
    seen = set(start)
    todo = list(start)
    while todo:
        m = todo.pop()
        for d in sla.outputs_of(m) if forward else sla.inputs_of(m):
            nxt = d.consumer if forward else d.producer
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


def touched_constraints(sla: Sla, hops: set[Dataflow]) -> frozenset[str]:
    """The constraints whose paths may cross a dataflow of ``hops`` (a superset).

    A `from:` group's paths all lie between its source and its consumer: it is
    touched if its source reaches some hop and some hop reaches its consumer
    (two graph searches per move, whatever the number of groups).
    """
    downstream = _closure(sla, {d.consumer for d in hops}, forward=True)
    upstream = _closure(sla, {d.producer for d in hops}, forward=False)
    out: set[str] = set()
    for c in sla.constraints:
        if isinstance(c, LatencyConstraint):
            hit = any(h in hops for h in c.path.hops)
        elif c.source is None:
            hit = any(h in hops for p in c.paths for h in p.hops)
        else:
            hit = c.source in upstream and c.consumer in downstream
        if hit:
            out.add(c.name)
    return frozenset(out)


class MoveVetter:
    """Decides, by re-checking, whether a move may be proposed."""

    def __init__(self, sla: Sla, sea: Sea, before: Mapping[str, float], evaluate: Evaluate) -> None:
        self._sla = sla
        self._sea = sea
        self._before = before
        self._evaluate = evaluate
        self._after: dict[Move, Mapping[str, float] | None] = {}

    def vet(self, move: Move, target: str) -> Verdict:
        """Accept ``move`` if ``target`` improves and nothing that held breaks."""
        if move not in self._after:
            if len(self._after) >= MAX_VERIFIED:
                return Verdict(accepted=False, checked=False)
            self._after[move] = self._recheck(move)
        after = self._after[move]
        if after is None:
            return Verdict(accepted=False, possible=False)
        broken = tuple(
            name
            for name, count in self._before.items()
            if count == 0 and after.get(name, 1) > 0 and name != target
        )
        improves = after.get(target, self._before.get(target, 0)) < self._before.get(target, 0)
        return Verdict(accepted=improves and not broken, broken=broken)

    def _recheck(self, move: Move) -> Mapping[str, float] | None:
        """Violation counts after ``move``; only the constraints it can change are re-run."""
        new = apply_move(self._sla, self._sea, move)
        if new is None:
            return None
        hops = touched_dataflows(self._sla, self._sea, new, move.model)
        names = touched_constraints(self._sla, hops)
        got = self._evaluate(new, names)
        # A re-run constraint missing from the answer could not be analysed: broken.
        return {**self._before, **{n: got.get(n, 1) for n in names}}

    def allocate_command(self) -> str:
        """The ``sla allocate`` command that repairs this mapping as a whole."""
        model = self._sla.file if not self._sla.file.startswith("<") else "MODEL"
        mapping = self._sea.file if not self._sea.file.startswith("<") else "MAPPING"
        return f"sla allocate {model} --near {mapping} -o repaired.yaml"
