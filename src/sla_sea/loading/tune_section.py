"""The `tune:` section of a model file: the simulators whose step size a search may change.

``tune: {c: {min: 20, max: 60}}`` names simulators of the `structure:`
configuration and the range of each one's step, in the file's ``time_unit``.
The master that runs the configuration (``master:``, default the file's:
libcosim for OSP-IS) decides the rest, through its profile
(``sla_sea.masters.steps``): a range allows the steps it runs as written
(libcosim and Ecos: multiples of their base step that their rounding keeps;
FMPy: any step), and where each step is written decides what one decision
changes. A step written once for several simulators (OMSimulator's
``oms:FixedStepMaster stepSize`` of a system, FMPy's one ``step_size``) is one
decision: naming any of them tunes all, within the ranges of those named. A
range that allows no step, a name that is no simulator, a step that is not
written where it can be edited, or a configuration that no master runs, is a
located error here, before any search.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from sla_sea.diagnostics import Label
from sla_sea.importers.structure import Component, Structure
from sla_sea.loading.reporter import names, point
from sla_sea.loading.sla_reader import Imported, SlaReader
from sla_sea.loading.suggest import did_you_mean
from sla_sea.loading.yamlnodes import YNode, YScalar
from sla_sea.masters.steps import StepRule, rule
from sla_sea.model import Model, StepRange, Tuning
from sla_sea.source import Span

EXAMPLE = "tune: {c: {min: 20, max: 60}}"
#: Most steps one range may allow (each is a variable of the search; a hostile range
#: of 2**63 ticks would otherwise be enumerated).
MAX_STEPS = 1000
#: A step written once for several components (OMSimulator's system step) is edited there.
_SHARED_SOURCES = ("`FixedStepMaster`",)
#: Where a step is decided (a key), the simulators it sets, and its name for messages.
_Source = tuple[object, tuple[str, ...], str]


@dataclass(slots=True)
class _Decision:
    """One step of the search: the simulators it sets, and the ranges named for it."""

    members: tuple[str, ...]
    source: str
    #: ``(simulator, low, high, where)`` of each range that names one of the members.
    named: list[tuple[str, int, int, Span]] = field(default_factory=list)


def read_tune(loader: SlaReader, node: YNode, key_span: Span, unit_given: bool) -> Tuning | None:
    """The `tune:` section, read once the models are known (`models:` may add offsets)."""
    return _TuneReader(loader).read(node, key_span, unit_given)


class _TuneReader:
    def __init__(self, loader: SlaReader) -> None:
        self.loader = loader
        self.report = loader.report
        self.unit = loader.unit or "s"

    def read(self, node: YNode, key_span: Span, unit_given: bool) -> Tuning | None:
        imported = self.loader.imported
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
        plan, written = imported.plan, imported.written or imported.structure
        if plan is None:
            self._no_master(written, key_span)
            return None
        body = self.loader.mapping(node, "`tune`", EXAMPLE)
        if body is None or self.loader.unit is None:
            return None
        self.unit = self.loader.unit
        steps = rule(plan.master, self.unit, plan.base)
        decisions: dict[object, _Decision] = {}
        for key, value in body.entries:
            self._entry(key, value, imported, written, steps, decisions)
        ranges = [r for d in decisions.values() if (r := self._range(d, steps)) is not None]
        # Inside an archive the structure is named `system.ssp!SystemStructure.ssd`.
        configuration = written.file.removesuffix("!SystemStructure.ssd")
        return Tuning(tuple(ranges), plan.master, plan.base, configuration)

    def _no_master(self, written: Structure, key_span: Span) -> None:
        """E128: no master runs the file, so no rule says which steps it runs."""
        if written.format == "fmu":
            why = "a list of FMUs names no master, and holds no step size to change"
            fix = "import an OSP-IS or SSP configuration with `structure:`"
        else:
            why = "this SSP names no master (it has no `osp:FixedStepAlgorithm`)"
            fix = (
                "name the master that runs it beside `structure:` (`master: ecos` with"
                " `base_step: 0.01`, `master: libcosim` with `base_step:`, or `master: fmpy`)"
            )
        self.report.error(
            "E128",
            f"`tune` chooses the step sizes a master runs, and {why}",
            key_span,
            "no master",
            help=fix,
        )

    def _entry(  # noqa: PLR0917 - one entry, with what it is checked against
        self,
        key: YNode,
        value: YNode,
        imported: Imported,
        written: Structure,
        steps: StepRule,
        decisions: dict[object, _Decision],
    ) -> None:
        name = key.text if isinstance(key, YScalar) else ""
        models = imported.models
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
            return
        bounds = self._bounds(name, value, steps)
        source = self._source(name, models[name], written, steps, key.span)
        if bounds is None or source is None:
            return
        where, members, what = source
        decision = decisions.setdefault(where, _Decision(members, what))
        decision.named.append((name, *bounds))

    def _bounds(self, name: str, value: YNode, steps: StepRule) -> tuple[int, int, Span] | None:
        where = f"the range of `{name}`"
        body = self.loader.mapping(value, f"`tune` of `{name}`", f"{name}: {{min: 20, max: 60}}")
        if body is None:
            return None
        keys = ("min", "max")
        f = self.loader.fields(body, keys, where, point(body.span), required=keys)
        low, high = (
            self.loader.integer(f.values[k], f"`{k}` of `{name}`", k, minimum=1, time=True)
            if k in f
            else None
            for k in keys
        )
        if low is None or high is None:
            return None
        unit = self.unit
        if low > high:
            self.report.error(
                "E218",
                f"{where} is empty: `min` {low} {unit} is above `max` {high} {unit}",
                body.span,
                "min > max",
                help="swap them, or write the range the step may take",
            )
            return None
        if (high - low) // steps.grid >= MAX_STEPS:
            self.report.error(
                "E218",
                f"{where}, {low}..{high} {unit}, holds more than {MAX_STEPS} steps of"
                f" {steps.grid} {unit}: the search takes at most {MAX_STEPS} per simulator",
                body.span,
                "too many steps",
                help="narrow the range to the steps worth trying",
            )
            return None
        return low, high, body.span

    def _source(
        self, name: str, model: Model, written: Structure, steps: StepRule, at: Span
    ) -> _Source | None:
        """Where ``name``'s step is decided: a key, the simulators it sets, its name; E219."""
        if model.offset:
            return self._untunable(
                name,
                at,
                f"`{name}` has an offset ({model.offset} {self.unit}): a simulator stepping at"
                " its step size starts at 0",
                "remove the offset, or leave its step as it is",
            )
        if steps.shared:
            every = tuple(c.name for c in written.components)
            return "shared", every, "FMPy's one `step_size`"
        component = written.component(name)
        assert component is not None  # an imported model is a component of the file
        if written.format == "osp":
            return self._osp_source(name, component, at)
        step = component.period
        base = written.base_step
        if step is None or (base is not None and step.span == base.span):
            return self._untunable(
                name,
                at,
                f"the step of `{name}` is not its own in the configuration: it runs at the"
                " system's base step",
                f"give `{name}` an `osp:StepSizeHint` in its `Annotations`",
                step.span if step is not None else None,
            )
        if "StepSizeHint" in step.origin:
            return step.span, (name,), f"`StepSizeHint` of `{name}`"
        if not any(s in step.origin for s in _SHARED_SOURCES):
            return self._untunable(
                name,
                at,
                f"the step of `{name}` comes from {step.origin}, which `--config-out` cannot"
                " edit",
                f"give `{name}` an `osp:StepSizeHint`, or a system `oms:FixedStepMaster`",
                step.span,
            )
        sharing = tuple(
            c.name for c in written.components if c.period and c.period.span == step.span
        )
        return step.span, sharing, step.origin

    def _osp_source(
        self, name: str, component: Component, at: Span
    ) -> _Source | None:
        step = component.period
        if step is not None and step.origin.startswith("ECCO"):
            return self._untunable(
                name,
                at,
                "libcosim's `ecco` algorithm adapts one common step for every simulator and"
                " ignores their `stepSize`: there is no fixed step to choose",
                "choose the fixed-step algorithm (no `<Algorithm>ecco</Algorithm>`) to tune steps",
                step.span,
            )
        # Its own `stepSize`, or one written on its `Simulator` when it runs at the base step.
        return component.span, (name,), f"`stepSize` of `{name}`"

    def _untunable(
        self, _name: str, at: Span, message: str, help_text: str, source: Span | None = None
    ) -> _Source | None:
        """E219 at ``at``; None, for the caller to return."""
        secondary = [Label(source, "its step comes from here")] if source is not None else []
        self.report.error(
            "E219", message, at, "cannot be tuned", help=help_text, secondary=secondary
        )
        return None

    def _range(self, decision: _Decision, steps: StepRule) -> StepRange | None:
        """The decision's steps: those its master runs in every range named for it."""
        (first, low, high, span), *others = decision.named
        for _, lo, hi, _ in others:
            low, high = max(low, lo), min(high, hi)
        unit, master = self.unit, steps.master
        named = [n for n, *_ in decision.named]
        allowed = steps.allowed(low, high) if low <= high else ()
        if allowed:
            members = (first, *(m for m in decision.members if m != first))
            return StepRange(first, low, high, allowed, span, members, decision.source)
        if len(named) > 1:
            message = (
                f"{', '.join(f'`{n}`' for n in named)} take one step ({decision.source}), and"
                f" their ranges allow no step {master} runs in common"
            )
        else:
            message = f"the range of `{first}`, {low}..{high} {unit}, holds no step {master} runs"
        grid = steps.grid
        self.report.error(
            "E218",
            f"{message}: steps are multiples of the base step, {grid} {unit}, that {master}"
            " runs as written",
            span,
            "no step",
            help=_nearest(steps, low, high, unit),
        )
        return None


def _nearest(steps: StepRule, low: int, high: int, unit: str) -> str:
    """The help of an empty range: the nearest steps the master runs, below and above."""
    grid = steps.grid
    top = low // grid * grid
    below = next(
        (s for s in range(top, max(0, top - MAX_STEPS * grid), -grid) if steps.runs(s) == s), None
    )
    start = max(grid, -(-high // grid) * grid)
    above = next(
        (s for s in range(start, start + MAX_STEPS * grid, grid) if steps.runs(s) == s), None
    )
    near = [f"{v} {unit}" for v in (below, above) if v is not None]
    return "widen it to " + " or ".join(near) if near else "widen it"
