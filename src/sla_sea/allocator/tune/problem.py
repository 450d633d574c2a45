"""The step-size MILP: one-hot step variables, the constraints' no-goods, the cost objective.

``y[d, s] = 1``: decision ``d`` (a step that sets one or more simulators) is
``s``, exactly one per decision. Each constraint's forbidden step combinations are no-good rows
(``encode.py``), coincidence groups of many paths pairwise rows over profile
binaries (the allocator's ``families.add_pairwise``). The objective is linear in
``y``: ``sum(cost_d / s * y[d, s])`` (``cost_d``: the costs of the simulators ``d``
sets), plus a tie-break term per changed step.

When every ``cost / step`` is a multiple of ``1 / scale`` for a scale up to
:data:`MAX_SCALE`, the costs are scaled to integers and each change weighs
``1 / (n + 1)`` (n tuned simulators): two different costs differ by at least 1
and all the changes together by less, so one solve gives the least cost and,
among the least-cost answers, the fewest changed steps (exactly). Otherwise
the costs stay fractions and a change weighs a ten-millionth of the smallest
cost step, so costs closer than that count as equal.

A :class:`TuneProblem` is what the propose-verify-cut loop (``allocator/loop.py``)
runs: a MILP solution is proposed as the SEA the master executes, and the checker
judges it on the SLA at those steps.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from fractions import Fraction
from math import lcm

from sla_sea.allocator import families as fam
from sla_sea.allocator.encoding import MAX_COMBINATIONS
from sla_sea.allocator.milp import Milp
from sla_sea.allocator.tune.encode import StepEncoding, StepNoGood, encode
from sla_sea.allocator.tune.space import StepSpace
from sla_sea.analysis.checker import CheckOptions, check
from sla_sea.analysis.report import Report
from sla_sea.model import Constraint, Sea, Sla

#: Largest scale that makes the costs integers (beyond it: fractional costs, see above).
MAX_SCALE = 10**9


@dataclass(frozen=True, slots=True)
class StepVerdict:
    """The checker's verdict on proposed steps, and a cut per constraint that fails."""

    report: Report
    ok: bool
    cuts: tuple[tuple[str, StepNoGood], ...]


@dataclass(slots=True)
class TuneProblem:
    """The MILP of one step-size search, with the maps to decode and cut it."""

    space: StepSpace
    milp: Milp
    y: dict[tuple[str, int], int]
    encodings: tuple[StepEncoding, ...]
    #: Costs were scaled by this to integers (None: left as fractions).
    scale: int | None
    #: The weight of one changed step in the objective.
    tie: float
    cuts: int = 0
    #: ``(simulator, step)`` -> the coefficients of its one-hot variable (for rows).
    indicator: dict[tuple[str, int], dict[int, float]] = field(default_factory=dict)
    #: Proposals so far: id of the SEA -> (SEA, SLA at its steps, the steps).
    proposed: dict[int, tuple[Sea, Sla, dict[str, int]]] = field(default_factory=dict)

    @property
    def lazy(self) -> bool:
        return any(not e.exact for e in self.encodings)

    def add_nogood(self, nogood: StepNoGood, name: str) -> None:
        self.milp.add(fam.nogood_row(self.indicator, nogood), None, len(nogood) - 1, name)

    def steps_of(self, values: Sequence[float]) -> dict[str, int]:
        return {m: s for (m, s), k in self.y.items() if values[k] > 0.5}

    def propose(self, values: Sequence[float]) -> Sea:
        steps = self.steps_of(values)
        sla, sea = self.space.execution(steps)
        self.proposed[id(sea)] = (sea, sla, steps)
        return sea

    def proposal(self, sea: Sea) -> tuple[Sla, dict[str, int]]:
        """The SLA and steps of a SEA that :meth:`propose` (or :meth:`adopt`) returned."""
        _, sla, steps = self.proposed[id(sea)]
        return sla, steps

    def adopt(self, steps: Mapping[str, int]) -> Sea:
        """``steps`` as a proposal (a known assignment, e.g. the current steps)."""
        sla, sea = self.space.execution(steps)
        self.proposed[id(sea)] = (sea, sla, dict(steps))
        return sea

    def judge(self, sea: Sea) -> StepVerdict:
        """Check the SLA at the proposed steps; each failing constraint is cut on its steps."""
        sla, steps = self.proposal(sea)
        chosen = {e.constraint.name for e in self.encodings}
        report = check(_restricted(sla, chosen), sea, options=CheckOptions(verify_help=False))
        verdicts = {r.constraint.name: r.ok for r in report.constraints}
        cuts: list[tuple[str, StepNoGood]] = []
        encodings = list(self.encodings)
        for i, enc in enumerate(encodings):
            if verdicts.get(enc.constraint.name, False):
                continue
            name = enc.constraint.name
            if not enc.exact and enc.combinations <= MAX_COMBINATIONS:
                # Left out for time: now that it fails, encode it whole (every no-good).
                full = encode(self.space, enc.constraint)
                if full.exact and full.pairwise is None:
                    encodings[i] = full
                    cuts.extend((name, ng) for ng in full.nogoods)
                    continue
            keys = enc.keys
            if enc.pairwise is not None:
                pair = enc.pairwise.violated_pair(steps)
                if pair is not None:
                    keys = tuple(dict.fromkeys(k for j in pair for k in enc.pairwise.paths[j].hops))
            cuts.append((name, tuple((k, steps[k]) for k in keys)))
        self.encodings = tuple(encodings)
        ok = not cuts and all(verdicts.get(n, False) for n in chosen)
        return StepVerdict(report, ok, tuple(cuts))

    def value(self, sea: Sea) -> float:
        """The simulation cost ``sum(cost / step)`` at the proposal's steps."""
        return float(self.space.cost(self.proposal(sea)[1]))

    def values_of(self, steps: Mapping[str, int]) -> tuple[float, ...] | None:
        """A complete MILP solution for ``steps`` (None when profile rows need a solve)."""
        if any(e.pairwise is not None for e in self.encodings):
            return None
        out = [0.0] * len(self.milp.names)
        for (m, s), k in self.y.items():
            out[k] = 1.0 if steps[m] == s else 0.0
        return tuple(out)

    def cost_bound(self, bound: float | None) -> float | None:
        """A lower bound on the cost from a bound on the MILP objective (ties taken off)."""
        if bound is None:
            return None
        ties = self.tie * len(self.space.names)
        scaled = bound - ties
        return max(0.0, scaled / self.scale if self.scale else scaled)


