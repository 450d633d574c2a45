"""What a master lets a step search change: the steps it runs as written, and its SEA at them.

Choosing step sizes (``sla allocate --tune-steps``) asks the master that runs the
configuration two things, and its profile answers both with the rules the plans
use (one implementation of each):

- :meth:`StepRule.allowed`: which steps in a range it runs *exactly as written*,
  the fixed points of the profile's ``period`` (libcosim truncates to nanoseconds
  and rounds down to whole base steps, so a step it runs is a multiple of the base
  step whose nanoseconds survive; Ecos rounds ``hint / base`` up in doubles, so
  ``0.07`` on a ``0.01`` base is not among them, it runs at 80 ms; FMPy runs its
  one ``step_size``, any step);
- :meth:`StepRule.execution`: the SLA at given steps and the SEA the master then
  executes, one logical processor per component whose timestep is the profile's
  ``timestep`` (libcosim and FMPy: the component's step; Ecos: the base step),
  with its exchange (libcosim: ``common-steps``; Ecos and FMPy: ``every-step``).

Under FMPy every component takes the one step (:attr:`StepRule.shared`): the
search then has one decision for all of them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from fractions import Fraction
from typing import Literal

from sla_sea.importers.units import PER_SECOND, to_ticks
from sla_sea.masters import ecos, fmpy, libcosim
from sla_sea.masters.plan import MasterName
from sla_sea.model import Model, Processor, Sea, Sla

Period = Callable[[Fraction | None, Fraction], Fraction]
Timestep = Callable[[Fraction, Fraction], Fraction]
Exchange = Literal["every-step", "common-steps"]

#: Each master's ``(period, timestep, exchange, shared)``, from its profile module.
_PROFILES: dict[str, tuple[Period, Timestep, Exchange, bool]] = {
    "libcosim": (libcosim.period, libcosim.timestep, libcosim.EXCHANGE, False),
    "ecos": (ecos.period, ecos.timestep, ecos.EXCHANGE, False),
    "fmpy": (fmpy.period, fmpy.timestep, fmpy.EXCHANGE, True),
}


@dataclass(frozen=True, slots=True)
class StepRule:
    """One master's step rule, on its base step, in ticks of ``unit``."""

    master: MasterName
    unit: str
    #: The base step the master runs at (seconds; FMPy: its current one step).
    base: Fraction

    @property
    def exchange(self) -> Exchange:
        return _PROFILES[self.master][2]

    @property
    def shared(self) -> bool:
        """Every component takes one step (FMPy's ``step_size``)."""
        return _PROFILES[self.master][3]

    @property
    def grid(self) -> int:
        """Ticks of which every step the master runs is a multiple (FMPy: any tick)."""
        if self.shared:
            return 1
        least = _PROFILES[self.master][0](None, self.base) * PER_SECOND[self.unit]
        # A base step that is no whole number of ticks (0.5 ms in `ms`): its least whole multiple.
        return max(1, least.numerator)

    def runs(self, ticks: int) -> int | None:
        """The step (ticks) the master runs a component at whose file asks ``ticks``."""
        if self.shared:
            return ticks
        seconds = _PROFILES[self.master][0](Fraction(ticks, PER_SECOND[self.unit]), self.base)
        return to_ticks(seconds, self.unit)

    def allowed(self, low: int, high: int) -> tuple[int, ...]:
        """The steps in ``low..high`` (ticks) the master runs as written, ascending."""
        grid = self.grid
        first = max(grid, -(-low // grid) * grid)
        return tuple(s for s in range(first, high + 1, grid) if self.runs(s) == s)

    def timestep(self, step: int) -> int:
        """The timestep (ticks) of the processor of a component that runs at ``step``."""
        per = PER_SECOND[self.unit]
        if self.shared:
            return step
        seconds = _PROFILES[self.master][1](Fraction(step, per), self.base)
        ticks = to_ticks(seconds, self.unit)
        # The plan refused a base step that is no whole number of ticks (E126).
        return ticks if ticks is not None and ticks > 0 else step

    def execution(self, sla: Sla, steps: Mapping[str, int]) -> tuple[Sla, Sea]:
        """``sla`` with the models of ``steps`` at those steps, and the SEA the master runs."""
        stepped = sla
        if any(sla.model(m).period != s for m, s in steps.items()):
            models = tuple(
                m if steps.get(m.name, m.period) == m.period else with_period(m, steps[m.name])
                for m in sla.models
            )
            stepped = replace(sla, models=models)  # the lookup tables follow the new models
        processors = tuple(
            Processor(m.name, (m.name,), self.timestep(m.period), timestep_given=True)
            for m in stepped.models
        )
        return stepped, Sea(self.master, processors, exchange=self.exchange)


def rule(master: str, unit: str, base: Fraction | None = None) -> StepRule:
    """The step rule of ``master`` (a name of ``sla_sea.masters.MASTERS``) on ``base``
    seconds (None: one tick of ``unit``, for an SLA written without a configuration).

    Raises:
        KeyError: an unknown master.
    """
    if master not in _PROFILES:
        raise KeyError(master)
    seconds = base if base is not None else Fraction(1, PER_SECOND[unit])
    return StepRule(master, unit, seconds)  # type: ignore[arg-type]


def with_period(model: Model, period: int) -> Model:
    """``model`` at another period (``dataclasses.replace`` without its introspection:
    a search builds many)."""
    return Model(
        model.name,
        period,
        model.offset,
        model.inputs,
        model.outputs,
        model.initial,
        model.cost,
        model.kind,
        model.description,
        model.span,
    )
