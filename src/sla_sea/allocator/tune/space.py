"""The step-size search's space: which steps may change, to what, and at what cost.

A :class:`StepSpace` is an SLA whose simulators each run at one step (its
period), the step rule of the master that runs them (``sla_sea.masters.steps``:
what it runs, the SEA it executes), and the decisions: each a step that may
take one of its choices and sets one or more simulators (a step written once
for several, FMPy's one step for all). Decisions are named by their first
simulator. The simulation cost of an assignment is ``sum(cost / step)`` over
every simulator (``cost`` from the model file, default 1), exactly, in
fractions of the SLA's time unit.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction

from sla_sea.masters.steps import StepRule, rule
from sla_sea.model import Sea, Sla


class TuneError(Exception):
    """The step-size request is invalid (no ``tune:`` section, unknown simulator, bad step...)."""


@dataclass(frozen=True, slots=True)
class StepSpace:
    """What the search chooses: a step for each decision, among its choices."""

    sla: Sla
    master: StepRule
    #: The decisions, in the order the request names them.
    names: tuple[str, ...]
    choices: Mapping[str, tuple[int, ...]]
    #: The simulators each decision sets (itself first).
    members: Mapping[str, tuple[str, ...]]

    def step(self, decision: str) -> int:
        """The step ``decision`` has now (its simulator's period)."""
        return self.sla.model(decision).period

    def expand(self, steps: Mapping[str, int]) -> dict[str, int]:
        """Decision -> step, as simulator -> step."""
        return {m: s for d, s in steps.items() for m in self.members[d]}

    def weight(self, model: str) -> Fraction:
        """``cost`` of ``model`` as an exact fraction (its decimal text: 0.1 is 1/10)."""
        cost = self.sla.model(model).cost
        return Fraction(1) if cost is None else Fraction(repr(float(cost)))

    def decision_weight(self, decision: str) -> Fraction:
        """The summed ``cost`` of the simulators ``decision`` sets."""
        return sum((self.weight(m) for m in self.members[decision]), Fraction(0))

    def fixed(self) -> tuple[str, ...]:
        """The simulators no decision sets."""
        tuned = {m for d in self.names for m in self.members[d]}
        return tuple(m.name for m in self.sla.models if m.name not in tuned)

    def cost(self, steps: Mapping[str, int]) -> Fraction:
        """``sum(cost / step)`` over every simulator, the tuned ones at ``steps``."""
        each = self.expand(steps)
        return sum(
            (self.weight(m.name) / each.get(m.name, m.period) for m in self.sla.models),
            Fraction(0),
        )

    def changes(self, steps: Mapping[str, int]) -> tuple[tuple[str, int, int], ...]:
        """``(decision, step now, step in steps)`` for each step ``steps`` changes."""
        return tuple((m, self.step(m), steps[m]) for m in self.names if steps[m] != self.step(m))

    def execution(self, steps: Mapping[str, int]) -> tuple[Sla, Sea]:
        """The SLA and the SEA the master runs with the decisions at ``steps``."""
        return self.master.execution(self.sla, self.expand(steps))


def _rule(sla: Sla, master: str | StepRule | None) -> StepRule:
    if isinstance(master, StepRule):
        return master
    tuning = sla.tuning
    name = master or (tuning.master if tuning is not None else "libcosim")
    base = tuning.base if tuning is not None and tuning.master == name else None
    try:
        return rule(name, sla.time_unit, base)
    except KeyError:
        raise TuneError(f"unknown master `{name}`: one of libcosim, ecos, fmpy") from None


def space_of(
    sla: Sla,
    ranges: Mapping[str, Sequence[int]] | None = None,
    master: str | StepRule | None = None,
) -> StepSpace:
    """The space of ``sla``'s ``tune:`` section, or of explicit ``ranges`` (model -> steps).

    Explicit ranges are one decision per simulator, but for simulators that the
    ``tune:`` section says share one step; under a master that runs one step for
    all (FMPy) they are one decision, in the steps every range allows.

    Raises:
        TuneError: no ranges, a name that is not a model, a step that is not a
            positive integer, a tuned model with an offset, an unknown master.
    """
    chosen = _rule(sla, master)
    tuning = sla.tuning
    shared = {m: r.members for r in tuning.ranges for m in r.members} if tuning else {}
    if ranges is None:
        if tuning is None or not tuning.ranges:
            raise TuneError(
                "the model file has no `tune:` section naming the steps that may change"
            )
        ranges = {r.model: r.steps for r in tuning.ranges}
    problems: list[str] = []
    choices: dict[str, tuple[int, ...]] = {}
    members: dict[str, tuple[str, ...]] = {}
    for model, steps in ranges.items():
        values = tuple(sorted(set(steps)))
        if not sla.has_model(model):
            problems.append(f"`{model}` is not a model of the SLA")
        elif not values or any(
            not isinstance(s, int) or isinstance(s, bool) or s < 1 for s in values
        ):
            problems.append(f"the steps of `{model}` must be positive integers, at least one")
        elif sla.model(model).offset:
            problems.append(f"`{model}` has an offset: its step cannot change")
        else:
            choices[model] = values
            members[model] = shared.get(model, (model,))
    if chosen.shared:
        members = dict.fromkeys(members, tuple(m.name for m in sla.models))
    decisions: dict[tuple[str, ...], str] = {}
    for model in list(choices):
        first = decisions.setdefault(members[model], model)
        if first != model:  # a step shared with a decision named before: one decision
            common = tuple(s for s in choices[first] if s in choices.pop(model))
            del members[model]
            choices[first] = common
            if not common:
                problems.append(f"`{first}` and `{model}` take one step; their ranges share none")
    if problems:
        raise TuneError("; ".join(problems))
    members = {d: (d, *(m for m in members[d] if m != d)) for d in choices}
    return StepSpace(sla, chosen, tuple(choices), choices, members)
