"""The checker: every constraint of an SLA against an SEA, with explanations.

Three levels, as in jsonschema's validator protocol: :func:`iter_diagnostics`
yields the problems, :func:`check` returns a :class:`~sla_sea.analysis.report.Report`
with every figure, :func:`is_valid` answers yes or no. All are pure.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterable, Iterator
from dataclasses import dataclass, replace
from functools import partial
from typing import TYPE_CHECKING

from sla_sea.analysis.chains import ChainMetrics, chain_metrics
from sla_sea.analysis.coincidence import (
    DEFAULT_MAX_PATHS,
    CoincidenceResult,
    check_coincidence,
)
from sla_sea.analysis.exchange import exchange_warnings
from sla_sea.analysis.future import future_warnings
from sla_sea.analysis.latency import PathLatency, dataflow_latency, path_latency, scan_path
from sla_sea.analysis.report import Report
from sla_sea.analysis.verdicts import ConstraintResult, LatencyResult
from sla_sea.analysis.wiring import port_warnings
from sla_sea.diagnostics import AnalysisLimitError, Diagnostic, Label, Severity
from sla_sea.model import Dataflow, LatencyConstraint, Sea, Sla
from sla_sea.semantics.chain import DEFAULT_MAX_INSTANCES
from sla_sea.semantics.clock import hyperperiod

if TYPE_CHECKING:
    from sla_sea.analysis.graph import GraphIndex


@dataclass(frozen=True, slots=True)
class CheckOptions:
    """Bounds that keep an analysis finite (see ``docs/robustness.md``)."""

    max_instances: int = DEFAULT_MAX_INSTANCES
    max_paths: int = DEFAULT_MAX_PATHS
    #: Re-check the system under each move a `help:` would propose (see
    #: :mod:`sla_sea.analysis.hints`); without it no move is proposed, which a caller
    #: that needs only the verdicts (the allocator's loop) may prefer.
    verify_help: bool = True
    #: Explain each violated constraint (the hop to blame, a `help:`); without it a
    #: violation keeps its verdict and figures but gets no diagnostic, and the
    #: explanation machinery is not loaded, for a caller that shows only the
    #: verdicts (``sla-check -q``).
    explain: bool = True


def check_latency(
    sla: Sla,
    sea: Sea,
    constraint: LatencyConstraint,
    *,
    hyperperiod: int,
    max_instances: int = DEFAULT_MAX_INSTANCES,
) -> LatencyResult:
    """``min <= latency <= max`` at every steady-state instance of the path.

    Raises:
        AnalysisLimitError: the path's window has too many consumer instances.
    """
    scan = scan_path(
        sla,
        sea,
        constraint.path,
        bounds=(constraint.min, constraint.max),
        what=f"latency `{constraint.name}`",
        label=Label(constraint.span, "constraint declared here") if constraint.span else None,
        max_instances=max_instances,
    )
    scale = hyperperiod // scan.latency.window
    chain: ChainMetrics | None
    try:
        chain = chain_metrics(sla, sea, constraint.path, max_instances=max_instances)
    except AnalysisLimitError:
        chain = None  # the verdict stands; only the chain figures are left out
    return LatencyResult(
        constraint=constraint,
        latency=scan.latency,
        ok=scan.violations == 0,
        violations=scan.violations * scale,
        instances=scan.latency.instances * scale,
        first=scan.first_violation,
        violating=scan.violating,
        chain=chain,
    )


def check(
    sla: Sla,
    sea: Sea,
    *,
    options: CheckOptions | None = None,
) -> Report:
    """Check every constraint of ``sla`` under ``sea``; never raises for big inputs.

    An analysis that would exceed ``options``' bounds becomes an ``E304``
    diagnostic in the report instead of a hang.
    """
    opts = options or CheckOptions()
    h = hyperperiod(sla, sea)
    dataflows = tuple(dataflow_latency(sla, sea, df) for df in sla.dataflows)
    index = _Index(sla)
    results, limits, paths = _evaluate(sla, sea, opts, index, with_paths=True)
    explain = _explainer(sla, sea, opts, index, results)
    # A configuration's unconnected input (the importer's W404) is the SLA's W407, at the
    # same connector: one warning for it, whether `structure:` or `sla import` loaded it
    # (a master's W411 says what that master then does, beside it).
    diagnostics = [
        *limits,
        *(d for d in sla.warnings if d.code != "W404"),
        *exchange_warnings(sla, sea),
        *future_warnings(sla, sea),
        *port_warnings(sla),
    ]
    for r in results:
        diagnostics.extend(explain(r))
        diagnostics.extend(_warnings(r))
    return Report(
        sla=sla,
        sea=sea,
        hyperperiod=h,
        dataflows=dataflows,
        paths=_unique_paths(paths),
        constraints=tuple(results),
        diagnostics=tuple(sorted(diagnostics, key=lambda d: d.sort_key)),
    )


def _explainer(
    sla: Sla,
    sea: Sea,
    opts: CheckOptions,
    index: _Index,
    results: list[LatencyResult | CoincidenceResult],
) -> Callable[[ConstraintResult], Iterable[Diagnostic]]:
    """What each verdict adds to the report: its explanation, if violated.

    The explanation machinery (:mod:`sla_sea.analysis.explain`, the moves of
    :mod:`sla_sea.analysis.hints` and their re-checks) is a lazy boundary: a check
    in which every constraint holds, the usual run of a CI gate, or one that shows
    only its verdicts (``CheckOptions.explain``) does not load it.
    """
    if not opts.explain or all(r.ok for r in results):
        return lambda r: ()
    from sla_sea.analysis.explain import explain  # noqa: PLC0415 - lazy boundary (above)
    from sla_sea.analysis.hints import MoveVetter  # noqa: PLC0415

    vetter = (
        MoveVetter(
            sla,
            sea,
            _violations(results),
            lambda new, names: _violations(_evaluate(sla, new, opts, index, only=names)[0]),
        )
        if opts.verify_help
        else None
    )
    return partial(explain, sla, sea, vetter=vetter)


def _violations(results: list[LatencyResult | CoincidenceResult]) -> dict[str, float]:
    # The share of violating instances: a move can change the hyperperiod, and
    # with it the per-hyperperiod counts.
    return {r.constraint.name: r.violations / max(r.instances, 1) for r in results}


class _Index:
    """The SLA's graph index, built on first need and shared by every re-check."""

    def __init__(self, sla: Sla) -> None:
        self._sla = sla
        self._index: GraphIndex | None = None

    def get(self) -> GraphIndex:
        if self._index is None:
            # The graph algorithms serve `from:` groups only: loaded with the first.
            from sla_sea.analysis.graph import graph_index  # noqa: PLC0415

            self._index = graph_index(self._sla)
        return self._index


