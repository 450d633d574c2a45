"""A verified starting mapping: a library partition repaired by checker-guided local search.

The partition (``partition.py``) knows loads and dataflows but not the SLA's
timing constraints. It becomes a mapping (each processor runs its models in
the dataflow order of the whole graph, timestep by the gcd rule), and the
local search then moves models until the checker accepts every constraint:
a violated constraint's models are gathered on one processor (in dataflow
order, as a reference mapping on one processor would run them), then single
moves improve the objective, each kept only if the checker still agrees.
Every mapping this module returns has passed :func:`sla_sea.analysis.checker.check`.
"""

from __future__ import annotations

import heapq
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.encoding import constraint_paths, model_load, rule_processor
from sla_sea.allocator.partition import dataflow_graph, partition
from sla_sea.analysis.checker import check
from sla_sea.model import Processor, Sea, Sla

#: For ``balance``: the repair keeps every load within this factor of the
#: partition's max load, trying the tightest first (None: no limit).
BALANCE_SLACK = (1.02, 1.05, 1.1, 1.2, None)
#: How many single-model moves the improvement phase may verify.
MAX_IMPROVING_CHECKS = 400


@dataclass(frozen=True, slots=True)
class Incumbent:
    """A checker-verified mapping and how it was obtained."""

    sea: Sea
    #: The partition's own cut (inter-processor dataflows) before the repair.
    partition_cut: int
    moves: int
    seconds: float


def dataflow_order(sla: Sla) -> dict[str, int]:
    """A topological order of the dataflow graph (loops broken by declaration order)."""
    models = sla.model_names
    rank = {m: i for i, m in enumerate(models)}
    succ: dict[str, list[str]] = {m: [] for m in models}
    indeg = dict.fromkeys(models, 0)
    for df in sla.dataflows:
        if df.producer != df.consumer:
            succ[df.producer].append(df.consumer)
            indeg[df.consumer] += 1
    heap = [(rank[m], m) for m in models if indeg[m] == 0]
    heapq.heapify(heap)
    out: dict[str, int] = {}
    while len(out) < len(models):
        if not heap:  # a loop: release its first declared model
            m = min((m for m in models if m not in out), key=rank.__getitem__)
            heap.append((rank[m], m))
            indeg[m] = 0
        _, m = heapq.heappop(heap)
        if m in out:
            continue
        out[m] = len(out)
        for s in succ[m]:
            indeg[s] -= 1
            if indeg[s] == 0 and s not in out:
                heapq.heappush(heap, (rank[s], s))
    return out


@dataclass(slots=True)
class _State:
    """A placement under local search (mutable), with what scoring needs."""

    sla: Sla
    opts: AllocationOptions
    processors: tuple[str, ...]
    order: Mapping[str, int]
    loads: Mapping[str, float]
    place: dict[str, str]
    #: Dataflows between two models, both ways.
    weight: Mapping[str, Mapping[str, int]]
    #: The load bound the search keeps: the option's, or (balance) the partition's.
    limit: float | None = None

    def sea(self) -> Sea:
        members: dict[str, list[str]] = {p: [] for p in self.processors}
        for m in sorted(self.place, key=self.order.__getitem__):
            members[self.place[m]].append(m)
        procs = []
        for p in self.processors:
            if members[p]:
                procs.append(rule_processor(self.sla, p, members[p], self.opts.phases))
        name = self.opts.sea or f"{self.sla.name}-allocated"
        return Sea(name, tuple(procs), exchange=self.opts.exchange)

    def proc_loads(self) -> dict[str, float]:
        out = dict.fromkeys(self.processors, 0.0)
        for m, p in self.place.items():
            out[p] += self.loads[m]
        return out

    def fits(self) -> bool:
        bound = self.limit
        if bound is None:
            return True
        return all(v <= bound * (1 + 1e-9) + 1e-12 for v in self.proc_loads().values())

    def violated(self) -> list[str]:
        report = check(self.sla, self.sea())
        return [r.constraint.name for r in report.constraints if not r.ok]


def _members(state: _State, name: str) -> set[str]:
    """The models on a constraint's paths."""
    c = next(c for c in state.sla.constraints if c.name == name)
    return {
        m
        for p in constraint_paths(state.sla, c)
        for df in p.hops
        for m in (df.producer, df.consumer)
    }


