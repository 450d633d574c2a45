"""The families of rows of the allocation MILP, one ``add_*`` function each.

Every function appends its variables and rows to the :class:`Rows` it is
given; ``problem.build_problem`` calls them in a fixed order, so that variable
indices and row order stay the same from one build to the next. The
formulation is written out in ``docs/allocation.md``.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from math import lcm

from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.encoding import HopState, delay_domain
from sla_sea.allocator.milp import Milp
from sla_sea.allocator.nogoods import K, PairwiseEncoding, V
from sla_sea.model import Dataflow, Sla

Pair = tuple[str, str]


@dataclass(slots=True)
class Rows:
    """The MILP under construction and the variable maps its families share."""

    sla: Sla
    opts: AllocationOptions
    processors: tuple[str, ...]
    #: ``(closure, candidates)`` of ``encoding.candidate_timesteps``.
    closure: tuple[int, ...]
    cands: tuple[int, ...]
    grains: dict[str, int]
    offsets: dict[str, int]
    loads: dict[str, float]
    rank: dict[str, int]
    #: Identical processors: no pin, no fixed timestep, no mapping to stay near.
    symmetric: bool
    milp: Milp = field(default_factory=Milp)
    x: dict[Pair, int] = field(default_factory=dict)
    u: dict[str, int] = field(default_factory=dict)
    z: dict[tuple[str, int], int] = field(default_factory=dict)
    classes: dict[tuple[str, int, int], int] = field(default_factory=dict)
    s: dict[tuple[Pair, str], int] = field(default_factory=dict)
    same: dict[Pair, dict[int, float]] = field(default_factory=dict)
    order: dict[Pair, int] = field(default_factory=dict)
    indicator: dict[tuple[Dataflow, HopState], dict[int, float]] = field(default_factory=dict)

    @property
    def models(self) -> tuple[str, ...]:
        return self.sla.model_names


def pair(rank: Mapping[str, int], a: str, b: str) -> Pair:
    return (a, b) if rank[a] < rank[b] else (b, a)


# --- partition ----------------------------------------------------------------


def add_partition(b: Rows) -> None:
    """``x[m, p]``: model ``m`` runs on ``p``, exactly one each; ``used[p]`` per processor."""
    milp, x = b.milp, b.x
    for i, m in enumerate(b.models):
        for j, p in enumerate(b.processors):
            # Identical processors: processor j holds a model of rank >= j.
            ub = 0.0 if b.symmetric and j > i else 1.0
            x[(m, p)] = milp.var(f"x[{m},{p}]", upper=ub)
        milp.add({x[(m, p)]: 1.0 for p in b.processors}, 1, 1, f"assign[{m}]")
    b.u.update({p: b.milp.var(f"used[{p}]") for p in b.processors})


def add_usage(b: Rows, j: int, p: str) -> None:
    """``used[p]`` is exactly "some model runs on ``p``"; all used with ``exact``."""
    milp, x, u = b.milp, b.x, b.u
    for m in b.models:
        milp.add({u[p]: 1.0, x[(m, p)]: -1.0}, 0, None, f"used[{p}]>=x[{m}]")
    milp.add({u[p]: -1.0, **{x[(m, p)]: 1.0 for m in b.models}}, 0, None, f"used[{p}]<=sum")
    if b.opts.exact:
        milp.add({u[p]: 1.0}, 1, 1, f"exact[{p}]")
    if b.symmetric and j + 1 < len(b.processors):
        milp.add({u[p]: 1.0, u[b.processors[j + 1]]: -1.0}, 0, None, f"sym[{p}]")


def add_load(b: Rows, p: str) -> None:
    """The load bound of ``p``, if any."""
    if b.opts.load_bound is not None:
        b.milp.add(
            {b.x[(m, p)]: b.loads[m] for m in b.models if b.loads[m]},
            None,
            b.opts.load_bound,
            f"load[{p}]",
        )


def add_symmetry(b: Rows) -> None:
    """Interchangeable processors, ordered by their lowest-ranked model.

    Any partition can be renamed so that processor ``j - 1``'s lowest-ranked
    model comes before processor ``j``'s; so a model runs on ``j`` only if a
    model of lower rank runs on ``j - 1``. ``c[i, j]`` counts the models of
    rank ``<= i`` on ``j`` (continuous, exact by its rows).
    """
    milp, x, processors = b.milp, b.x, b.processors
    for j in range(len(processors) - 1):
        p, q = processors[j], processors[j + 1]
        prev: int | None = None
        for i, m in enumerate(b.models):
            c = milp.var(f"prefix[{p},{i}]", binary=False, upper=float(i + 1))
            row = {c: 1.0, x[(m, p)]: -1.0}
            if prev is not None:
                row[prev] = -1.0
                milp.add({x[(m, q)]: 1.0, prev: -1.0}, None, 0, f"sym_min[{q},{m}]")
            milp.add(row, 0, 0, f"prefix[{p},{i}]")
            prev = c


def add_placement(b: Rows) -> None:
    """The user's pins, ``together`` and ``apart`` groups."""
    milp, x, opts = b.milp, b.x, b.opts
    for m, p in opts.pinned.items():
        milp.add({x[(m, p)]: 1.0}, 1, 1, f"pin[{m}]")
    for g in opts.together:
        for a, c in itertools.pairwise(g):
            for p in b.processors:
                milp.add({x[(a, p)]: 1.0, x[(c, p)]: -1.0}, 0, 0, f"together[{a},{c},{p}]")
    for g in opts.apart:
        for p in b.processors:
            milp.add({x[(m, p)]: 1.0 for m in g}, None, 1, f"apart[{','.join(g)},{p}]")


