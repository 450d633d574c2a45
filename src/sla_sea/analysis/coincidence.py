"""The coincidence constraint, instance by instance (``docs/semantics.md`` section 6).

For every steady-state instance ``(n, t)`` of the consumer, the origins of the
group's paths must be equal (within the tolerance). Equal min/max latencies do
not imply that: the comparison is made per instance.

Explicit groups trace each path. ``from: S`` groups are every simple path from
``S`` to the consumer, and they are never enumerated: the paths are factored
through the strongly connected components (:func:`sla_sea.analysis.pathdag.path_dag`),
and the set of origin instants of ``S`` that reach each model instance is
propagated backwards from the consumer instance, memoised on
``(model, instant)`` (:class:`sla_sea.analysis.origins.OriginPropagator`). A mesh
with 10^9 simple paths costs what one with 10 costs: the model instances
that matter, times the dataflows entering them.
Each distinct origin keeps one back-pointer, from which a witness (a real
simple path and its trace) is rebuilt. See ``docs/performance.md``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING

from sla_sea.diagnostics import AnalysisLimitError, Diagnostic, Label
from sla_sea.model import CoincidenceConstraint, Dataflow, Path, Sea, Sla
from sla_sea.semantics.chain import (
    DEFAULT_MAX_INSTANCES,
    Chain,
    Instance,
    Trace,
    check_instance_budget,
    consumer_instants,
    group_spread,
    group_window,
    scan,
)
from sla_sea.semantics.clock import lcm_of
from sla_sea.semantics.readrule import Placement, placement

if TYPE_CHECKING:
    from sla_sea.analysis.graph import GraphIndex
    from sla_sea.analysis.origins import OriginPropagator
    from sla_sea.analysis.pathdag import PathDag

#: Default cap on the simple segments inside one cycle of a ``from:`` group
#: (the paths themselves are never enumerated).
DEFAULT_MAX_PATHS = 100_000


@dataclass(frozen=True, slots=True)
class Divergence:
    """The hop that makes the oldest data older than the newest, and why."""

    dataflow: Dataflow
    delay: int
    placement: Placement


@dataclass(frozen=True, slots=True)
class CoincidenceViolation:
    """The first violating consumer instance and what each path delivered there."""

    consumer: Instance
    #: One trace per path (explicit group) or per distinct origin (``from:``), oldest first.
    traces: tuple[Trace, ...]
    spread: int
    divergence: Divergence | None


@dataclass(frozen=True, slots=True)
class CoincidenceResult:
    """Verdict of one coincidence constraint over one steady-state window."""

    constraint: CoincidenceConstraint
    #: Explicit groups: every path. ``from:`` groups: the witness paths of the
    #: first violation (or, when the constraint holds, of the first steady instance).
    paths: tuple[Path, ...]
    ok: bool
    #: Violating and examined consumer instances per hyperperiod ``H``.
    violations: int
    instances: int
    #: First consumer instant at or after which no path of the group reads an initial value.
    steady_from: int
    max_spread: int
    first: CoincidenceViolation | None
    #: How many paths the group has (``from:`` groups: counted, not enumerated).
    path_count: int = 0
    #: ``(instant, spread)`` of the violating instances of the window (at most
    #: :data:`~sla_sea.semantics.chain.MAX_LISTED`); the pattern repeats every ``window`` ticks.
    violating: tuple[tuple[int, int], ...] = ()
    window: int = 0

    def __repr__(self) -> str:
        c = self.constraint
        verdict = "ok" if self.ok else "VIOLATED"
        return (
            f"<CoincidenceResult {c.name!r} at {c.consumer!r}: {verdict}, "
            f"{self.violations}/{self.instances} instances violate, "
            f"max spread {self.max_spread} over {self.path_count or len(self.paths)} paths>"
        )


def group_paths(
    sla: Sla, constraint: CoincidenceConstraint, *, max_paths: int = DEFAULT_MAX_PATHS
) -> tuple[Path, ...]:
    """The constraint's paths: explicit, or every simple path ``from:`` the source.

    For a ``from:`` group this enumerates, which can take exponential time:
    :func:`check_coincidence` never calls it for them.

    Raises:
        AnalysisLimitError: a ``from:`` group has more than ``max_paths`` simple paths.
    """
    if constraint.source is None:
        return constraint.paths
    from sla_sea.analysis.graph import simple_paths  # noqa: PLC0415 - `from:` groups only

    out: list[Path] = []
    for p in simple_paths(sla, constraint.source, constraint.consumer, inputs=constraint.inputs):
        out.append(p)
        if len(out) > max_paths:
            raise AnalysisLimitError(
                _limit(
                    constraint,
                    f"more than {max_paths} simple paths",
                    "list the paths explicitly, or limit them with `inputs:`",
                )
            )
    return tuple(out)


def _limit(constraint: CoincidenceConstraint, what: str, help_: str) -> Diagnostic:
    return Diagnostic(
        code="E304",
        message=(
            f"coincidence `{constraint.name}` has {what} from "
            f"`{constraint.source}` to `{constraint.consumer}`"
        ),
        primary=Label(constraint.span, "constraint declared here") if constraint.span else None,
        help=help_,
    )


def _divergence(sea: Sea, traces: Sequence[Trace]) -> Divergence | None:
    # Blame the hop of the oldest data that no newest data took and that adds
    # the most delay: changing it is the smallest fix that can align the
    # origins. Every path tied for oldest or newest counts, and ties go to the
    # hop nearest the consumer, then to the first label, so that the answer
    # never depends on the order in which the paths are listed.
    lo = min(tr.origin.time for tr in traces)
    hi = max(tr.origin.time for tr in traces)
    shared = {h for tr in traces if tr.origin.time == hi for h in tr.path.hops}
    best: tuple[int, int, str, Dataflow] | None = None
    for tr in traces:
        if tr.origin.time != lo:
            continue
        n = len(tr.path.hops)
        for i, (hop, delay) in enumerate(zip(tr.path.hops, tr.delays, strict=True)):
            if hop in shared:
                continue
            # Most delay, then nearest the consumer, then the first label.
            if (
                best is None
                or (delay, i - n) > best[:2]
                or ((delay, i - n) == best[:2] and hop.label < best[2])
            ):
                best = (delay, i - n, hop.label, hop)
    if best is None:
        return None
    return Divergence(best[3], best[0], placement(sea, best[3]))


def check_coincidence(
    sla: Sla,
    sea: Sea,
    constraint: CoincidenceConstraint,
    *,
    hyperperiod: int,
    max_instances: int = DEFAULT_MAX_INSTANCES,
    max_paths: int = DEFAULT_MAX_PATHS,
    index: GraphIndex | None = None,
) -> CoincidenceResult:
    """Evaluate ``constraint`` over one steady-state window of its paths.

    ``index`` (:func:`sla_sea.analysis.graph.graph_index`) shares the graph preparation
    between the ``from:`` groups of one SLA; without it each builds its own.

    Counts are scaled to one ``hyperperiod`` of the whole system (the pattern
    of the group repeats with the lcm of its own periods, which divides it).

    Raises:
        AnalysisLimitError: too many instances, or (``from:`` groups) too many
            simple segments inside one cycle.
    """
    if constraint.source is not None:
        return _check_from(
            sla,
            sea,
            constraint,
            hyperperiod=hyperperiod,
            max_instances=max_instances,
            max_segments=max_paths,
            index=index,
        )
    paths = group_paths(sla, constraint, max_paths=max_paths)
    assert paths, "an explicit group lists its paths"  # the loader requires two or more
    consumer = sla.model(constraint.consumer)
    chains = [Chain.of(sla, sea, p) for p in paths]
    window = group_window(chains, consumer.period)
    count = window // consumer.period
    label = Label(constraint.span, "constraint declared here") if constraint.span else None
    involved = [consumer.period, *(sla.model(m).period for p in paths for m in p.models)]
    check_instance_budget(
        count,
        f"coincidence `{constraint.name}`",
        max_instances,
        label,
        periods=involved,
        unit=consumer.period,
    )
    assert hyperperiod % window == 0, "the group's periods are among the system's"
    scale = hyperperiod // window
    steady = max(ch.steady_from for ch in chains)
    instants = consumer_instants(consumer.offset, consumer.period, steady, count)
    sc = scan(instants, partial(group_spread, chains), (None, constraint.tolerance))
    first = None
    if sc.first_violation is not None:
        t = sc.first_violation
        origins = [ch.origin(t) for ch in chains]
        first = _violation(sea, chains, origins, t, group_spread(chains, t))
    return CoincidenceResult(
        constraint=constraint,
        paths=paths,
        ok=sc.violations == 0,
        violations=sc.violations * scale,
        instances=count * scale,
        steady_from=steady,
        max_spread=sc.max,
        first=first,
        path_count=len(paths),
        violating=sc.violating,
        window=window,
    )


def _violation(
    sea: Sea, tracers: list[Chain], origins: list[int | None], t: int, spread: int
) -> CoincidenceViolation:
    traces: list[Trace] = []
    extremes: list[Trace] = []
    seen: set[int] = set()
    explicit_limit = 16  # beyond that, one witness per distinct origin is clearer
    lo = min(o for o in origins if o is not None)
    hi = max(o for o in origins if o is not None)
    for tr, o in sorted(zip(tracers, origins, strict=True), key=lambda x: x[1] or 0):
        assert o is not None
        if len(tracers) > explicit_limit and o in seen and o not in (lo, hi):
            continue
        trace = tr.trace(t)
        assert trace is not None
        if o in (lo, hi):
            extremes.append(trace)
        if len(tracers) > explicit_limit and o in seen:
            continue
        seen.add(o)
        traces.append(trace)
    return CoincidenceViolation(
        consumer=Instance(traces[0].consumer.model, t),
        traces=tuple(traces),
        spread=spread,
        divergence=_divergence(sea, extremes),
    )


def _check_from(
    sla: Sla,
    sea: Sea,
    constraint: CoincidenceConstraint,
    *,
    hyperperiod: int,
    max_instances: int,
    max_segments: int,
    index: GraphIndex | None,
) -> CoincidenceResult:
    # The `from:` machinery (graph algorithms, the path DAG, origin propagation)
    # is a lazy boundary: an SLA without a `from:` group does not load it.
    from sla_sea.analysis.origins import OriginPropagator  # noqa: PLC0415

    label = Label(constraint.span, "constraint declared here") if constraint.span else None
    dag = _path_dag(sla, constraint, max_segments=max_segments, index=index)
    consumer = sla.model(constraint.consumer)
    window = lcm_of([consumer.period, *(sla.model(m).period for m in dag.models)])
    count = window // consumer.period
    check_instance_budget(
        count,
        f"coincidence `{constraint.name}`",
        max_instances,
        label,
        periods=[consumer.period, *(sla.model(m).period for m in dag.models)],
        unit=consumer.period,
    )
    assert hyperperiod % window == 0, "the group's periods are among the system's"
    scale = hyperperiod // window
    if dag.count == 0:
        # A `from:` group with no path constrains nothing: it holds trivially.
        return CoincidenceResult(
            constraint, (), True, 0, count * scale, consumer.offset, 0, None, 0
        )
    prop = OriginPropagator(sla, sea, dag)
    steady = prop.steady_from(sla)

    def spread(t: int) -> int:
        origins = prop.origins(t)
        return origins[-1] - origins[0]

    instants = consumer_instants(consumer.offset, consumer.period, steady, count)
    sc = scan(instants, spread, (None, constraint.tolerance))
    first: CoincidenceViolation | None = None
    if sc.first_violation is not None:
        t = sc.first_violation
        first = _from_violation(sea, prop, t, prop.origins(t), spread(t))
        paths = tuple(tr.path for tr in first.traces)
    else:
        paths = tuple(prop.witness(steady, o).path for o in prop.origins(steady))
    return CoincidenceResult(
        constraint=constraint,
        paths=paths,
        ok=sc.violations == 0,
        violations=sc.violations * scale,
        instances=count * scale,
        steady_from=steady,
        max_spread=sc.max,
        first=first,
        path_count=dag.count,
        violating=sc.violating,
        window=window,
    )


def _path_dag(
    sla: Sla, constraint: CoincidenceConstraint, *, max_segments: int, index: GraphIndex | None
) -> PathDag:
    """The group's simple paths factored through their cycles, or ``E304``."""
    from sla_sea.analysis.pathdag import PathLimitError, path_dag  # noqa: PLC0415 - `from:` only

    assert constraint.source is not None
    try:
        return path_dag(
            sla,
            constraint.source,
            constraint.consumer,
            inputs=constraint.inputs,
            max_segments=max_segments,
            index=index,
        )
    except PathLimitError as exc:
        raise AnalysisLimitError(
            _limit(
                constraint,
                f"more than {exc.limit} simple paths inside one cycle",
                "list the paths explicitly, limit them with `inputs:`, or break the cycle",
            )
        ) from exc


def _from_violation(
    sea: Sea, prop: OriginPropagator, t: int, origins: tuple[int, ...], spread: int
) -> CoincidenceViolation:
    traces = tuple(prop.witness(t, o) for o in origins)
    return CoincidenceViolation(
        consumer=Instance(prop.dag.consumer, t),
        traces=traces,
        spread=spread,
        divergence=_divergence(sea, traces),
    )
