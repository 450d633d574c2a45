"""Graph algorithms on the dataflow graph, with the standard library only.

Models are vertices and dataflows are edges (parallel edges allowed: two
dataflows between the same models are two distinct edges). Iteration order is
deterministic: dataflow declaration order.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator, Mapping, Sequence
from dataclasses import dataclass

from sla_sea.model import Dataflow, Path, Sla, path_name


def reachable(sla: Sla, source: str) -> set[str]:
    """Models reachable from ``source`` (``source`` included)."""
    seen = {source}
    stack = [source]
    while stack:
        m = stack.pop()
        for df in sla.outputs_of(m):
            if df.consumer not in seen:
                seen.add(df.consumer)
                stack.append(df.consumer)
    return seen


def last_hops(sla: Sla, consumer: str, inputs: Collection[str] | None) -> tuple[Dataflow, ...]:
    """Dataflows into ``consumer``, limited to ``inputs`` when given."""
    return tuple(df for df in sla.inputs_of(consumer) if inputs is None or df.input in inputs)


def simple_paths(
    sla: Sla,
    source: str,
    consumer: str,
    *,
    inputs: Collection[str] | None = None,
) -> Iterator[Path]:
    """Every simple path (no model twice) from ``source`` to ``consumer``.

    Paths are generated backwards from the consumer (so that ``inputs`` prunes
    at once) and yielded in a deterministic order. Their number can grow
    exponentially with the graph: callers that must stay fast use
    :mod:`sla_sea.analysis.coincidence`'s instance propagation instead.
    """
    allowed = reachable(sla, source)
    if consumer not in allowed:
        return
    # Iterative DFS over (model, index of next incoming dataflow to try).
    suffix: list[Dataflow] = []
    on_path = {consumer}
    starts = last_hops(sla, consumer, inputs)
    stack: list[tuple[tuple[Dataflow, ...], int]] = [(starts, 0)]
    while stack:
        cands, i = stack[-1]
        if i >= len(cands):
            stack.pop()
            if suffix:
                on_path.discard(suffix.pop().producer)
            continue
        stack[-1] = (cands, i + 1)
        df = cands[i]
        p = df.producer
        if p in on_path or p not in allowed:
            continue
        if p == source:
            hops = tuple(reversed([*suffix, df]))
            yield Path(hops, text=path_text(sla, hops))
            continue
        suffix.append(df)
        on_path.add(p)
        stack.append((sla.inputs_of(p), 0))


def strongly_connected_components(
    nodes: Collection[str], successors: dict[str, list[str]]
) -> list[list[str]]:
    """Tarjan's algorithm, iterative; components in reverse topological order."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    out: list[list[str]] = []
    counter = 0
    for root in nodes:
        if root in index:
            continue
        work: list[tuple[str, int]] = [(root, 0)]
        while work:
            v, i = work[-1]
            if i == 0:
                index[v] = low[v] = counter
                counter += 1
                stack.append(v)
                on_stack.add(v)
            succ = successors.get(v, [])
            if i < len(succ):
                work[-1] = (v, i + 1)
                w = succ[i]
                if w not in index:
                    work.append((w, 0))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                u = work[-1][0]
                low[u] = min(low[u], low[v])
            if low[v] == index[v]:
                comp: list[str] = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                out.append(comp)
    return out


@dataclass(frozen=True, slots=True)
class GraphIndex:
    """Facts about one SLA's graph shared by every path query on it (built in O(V + E)).

    ``level`` is the longest-path depth of a model's strongly connected
    component in the condensation DAG: every model on a path ``S -> ... -> C``
    has a level between those of ``S`` and ``C``, which bounds a search.
    """

    rank: Mapping[str, int]
    level: Mapping[str, int]


def graph_index(sla: Sla) -> GraphIndex:
    """Declaration rank and condensation level of every model."""
    names = sla.model_names
    succ = {m: [df.consumer for df in sla.outputs_of(m)] for m in names}
    comps = strongly_connected_components(names, succ)
    comp_of = {m: i for i, comp in enumerate(comps) for m in comp}
    level = [0] * len(comps)
    # Tarjan lists components sinks first: walk them sources first.
    for i in range(len(comps) - 1, -1, -1):
        for m in comps[i]:
            for w in succ[m]:
                j = comp_of[w]
                if j != i and level[j] < level[i] + 1:
                    level[j] = level[i] + 1
    return GraphIndex(
        rank={m: i for i, m in enumerate(names)},
        level={m: level[comp_of[m]] for m in names},
    )


def path_text(sla: Sla, hops: Sequence[Dataflow]) -> str:
    """The name of the path ``hops`` of ``sla``, which loads back as it (see :func:`path_name`)."""
    return path_name(
        hops,
        lambda h: sum(1 for d in sla.outputs_of(h.producer) if d.consumer == h.consumer) > 1,
        lambda m, port: port in sla.model(m).output_names,
    )