# --- timesteps ----------------------------------------------------------------


def add_timesteps(b: Rows, p: str) -> None:
    """``ts[p] = t`` binaries: one when used, dividing every model's grain, by the rule."""
    milp, x, z, models, opts = b.milp, b.x, b.z, b.models, b.opts
    fixed_ts = opts.timesteps
    allowed = (fixed_ts[p],) if p in fixed_ts else b.cands
    for t in allowed:
        z[(p, t)] = milp.var(f"ts[{p}]={t}")
    milp.add({b.u[p]: -1.0, **{z[(p, t)]: 1.0 for t in allowed}}, 0, 0, f"one_ts[{p}]")
    for t in allowed:
        for m in models:
            if b.grains[m] % t:
                milp.add({x[(m, p)]: 1.0, z[(p, t)]: 1.0}, None, 1, f"divides[{p},{t},{m}]")
        if opts.phases:
            _add_phase_classes(milp, x, z[(p, t)], (p, t), b.offsets)
        if opts.timestep_rule == "gcd" and p not in fixed_ts:
            # ts = gcd of the grains: no larger candidate divides them all.
            for big in b.closure:
                if big != t and big % t == 0:
                    fails = {x[(m, p)]: 1.0 for m in models if b.grains[m] % big}
                    split = (
                        _residues_differ(milp, x, (p, big), b.offsets, b.classes)
                        if opts.phases
                        else {}
                    )
                    # With classes: 2 z <= fails + classes present (>= 1 when used).
                    zc = -2.0 if split else -1.0
                    milp.add({z[(p, t)]: zc, **fails, **split}, 0, None, f"gcd[{p},{t}<{big}]")


def _add_phase_classes(
    milp: Milp,
    x: Mapping[Pair, int],
    zt: int,
    pt: tuple[str, int],
    offsets: Mapping[str, int],
) -> None:
    """With timestep ``t`` on ``p`` (``zt``), its models' offsets agree modulo ``t``.

    One binary per residue class picks the processor's phase; a model whose
    offset is in another class cannot run there.
    """
    p, t = pt
    residues = sorted({o % t for o in offsets.values()})
    if len(residues) < 2:
        return
    y = {r: milp.var(f"phase[{p},{t}]={r}") for r in residues}
    milp.add({zt: -1.0, **dict.fromkeys(y.values(), 1.0)}, 0, 0, f"one_phase[{p},{t}]")
    for m, o in offsets.items():
        milp.add({x[(m, p)]: 1.0, zt: 1.0, y[o % t]: -1.0}, None, 1, f"phase[{p},{t},{m}]")


def _residues_differ(
    milp: Milp,
    x: Mapping[Pair, int],
    pt: tuple[str, int],
    offsets: Mapping[str, int],
    classes: dict[tuple[str, int, int], int],
) -> dict[int, float]:
    """Coefficients whose sum minus one is positive iff ``p``'s models span two classes mod ``big``.

    ``w[p, big, r]`` is exactly "some model of ``p`` has offset ``r`` modulo
    ``big``" (both sides are bounded), so the sum counts the classes present.
    Empty when every offset falls in one class (``big`` never splits them).
    """
    p, big = pt
    groups: dict[int, list[str]] = {}
    for m, o in offsets.items():
        groups.setdefault(o % big, []).append(m)
    if len(groups) < 2:
        return {}
    out: dict[int, float] = {}
    for r, members in sorted(groups.items()):
        key = (p, big, r)
        if key not in classes:
            w = milp.var(f"class[{p},{big}]={r}")
            classes[key] = w
            milp.add({w: 1.0, **{x[(m, p)]: -1.0 for m in members}}, None, 0, f"class<=[{key}]")
            for m in members:
                milp.add({w: 1.0, x[(m, p)]: -1.0}, 0, None, f"class>=[{key},{m}]")
        out[classes[key]] = 1.0
    return out


