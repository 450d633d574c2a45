"""Encode each constraint as the hop-delay combinations it forbids.

Exactness rests on one observation (``semantics/readrule.py``): under the read rule, a
hop's behaviour depends only on its delay ``d``, which is 0 (same processor,
producer earlier) or the timestep of the producer's processor (otherwise). So
for each constraint the checker's instance-by-instance semantics can be
evaluated for every combination of its hops' delays, and the forbidden
combinations become no-good rows over delay indicator variables. Coincidence
groups with many paths are encoded through their pairs of paths instead: each
path's latency profile is fixed by its own hops' delays, and a pair holds iff
the two profiles are within the tolerance (``encode_pairwise``).
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from math import gcd, lcm
from typing import Generic, TypeVar

from sla_sea.analysis.coincidence import group_paths
from sla_sea.model import (
    CoincidenceConstraint,
    Constraint,
    Dataflow,
    LatencyConstraint,
    Path,
    Processor,
    Sla,
    default_timestep,
)
from sla_sea.optional import require
from sla_sea.semantics.chain import Chain, consumer_instants, group_spread, group_window, scan

#: Above this many hop-delay combinations, a constraint is left to the cut loop.
MAX_COMBINATIONS = 4096
#: Up to this many, forbidden combinations are generalised into shorter no-goods.
MAX_REDUCE = 1024
#: Cap on the simple paths of a ``from:`` coincidence group (as the checker's).
MAX_PATHS = 10_000
#: Groups with more paths than this, or more combinations than ``MAX_COMBINATIONS``,
#: are encoded pairwise through path profiles (``encode_pairwise``).
PAIRWISE_PATHS = 2
#: Above this many delay combinations on one path, a group is left to the cut loop.
MAX_PATH_COMBINATIONS = 20_000

#: A path's latency at each steady consumer instance, indexed by the consumer
#: instance number ``k`` (instant ``offset + k * period``) modulo the path's
#: window in consumer periods. Two paths with equal profiles behave identically.
Profile = tuple[int, ...]


# --- exact hop behaviour ------------------------------------------------------


def model_grain(sla: Sla, model: str, phases: bool = False) -> int:
    """The largest timestep a processor running ``model`` may have (gcd of period, offset).

    With ``phases`` the processor's phase absorbs the offset: only the period limits it.
    """
    m = sla.model(model)
    if phases:
        return m.period
    return gcd(m.period, m.offset) if m.offset else m.period


def rule_processor(sla: Sla, name: str, order: Sequence[str], phases: bool = False) -> Processor:
    """``order`` on processor ``name`` with the gcd rule's timestep (and phase, with ``phases``).

    With phases the rule is the gcd of the periods and of the offsets' distances
    to the first model's, and the phase that first offset modulo the timestep.
    """
    models = [sla.model(m) for m in order]
    if not phases:
        ts = default_timestep(tuple(model_grain(sla, m) for m in order))
        return Processor(name, tuple(order), ts)
    o0 = models[0].offset
    ts = default_timestep(tuple(v for m in models for v in (m.period, abs(m.offset - o0)) if v))
    phase = o0 % ts
    plain = default_timestep(tuple(model_grain(sla, m) for m in order))
    given = phase != 0 or ts != plain
    return Processor(name, tuple(order), ts, timestep_given=given, phase=phase)


def candidate_timesteps(
    sla: Sla, fixed: Iterable[int] = (), phases: bool = False
) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """``(closure, candidates)``: the timesteps the gcd rule can produce, and those plus ``fixed``.

    The gcd rule gives a processor the gcd of its models' grains, so the values
    it can take are the gcd-closure of the grains. With ``phases`` the rule is
    the gcd of the periods and of the offsets' pairwise distances, so those
    distances join the closure.
    """
    seeds = [model_grain(sla, name, phases) for name in sla.model_names]
    if phases:
        offsets = sorted({sla.model(name).offset for name in sla.model_names})
        seeds += [b - a for a, b in itertools.combinations(offsets, 2)]
    closure: set[int] = set()
    for g in seeds:
        closure |= {gcd(g, c) for c in closure} | {g}
    if phases:
        # A distance alone is no timestep: keep the values some model's period allows.
        periods = [sla.model(name).period for name in sla.model_names]
        closure = {c for c in closure if any(p % c == 0 for p in periods)}
    return tuple(sorted(closure)), tuple(sorted(closure | set(fixed)))


def delay_domain(
    sla: Sla, df: Dataflow, candidates: Sequence[int], phases: bool = False
) -> tuple[int, ...]:
    """The delays ``df`` can have: 0 (same processor, before), each feasible producer timestep."""
    g = model_grain(sla, df.producer, phases)
    remote = tuple(t for t in candidates if g % t == 0)
    return ((0,) if df.producer != df.consumer else ()) + remote


def _chain(sla: Sla, path: Path, delays: Mapping[Dataflow, int]) -> Chain:
    # The checker's own chain, fed hop delays instead of a placement: the
    # allocator can never be stricter (or looser) than the checker it answers to.
    return Chain.with_delays(sla, path, [delays[h] for h in path.hops])


def holds(
    sla: Sla, constraint: Constraint, paths: Sequence[Path], delays: Mapping[Dataflow, int]
) -> bool:
    """Whether ``constraint`` holds when its hops have ``delays`` (the checker's semantics)."""
    if isinstance(constraint, LatencyConstraint):
        return chains_hold(sla, constraint, [_chain(sla, constraint.path, delays)])
    return chains_hold(sla, constraint, [_chain(sla, p, delays) for p in paths])


def chains_hold(sla: Sla, constraint: Constraint, chains: Sequence[Chain]) -> bool:
    """Whether ``constraint`` holds on the chains of its paths (one for a latency constraint).

    The checker's semantics, instance by instance over one steady-state window;
    the chains carry the read rules (of hop delays, or of a master's SEA).
    """
    if isinstance(constraint, LatencyConstraint):
        ch = chains[0]
        instants = ch.instants(ch.steady_from, ch.window // ch.consumer_period)
        bounds = (constraint.min, constraint.max)
        return scan(instants, ch.latency, bounds, stop_at_violation=True).violations == 0
    if not chains:
        return True
    cons = sla.model(constraint.consumer)
    count = group_window(chains, cons.period) // cons.period
    start = max(ch.steady_from for ch in chains)
    instants = consumer_instants(cons.offset, cons.period, start, count)
    spread = functools.partial(group_spread, chains)
    bounds = (None, constraint.tolerance)
    return scan(instants, spread, bounds, stop_at_violation=True).violations == 0


def chain_profile(ch: Chain) -> Profile:
    """The latency profile of a chain (see ``Profile``)."""
    n = ch.window // ch.consumer_period
    lat = [0] * n
    for t in ch.instants(ch.steady_from, n):
        lat[((t - ch.consumer_offset) // ch.consumer_period) % n] = ch.latency(t)
    return tuple(lat)


def constraint_paths(sla: Sla, c: Constraint) -> tuple[Path, ...]:
    if isinstance(c, LatencyConstraint):
        return (c.path,)
    return group_paths(sla, c, max_paths=MAX_PATHS)


def constraint_hops(paths: Sequence[Path]) -> tuple[Dataflow, ...]:
    """The distinct dataflows of ``paths``, in first-seen order."""
    seen: dict[Dataflow, None] = {}
    for p in paths:
        for h in p.hops:
            seen.setdefault(h, None)
    return tuple(seen)


#: A partial assignment of delays to hops: ``((dataflow, delay), ...)``.
NoGood = tuple[tuple[Dataflow, int], ...]

#: What an assignment assigns to: hops (their delays) for the allocator, simulators
#: (their steps) for the step-size search.
K = TypeVar("K", bound=Hashable)


def path_profile(sla: Sla, path: Path, delays: Mapping[Dataflow, int]) -> Profile:
    """The latency profile of ``path`` when its hops have ``delays`` (see ``Profile``)."""
    return chain_profile(_chain(sla, path, delays))


def profiles_coincide(a: Profile, b: Profile, tolerance: int) -> bool:
    """Whether two paths with these profiles are within ``tolerance`` at every steady instance.

    Origins differ by the latencies' difference; both profiles are periodic in
    the consumer instance number, so one common period covers every instance.
    """
    na, nb = len(a), len(b)
    return all(abs(a[k % na] - b[k % nb]) <= tolerance for k in range(lcm(na, nb)))


@dataclass(frozen=True, slots=True)
class PathCode(Generic[K]):
    """One path of a pairwise-encoded group: which choices (delays, steps) give which profile."""

    path: Path
    #: What the choices are made for: the path's hops, or its simulators whose step may change.
    hops: tuple[K, ...]
    #: Distinct profiles of the path over all its choice combinations.
    profiles: tuple[Profile, ...]
    #: ``(partial assignment, profile index)``: every completion has that profile.
    implications: tuple[tuple[tuple[tuple[K, int], ...], int], ...]


@dataclass(frozen=True, slots=True)
class PairwiseEncoding(Generic[K]):
    """A coincidence group as its pairs of paths (exact; ``docs/allocation.md``)."""

    paths: tuple[PathCode[K], ...]
    #: ``(i, q, j, profiles of path j within tolerance of profile q of path i)``,
    #: only where that is not every profile of ``j``.
    support: tuple[tuple[int, int, int, tuple[int, ...]], ...]

    def profile_index(self, i: int, delays: Mapping[K, int]) -> int:
        """The profile path ``i`` has when its hops have ``delays`` (as the MILP forces it)."""
        for partial, q in self.paths[i].implications:
            if all(delays[h] == d for h, d in partial):
                return q
        raise ValueError(f"delays outside the domains of path {i}")

    def violated_pair(self, delays: Mapping[K, int]) -> tuple[int, int] | None:
        """A pair of paths the MILP rows forbid under ``delays``, or None if they allow them."""
        q = [self.profile_index(i, delays) for i in range(len(self.paths))]
        for i, qi, j, ok in self.support:
            if q[i] == qi and q[j] not in ok:
                return i, j
        return None


@dataclass(frozen=True, slots=True)
class ConstraintEncoding:
    """How one SLA constraint enters the MILP."""

    constraint: Constraint
    paths: tuple[Path, ...]
    hops: tuple[Dataflow, ...]
    #: True: every forbidden delay combination is excluded up front (no cut needed).
    exact: bool
    combinations: int
    #: Forbidden partial delay assignments (an empty one: the constraint never holds).
    nogoods: tuple[NoGood, ...] = ()
    #: Groups encoded through their pairs of paths instead of ``nogoods``.
    pairwise: PairwiseEncoding[Dataflow] | None = None


def implications(
    hops: Sequence[K],
    profile_of: Mapping[tuple[int, ...], int],
) -> tuple[tuple[tuple[tuple[K, int], ...], int], ...]:
    """Shortest prefixes (in the better of two hop orders) that fix the profile."""

    def split(order: Sequence[int]) -> list[tuple[tuple[tuple[K, int], ...], int]]:
        out: list[tuple[tuple[tuple[K, int], ...], int]] = []
        # Depth-first over a prefix tree of the hops in ``order``.
        stack: list[tuple[int, list[tuple[int, ...]]]] = [(0, list(profile_of))]
        while stack:
            depth, combos = stack.pop()
            seen = {profile_of[k] for k in combos}
            if len(seen) == 1:
                k = combos[0]
                fixed = tuple((hops[i], k[i]) for i in order[:depth])
                out.append((fixed, seen.pop()))
                continue
            i = order[depth]
            branches: dict[int, list[tuple[int, ...]]] = {}
            for k in combos:
                branches.setdefault(k[i], []).append(k)
            stack.extend((depth + 1, b) for b in branches.values())
        return out

    n = len(hops)
    forward = split(range(n))
    backward = split(range(n - 1, -1, -1))
    return tuple(forward if len(forward) <= len(backward) else backward)


def encode_pairwise(
    sla: Sla,
    c: CoincidenceConstraint,
    paths: Sequence[Path],
    candidates: Sequence[int],
    phases: bool = False,
) -> PairwiseEncoding[Dataflow] | None:
    """The group as pairs of paths, or None when one path has too many delay combinations.

    ``max - min <= tol`` over the group iff every pair is within ``tol``, and a
    pair's verdict depends only on the two paths' profiles (the read rule makes
    each path's latency periodic once it is steady; ``docs/allocation.md``).
    """
    codes: list[PathCode[Dataflow]] = []
    for p in paths:
        hops = constraint_hops((p,))
        domains = [delay_domain(sla, h, candidates, phases) for h in hops]
        count = 1
        for d in domains:
            count *= len(d)
        if count > MAX_PATH_COMBINATIONS:
            return None
        index: dict[Profile, int] = {}
        profile_of: dict[tuple[int, ...], int] = {}
        for combo in itertools.product(*domains):
            prof = path_profile(sla, p, dict(zip(hops, combo, strict=True)))
            profile_of[combo] = index.setdefault(prof, len(index))
        codes.append(PathCode(p, hops, tuple(index), implications(hops, profile_of)))
    return PairwiseEncoding(tuple(codes), pair_support(codes, c.tolerance))


def pair_support(
    codes: Sequence[PathCode[K]], tolerance: int
) -> tuple[tuple[int, int, int, tuple[int, ...]], ...]:
    """Every pair's support rows (see ``PairwiseEncoding.support``)."""
    support: list[tuple[int, int, int, tuple[int, ...]]] = []
    for i, j in itertools.permutations(range(len(codes)), 2):
        compat = compatible(codes[i].profiles, codes[j].profiles, tolerance)
        every = len(codes[j].profiles)
        support.extend((i, q, j, ok) for q, ok in enumerate(compat) if len(ok) < every)
    return tuple(support)


def compatible(
    a: Sequence[Profile], b: Sequence[Profile], tolerance: int
) -> list[tuple[int, ...]]:
    """For each profile of ``a``, the indices of the profiles of ``b`` within ``tolerance``."""
    # numpy comes with the allocator's solver extra, not with the checker.
    np = require("numpy", purpose="the allocator", extra="allocate")

    na, nb = len(a[0]), len(b[0])
    span = lcm(na, nb)
    ka = np.arange(span) % na
    kb = np.arange(span) % nb
    big_a = np.asarray(a, dtype=np.int64)[:, ka]
    big_b = np.asarray(b, dtype=np.int64)[:, kb]
    out: list[tuple[int, ...]] = []
    chunk = max(1, 2_000_000 // max(1, len(b) * span))
    for start in range(0, len(a), chunk):
        block = big_a[start : start + chunk]
        ok = (np.abs(block[:, None, :] - big_b[None, :, :]) <= tolerance).all(axis=2)
        out.extend(tuple(int(v) for v in np.flatnonzero(row)) for row in ok)
    return out


def encode_constraint(
    sla: Sla,
    c: Constraint,
    candidates: Sequence[int],
    *,
    max_combinations: int = MAX_COMBINATIONS,
    phases: bool = False,
) -> ConstraintEncoding:
    """Evaluate ``c`` on every combination of its hops' delays; keep the forbidden ones.

    Forbidden combinations are generalised greedily: a hop is dropped from a
    no-good when every delay it can take is forbidden with the others fixed,
    which keeps each row as strong as is valid. Coincidence groups of more
    than ``PAIRWISE_PATHS`` paths, or too many combinations, are encoded
    through their pairs of paths instead (``encode_pairwise``).
    """
    paths = constraint_paths(sla, c)
    hops = constraint_hops(paths)
    domains = [delay_domain(sla, h, candidates, phases) for h in hops]
    count = 1
    for d in domains:
        count *= len(d)
    if isinstance(c, CoincidenceConstraint) and (
        len(paths) > PAIRWISE_PATHS or count > max_combinations
    ):
        if len(paths) < 2:
            return ConstraintEncoding(c, paths, hops, True, count)
        pw = encode_pairwise(sla, c, paths, candidates, phases)
        if pw is not None:
            return ConstraintEncoding(c, paths, hops, True, count, pairwise=pw)
    if count > max_combinations:
        return ConstraintEncoding(c, paths, hops, exact=False, combinations=count)
    verdict: dict[tuple[int, ...], bool] = {}
    for combo in itertools.product(*domains):
        verdict[combo] = holds(sla, c, paths, dict(zip(hops, combo, strict=True)))
    return ConstraintEncoding(c, paths, hops, True, count, generalise(hops, domains, verdict))


def generalise(
    keys: Sequence[K],
    domains: Sequence[tuple[int, ...]],
    verdict: Mapping[tuple[int, ...], bool],
) -> tuple[tuple[tuple[K, int], ...], ...]:
    """The forbidden combinations of ``verdict`` as no-goods, generalised greedily.

    A key is dropped from a no-good when every value it can take is forbidden
    with the others fixed, which keeps each row as strong as is valid; above
    ``MAX_REDUCE`` combinations they are kept as they are.
    """
    forbidden = [k for k, ok in verdict.items() if not ok]
    if len(verdict) > MAX_REDUCE:
        return tuple(tuple(zip(keys, k, strict=True)) for k in forbidden)
    patterns: list[tuple[int | None, ...]] = []

    def covered(k: tuple[int, ...]) -> bool:
        return any(
            all(p is None or p == v for p, v in zip(pat, k, strict=True)) for pat in patterns
        )

    def all_forbidden(pat: tuple[int | None, ...]) -> bool:
        free = [domains[i] if v is None else (v,) for i, v in enumerate(pat)]
        return not any(verdict[k] for k in itertools.product(*free))

    for k in forbidden:
        if covered(k):
            continue
        pat: list[int | None] = list(k)
        for i in range(len(pat)):
            trial = list(pat)
            trial[i] = None
            if all_forbidden(tuple(trial)):
                pat = trial
        patterns.append(tuple(pat))
    return tuple(
        tuple((h, v) for h, v in zip(keys, pat, strict=True) if v is not None) for pat in patterns
    )


def model_load(sla: Sla, name: str) -> float:
    m = sla.model(name)
    return (m.cost or 0.0) / m.period

