"""Dataflow and path latencies with their witness instances (``docs/semantics.md`` section 5).

A dataflow's latency is closed-form arithmetic on its read rule; a path's is
one :func:`~sla_sea.semantics.chain.scan` of its chain over one steady-state
window (:mod:`sla_sea.semantics.chain` says why that window suffices).
"""

from __future__ import annotations

from dataclasses import dataclass

from sla_sea.diagnostics import Label
from sla_sea.model import Dataflow, Path, Sea, Sla
from sla_sea.semantics.chain import (
    DEFAULT_MAX_INSTANCES,
    Chain,
    Trace,
    check_instance_budget,
    scan,
)
from sla_sea.semantics.readrule import ReadRule, read_rule
from sla_sea.semantics.valuetime import value_age_range


@dataclass(frozen=True, slots=True)
class DataflowLatency:
    """Steady-state latency of one dataflow, and where its warm-up ends."""

    dataflow: Dataflow
    rule: ReadRule
    min: int
    max: int
    #: First consumer instant that reads a produced value (before: initial values).
    steady_from: int
    #: Consumer instances that read the initial value.
    warmup_instances: int
    #: For an FMU producer, (min, max) of the age in value time: latency minus the
    #: producer's step (``semantics.valuetime``); negative reads come from the future.
    value_age: tuple[int, int] | None = None

    def __repr__(self) -> str:
        return f"<DataflowLatency {self.dataflow.label}: {self.min}..{self.max}>"


@dataclass(frozen=True, slots=True)
class PathLatency:
    """Steady-state latency of a path over one window, with the witness traces."""

    path: Path
    min: int
    max: int
    witness_min: Trace
    witness_max: Trace
    steady_from: int
    #: Consumer instances examined (one steady-state window of the path).
    instances: int
    window: int

    def __repr__(self) -> str:
        return f"<PathLatency {self.path.label}: {self.min}..{self.max}>"


def dataflow_latency(sla: Sla, sea: Sea, dataflow: Dataflow) -> DataflowLatency:
    """The one-hop latency of ``dataflow`` from closed-form arithmetic."""
    rule = read_rule(sla, sea, dataflow)
    steady = rule.first_defined()
    cons = sla.model(dataflow.consumer)
    return DataflowLatency(
        dataflow=dataflow,
        rule=rule,
        min=rule.latency_min,
        max=rule.latency_max,
        steady_from=steady,
        warmup_instances=(steady - cons.offset) // cons.period,
        value_age=value_age_range(rule) if dataflow.producer in sla.fmus else None,
    )


@dataclass(frozen=True, slots=True)
class PathScan:
    """A path's latencies over one window, with the instances outside given bounds."""

    latency: PathLatency
    violations: int
    first_violation: Trace | None
    #: ``(instant, latency)`` of the violating instances (at most
    #: :data:`~sla_sea.semantics.chain.MAX_LISTED`).
    violating: tuple[tuple[int, int], ...] = ()


def scan_path(
    sla: Sla,
    sea: Sea,
    path: Path,
    *,
    bounds: tuple[int | None, int | None] = (None, None),
    what: str | None = None,
    label: Label | None = None,
    max_instances: int = DEFAULT_MAX_INSTANCES,
) -> PathScan:
    """Every steady-state instance of one window: min, max, and ``bounds`` violations.

    Raises:
        AnalysisLimitError: the window has more consumer instances than ``max_instances``.
    """
    chain = Chain.of(sla, sea, path)
    count = chain.window // chain.consumer_period
    if label is None and path.span:
        label = Label(path.span, "path declared here")
    check_instance_budget(
        count,
        what or f"path `{path.label}`",
        max_instances,
        label,
        periods=[sla.model(m).period for m in path.models],
        unit=chain.consumer_period,
    )
    sc = scan(chain.instants(chain.steady_from, count), chain.latency, bounds)
    wmin = chain.trace(sc.min_at)
    wmax = chain.trace(sc.max_at)
    assert wmin is not None
    assert wmax is not None
    latency = PathLatency(
        path=path,
        min=sc.min,
        max=sc.max,
        witness_min=wmin,
        witness_max=wmax,
        steady_from=chain.steady_from,
        instances=count,
        window=chain.window,
    )
    first = None if sc.first_violation is None else chain.trace(sc.first_violation)
    return PathScan(latency, sc.violations, first, sc.violating)


def path_latency(
    sla: Sla,
    sea: Sea,
    path: Path,
    *,
    max_instances: int = DEFAULT_MAX_INSTANCES,
) -> PathLatency:
    """Min and max latency of ``path`` over one steady-state window, with witnesses.

    Raises:
        AnalysisLimitError: the window has more consumer instances than ``max_instances``.
    """
    return scan_path(sla, sea, path, max_instances=max_instances).latency
