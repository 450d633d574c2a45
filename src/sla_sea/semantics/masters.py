"""What a co-simulation master does with step sizes: the steps it runs, and how it exchanges.

Choosing step sizes (``sla allocate --tune-steps``) depends on the master through
two questions only, and each master answers them here:

- :meth:`Master.allowed`: which steps in a range it can run for a simulator, given
  its base step (libcosim: the multiples of ``BaseStepSize``; a master that rounds
  hints differently answers differently);
- :meth:`Master.execution`: the SLA and SEA it executes when the simulators run at
  given steps, which carries its read rule (libcosim: one processor per simulator
  whose timestep is its step, values crossing at common step boundaries,
  ``exchange: common-steps``).

Everything else (the search, its encoding, the checker that verifies) is the same
for every master. A master is registered in :data:`MASTERS` by name.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Protocol

from sla_sea.model import Model, Processor, Sea, Sla


class Master(Protocol):
    """A co-simulation master, as far as its step sizes and its exchange are concerned."""

    @property
    def name(self) -> str: ...

    def allowed(self, low: int, high: int, base: int) -> tuple[int, ...]:
        """The steps in ``low..high`` (ticks) it can run, ascending, for ``base`` ticks."""
        ...

    def execution(self, sla: Sla, steps: Mapping[str, int]) -> tuple[Sla, Sea]:
        """``sla`` with the simulators in ``steps`` at those steps, and the SEA it runs."""
        ...


@dataclass(frozen=True, slots=True)
class Libcosim:
    """libcosim's fixed-step algorithm (``docs/fmi.md``, the libcosim rule).

    A simulator steps every ``stepSize / BaseStepSize`` base steps, so it runs the
    multiples of the base step; values cross between two simulators at the
    multiples of the lcm of their steps.
    """

    name: str = "libcosim"

    def allowed(self, low: int, high: int, base: int) -> tuple[int, ...]:
        first = max(1, -(-low // base))
        return tuple(k * base for k in range(first, high // base + 1))

    def execution(self, sla: Sla, steps: Mapping[str, int]) -> tuple[Sla, Sea]:
        stepped = sla
        if any(sla.model(m).period != s for m, s in steps.items()):
            models = tuple(
                m if steps.get(m.name, m.period) == m.period else with_period(m, steps[m.name])
                for m in sla.models
            )
            stepped = replace(sla, models=models)  # the lookup tables follow the new models
        processors = tuple(
            Processor(m.name, (m.name,), m.period, timestep_given=True) for m in stepped.models
        )
        return stepped, Sea(f"{sla.name}-{self.name}", processors, exchange="common-steps")


def with_period(model: Model, period: int) -> Model:
    """``model`` at another period (``dataclasses.replace``, without its introspection:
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


LIBCOSIM = Libcosim()

#: Masters by the name the ``tune:`` section and the options use.
MASTERS: dict[str, Master] = {LIBCOSIM.name: LIBCOSIM}
