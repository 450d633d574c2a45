"""The allocation MILP of one request: partition, order and timesteps as binary variables.

``build_problem`` assembles it from the families of rows (``families.py``,
``objective.py``) over the constraints' encodings (``encoding.py``); ``decode``
reads a solution back as a SEA. The MILP stays solver-neutral (``milp.py``), so
that cuts can be appended between solves. The formulation is written out in
``docs/allocation.md``.
"""

from __future__ import annotations

import heapq
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from sla_sea.allocator import families as fam
from sla_sea.allocator.config import AllocationOptions, option_problems
from sla_sea.allocator.encoding import (
    ConstraintEncoding,
    HopState,
    NoGood,
    candidate_timesteps,
    encode_constraint,
    model_grain,
    model_load,
)
from sla_sea.allocator.milp import Milp
from sla_sea.allocator.objective import add_objective, add_repair_objective, needed_pairs
from sla_sea.allocator.pairs import add_pair_families, applies
from sla_sea.allocator.verify import Verdict, problem_value, structural_problems, verify
from sla_sea.model import Constraint, Dataflow, Processor, Sea, Sla, default_timestep


class AllocationError(Exception):
    """The allocation request is invalid (unknown model, bad pin, ...) or cannot be verified."""


@dataclass(slots=True)
class AllocationProblem:
    """The MILP of one allocation request, with the maps needed to decode and cut it."""

    sla: Sla
    options: AllocationOptions
    processors: tuple[str, ...]
    candidates: tuple[int, ...]
    milp: Milp
    x: dict[tuple[str, str], int]
    z: dict[tuple[str, int], int]
    #: Unordered model pair (by model order) -> "first before second" binary.
    order: dict[tuple[str, str], int]
    #: ``(dataflow, delay)`` -> the coefficients of its 0/1 indicator.
    indicator: dict[tuple[Dataflow, HopState], dict[int, float]]
    encodings: tuple[ConstraintEncoding, ...]
    near: Sea | None
    #: How many cut rows have been appended by the verification loop.
    cuts: int = 0

    def add_nogood(self, nogood: NoGood, name: str) -> None:
        """Forbid the delay assignment ``nogood`` (``not all of these together``)."""
        self.milp.add(fam.nogood_row(self.indicator, nogood), None, len(nogood) - 1, name)

    # -- what the propose-verify-cut loop asks of a problem (``loop.Proposals``) --

    @property
    def lazy(self) -> bool:
        """Some constraint is left to the cut loop (not encoded up front)."""
        return any(not e.exact for e in self.encodings)

    def propose(self, values: Sequence[float]) -> Sea:
        return decode(self, values)

    def judge(self, sea: Sea) -> Verdict:
        """The checker's verdict on ``sea``, with the cuts for what fails.

        Raises:
            AllocationError: the checker cannot verify it, or it breaks the MILP's structure.
        """
        verdict = verify(self, sea)
        if verdict.errors:
            msg = "the checker cannot verify the proposed mapping: " + "; ".join(verdict.errors)
            raise AllocationError(msg)
        broken = structural_problems(self, sea)
        if broken:
            msg = "internal error: the decoded mapping breaks " + "; ".join(broken)
            raise AllocationError(msg)
        return verdict

    def value(self, sea: Sea) -> float:
        return problem_value(self, sea)


def validate_request(sla: Sla, opts: AllocationOptions, processors: Sequence[str]) -> None:
    """Reject invalid option values and requests that name unknown models or processors.

    Every problem is listed, not only the first.

    Raises:
        AllocationError: the options do not fit the SLA.
    """
    problems = option_problems(opts)
    known = set(sla.model_names)
    procs = set(processors)
    for m, p in opts.pinned.items():
        if m not in known:
            problems.append(f"pinned model `{m}` is not in the SLA")
        if p not in procs:
            problems.append(
                f"`{m}` is pinned to `{p}`, which is not one of {', '.join(processors)}"
            )
    for key, groups in (("together", opts.together), ("apart", opts.apart)):
        for g in groups:
            problems.extend(
                f"`{key}` names `{m}`, which is not in the SLA" for m in g if m not in known
            )
    for p in opts.timesteps:
        if p not in procs:
            problems.append(
                f"timestep given for `{p}`, which is not one of {', '.join(processors)}"
            )
    if opts.exact and len(processors) > len(known):
        problems.append(
            f"exactly {len(processors)} processors cannot be used by {len(known)} models"
        )
    if problems:
        raise AllocationError("; ".join(problems))


