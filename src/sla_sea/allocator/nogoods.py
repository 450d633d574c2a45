"""No-goods and latency profiles over any discrete choices: the generic part of the encodings.

The allocator chooses hop states (``encoding.py``: each hop's delay and exchange),
the step-size search simulators' steps (``tune/encode.py``); both evaluate a
constraint on every combination of its choices with the checker's chains and
turn the forbidden ones into no-goods (:func:`generalise`), or, for coincidence
groups of many paths, compare the paths' latency profiles pair by pair
(:class:`PairwiseEncoding`, ``docs/allocation.md``). This module knows choices
only as keys and values.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass
from math import lcm
from typing import Generic, TypeVar

from sla_sea.model import Constraint, LatencyConstraint, Path, Sla
from sla_sea.optional import require
from sla_sea.semantics.chain import Chain, consumer_instants, group_spread, group_window, scan

#: Up to this many, forbidden combinations are generalised into shorter no-goods.
MAX_REDUCE = 1024

#: A path's latency at each steady consumer instance, indexed by the consumer
#: instance number ``k`` (instant ``offset + k * period``) modulo the path's
#: window in consumer periods. Two paths with equal profiles behave identically.
Profile = tuple[int, ...]


#: What an assignment assigns to: hops (their states) for the allocator, simulators
#: (their steps) for the step-size search; and what it assigns.
K = TypeVar("K", bound=Hashable)
V = TypeVar("V", bound=Hashable)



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


def profiles_coincide(a: Profile, b: Profile, tolerance: int) -> bool:
    """Whether two paths with these profiles are within ``tolerance`` at every steady instance.

    Origins differ by the latencies' difference; both profiles are periodic in
    the consumer instance number, so one common period covers every instance.
    """
    na, nb = len(a), len(b)
    return all(abs(a[k % na] - b[k % nb]) <= tolerance for k in range(lcm(na, nb)))


@dataclass(frozen=True, slots=True)
class PathCode(Generic[K, V]):
    """One path of a pairwise-encoded group: which choices (delays, steps) give which profile."""

    path: Path
    #: What the choices are made for: the path's hops, or its simulators whose step may change.
    hops: tuple[K, ...]
    #: Distinct profiles of the path over all its choice combinations.
    profiles: tuple[Profile, ...]
    #: ``(partial assignment, profile index)``: every completion has that profile.
    implications: tuple[tuple[tuple[tuple[K, V], ...], int], ...]


@dataclass(frozen=True, slots=True)
class PairwiseEncoding(Generic[K, V]):
    """A coincidence group as its pairs of paths (exact; ``docs/allocation.md``)."""

    paths: tuple[PathCode[K, V], ...]
    #: ``(i, q, j, profiles of path j within tolerance of profile q of path i)``,
    #: only where that is not every profile of ``j``.
    support: tuple[tuple[int, int, int, tuple[int, ...]], ...]

    def profile_index(self, i: int, delays: Mapping[K, V]) -> int:
        """The profile path ``i`` has when its hops have ``delays`` (as the MILP forces it)."""
        for partial, q in self.paths[i].implications:
            if all(delays[h] == d for h, d in partial):
                return q
        raise ValueError(f"delays outside the domains of path {i}")

    def violated_pair(self, delays: Mapping[K, V]) -> tuple[int, int] | None:
        """A pair of paths the MILP rows forbid under ``delays``, or None if they allow them."""
        q = [self.profile_index(i, delays) for i in range(len(self.paths))]
        for i, qi, j, ok in self.support:
            if q[i] == qi and q[j] not in ok:
                return i, j
        return None


def implications(
    hops: Sequence[K],
    profile_of: Mapping[tuple[V, ...], int],
) -> tuple[tuple[tuple[tuple[K, V], ...], int], ...]:
    """Shortest prefixes (in the better of two hop orders) that fix the profile."""

    def split(order: Sequence[int]) -> list[tuple[tuple[tuple[K, V], ...], int]]:
        out: list[tuple[tuple[tuple[K, V], ...], int]] = []
        # Depth-first over a prefix tree of the hops in ``order``.
        stack: list[tuple[int, list[tuple[V, ...]]]] = [(0, list(profile_of))]
        while stack:
            depth, combos = stack.pop()
            seen = {profile_of[k] for k in combos}
            if len(seen) == 1:
                k = combos[0]
                fixed = tuple((hops[i], k[i]) for i in order[:depth])
                out.append((fixed, seen.pop()))
                continue
            i = order[depth]
            branches: dict[V, list[tuple[V, ...]]] = {}
            for k in combos:
                branches.setdefault(k[i], []).append(k)
            stack.extend((depth + 1, b) for b in branches.values())
        return out

    n = len(hops)
    forward = split(range(n))
    backward = split(range(n - 1, -1, -1))
    return tuple(forward if len(forward) <= len(backward) else backward)


def pair_support(
    codes: Sequence[PathCode[K, V]], tolerance: int
) -> tuple[tuple[int, int, int, tuple[int, ...]], ...]:
    """Every pair's support rows (see ``PairwiseEncoding.support``)."""
    support: list[tuple[int, int, int, tuple[int, ...]]] = []
    for i, j in itertools.permutations(range(len(codes)), 2):
        compat = compatible(codes[i].profiles, codes[j].profiles, tolerance)
        every = len(codes[j].profiles)
        support.extend((i, q, j, ok) for q, ok in enumerate(compat) if len(ok) < every)
    return tuple(support)


def compatible(a: Sequence[Profile], b: Sequence[Profile], tolerance: int) -> list[tuple[int, ...]]:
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


def generalise(
    keys: Sequence[K],
    domains: Sequence[tuple[V, ...]],
    verdict: Mapping[tuple[V, ...], bool],
) -> tuple[tuple[tuple[K, V], ...], ...]:
    """The forbidden combinations of ``verdict`` as no-goods, generalised greedily.

    A key is dropped from a no-good when every value it can take is forbidden
    with the others fixed, which keeps each row as strong as is valid; above
    ``MAX_REDUCE`` combinations they are kept as they are.
    """
    forbidden = [k for k, ok in verdict.items() if not ok]
    if len(verdict) > MAX_REDUCE:
        return tuple(tuple(zip(keys, k, strict=True)) for k in forbidden)
    patterns: list[tuple[V | None, ...]] = []

    def covered(k: tuple[V, ...]) -> bool:
        return any(
            all(p is None or p == v for p, v in zip(pat, k, strict=True)) for pat in patterns
        )

    def all_forbidden(pat: tuple[V | None, ...]) -> bool:
        free = [domains[i] if v is None else (v,) for i, v in enumerate(pat)]
        return not any(verdict[k] for k in itertools.product(*free))

    for k in forbidden:
        if covered(k):
            continue
        pat: list[V | None] = list(k)
        for i in range(len(pat)):
            trial = list(pat)
            trial[i] = None
            if all_forbidden(tuple(trial)):
                pat = trial
        patterns.append(tuple(pat))
    return tuple(
        tuple((h, v) for h, v in zip(keys, pat, strict=True) if v is not None) for pat in patterns
    )
