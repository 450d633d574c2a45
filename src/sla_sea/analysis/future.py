"""Warnings about values from the future: a consumer that reads an FMU step ending after it starts.

An FMU's outputs after ``doStep(t_m, T_m)`` are its state at ``t_m + T_m``.
A consumer step at ``t < t_m + T_m`` that reads them acts on the state of a
later instant than its own: no physical system does that, and a controller
checked that way looks better than it is. Under Ecos, a 20 ms consumer at 60 ms
reads a 50 ms producer's step [50, 100): 40 ms ahead. This is the silent
fidelity loss the gate exists to show, so every such dataflow of an FMU
configuration gets a located W410 with the amount (``semantics.valuetime``).
"""

from __future__ import annotations

from sla_sea.diagnostics import Diagnostic, Label, Severity
from sla_sea.model import Sea, Sla
from sla_sea.semantics.readrule import Placement, read_rule
from sla_sea.semantics.valuetime import future_reads, value_age_range

#: Consumer instances enumerated per dataflow for the example and the count.
MAX_LISTED = 100_000


def future_warnings(sla: Sla, sea: Sea) -> list[Diagnostic]:
    """W410 for every dataflow from an FMU whose consumer reads that FMU's future."""
    found: list[Diagnostic] = []
    unit = sla.time_unit
    for df in sla.dataflows:
        if df.producer not in sla.fmus:
            continue
        rule = read_rule(sla, sea, df)
        lowest = value_age_range(rule)[0]
        if lowest >= 0:
            continue
        period = rule.producer_period
        seen = future_reads(rule, MAX_LISTED)
        where = ""
        if seen is not None and seen[0]:
            reads, count = seen
            first = reads[0]
            where = (
                f": the step of `{df.consumer}` at {first.time} {unit} reads `{df.producer}`'s"
                f" step [{first.read}, {first.read + period}), the state at"
                f" {first.read + period} {unit}, {first.ahead} {unit} ahead ({len(reads)} of"
                f" every {count} steps of `{df.consumer}` read ahead, by up to {-lowest} {unit})"
            )
        else:
            where = f": up to {-lowest} {unit} ahead"
        found.append(
            Diagnostic(
                "W410",
                f"`{df.label}` reads values from its consumer's future under `{sea.name}`" + where,
                Severity.WARNING,
                Label(df.span, "reads ahead of its own time") if df.span else None,
                help=_fix(df.producer, df.consumer, period, unit, rule.placement),
            )
        )
    return found


def _fix(producer: str, consumer: str, period: int, unit: str, where: Placement) -> str:
    if where is Placement.BEFORE:
        return (
            f"`{producer}` steps before `{consumer}` on one processor (Gauss-Seidel order), so"
            f" `{consumer}` sees the state `{producer}` reaches at the end of its step: put"
            f" `{producer}` after `{consumer}`, or on another processor, if that is not meant"
        )
    return (
        f"make `{producer}`'s step ({period} {unit}) divide `{consumer}`'s, or run under a master"
        " that hands a value over only once its step has ended (libcosim; an SEA whose"
        " processors step at their models' periods)"
    )
