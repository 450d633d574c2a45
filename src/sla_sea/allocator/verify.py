"""Verification of a proposed SEA by the exact checker, and the cuts it yields.

The MILP is never the only judge: each proposed mapping is
checked with :func:`sla_sea.analysis.checker.check`, and each violated constraint turns
into a no-good on the delays its hops have in that mapping, which is valid for
every mapping (a constraint's verdict depends on its hops' delays only).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Protocol

from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.encoding import (
    ConstraintEncoding,
    HopState,
    NoGood,
    constraint_hops,
    model_load,
    state_of,
)
from sla_sea.allocator.repair import distance
from sla_sea.analysis.checker import check
from sla_sea.analysis.report import Report
from sla_sea.model import Dataflow, Sea, Sla
from sla_sea.semantics.readrule import read_rule


class AllocationProblem(Protocol):
    """What verification reads of an allocation problem (``problem.AllocationProblem``)."""

    sla: Sla
    options: AllocationOptions
    processors: tuple[str, ...]
    encodings: tuple[ConstraintEncoding, ...]
    near: Sea | None


@dataclass(frozen=True, slots=True)
class Verdict:
    """The checker's answer on a proposed SEA, and the cuts for what failed."""

    report: Report
    ok: bool
    #: ``(constraint name, no-good)`` per violated constraint.
    cuts: tuple[tuple[str, NoGood], ...]
    #: Analysis problems that no cut can fix (e.g. instance limits).
    errors: tuple[str, ...]


def verify(problem: AllocationProblem, sea: Sea) -> Verdict:
    """Check ``sea`` against the constraints ``problem`` honours."""
    sla = problem.sla
    chosen = tuple(enc.constraint for enc in problem.encodings)
    sub = replace(sla, constraints=chosen)
    report = check(sub, sea)
    cuts: list[tuple[str, NoGood]] = []
    for enc in problem.encodings:
        res = next(
            (r for r in report.constraints if r.constraint.name == enc.constraint.name), None
        )
        if res is None or res.ok:
            continue
        hops = constraint_hops(enc.paths)
        if enc.pairwise is not None:
            # Only the pair that fails needs cutting (the rows should have
            # excluded it already: this is the safety net).
            delays = {h: _state(sla, sea, h) for h in hops}
            pair = enc.pairwise.violated_pair(delays)
            if pair is not None:
                hops = constraint_hops(tuple(enc.pairwise.paths[i].path for i in pair))
        cuts.append((enc.constraint.name, tuple((h, _state(sla, sea, h)) for h in hops)))
    checked = {r.constraint.name for r in report.constraints}
    errors = tuple(d.message for d in report.diagnostics if d.code == "E304") + tuple(
        f"constraint `{e.constraint.name}` could not be analysed"
        for e in problem.encodings
        if e.constraint.name not in checked
    )
    return Verdict(report, report.ok and not errors, tuple(cuts), errors)


def _state(sla: Sla, sea: Sea, hop: Dataflow) -> HopState:
    rule = read_rule(sla, sea, hop)
    return state_of(rule.delay, rule.exchange)


def traffic(sla: Sla, sea: Sea) -> int:
    """Dataflows whose producer and consumer run on different processors."""
    return sum(
        1
        for df in sla.dataflows
        if sea.processor_of(df.producer).name != sea.processor_of(df.consumer).name
    )


def loads(sla: Sla, sea: Sea) -> dict[str, float]:
    """Each processor's load: the sum of ``cost / period`` of its models."""
    return {p.name: sum(model_load(sla, m) for m in p.order) for p in sea.processors}


def max_load(sla: Sla, sea: Sea) -> float:
    return max(loads(sla, sea).values(), default=0.0)


def structural_problems(problem: AllocationProblem, sea: Sea) -> list[str]:
    """Requirements outside the SLA that ``sea`` breaks (a guard on the decoder)."""
    opts = problem.options
    out: list[str] = []
    names = {p.name for p in sea.processors}
    if opts.exact and len(names) != len(problem.processors):
        out.append(f"uses {len(names)} processors, not exactly {len(problem.processors)}")
    if opts.load_bound is not None:
        for p, load in loads(problem.sla, sea).items():
            if load > opts.load_bound * (1 + 1e-9) + 1e-12:
                out.append(f"load of `{p}` is {load:g} > {opts.load_bound:g}")
    for m, p in opts.pinned.items():
        if sea.processor_of(m).name != p:
            out.append(f"`{m}` is not on `{p}`")
    for g in opts.together:
        if len({sea.processor_of(m).name for m in g}) > 1:
            out.append(f"{', '.join(g)} do not share a processor")
    for g in opts.apart:
        if len({sea.processor_of(m).name for m in g}) < len(g):
            out.append(f"{', '.join(g)} do not run on different processors")
    for p, t in opts.timesteps.items():
        if p in names and sea.processor(p).timestep != t:
            out.append(f"timestep of `{p}` is not {t}")
    return out


def primary_value(sla: Sla, sea: Sea, objective: str, near: Sea | None) -> float:
    """The objective's primary value on ``sea`` (what the user asked to minimise)."""
    if near is not None:
        return float(distance(near, sea).moves)
    if objective == "traffic":
        return float(traffic(sla, sea))
    if objective == "balance":
        return max_load(sla, sea)
    return float(len(sea.processors))


def problem_value(problem: AllocationProblem, sea: Sea) -> float:
    """:func:`primary_value` of ``sea`` for ``problem``'s objective (the progress line's)."""
    return primary_value(problem.sla, sea, problem.options.objective, problem.near)
