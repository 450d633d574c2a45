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

import itertools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from math import gcd, lcm

from sla_sea.allocator.nogoods import (
    PairwiseEncoding,
    PathCode,
    Profile,
    chain_profile,
    chains_hold,
    generalise,
    implications,
    pair_support,
)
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
from sla_sea.semantics.chain import Chain

#: Above this many hop-delay combinations, a constraint is left to the cut loop.
MAX_COMBINATIONS = 4096
#: Cap on the simple paths of a ``from:`` coincidence group (as the checker's).
MAX_PATHS = 10_000
#: Groups with more paths than this, or more combinations than ``MAX_COMBINATIONS``,
#: are encoded pairwise through path profiles (``encode_pairwise``).
PAIRWISE_PATHS = 2
#: Above this many delay combinations on one path, a group is left to the cut loop.
MAX_PATH_COMBINATIONS = 20_000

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


#: A hop's state: its delay (0, or the producer processor's timestep), and under
#: ``exchange: common-steps`` across processors whose timesteps are not harmonic,
#: ``(delay, L)`` with ``L`` the lcm of both timesteps (``semantics/readrule.py``).
HopState = int | tuple[int, int]


def delay_domain(
    sla: Sla,
    df: Dataflow,
    candidates: Sequence[int],
    phases: bool = False,
    exchange: str = "every-step",
) -> tuple[HopState, ...]:
    """The states ``df`` can have: 0 (same processor, before), each feasible producer timestep,
    and under common-step exchange each non-harmonic pair of producer and consumer timesteps."""
    g = model_grain(sla, df.producer, phases)
    remote = tuple(t for t in candidates if g % t == 0)
    out: tuple[HopState, ...] = ((0,) if df.producer != df.consumer else ()) + remote
    if exchange == "common-steps" and df.producer != df.consumer:
        gc = model_grain(sla, df.consumer, phases)
        out += tuple(
            sorted(
                {
                    (t, lcm(t, c))
                    for t in remote
                    for c in candidates
                    if gc % c == 0 and lcm(t, c) not in (t, c)
                }
            )
        )
    return out


def state_of(delay: int, exchange: int) -> HopState:
    """A read rule's hop state (see ``HopState``)."""
    return (delay, exchange) if exchange else delay


def _chain(sla: Sla, path: Path, delays: Mapping[Dataflow, HopState]) -> Chain:
    # The checker's own chain, fed hop states instead of a placement: the
    # allocator can never be stricter (or looser) than the checker it answers to.
    states = [delays[h] for h in path.hops]
    return Chain.with_delays(
        sla,
        path,
        [s if isinstance(s, int) else s[0] for s in states],
        [0 if isinstance(s, int) else s[1] for s in states],
    )


def holds(
    sla: Sla, constraint: Constraint, paths: Sequence[Path], delays: Mapping[Dataflow, HopState]
) -> bool:
    """Whether ``constraint`` holds when its hops have ``delays`` (the checker's semantics)."""
    if isinstance(constraint, LatencyConstraint):
        return chains_hold(sla, constraint, [_chain(sla, constraint.path, delays)])
    return chains_hold(sla, constraint, [_chain(sla, p, delays) for p in paths])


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


#: A partial assignment of states to hops: ``((dataflow, state), ...)``.
NoGood = tuple[tuple[Dataflow, HopState], ...]

def path_profile(sla: Sla, path: Path, delays: Mapping[Dataflow, HopState]) -> Profile:
    """The latency profile of ``path`` when its hops have ``delays`` (see ``Profile``)."""
    return chain_profile(_chain(sla, path, delays))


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
    pairwise: PairwiseEncoding[Dataflow, HopState] | None = None


def encode_pairwise(
    sla: Sla,
    c: CoincidenceConstraint,
    paths: Sequence[Path],
    candidates: Sequence[int],
    *,
    phases: bool = False,
    exchange: str = "every-step",
) -> PairwiseEncoding[Dataflow, HopState] | None:
    """The group as pairs of paths, or None when one path has too many delay combinations.

    ``max - min <= tol`` over the group iff every pair is within ``tol``, and a
    pair's verdict depends only on the two paths' profiles (the read rule makes
    each path's latency periodic once it is steady; ``docs/allocation.md``).
    """
    codes: list[PathCode[Dataflow, HopState]] = []
    for p in paths:
        hops = constraint_hops((p,))
        domains = [delay_domain(sla, h, candidates, phases, exchange) for h in hops]
        count = 1
        for d in domains:
            count *= len(d)
        if count > MAX_PATH_COMBINATIONS:
            return None
        index: dict[Profile, int] = {}
        profile_of: dict[tuple[HopState, ...], int] = {}
        for combo in itertools.product(*domains):
            prof = path_profile(sla, p, dict(zip(hops, combo, strict=True)))
            profile_of[combo] = index.setdefault(prof, len(index))
        codes.append(PathCode(p, hops, tuple(index), implications(hops, profile_of)))
    return PairwiseEncoding(tuple(codes), pair_support(codes, c.tolerance))


def encode_constraint(
    sla: Sla,
    c: Constraint,
    candidates: Sequence[int],
    *,
    max_combinations: int = MAX_COMBINATIONS,
    phases: bool = False,
    exchange: str = "every-step",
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
    domains = [delay_domain(sla, h, candidates, phases, exchange) for h in hops]
    count = 1
    for d in domains:
        count *= len(d)
    if isinstance(c, CoincidenceConstraint) and (
        len(paths) > PAIRWISE_PATHS or count > max_combinations
    ):
        if len(paths) < 2:
            return ConstraintEncoding(c, paths, hops, True, count)
        pw = encode_pairwise(sla, c, paths, candidates, phases=phases, exchange=exchange)
        if pw is not None:
            return ConstraintEncoding(c, paths, hops, True, count, pairwise=pw)
    if count > max_combinations:
        return ConstraintEncoding(c, paths, hops, exact=False, combinations=count)
    verdict: dict[tuple[HopState, ...], bool] = {}
    for combo in itertools.product(*domains):
        verdict[combo] = holds(sla, c, paths, dict(zip(hops, combo, strict=True)))
    return ConstraintEncoding(c, paths, hops, True, count, generalise(hops, domains, verdict))


def model_load(sla: Sla, name: str) -> float:
    m = sla.model(name)
    return (m.cost or 0.0) / m.period