def build_problem(
    sla: Sla,
    opts: AllocationOptions,
    processors: tuple[str, ...],
    *,
    constraints: Sequence[Constraint] | None = None,
    near: Sea | None = None,
    feasibility: bool = False,
) -> AllocationProblem:
    """The MILP for allocating ``sla`` on ``processors`` (see ``docs/allocation.md``).

    ``constraints`` restricts the SLA constraints honoured (deletion filtering);
    ``near`` turns the objective into the repair distance to that mapping;
    ``feasibility`` drops the objective. The families are added in a fixed
    order, which fixes the variables' indices and the rows' order.
    """
    models = sla.model_names
    phases = opts.phases
    closure, cands = candidate_timesteps(sla, opts.timesteps.values(), phases)
    b = fam.Rows(
        sla,
        opts,
        processors,
        closure,
        cands,
        grains={m: model_grain(sla, m, phases) for m in models},
        offsets={m: sla.model(m).offset for m in models},
        loads={m: model_load(sla, m) for m in models},
        rank={m: i for i, m in enumerate(models)},
        symmetric=near is None and not opts.pinned and not opts.timesteps,
    )
    fam.add_partition(b)
    for j, p in enumerate(processors):
        fam.add_usage(b, j, p)
        fam.add_timesteps(b, p)
        fam.add_load(b, p)
    if b.symmetric:
        fam.add_symmetry(b)
    fam.add_placement(b)

    chosen = sla.constraints if constraints is None else tuple(constraints)
    encodings = tuple(
        encode_constraint(sla, c, cands, phases=phases, exchange=opts.exchange) for c in chosen
    )
    relevant: dict[Dataflow, None] = {}
    for enc in encodings:
        for h in enc.hops:
            relevant.setdefault(h, None)
    same_pairs, order_pairs, near_pairs = needed_pairs(b, relevant, near, feasibility)
    fam.add_same(b, same_pairs)
    fam.add_order(b, order_pairs)
    fam.add_delays(b, relevant)
    if applies(b, feasibility, near):
        add_pair_families(b)

    problem = AllocationProblem(
        sla, opts, processors, cands, b.milp, b.x, b.z, b.order, b.indicator, encodings, near
    )
    for enc in encodings:
        for i, ng in enumerate(enc.nogoods):
            problem.add_nogood(ng, f"{enc.constraint.name}#{i}")
        if enc.pairwise is not None:
            fam.add_pairwise(b.milp, b.indicator, enc.constraint.name, enc.pairwise)
    if feasibility:
        return problem
    if near is not None:
        add_repair_objective(b, near, near_pairs)
    else:
        add_objective(b)
    return problem


# --- decoding -----------------------------------------------------------------


def decode(problem: AllocationProblem, values: Sequence[float]) -> Sea:
    """The SEA encoded by a MILP solution: placement, order, timestep per processor.

    Orders follow the solution's precedence binaries; models they leave free
    keep the SLA's declaration order (the deterministic tie-break).
    """
    sla = problem.sla
    models = sla.model_names
    rank = {m: i for i, m in enumerate(models)}
    placed: dict[str, list[str]] = {p: [] for p in problem.processors}
    for m in models:
        best = max(problem.processors, key=lambda p: values[problem.x[(m, p)]])
        placed[best].append(m)
    procs: list[Processor] = []
    for p in problem.processors:
        members = placed[p]
        if not members:
            continue
        ts = next(
            (t for (q, t), v in problem.z.items() if q == p and values[v] > 0.5),
            None,
        )
        rule_ts = default_timestep(tuple(model_grain(sla, m) for m in members))
        if ts is None:
            ts = rule_ts
        order = _topological(members, problem.order, values, rank)
        # Every member's offset is congruent modulo ``ts`` (the phase rows).
        phase = sla.model(order[0]).offset % ts
        given = ts != rule_ts or p in problem.options.timesteps or phase != 0
        procs.append(Processor(p, tuple(order), ts, timestep_given=given, phase=phase))
    name = problem.options.sea or f"{sla.name}-allocated"
    return Sea(name, tuple(procs), exchange=problem.options.exchange)


def _topological(
    members: list[str],
    order: Mapping[tuple[str, str], int],
    values: Sequence[float],
    rank: Mapping[str, int],
) -> list[str]:
    succ: dict[str, list[str]] = {m: [] for m in members}
    indeg = dict.fromkeys(members, 0)
    inside = set(members)
    for (a, b), r in order.items():
        if a in inside and b in inside:
            first, second = (a, b) if values[r] > 0.5 else (b, a)
            succ[first].append(second)
            indeg[second] += 1
    heap = [(rank[m], m) for m in members if indeg[m] == 0]
    heapq.heapify(heap)
    out: list[str] = []
    while heap:
        _, m = heapq.heappop(heap)
        out.append(m)
        for s in succ[m]:
            indeg[s] -= 1
            if indeg[s] == 0:
                heapq.heappush(heap, (rank[s], s))
    if len(out) != len(members):
        # Cannot happen with a feasible solution (positions forbid cycles);
        # fall back to the SLA order so that the checker has the last word.
        return sorted(members, key=lambda m: rank[m])
    return out
