"""Explanations of violated constraints: which hop to blame, and a vetted move.

A violated latency names the hops of its worst trace and whether a move of a
model shortens it; a violated coincidence names the hop that makes the oldest
data older. A move is proposed only when a :class:`~sla_sea.analysis.hints.MoveVetter`
re-checked the system with it done and every other constraint still holds.
"""

from __future__ import annotations

from collections.abc import Iterator

from sla_sea.analysis.coincidence import CoincidenceResult, CoincidenceViolation
from sla_sea.analysis.hints import Move, MoveVetter, Verdict
from sla_sea.analysis.verdicts import LatencyResult
from sla_sea.diagnostics import Diagnostic, Label
from sla_sea.model import Dataflow, Sea, Sla
from sla_sea.semantics.chain import Trace
from sla_sea.semantics.readrule import Placement, placement
from sla_sea.source import Span


def explain(
    sla: Sla,
    sea: Sea,
    result: LatencyResult | CoincidenceResult,
    *,
    vetter: MoveVetter | None = None,
) -> Iterator[Diagnostic]:
    """The diagnostic of a violated constraint (nothing when it holds).

    With a ``vetter`` a proposed move is printed only if re-checking the
    system with it done keeps every other constraint (see :mod:`sla_sea.analysis.hints`);
    without one, no move is proposed.
    """
    if result.ok:
        return
    if isinstance(result, LatencyResult):
        yield _explain_latency(sla, sea, result, vetter)
    else:
        yield _explain_coincidence(sla, sea, result, vetter)


def _vetted(
    sea: Sea, moves: list[Move], target: str, vetter: MoveVetter | None
) -> tuple[str | None, list[str], str | None]:
    """(the first move that may be proposed, notes on a refused one, the fallback help).

    The moves are tried in order of preference; the first one that improves the
    target and keeps every other constraint is proposed. If none does, a note
    says what the first would break, and the help names the allocator.
    """
    moves = list(dict.fromkeys(moves))
    if not moves or vetter is None:
        return None, [], None
    verdicts: list[Verdict] = []
    for move in moves:
        verdict = vetter.vet(move, target)
        if verdict.accepted:
            return move.text(sea), _refusal(sea, moves[0], verdicts[:1]), None
        verdicts.append(verdict)
    fallback = f"`{vetter.allocate_command()}` searches for a mapping that keeps every constraint"
    return None, _refusal(sea, moves[0], verdicts[:1]), fallback


def _refusal(sea: Sea, move: Move, verdicts: list[Verdict]) -> list[str]:
    if not verdicts:
        return []
    v = verdicts[0]
    if not v.possible:
        return [
            f"{move.text(sea)} is not possible: the `timestep` written for that processor "
            f"does not divide the period or offset of `{move.model}`"
        ]
    if v.broken:
        more = f" and {len(v.broken) - 4} more" if len(v.broken) > 4 else ""
        return [f"{move.text(sea)} would break " + ", ".join(f"`{b}`" for b in v.broken[:4]) + more]
    if v.checked:
        return [f"{move.text(sea)} would not fix it"]
    return []


def _hop_labels(sla: Sla, sea: Sea, hops: tuple[Dataflow, ...]) -> list[Label]:
    # One label per mapping entry: the first hop that leaves a model explains it.
    labels: list[Label] = []
    seen: set[Span] = set()
    for hop in hops:
        span = sea.processor_of(hop.producer).entry_span(hop.producer)
        if span is None or span in seen:
            continue
        seen.add(span)
        labels.append(Label(span, describe_hop(sla, sea, hop)))
    return labels


def describe_hop(sla: Sla, sea: Sea, hop: Dataflow, where: Placement | None = None) -> str:
    """Why a hop has the delay it has, in the mapping's terms."""
    where = where or placement(sea, hop)
    p = sea.processor_of(hop.producer)
    c = sea.processor_of(hop.consumer)
    if where is Placement.BEFORE:
        return f"`{hop.producer}` runs before `{hop.consumer}` on processor `{p.name}`"
    if where is Placement.AFTER:
        if hop.producer == hop.consumer:
            return f"`{hop.producer}` reads its own previous output"
        return f"`{hop.producer}` runs after `{hop.consumer}` on processor `{p.name}`"
    return (
        f"`{hop.producer}` on `{p.name}` sends to `{hop.consumer}` on `{c.name}` "
        f"one timestep ({p.timestep}) late"
    )


