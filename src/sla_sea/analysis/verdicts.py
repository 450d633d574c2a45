"""The verdict of one constraint: a latency constraint's, or a coincidence constraint's."""

from __future__ import annotations

from dataclasses import dataclass

from sla_sea.analysis.chains import ChainMetrics
from sla_sea.analysis.coincidence import CoincidenceResult
from sla_sea.analysis.latency import PathLatency
from sla_sea.model import LatencyConstraint
from sla_sea.semantics.chain import Trace


@dataclass(frozen=True, slots=True)
class LatencyResult:
    """Verdict of one latency constraint over one steady-state window."""

    constraint: LatencyConstraint
    latency: PathLatency
    ok: bool
    #: Violating and examined consumer instances per hyperperiod ``H``.
    violations: int
    instances: int
    first: Trace | None
    #: ``(instant, latency)`` of the violating instances of one window (at most 1000).
    violating: tuple[tuple[int, int], ...] = ()
    #: Data ages and reaction times of the path (None: its window is over the limit).
    chain: ChainMetrics | None = None

    def __repr__(self) -> str:
        c = self.constraint
        verdict = "ok" if self.ok else "VIOLATED"
        return (
            f"<LatencyResult {c.name!r}: {verdict}, latency {self.latency.min}.."
            f"{self.latency.max}, {self.violations}/{self.instances} instances violate>"
        )


ConstraintResult = LatencyResult | CoincidenceResult
