"""Each constraint as the step combinations it forbids, evaluated under the master's rule.

With one processor per simulator (each master's SEA), a constraint's verdict
depends only on the steps of the simulators on its paths: each hop's read rule
is fixed by its producer's and consumer's steps (libcosim's ``common-steps``:
their lcm; Ecos: the base step; FMPy: the one step), and a path composes its
hops. The decisions that set those simulators are the constraint's keys. So,
as the allocator does with hop delays (``allocator/encoding.py``), every
combination of the decisions' steps on a constraint is evaluated with the
checker's own chain, on the SLA and SEA the master executes
(``StepSpace.execution``), and the forbidden ones become no-goods over the
one-hot step variables, generalised greedily. Coincidence
groups of many paths are encoded through their pairs of paths: a path's latency
profile (with its consumer's step, which indexes it) is fixed by its own
simulators' steps. A constraint with too many combinations is left to the
propose-verify-cut loop.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from math import prod

from sla_sea.allocator.encoding import (
    MAX_COMBINATIONS,
    MAX_PATH_COMBINATIONS,
    PAIRWISE_PATHS,
    constraint_hops,
    constraint_paths,
)
from sla_sea.allocator.nogoods import (
    PairwiseEncoding,
    PathCode,
    Profile,
    chain_profile,
    chains_hold,
    compatible,
    generalise,
    implications,
)
from sla_sea.allocator.tune.space import StepSpace
from sla_sea.model import CoincidenceConstraint, Constraint, Path, Sla
from sla_sea.semantics.chain import DEFAULT_MAX_INSTANCES, Chain, group_window

#: A partial assignment of steps: ``((simulator, step), ...)``.
StepNoGood = tuple[tuple[str, int], ...]


@dataclass(frozen=True, slots=True)
class StepEncoding:
    """How one SLA constraint enters the step-size MILP."""

    constraint: Constraint
    paths: tuple[Path, ...]
    #: The tuned simulators on the constraint's paths (its verdict depends on them only).
    keys: tuple[str, ...]
    #: True: every forbidden combination is excluded up front.
    exact: bool
    combinations: int
    nogoods: tuple[StepNoGood, ...] = ()
    pairwise: PairwiseEncoding[str, int] | None = None


def _sub(sla: Sla, paths: Sequence[Path]) -> Sla:
    """The part of ``sla`` that ``paths`` run through: its models and their hops, no constraint."""
    names: dict[str, None] = {}
    for p in paths:
        names.update(dict.fromkeys(p.models))
    hops = constraint_hops(paths)
    return Sla(sla.name, sla.time_unit, tuple(sla.model(m) for m in names), hops)


def _chains(
    space: StepSpace, sub: Sla, paths: Sequence[Path], steps: Mapping[str, int]
) -> tuple[Sla, list[Chain]]:
    """The chains of ``paths`` with the decisions at ``steps``, on the part ``sub`` of the SLA."""
    each = {m: s for m, s in space.expand(steps).items() if sub.has_model(m)}
    stepped, sea = space.master.execution(sub, each)
    return stepped, [Chain.of(stepped, sea, p) for p in paths]


def holds_at(
    space: StepSpace,
    c: Constraint,
    paths: Sequence[Path],
    steps: Mapping[str, int],
    sub: Sla | None = None,
) -> bool:
    """Whether ``c`` holds with its tuned simulators at ``steps`` (the checker's semantics).

    A combination whose steady-state window holds more consumer instances than
    the checker's default limit counts as forbidden: the checker could not verify it.
    """
    part = sub if sub is not None else _sub(space.sla, paths)
    stepped, chains = _chains(space, part, paths, steps)
    period = stepped.model(paths[0].consumer).period
    if group_window(chains, period) // period > DEFAULT_MAX_INSTANCES:
        return False
    return chains_hold(stepped, c, chains)


def _keys(space: StepSpace, paths: Sequence[Path]) -> tuple[str, ...]:
    """The decisions that set a simulator on ``paths``."""
    decision = {m: d for d in space.names for m in space.members[d]}
    seen: dict[str, None] = {}
    for p in paths:
        seen.update((decision[m], None) for m in p.models if m in decision)
    return tuple(seen)


def encode(space: StepSpace, c: Constraint, *, lazy: bool = False) -> StepEncoding:
    """Evaluate ``c`` on every step combination of its tuned simulators; keep the forbidden ones.

    ``lazy``: leave it to the cut loop (the time for encoding is up).
    """
    paths = constraint_paths(space.sla, c)
    keys = _keys(space, paths)
    domains = [space.choices[k] for k in keys]
    count = prod(len(d) for d in domains)
    if lazy and paths:
        return StepEncoding(c, paths, keys, exact=False, combinations=count)
    if not paths:
        return StepEncoding(c, paths, keys, True, count)
    if isinstance(c, CoincidenceConstraint) and (
        len(paths) > PAIRWISE_PATHS or count > MAX_COMBINATIONS
    ):
        pw = encode_pairwise(space, c, paths)
        if pw is not None:
            return StepEncoding(c, paths, keys, True, count, pairwise=pw)
    if count > MAX_COMBINATIONS:
        return StepEncoding(c, paths, keys, exact=False, combinations=count)
    sub = _sub(space.sla, paths)
    verdict = {
        combo: holds_at(space, c, paths, dict(zip(keys, combo, strict=True)), sub)
        for combo in itertools.product(*domains)
    }
    return StepEncoding(c, paths, keys, True, count, generalise(keys, domains, verdict))


def encode_pairwise(
    space: StepSpace, c: CoincidenceConstraint, paths: Sequence[Path]
) -> PairwiseEncoding[str, int] | None:
    """The group as pairs of paths, each path's profile keyed by its consumer's step too.

    Two profiles are compared only when they index the same consumer instants
    (the same consumer step): a pair holds iff its profiles are within the
    tolerance (``docs/allocation.md``, coincidence groups pair by pair).
    """
    codes: list[PathCode[str, int]] = []
    step_of: list[list[int]] = []
    for p in paths:
        keys = _keys(space, (p,))
        domains = [space.choices[k] for k in keys]
        if prod(len(d) for d in domains) > MAX_PATH_COMBINATIONS:
            return None
        sub = _sub(space.sla, (p,))
        index: dict[tuple[int, Profile], int] = {}
        profile_of: dict[tuple[int, ...], int] = {}
        for combo in itertools.product(*domains):
            _stepped, (chain,) = _chains(space, sub, (p,), dict(zip(keys, combo, strict=True)))
            key = (chain.consumer_period, chain_profile(chain))
            profile_of[combo] = index.setdefault(key, len(index))
        codes.append(
            PathCode(p, keys, tuple(prof for _, prof in index), implications(keys, profile_of))
        )
        step_of.append([step for step, _ in index])
    return PairwiseEncoding(tuple(codes), _support(codes, step_of, c.tolerance))


def _support(
    codes: Sequence[PathCode[str, int]], step_of: Sequence[Sequence[int]], tolerance: int
) -> tuple[tuple[int, int, int, tuple[int, ...]], ...]:
    """Each pair's support rows: profiles of one consumer step and window length compared."""
    support: list[tuple[int, int, int, tuple[int, ...]]] = []
    for i, j in itertools.permutations(range(len(codes)), 2):
        groups_j: dict[tuple[int, int], list[int]] = {}
        for r, prof in enumerate(codes[j].profiles):
            groups_j.setdefault((step_of[j][r], len(prof)), []).append(r)
        ok: dict[int, list[int]] = {q: [] for q in range(len(codes[i].profiles))}
        groups_i: dict[tuple[int, int], list[int]] = {}
        for q, prof in enumerate(codes[i].profiles):
            groups_i.setdefault((step_of[i][q], len(prof)), []).append(q)
        for (step, _), qs in groups_i.items():
            for (step_j, _), rs in groups_j.items():
                if step_j != step:
                    continue
                found = compatible(
                    [codes[i].profiles[q] for q in qs],
                    [codes[j].profiles[r] for r in rs],
                    tolerance,
                )
                for q, hits in zip(qs, found, strict=True):
                    ok[q].extend(rs[h] for h in hits)
        every = len(codes[j].profiles)
        support.extend((i, q, j, tuple(sorted(rs))) for q, rs in ok.items() if len(rs) < every)
    return tuple(support)
