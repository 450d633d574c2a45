"""The `tune:` section of a model file: the simulators whose step size a search may change.

``tune: {c: {min: 20, max: 60}}`` names simulators of the `structure:`
configuration and the range of each one's step, in the file's ``time_unit``.
The steps a range allows are those the master runs (libcosim: the multiples of
its base step, ``sla_sea.semantics.masters``), so a range that holds none, a
name that is not a simulator of the configuration, or a simulator whose step
the configuration cannot say (an SSP component that runs at the system's base
step) are located errors here, before any search.
"""

from __future__ import annotations

from fractions import Fraction

from sla_sea.diagnostics import Label
from sla_sea.importers.structure import Structure
from sla_sea.importers.units import PER_SECOND
from sla_sea.loading.reporter import names, point
from sla_sea.loading.sla_reader import SlaReader
from sla_sea.loading.suggest import did_you_mean
from sla_sea.loading.yamlnodes import YNode, YScalar
from sla_sea.model import Model, StepRange, Tuning
from sla_sea.semantics.masters import LIBCOSIM, Master
from sla_sea.source import Span

EXAMPLE = "tune: {c: {min: 20, max: 60}}"
#: Most steps one range may allow (each is a variable of the search; a hostile range
#: of 2**63 ticks would otherwise be enumerated).
MAX_STEPS = 1000


def base_grid(structure: Structure, unit: str) -> int:
    """The master's base step in ticks of ``unit``: every step it runs is a multiple of it.

    A base step that is not a whole number of ticks (0.5 ms in ``ms``) makes the
    grid its smallest multiple that is; no base step at all: every tick.
    """
    if structure.base_step is None:
        return 1
    ticks = Fraction(structure.base_step.seconds) * PER_SECOND[unit]
    return max(1, ticks.numerator)


def read_tune(loader: SlaReader, node: YNode, key_span: Span, unit_given: bool) -> Tuning | None:
    """The `tune:` section, read once the models are known (`models:` may add offsets)."""
    return _TuneReader(loader).read(node, key_span, unit_given)


class _TuneReader:
    def __init__(self, loader: SlaReader) -> None:
        self.loader = loader
        self.report = loader.report
        self.unit = loader.unit
        self.master: Master = LIBCOSIM
        self.grid = 1

    def read(self, node: YNode, key_span: Span, unit_given: bool) -> Tuning | None:
        loader = self.loader
        imported = loader.imported
        if imported is None:
            self.report.error(
                "E103",
                "`tune` changes the step sizes of a configuration: it needs a `structure:` key",
                key_span,
                "no configuration imported",
                help="import the configuration with `structure: OspSystemStructure.xml`",
            )
            return None
        if not unit_given:
            self.report.error(
                "E105",
                "`tune` gives its ranges in `time_unit`, which the model file must then state",
                point(key_span),
                "`time_unit` is required with `tune`",
                help="add `time_unit: ms` (or the unit the ranges are written in)",
            )
            return None
        body = loader.mapping(node, "`tune`", EXAMPLE)
        if body is None or self.unit is None:
            return None
        structure = imported.structure
        self.grid = base_grid(structure, self.unit)
        ranges: list[StepRange] = []
        for key, value in body.entries:
            found = self._range(key, value, imported.models, structure)
            if found is not None:
                ranges.append(found)
        # Inside an archive the structure is named `system.ssp!SystemStructure.ssd`.
        configuration = structure.file.removesuffix("!SystemStructure.ssd")
        return Tuning(tuple(ranges), self.master.name, self.grid, configuration)

    def _range(
        self, key: YNode, value: YNode, models: dict[str, Model], structure: Structure
    ) -> StepRange | None:
        master, grid = self.master, self.grid
        name = key.text if isinstance(key, YScalar) else ""
        if name not in models:
            declared = any(m.name == name for m in self.loader.models)
            self.report.error(
                "E201",
                f"`tune` names `{name}`, which is not a simulator of the configuration",
                key.span,
                "declared in the model file" if declared else "no such simulator",
                help=(
                    "only the configuration's simulators have a step size to change"
                    if declared
                    else did_you_mean(name, list(models))
                    or f"simulators: {names(sorted(models), 8)}"
                ),
            )
            return None
        where = f"the range of `{name}`"
        body = self.loader.mapping(value, f"`tune` of `{name}`", f"{name}: {{min: 20, max: 60}}")
        if body is None:
            return None
        bounds = ("min", "max")
        f = self.loader.fields(body, bounds, where, point(body.span), required=bounds)
        low, high = (
            self.loader.integer(f.values[k], f"`{k}` of `{name}`", k, minimum=1, time=True)
            if k in f
            else None
            for k in bounds
        )
        if low is None or high is None or not self._tunable(name, models[name], structure, key):
            return None
        unit = self.unit
        if low > high:
            self.report.error(
                "E128",
                f"{where} is empty: `min` {low} {unit} is above `max` {high} {unit}",
                body.span,
                "min > max",
                help="swap them, or write the range the step may take",
            )
            return None
        if (high - low) // grid >= MAX_STEPS:
            self.report.error(
                "E128",
                f"{where}, {low}..{high} {unit}, holds more than {MAX_STEPS} steps of"
                f" {grid} {unit}: the search takes at most {MAX_STEPS} per simulator",
                body.span,
                "too many steps",
                help="narrow the range to the steps worth trying",
            )
            return None
        steps = master.allowed(low, high, grid)
        if not steps:
            below, above = (low // grid) * grid, -(-high // grid) * grid
            near = [v for v in (below, above) if v > 0]
            self.report.error(
                "E128",
                f"{where}, {low}..{high} {unit}, holds no step {master.name} can run:"
                f" steps are multiples of the base step, {grid} {unit}",
                body.span,
                "no multiple of the base step",
                help="widen it to " + " or ".join(f"{v} {unit}" for v in near),
            )
            return None
        return StepRange(name, low, high, steps, key.span)

    def _tunable(self, name: str, model: Model, structure: Structure, key: YNode) -> bool:
        """Whether ``name``'s step can change and be written back; E129 if not."""
        component = structure.component(name)
        period = component.period if component is not None else None
        why = None
        if model.offset:
            why = (
                f"`{name}` has an offset ({model.offset} {self.unit}): a simulator stepping"
                " at its step size starts at 0",
                "remove the offset, or leave its step as it is",
            )
        elif structure.format == "fmu":
            why = (
                f"`{name}` is an FMU of a list: no configuration holds its step size",
                "import an OSP-IS or SSP configuration with `structure:`",
            )
        elif structure.format == "ssp" and (
            period is None
            or (structure.base_step is not None and period.span == structure.base_step.span)
        ):
            why = (
                f"the step of `{name}` is not its own in the configuration: it runs at the"
                " system's base step",
                f"give `{name}` an `osp:StepSizeHint` in its `Annotations`",
            )
        shared = [
            c.name
            for c in structure.components
            if period is not None
            and c.name != name
            and c.period is not None
            and c.period.span == period.span
        ]
        if why is None and shared and structure.format == "ssp":
            why = (
                f"the step of `{name}` is one attribute shared with {names(shared)}:"
                " changing it changes theirs",
                f"give `{name}` an `osp:StepSizeHint` of its own",
            )
        if why is None:
            return True
        secondary = [Label(period.span, "its step comes from here")] if period else []
        self.report.error(
            "E129", why[0], key.span, "cannot be tuned", help=why[1], secondary=secondary
        )
        return False
