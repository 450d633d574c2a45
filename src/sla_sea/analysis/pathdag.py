"""Simple paths factored through strongly connected components, never enumerated.

A ``from:`` coincidence group is every simple path between two models; there
can be exponentially many. :func:`path_dag` describes them all by the simple
*segments* inside each component and the dataflows between components, in
time linear in the models between source and consumer (plus the segments of
each cycle, capped).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass

from sla_sea.analysis.graph import GraphIndex, graph_index, strongly_connected_components
from sla_sea.model import Dataflow, Sla


class PathLimitError(ValueError):
    """A strongly connected component holds more simple segments than allowed."""

    def __init__(self, component: tuple[str, ...], limit: int) -> None:
        super().__init__(
            f"more than {limit} simple paths inside the cycle through {', '.join(component)}"
        )
        self.component = component
        self.limit = limit


@dataclass(frozen=True, slots=True)
class Segment:
    """A simple path inside one strongly connected component, ``entry`` to ``exit``.

    ``hops`` is empty when ``entry == exit`` (always so outside cycles).
    """

    entry: str
    exit: str
    hops: tuple[Dataflow, ...]


@dataclass(frozen=True, slots=True)
class PathDag:
    """Every simple path from ``source`` to ``consumer``, without listing them.

    The strongly connected components of the dataflow graph form a DAG, and a
    simple path never comes back to a component it has left; so a simple path
    is exactly a chain ``segment, dataflow, segment, ..., segment`` where each
    segment is a simple path inside one component (from where the path enters
    it to where it leaves it) and each dataflow joins two components. Only the
    segments are enumerated, per component; their number is exponential in a
    component's size only, not in the graph's.

    Only pieces that lie on at least one simple path are kept: every chain
    that follows ``segments`` and ``entries`` backwards from the consumer ends
    at the source.
    """

    source: str
    consumer: str
    #: Segments by exit model.
    segments: Mapping[str, tuple[Segment, ...]]
    #: Dataflows joining components, by the model they enter.
    entries: Mapping[str, tuple[Dataflow, ...]]
    #: Exits, each after every exit it reads (source first, consumer last).
    order: tuple[str, ...]
    #: Models on at least one simple path.
    models: frozenset[str]
    #: The number of simple paths (counted, not enumerated).
    count: int


def _segments_in(
    component: set[str],
    entry: str,
    succ: Mapping[str, list[Dataflow]],
    limit: int,
    name: tuple[str, ...],
) -> list[tuple[Dataflow, ...]]:
    """Every simple path inside ``component`` from ``entry`` (the empty one included)."""
    out: list[tuple[Dataflow, ...]] = [()]
    prefix: list[Dataflow] = []
    on_path = {entry}
    stack: list[tuple[list[Dataflow], int]] = [(succ.get(entry, []), 0)]
    while stack:
        cands, i = stack[-1]
        if i >= len(cands):
            stack.pop()
            if prefix:
                on_path.discard(prefix.pop().consumer)
            continue
        stack[-1] = (cands, i + 1)
        df = cands[i]
        if df.consumer in on_path or df.consumer not in component:
            continue
        prefix.append(df)
        on_path.add(df.consumer)
        out.append(tuple(prefix))
        if len(out) > limit:
            raise PathLimitError(name, limit)
        stack.append((succ.get(df.consumer, []), 0))
    return out


def _models_between(
    sla: Sla, index: GraphIndex, source: str, consumer: str, inputs: Collection[str] | None
) -> set[str] | None:
    """The models on some path ``source -> consumer`` (a superset of the simple ones)."""
    top = index.level[consumer]
    # A simple path enters the source never and leaves the consumer never, and
    # uses no self-loop: those dataflows are left out, and so are the last hops
    # the `inputs` filter excludes.
    fwd = {source}
    stack = [source]
    while stack:
        m = stack.pop()
        for df in sla.outputs_of(m):
            w = df.consumer
            if w not in fwd and w != source and index.level[w] <= top:
                fwd.add(w)
                if w != consumer:
                    stack.append(w)
    if consumer not in fwd:
        return None
    keep = {consumer}
    stack = [consumer]
    while stack:
        m = stack.pop()
        for df in sla.inputs_of(m):
            p = df.producer
            if m == consumer and inputs is not None and df.input not in inputs:
                continue
            if p not in keep and p in fwd and p != consumer:
                keep.add(p)
                if p != source:
                    stack.append(p)
    return keep


def _edges_between(
    sla: Sla, nodes: Sequence[str], source: str, consumer: str, inputs: Collection[str] | None
) -> tuple[dict[str, list[Dataflow]], list[Dataflow]]:
    """The dataflows among ``nodes`` that a simple path ``source -> consumer`` may take."""
    keep = set(nodes)
    succ: dict[str, list[Dataflow]] = {}
    edges: list[Dataflow] = []
    for m in nodes:
        if m == consumer:
            continue
        for df in sla.outputs_of(m):
            w = df.consumer
            if w not in keep or w in (source, m):
                continue
            if w == consumer and inputs is not None and df.input not in inputs:
                continue
            edges.append(df)
            succ.setdefault(m, []).append(df)
    return succ, edges


def _entry_segments(
    comps: list[list[str]],
    into: Mapping[str, list[Dataflow]],
    succ: Mapping[str, list[Dataflow]],
    source: str,
    rank: Mapping[str, int],
    *,
    max_segments: int,
) -> tuple[dict[str, list[Segment]], set[str]]:
    """Forwards: the segments that start where a simple path can enter, by exit model."""
    reach_exit: set[str] = set()
    candidates: dict[str, list[Segment]] = {}
    for comp in comps:
        members = set(comp)
        name = tuple(sorted(comp, key=rank.__getitem__))
        for u in name:
            if u != source and not any(df.producer in reach_exit for df in into.get(u, ())):
                continue
            if len(comp) == 1:
                found: list[tuple[Dataflow, ...]] = [()]
            else:
                found = _segments_in(members, u, succ, max_segments, name)
            for hops in found:
                v = hops[-1].consumer if hops else u
                candidates.setdefault(v, []).append(Segment(u, v, hops))
                reach_exit.add(v)
    return candidates, reach_exit


def _count_paths(
    order: Sequence[str],
    segments: Mapping[str, tuple[Segment, ...]],
    entries: Mapping[str, tuple[Dataflow, ...]],
    source: str,
) -> dict[str, int]:
    """How many simple paths from ``source`` leave each model, in topological ``order``."""
    count_exit: dict[str, int] = {}
    for v in order:
        total = 0
        for seg in segments[v]:
            if seg.entry == source:
                total += 1
            else:
                total += sum(count_exit[df.producer] for df in entries[seg.entry])
        count_exit[v] = total
    return count_exit


def path_dag(
    sla: Sla,
    source: str,
    consumer: str,
    *,
    inputs: Collection[str] | None = None,
    max_segments: int = 100_000,
    index: GraphIndex | None = None,
) -> PathDag:
    """Factor the simple paths ``source -> consumer`` through strongly connected components.

    ``inputs`` keeps only the paths whose last hop enters one of those ports
    of the consumer (as :func:`simple_paths`). ``index`` (from
    :func:`graph_index`) lets many queries on one SLA share the O(V + E)
    preparation; each query then costs the models between source and consumer.

    Raises:
        PathLimitError: one component has more than ``max_segments`` simple segments.
    """
    empty = PathDag(source, consumer, {}, {}, (), frozenset(), 0)
    if source == consumer or not sla.has_model(source) or not sla.has_model(consumer):
        return empty
    index = index or graph_index(sla)
    keep = _models_between(sla, index, source, consumer, inputs)
    if keep is None:
        return empty
    rank = index.rank
    nodes = sorted(keep, key=rank.__getitem__)
    succ, edges = _edges_between(sla, nodes, source, consumer, inputs)
    comps = strongly_connected_components(
        nodes, {m: [df.consumer for df in succ.get(m, [])] for m in nodes}
    )
    comps.reverse()  # topological: the source's component first
    comp_of = {m: i for i, comp in enumerate(comps) for m in comp}
    into: dict[str, list[Dataflow]] = {}
    for df in edges:
        if comp_of[df.producer] != comp_of[df.consumer]:
            into.setdefault(df.consumer, []).append(df)

    candidates, reach_exit = _entry_segments(
        comps, into, succ, source, rank, max_segments=max_segments
    )
    # Backwards: keep the pieces from which the consumer is reached.
    segments: dict[str, tuple[Segment, ...]] = {}
    entries: dict[str, tuple[Dataflow, ...]] = {}
    needed = {consumer}
    for comp in reversed(comps):
        for v in sorted(comp, key=rank.__getitem__):
            if v not in needed or v not in candidates:
                continue
            segs = tuple(candidates[v])
            segments[v] = segs
            for seg in segs:
                if seg.entry == source or seg.entry in entries:
                    continue
                ins = tuple(df for df in into.get(seg.entry, ()) if df.producer in reach_exit)
                entries[seg.entry] = ins
                needed.update(df.producer for df in ins)
    order = tuple(v for comp in comps for v in sorted(comp, key=rank.__getitem__) if v in segments)
    models: set[str] = set()
    for segs in segments.values():
        for seg in segs:
            models.add(seg.entry)
            models.update(h.consumer for h in seg.hops)
    return PathDag(
        source=source,
        consumer=consumer,
        segments=segments,
        entries=entries,
        order=order,
        models=frozenset(models),
        count=_count_paths(order, segments, entries, source).get(consumer, 0),
    )