def _gather(state: _State, models: set[str], deadline: float, *, others: bool = False) -> bool:
    """Try to put ``models`` on one processor; True if the violations drop.

    The hosts tried are the processors holding some of them, or (``others``)
    the remaining ones.
    """
    before = len(state.violated())
    held = {state.place[m] for m in models}
    for host in state.processors:
        if (host in held) == others:
            continue
        if time.perf_counter() > deadline:
            return False
        saved = dict(state.place)
        for m in models:
            state.place[m] = host
        if _fit_loads(state, models) and len(state.violated()) < before and _nonempty(state):
            return True
        state.place = saved
    return False


def _repair(state: _State, deadline: float) -> int | None:
    """Gathers until every constraint holds: their count, or None (stuck or out of time).

    Each violated constraint is gathered on a processor holding some of its
    models; failing that, on another processor; failing that, together with
    the models of a constraint gathered before (the most recent first): two
    constraints sharing models often break each other when gathered apart
    (measured on gen100: most failed repairs).
    """
    moves = 0
    fixed: list[set[str]] = []
    while True:
        bad = state.violated()
        if not bad:
            return moves
        if time.perf_counter() > deadline:
            return None
        tries = [(_members(state, c), others) for others in (False, True) for c in bad]
        first = _members(state, bad[0])
        tries += [(first | group, others) for group in reversed(fixed) for others in (False, True)]
        for models, others in tries:
            if _gather(state, models, deadline, others=others):
                fixed.append(models)
                break
        else:
            return None
        moves += 1


def _fit_loads(state: _State, keep: set[str]) -> bool:
    """Move models (not in ``keep``) off overloaded processors, losing the fewest dataflows."""
    bound = state.limit
    if bound is None:
        return True
    limit = bound * (1 + 1e-9) + 1e-12
    weight = state.weight
    for _ in range(len(state.place)):
        loads = state.proc_loads()
        over = [p for p in state.processors if loads[p] > limit]
        if not over:
            return True
        p = over[0]
        best: tuple[int, int, str, str] | None = None
        for m, q0 in state.place.items():
            if q0 != p or m in keep or not state.loads[m]:
                continue
            local = sum(w for o, w in weight[m].items() if state.place[o] == p)
            for q in state.processors:
                if q == p or loads[q] + state.loads[m] > limit:
                    continue
                there = sum(w for o, w in weight[m].items() if state.place[o] == q)
                cand = (local - there, state.order[m], m, q)
                if best is None or cand < best:
                    best = cand
        if best is None:
            return False
        state.place[best[2]] = best[3]
    return state.fits()


def _nonempty(state: _State) -> bool:
    return not state.opts.exact or set(state.place.values()) == set(state.processors)


def _balance_moves(state: _State) -> list[tuple[str, str]]:
    loads = state.proc_loads()
    top = max(state.processors, key=loads.__getitem__)
    low = sorted(state.processors, key=loads.__getitem__)
    out = []
    for m in sorted((m for m, p in state.place.items() if p == top), key=state.loads.__getitem__):
        for q in low:
            if q != top and loads[q] + state.loads[m] < loads[top] - 1e-12:
                out.append((m, q))
    return out


def _traffic_moves(state: _State, weight: Mapping[str, Mapping[str, int]]) -> list[tuple[str, str]]:
    gains: list[tuple[int, int, str, str]] = []
    for m, p in state.place.items():
        to: dict[str, int] = {}
        for other, w in weight[m].items():
            to[state.place[other]] = to.get(state.place[other], 0) + w
        for q, w in to.items():
            gain = w - to.get(p, 0)
            if q != p and gain > 0:
                gains.append((-gain, state.order[m], m, q))
    gains.sort()
    return [(m, q) for _, _, m, q in gains]


def _weights(sla: Sla) -> dict[str, dict[str, int]]:
    weight: dict[str, dict[str, int]] = {m: {} for m in sla.model_names}
    for df in sla.dataflows:
        if df.producer != df.consumer:
            weight[df.producer][df.consumer] = weight[df.producer].get(df.consumer, 0) + 1
            weight[df.consumer][df.producer] = weight[df.consumer].get(df.producer, 0) + 1
    return weight