def _explain_latency(sla: Sla, sea: Sea, r: LatencyResult, vetter: MoveVetter | None) -> Diagnostic:
    c = r.constraint
    lat = r.latency
    path = c.path.label
    if c.max is not None and lat.max > c.max:
        code = "E301"
        message = f"path `{path}` exceeds its max latency: {lat.max} > {c.max}"
        worst = lat.witness_max
        fix = f"raise `max` to at least {lat.max}"
    else:
        code = "E302"
        assert c.min is not None
        message = f"path `{path}` is below its min latency: {lat.min} < {c.min}"
        worst = lat.witness_min
        fix = f"lower `min` to at most {lat.min}"
    hop_hint, refused, fallback = _vetted(
        sea, _latency_moves(sea, worst, code == "E301"), c.name, vetter
    )
    notes = [
        f"constraint `{c.name}`",
        f"worst case at t={worst.consumer.time}: {worst}",
        f"hop delays: {', '.join(str(d) for d in worst.delays)}",
        f"{r.violations} of {r.instances} steady-state instances violate it "
        f"(per hyperperiod; steady from t={lat.steady_from})",
        _instances_note(r.violating, lat.window, "latency"),
        *refused,
    ]
    if fallback is not None:
        fix = f"{fallback}, or {fix}"
    return Diagnostic(
        code=code,
        message=message,
        primary=Label(c.span, "constraint declared here") if c.span else None,
        secondary=tuple(_hop_labels(sla, sea, c.path.hops)),
        notes=tuple(notes),
        help=f"{hop_hint}, or {fix}" if hop_hint else fix,
    )


def _latency_moves(sea: Sea, trace: Trace, too_long: bool) -> list[Move]:
    """Moves that shorten (or lengthen) the worst chain, the most promising first."""
    hops = trace.path.hops
    if too_long:
        # The hop adding the most delay first; ties go to the hop nearest the consumer.
        order = sorted(range(len(hops)), key=lambda i: (trace.delays[i], i), reverse=True)
        return [m for i in order if (m := _hop_fix(sea, hops[i])) is not None]
    return [
        Move(hop.producer, hop.consumer, before=False)
        for hop in hops
        if placement(sea, hop) is Placement.BEFORE
    ]


def _instances_note(violating: tuple[tuple[int, int], ...], window: int, what: str) -> str:
    shown = ", ".join(f"t={t} ({what} {v})" for t, v in violating[:_NOTE_INSTANCES])
    more = len(violating) - _NOTE_INSTANCES
    tail = f", and {more} more" if more > 0 else ""
    return f"violating instances, repeating every {window}: {shown}{tail}"


#: Violating instances named one by one in a text note (JSON lists up to 1000).
_NOTE_INSTANCES = 8


def _hop_fix(sea: Sea, hop: Dataflow) -> Move | None:
    where = placement(sea, hop)
    if where is Placement.REMOTE or (where is Placement.AFTER and hop.producer != hop.consumer):
        return Move(hop.producer, hop.consumer)
    return None


def _delay_newest(sea: Sea, first: CoincidenceViolation) -> list[Move]:
    """The other way to align the origins: make a read of the newest data one step late."""
    lo = min(tr.origin.time for tr in first.traces)
    hi = max(tr.origin.time for tr in first.traces)
    oldest = {h for tr in first.traces if tr.origin.time == lo for h in tr.path.hops}
    return [
        Move(h.producer, h.consumer, before=False)
        for tr in first.traces
        if tr.origin.time == hi
        for h in tr.path.hops
        if h not in oldest and placement(sea, h) is Placement.BEFORE
    ]


def _explain_coincidence(
    sla: Sla, sea: Sea, r: CoincidenceResult, vetter: MoveVetter | None
) -> Diagnostic:
    c = r.constraint
    first = r.first
    assert first is not None
    notes = [f"first violating instance: `{first.consumer}`"]
    for tr in first.traces:
        delays = ", ".join(str(d) for d in tr.delays)
        notes.append(
            f"path `{tr.path.label}` brings data from `{tr.origin}` "
            f"(age {tr.latency}; hop delays {delays}): {tr}"
        )
    hint: str | None = None
    fallback: str | None = None
    if first.divergence is not None:
        d = first.divergence
        notes.append(
            f"the paths' delays differ at hop `{d.dataflow.label}`: {d.delay} "
            f"({describe_hop(sla, sea, d.dataflow, d.placement)})"
        )
        move = _hop_fix(sea, d.dataflow)
        moves = [move] if move is not None else []
        hint, refused, fallback = _vetted(sea, moves + _delay_newest(sea, first), c.name, vetter)
        notes.extend(refused)
        if move is None and d.placement is Placement.BEFORE:
            hint = (
                f"align the periods or offsets of `{d.dataflow.producer}` and "
                f"`{d.dataflow.consumer}`"
            )
    notes.append(
        f"{r.violations} of {r.instances} steady-state instances of `{c.consumer}` violate it "
        f"(per hyperperiod; steady from t={r.steady_from})"
    )
    notes.append(_instances_note(r.violating, r.window, "spread"))
    hops: tuple[Dataflow, ...] = tuple(h for tr in first.traces for h in tr.path.hops)
    tol = f" (tolerance {c.tolerance})"
    return Diagnostic(
        code="E303",
        message=(
            f"coincidence `{c.name}` at `{c.consumer}` is violated: "
            f"origins differ by {first.spread}{tol}"
        ),
        primary=Label(c.span, "constraint declared here") if c.span else None,
        secondary=tuple(_hop_labels(sla, sea, hops)),
        notes=tuple(notes),
        help=(
            f"{hint}, or move a model so that every path crosses the same delays"
            if hint
            else fallback
            or "reorder the models inside a processor, or move a model to another processor"
        ),
    )