# --- order --------------------------------------------------------------------


def same_var(b: Rows, k: Pair, p: str, exact: bool) -> int:
    """``same[a, b, p]``: both models of ``k`` on ``p`` (at most; exactly with ``exact``)."""
    if (k, p) in b.s:
        return b.s[(k, p)]
    milp, x = b.milp, b.x
    a, c = k
    v = milp.var(f"same[{a},{c},{p}]")
    b.s[(k, p)] = v
    milp.add({v: 1.0, x[(a, p)]: -1.0}, None, 0, f"same<=x[{a},{c},{p}]")
    milp.add({v: 1.0, x[(c, p)]: -1.0}, None, 0, f"same<=x[{c},{a},{p}]")
    if exact:
        milp.add({v: 1.0, x[(a, p)]: -1.0, x[(c, p)]: -1.0}, -1, None, f"same>=[{a},{c},{p}]")
    return v


def add_same(b: Rows, same_pairs: Mapping[Pair, bool]) -> None:
    """ "Same processor" sums for the pairs that need one (``True``: exact)."""
    for k, exact in same_pairs.items():
        b.same[k] = {same_var(b, k, p, exact): 1.0 for p in b.processors}


def add_order(b: Rows, order_pairs: Iterable[Pair]) -> None:
    """``before[a, b]`` per pair: a global order, restricted to each processor its order."""
    milp = b.milp
    n = len(b.models)
    pos: dict[str, int] = {}
    for k in order_pairs:
        a, c = k
        for m in k:
            if m not in pos:
                pos[m] = milp.var(f"pos[{m}]", binary=False, upper=float(max(n - 1, 0)))
        r = milp.var(f"before[{a},{c}]")
        b.order[k] = r
        milp.add({pos[a]: 1.0, pos[c]: -1.0, r: float(n)}, None, n - 1, f"order1[{a},{c}]")
        milp.add({pos[c]: 1.0, pos[a]: -1.0, r: -float(n)}, None, -1, f"order2[{a},{c}]")


# --- delays -------------------------------------------------------------------


def add_delays(b: Rows, relevant: Iterable[Dataflow]) -> None:
    """One indicator per (dataflow, state), exactly one per dataflow, tied to placement.

    Under ``exchange: common-steps`` a remote hop between processors whose
    timesteps are not harmonic has its own states ``(t, L)``; the consumer's
    timestep then decides between them (``_exchange_rows``).
    """
    milp = b.milp
    common = b.opts.exchange == "common-steps"
    timestep_of: dict[str, dict[int, int]] = {}
    for df in relevant:
        a = df.producer
        for m in (a, df.consumer) if common else (a,):
            if m not in timestep_of:
                timestep_of[m] = _producer_timestep(b, m)
        total: dict[int, float] = {}
        if a != df.consumer:
            bvar = _zero_delay(b, df)
            b.indicator[(df, 0)] = {bvar: 1.0}
            total[bvar] = 1.0
        for state in delay_domain(b.sla, df, b.cands, b.opts.phases, b.opts.exchange):
            if state == 0:
                continue
            t = state if isinstance(state, int) else state[0]
            w = milp.var(f"d{state}[{df.label}]")
            b.indicator[(df, state)] = {w: 1.0}
            total[w] = 1.0
            milp.add({w: 1.0, timestep_of[a][t]: -1.0}, None, 0, f"d{state}<=ts[{df}]")
            if common and a != df.consumer:
                _exchange_rows(b, df, state, w, timestep_of[df.consumer])
        milp.add(total, 1, 1, f"one_delay[{df}]")