def _evaluate(
    sla: Sla,
    sea: Sea,
    opts: CheckOptions,
    shared: _Index,
    *,
    with_paths: bool = False,
    only: Collection[str] | None = None,
) -> tuple[list[LatencyResult | CoincidenceResult], list[Diagnostic], list[PathLatency]]:
    """Every constraint's verdict (or those named ``only``), the analyses that hit a
    bound, and (if asked) the paths."""
    h = hyperperiod(sla, sea)
    results: list[LatencyResult | CoincidenceResult] = []
    limits: list[Diagnostic] = []
    paths: list[PathLatency] = []
    for c in sla.constraints:
        if only is not None and c.name not in only:
            continue
        try:
            if isinstance(c, LatencyConstraint):
                res = check_latency(sla, sea, c, hyperperiod=h, max_instances=opts.max_instances)
                paths.append(res.latency)
                results.append(res)
            else:
                # One index, shared by every `from:` group and every re-check.
                index = shared.get() if c.source is not None else None
                cres = check_coincidence(
                    sla,
                    sea,
                    c,
                    hyperperiod=h,
                    max_instances=opts.max_instances,
                    max_paths=opts.max_paths,
                    index=index,
                )
                results.append(cres)
                if c.source is None and with_paths:
                    paths.extend(
                        path_latency(sla, sea, p, max_instances=opts.max_instances)
                        for p in cres.paths
                    )
        except AnalysisLimitError as exc:
            limits.append(exc.diagnostic)
    return results, limits, paths


def _unique_paths(paths: list[PathLatency]) -> tuple[PathLatency, ...]:
    seen: set[tuple[Dataflow, ...]] = set()
    out: list[PathLatency] = []
    for p in paths:
        if p.path.hops not in seen:
            seen.add(p.path.hops)
            out.append(p)
    return tuple(out)


def iter_diagnostics(
    sla: Sla, sea: Sea, *, options: CheckOptions | None = None
) -> Iterator[Diagnostic]:
    """Every violation and analysis problem, sorted by position."""
    yield from check(sla, sea, options=options).diagnostics


def is_valid(sla: Sla, sea: Sea, *, options: CheckOptions | None = None) -> bool:
    """Whether every constraint holds."""
    opts = replace(options or CheckOptions(), verify_help=False)
    return check(sla, sea, options=opts).ok


# --- explanations -----------------------------------------------------------


def _warnings(result: LatencyResult | CoincidenceResult) -> Iterator[Diagnostic]:
    # A `from:` group that no path realises holds trivially, which is almost
    # always a typo or a wiring change the constraint's author did not expect.
    if isinstance(result, CoincidenceResult) and result.path_count == 0:
        c = result.constraint
        yield Diagnostic(
            code="W401",
            message=(
                f"coincidence `{c.name}` constrains nothing: no simple path leads from "
                f"`{c.source}` to `{c.consumer}`"
                + (" through the listed `inputs`" if c.inputs is not None else "")
            ),
            severity=Severity.WARNING,
            primary=Label(c.span, "constraint declared here") if c.span else None,
            help="check the `from:` model and the dataflows, or remove the constraint",
        )