def _improve(state: _State, deadline: float) -> int:
    """Single moves that improve the objective and keep every constraint; returns their count."""
    weight = state.weight
    done = checks = 0
    while checks < MAX_IMPROVING_CHECKS and time.perf_counter() < deadline:
        if state.opts.objective == "traffic":
            cands = _traffic_moves(state, weight)
        else:
            cands = _balance_moves(state)
        moved = False
        for m, q in cands[:20]:
            if checks >= MAX_IMPROVING_CHECKS or time.perf_counter() > deadline:
                break
            old = state.place[m]
            state.place[m] = q
            if not state.fits() or not _nonempty(state):
                state.place[m] = old
                continue
            checks += 1
            if state.violated():
                state.place[m] = old
                continue
            done += 1
            moved = True
            break
        if not moved:
            break
    return done


def _blocks(
    sla: Sla,
    opts: AllocationOptions,
    processors: Sequence[str],
    loads: Sequence[float],
    method: str,
    *,
    seed: int = 1,
    mode: str = "strong",
    room: float = 0.7,
) -> tuple[list[int], int]:
    """A partition and its cut; ``room``: the share of the load bound's room it may use."""
    from sla_sea.allocator.partition import edge_cut  # noqa: PLC0415

    total = sum(loads)
    k = len(processors)
    if opts.objective == "traffic" and opts.load_bound is not None and total > 0:
        # Some room under the bound: the repair gathers constraints' models.
        imbalance = max(0.001, (opts.load_bound * k / total - 1) * room)
    else:
        imbalance = 0.01
    graph = dataflow_graph(sla, loads)
    blocks = partition(graph, k, imbalance, method, seed, mode)
    return blocks, edge_cut(graph, blocks)


def relabel(sea: Sea, processors: Sequence[str], rank: Mapping[str, int]) -> Sea:
    """The same partition with processors named in the order of their lowest-ranked model.

    This is the symmetry-breaking order of the MILP (processor ``j`` holds a
    model of rank ``>= j``, and used processors come first).
    """
    procs = sorted(sea.processors, key=lambda p: min(rank[m] for m in p.order))
    return Sea(
        sea.name,
        tuple(
            Processor(name, p.order, p.timestep, p.timestep_given, phase=p.phase)
            for name, p in zip(processors, procs, strict=False)
        ),
        exchange=sea.exchange,
    )


def find_incumbent(
    sla: Sla,
    opts: AllocationOptions,
    processors: tuple[str, ...],
    deadline: float,
    methods: Sequence[str] = ("kahip", "metis"),
) -> Incumbent | None:
    """A verified mapping near a library's partition, or None (not found before ``deadline``).

    Tries each partitioner in turn (for ``balance``, keeping the partition's
    balance within each factor of ``BALANCE_SLACK`` in turn, the tightest first,
    with every partitioner), and keeps the first verified mapping.
    """
    start = time.perf_counter()
    if opts.pinned or opts.together or opts.apart or opts.timesteps:
        return None  # the partitioners know nothing of these requirements
    loads = [model_load(sla, m) for m in sla.model_names]
    cache: dict[str, tuple[list[int], int]] = {}
    for slack in BALANCE_SLACK if opts.load_bound is None else (None,):
        for method in methods:
            if time.perf_counter() > deadline:
                return None
            if method not in cache:
                cache[method] = _blocks(sla, opts, processors, loads, method)
            blocks = cache[method]
            found = _attempt(sla, opts, processors, deadline=deadline, blocks=blocks, slack=slack)
            if found is not None:
                sea, cut, moves = found
                return Incumbent(sea, cut, moves, time.perf_counter() - start)
    return None


def _attempt(
    sla: Sla,
    opts: AllocationOptions,
    processors: tuple[str, ...],
    *,
    deadline: float,
    blocks: tuple[list[int], int],
    slack: float | None,
) -> tuple[Sea, int, int] | None:
    models = sla.model_names
    loads = {m: model_load(sla, m) for m in models}
    parts, cut = blocks
    order = dataflow_order(sla)
    place = {m: processors[b] for m, b in zip(models, parts, strict=True)}
    state = _State(sla, opts, processors, order, loads, place, _weights(sla), opts.load_bound)
    if opts.load_bound is None and slack is not None and any(loads.values()):
        # Balance: gathering a constraint's models must not undo the partition's balance.
        state.limit = max(state.proc_loads().values()) * slack
    if not _fit_loads(state, set()):
        return None
    moves = _repair(state, deadline)
    if moves is None or not _nonempty(state):
        return None
    moves += _improve(state, deadline)
    rank = {m: i for i, m in enumerate(models)}
    sea = relabel(state.sea(), processors, rank)
    if not check(sla, sea).ok:  # the relabelled mapping is the one returned: verify it
        return None
    return sea, cut, moves