def _exchange_rows(
    b: Rows, df: Dataflow, state: HopState, w: int, consumer_ts: dict[int, int]
) -> None:
    """``(t, L)``: remote, and the consumer's timestep makes the lcm ``L``; ``t``: same
    processor (after), or a consumer timestep harmonic with ``t``."""
    milp = b.milp
    same = b.same[pair(b.rank, df.producer, df.consumer)]
    if isinstance(state, int):
        harmonic = {v: -1.0 for c, v in consumer_ts.items() if lcm(state, c) in (state, c)}
        row = {w: 1.0, **{v: -c for v, c in same.items()}, **harmonic}
        milp.add(row, None, 0, f"d{state}<=same|harmonic[{df}]")
        return
    t, big = state
    making = {v: -1.0 for c, v in consumer_ts.items() if lcm(t, c) == big and big not in (t, c)}
    milp.add({w: 1.0, **making}, None, 0, f"d{state}<=ts_of[{df.consumer}][{df}]")
    milp.add({w: 1.0, **same}, None, 1, f"d{state}<=remote[{df}]")


def _producer_timestep(b: Rows, a: str) -> dict[int, int]:
    """``ts_of[a] = t`` binaries: the timestep of the processor ``a`` runs on."""
    milp, x, z = b.milp, b.x, b.z
    mdom = [t for t in b.cands if b.grains[a] % t == 0]
    ts = {t: milp.var(f"ts_of[{a}]={t}") for t in mdom}
    milp.add(dict.fromkeys(ts.values(), 1.0), 1, 1, f"one_ts_of[{a}]")
    for t, v in ts.items():
        for p in b.processors:
            if (p, t) in z:
                row = {v: 1.0, x[(a, p)]: -1.0, z[(p, t)]: -1.0}
                milp.add(row, -1, None, f"ts_of[{a},{p},{t}]")
            else:
                milp.add({v: 1.0, x[(a, p)]: 1.0}, None, 1, f"ts_of[{a},{p},{t}]")
    return ts


def _zero_delay(b: Rows, df: Dataflow) -> int:
    """``d0[df]``: same processor and producer first (exactly, both ways)."""
    milp = b.milp
    a = df.producer
    k = pair(b.rank, a, df.consumer)
    bvar = milp.var(f"d0[{df.label}]")
    r = b.order[k]
    bef: dict[int, float] = {r: 1.0} if k[0] == a else {r: -1.0}
    bef_const = 0.0 if k[0] == a else 1.0
    same = b.same[k]
    milp.add({bvar: 1.0, **{v: -c for v, c in same.items()}}, None, 0, f"d0<=same[{df}]")
    milp.add({bvar: 1.0, **{v: -c for v, c in bef.items()}}, None, bef_const, f"d0<=bef[{df}]")
    milp.add(
        {bvar: 1.0, **{v: -c for v, c in same.items()}, **{v: -c for v, c in bef.items()}},
        bef_const - 1,
        None,
        f"d0>=[{df}]",
    )
    return bvar


# --- constraints --------------------------------------------------------------


def nogood_row(
    indicator: Mapping[tuple[K, V], Mapping[int, float]], nogood: Iterable[tuple[K, V]]
) -> dict[int, float]:
    """The coefficients of ``sum(delta)`` over the choices of ``nogood`` (delays, steps)."""
    coeffs: dict[int, float] = {}
    for df, d in nogood:
        for k, v in indicator[(df, d)].items():
            coeffs[k] = coeffs.get(k, 0.0) + v
    return coeffs


def add_pairwise(
    milp: Milp,
    indicator: Mapping[tuple[K, V], Mapping[int, float]],
    name: str,
    pw: PairwiseEncoding[K, V],
) -> None:
    """Profile binaries per path, the delays that imply them, and each pair's support rows."""
    y: list[list[int]] = []
    for i, code in enumerate(pw.paths):
        ys = [milp.var(f"profile[{name},{i}]={q}") for q in range(len(code.profiles))]
        y.append(ys)
        milp.add(dict.fromkeys(ys, 1.0), 1, 1, f"one_profile[{name},{i}]")
        for partial, q in code.implications:
            # These delays together force profile q: sum(delta) - y_q <= |partial| - 1.
            coeffs: dict[int, float] = {ys[q]: -1.0}
            for k, v in nogood_row(indicator, partial).items():
                coeffs[k] = coeffs.get(k, 0.0) + v
            milp.add(coeffs, None, len(partial) - 1, f"implies[{name},{i},{q}]")
    for i, q, j, ok in pw.support:
        milp.add(
            {y[i][q]: 1.0, **{y[j][r]: -1.0 for r in ok}}, None, 0, f"pair[{name},{i}={q},{j}]"
        )
