"""Warnings about common-step exchange: the age it adds to non-harmonic dataflows.

Under ``exchange: common-steps`` (libcosim's fixed-step algorithm), a value
crosses between two processors only at instants that are step boundaries of
both. When neither timestep divides the other, data gets older than the
paper's every-step rule predicts: that silent fidelity loss is what the gate is
for, so each such dataflow gets a located warning with the extra age.
"""

from __future__ import annotations

from dataclasses import replace

from sla_sea.diagnostics import Diagnostic, Label, Severity
from sla_sea.model import Sea, Sla
from sla_sea.semantics.readrule import read_rule


def exchange_warnings(sla: Sla, sea: Sea) -> list[Diagnostic]:
    """W403 for every dataflow whose common-step exchange makes data older."""
    if sea.exchange != "common-steps":
        return []
    found: list[Diagnostic] = []
    for df in sla.dataflows:
        rule = read_rule(sla, sea, df)
        if not rule.exchange:
            continue
        every = replace(rule, exchange=0)
        extra = rule.latency_max - every.latency_max
        tp = sea.processor_of(df.producer).timestep
        tc = sea.processor_of(df.consumer).timestep
        unit = sla.time_unit
        found.append(
            Diagnostic(
                "W403",
                f"`{df.label}` crosses between non-harmonic steps ({tp} and {tc} {unit}):"
                f" values move only every {rule.exchange} {unit}, so its latency is"
                f" {rule.latency_min}..{rule.latency_max} {unit}, up to {extra} {unit} older"
                f" than with exchange at every step ({every.latency_min}..{every.latency_max})",
                Severity.WARNING,
                Label(df.span, "non-harmonic connection") if df.span else None,
                help="make one step size divide the other (`sla allocate --tune-steps` chooses"
                " them, within the model file's `tune:` ranges), or accept the extra age in"
                " the constraints",
            )
        )
    return found
