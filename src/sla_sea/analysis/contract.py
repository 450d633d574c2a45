"""The JSON contract of a check's results (``docs/cli.md``), piece by piece.

A diagnostic, a trace, one constraint's verdict, a dataflow's and a path's
latency: each has one JSON form, written here. :class:`~sla_sea.analysis.report.Report`
assembles them (``to_dict``, ``to_records``); the renderers print them. This
module knows no renderer and no report.
"""

from __future__ import annotations

from typing import Any

from sla_sea.analysis.coincidence import CoincidenceResult
from sla_sea.analysis.latency import DataflowLatency, PathLatency
from sla_sea.analysis.verdicts import ConstraintResult
from sla_sea.diagnostics import Diagnostic
from sla_sea.semantics.chain import Trace


def diagnostic_to_dict(d: Diagnostic) -> dict[str, Any]:
    """The JSON form of a diagnostic (1-based line and column)."""
    out: dict[str, Any] = {
        "severity": d.severity.value,
        "code": d.code,
        "message": d.message,
        "file": d.span.file if d.span else None,
        "line": d.span.line if d.span else None,
        "column": d.span.column if d.span else None,
    }
    if d.span:
        out["end_line"] = d.span.end_line
        out["end_column"] = d.span.end_column
    if d.secondary:
        out["related"] = [
            {
                "file": lab.span.file,
                "line": lab.span.line,
                "column": lab.span.column,
                "message": lab.text,
            }
            for lab in d.secondary
        ]
    if d.notes:
        out["notes"] = list(d.notes)
    if d.help:
        out["help"] = d.help
    return out


def trace_to_dict(t: Trace | None) -> dict[str, Any] | None:
    if t is None:
        return None
    return {
        "path": t.path.label,
        "latency": t.latency,
        "instances": [{"model": i.model, "time": i.time} for i in t.instances],
    }


def constraint_to_dict(r: ConstraintResult) -> dict[str, Any]:
    """The JSON form of one constraint's verdict."""
    c = r.constraint
    out: dict[str, Any] = {
        "name": c.name,
        "kind": c.kind,
        "ok": r.ok,
        "violations": r.violations,
        "instances": r.instances,
    }
    if c.span:
        out["file"] = c.span.file
        out["line"] = c.span.line
    if not isinstance(r, CoincidenceResult):
        out.update(
            path=r.latency.path.label,
            min=r.latency.min,
            max=r.latency.max,
            bound_min=r.constraint.min,
            bound_max=r.constraint.max,
            witness_min=trace_to_dict(r.latency.witness_min),
            witness_max=trace_to_dict(r.latency.witness_max),
            first_violation=trace_to_dict(r.first),
            window=r.latency.window,
            violating_instances=[{"time": t, "latency": v} for t, v in r.violating],
            chain=None if r.chain is None else r.chain.to_dict(),
        )
    else:
        out.update(
            consumer=r.constraint.consumer,
            paths=[p.label for p in r.paths],
            path_count=r.path_count,
            tolerance=r.constraint.tolerance,
            max_spread=r.max_spread,
            steady_from=r.steady_from,
            window=r.window,
            violating_instances=[{"time": t, "spread": v} for t, v in r.violating],
        )
        if r.first is not None:
            f = r.first
            out["first_violation"] = {
                "time": f.consumer.time,
                "spread": f.spread,
                "origins": [
                    {
                        "path": t.path.label,
                        "origin": {"model": t.origin.model, "time": t.origin.time},
                        "trace": trace_to_dict(t),
                    }
                    for t in f.traces
                ],
                "divergence": None
                if f.divergence is None
                else {
                    "dataflow": f.divergence.dataflow.label,
                    "delay": f.divergence.delay,
                    "placement": f.divergence.placement.value,
                },
            }
    return out


def dataflow_to_dict(d: DataflowLatency) -> dict[str, Any]:
    """The JSON form of one dataflow's latency."""
    return {
        "dataflow": d.dataflow.label,
        "min": d.min,
        "max": d.max,
        "placement": d.rule.placement.value,
        "steady_from": d.steady_from,
        "warmup_instances": d.warmup_instances,
        # FMU producers only: the age from the end of the producer's step.
        **(
            {"value_age": {"min": d.value_age[0], "max": d.value_age[1]}}
            if d.value_age is not None
            else {}
        ),
    }


def path_to_dict(p: PathLatency) -> dict[str, Any]:
    """The JSON form of one path's latency, with its witnesses."""
    return {
        "path": p.path.label,
        "dataflows": [h.label for h in p.path.hops],
        "min": p.min,
        "max": p.max,
        "steady_from": p.steady_from,
        "witness_min": trace_to_dict(p.witness_min),
        "witness_max": trace_to_dict(p.witness_max),
    }