def _restricted(sla: Sla, names: set[str]) -> Sla:
    if len(names) == len(sla.constraints):
        return sla
    return replace(sla, constraints=tuple(c for c in sla.constraints if c.name in names))


def _scale(space: StepSpace) -> int | None:
    """The lcm of the denominators of every ``cost / step``, if at most :data:`MAX_SCALE`."""
    scale = 1
    terms = [(space.decision_weight(d), space.choices[d]) for d in space.names]
    terms += [(space.weight(m), (space.sla.model(m).period,)) for m in space.fixed()]
    for weight, steps in terms:
        for s in steps:
            scale = lcm(scale, (weight / s).denominator)
            if scale > MAX_SCALE:
                return None
    return scale


def build(
    space: StepSpace,
    *,
    constraints: Sequence[Constraint] | None = None,
    feasibility: bool = False,
    encode_until: float | None = None,
) -> TuneProblem:
    """The MILP of ``space`` (``constraints``: a subset honoured; ``feasibility``: no objective).

    Constraints still to encode at ``encode_until`` (a ``time.perf_counter()``
    instant) are left to the cut loop, so that a time limit leaves time to search.
    """
    milp = Milp()
    y: dict[tuple[str, int], int] = {}
    for m in space.names:
        for s in space.choices[m]:
            y[(m, s)] = milp.var(f"step[{m}]={s}")
        milp.add({y[(m, s)]: 1.0 for s in space.choices[m]}, 1, 1, f"one_step[{m}]")
    chosen = space.sla.constraints if constraints is None else tuple(constraints)
    encodings = tuple(
        encode(space, c, lazy=encode_until is not None and time.perf_counter() > encode_until)
        for c in chosen
    )
    scale = _scale(space)
    indicator = {key: {v: 1.0} for key, v in y.items()}
    problem = TuneProblem(space, milp, y, encodings, scale, 0.0, indicator=indicator)
    for enc in encodings:
        for i, ng in enumerate(enc.nogoods):
            problem.add_nogood(ng, f"{enc.constraint.name}#{i}")
        if enc.pairwise is not None:
            fam.add_pairwise(milp, indicator, enc.constraint.name, enc.pairwise)
    if not feasibility:
        _objective(problem)
    return problem


def _objective(problem: TuneProblem) -> None:
    space, milp, scale = problem.space, problem.milp, problem.scale
    factor = Fraction(scale or 1)
    coeffs = {k: float(space.decision_weight(d) / s * factor) for (d, s), k in problem.y.items()}
    milp.constant = float(
        sum((space.weight(m) / space.sla.model(m).period for m in space.fixed()), Fraction(0))
        * factor
    )
    if scale is not None:
        problem.tie = 1.0 / (len(space.names) + 1)
    else:
        steps = sorted(set(coeffs.values()))
        smallest = min((b - a for a, b in itertools.pairwise(steps)), default=1.0)
        problem.tie = 1e-7 * smallest / (len(space.names) + 1)
    for (m, s), k in problem.y.items():
        if s != space.step(m):
            coeffs[k] += problem.tie
    milp.cost(coeffs)
