"""The step-size search's space: which simulators may change, to what, and at what cost.

A :class:`StepSpace` is an SLA whose simulators each run at one step (its
period), a master (what it can run, how it exchanges), and for the tuned
simulators the steps they may take. The simulation cost of an assignment is
``sum(cost / step)`` over every simulator (``cost`` from the model file,
default 1), exactly, in fractions of the SLA's time unit.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction

from sla_sea.model import Sea, Sla
from sla_sea.semantics.masters import MASTERS, Master


class TuneError(Exception):
    """The step-size request is invalid (no ``tune:`` section, unknown simulator, bad step...)."""


@dataclass(frozen=True, slots=True)
class StepSpace:
    """What the search chooses: a step for each tuned simulator, among its choices."""

    sla: Sla
    master: Master
    #: The tuned simulators, in the order the request names them.
    names: tuple[str, ...]
    choices: Mapping[str, tuple[int, ...]]

    def step(self, model: str) -> int:
        """The step ``model`` runs at now (its period)."""
        return self.sla.model(model).period

    def weight(self, model: str) -> Fraction:
        """``cost`` of ``model`` as an exact fraction (its decimal text: 0.1 is 1/10)."""
        cost = self.sla.model(model).cost
        return Fraction(1) if cost is None else Fraction(repr(float(cost)))

    def cost(self, steps: Mapping[str, int]) -> Fraction:
        """``sum(cost / step)`` over every simulator, the tuned ones at ``steps``."""
        return sum(
            (self.weight(m.name) / steps.get(m.name, m.period) for m in self.sla.models),
            Fraction(0),
        )

    def changes(self, steps: Mapping[str, int]) -> tuple[tuple[str, int, int], ...]:
        """``(simulator, step now, step in steps)`` for each step ``steps`` changes."""
        return tuple((m, self.step(m), steps[m]) for m in self.names if steps[m] != self.step(m))

    def execution(self, steps: Mapping[str, int]) -> tuple[Sla, Sea]:
        """The SLA and the SEA the master runs with the tuned simulators at ``steps``."""
        return self.master.execution(self.sla, steps)


def space_of(
    sla: Sla,
    ranges: Mapping[str, Sequence[int]] | None = None,
    master: str | Master | None = None,
) -> StepSpace:
    """The space of ``sla``'s ``tune:`` section, or of explicit ``ranges`` (model -> steps).

    Raises:
        TuneError: no ranges, a name that is not a model, a step that is not a
            positive integer, a tuned model with an offset, an unknown master.
    """
    tuning = sla.tuning
    name = master if isinstance(master, str) else None
    if name is None and master is None:
        name = tuning.master if tuning is not None else "libcosim"
    chosen = (
        master if master is not None and not isinstance(master, str) else MASTERS.get(name or "")
    )
    if chosen is None:
        raise TuneError(f"unknown master `{name}`: one of {', '.join(MASTERS)}")
    if ranges is None:
        if tuning is None or not tuning.ranges:
            raise TuneError(
                "the model file has no `tune:` section naming the steps that may change"
            )
        ranges = {r.model: r.steps for r in tuning.ranges}
    problems: list[str] = []
    choices: dict[str, tuple[int, ...]] = {}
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
    if problems:
        raise TuneError("; ".join(problems))
    return StepSpace(sla, chosen, tuple(choices), choices)
