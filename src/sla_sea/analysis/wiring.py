"""Warnings about the wiring of an SLA: ports that no dataflow connects.

FMI and SSP tools flag an unconnected input because a model then reads only
its start value, which is rarely intended. An output that nobody reads is
flagged only beside outputs that are read: a model none of whose outputs is
read is a sink (a display, a recorder, the system's result), and its outputs
are what the simulation is for.
"""

from __future__ import annotations

from collections.abc import Iterator

from sla_sea.diagnostics import Diagnostic, Label, Severity
from sla_sea.model import Sla
from sla_sea.names import endpoint


def port_warnings(sla: Sla) -> Iterator[Diagnostic]:
    """``W407`` per input fed by no dataflow, ``W408`` per unread output of a non-sink."""
    for m in sla.models:
        for port in m.inputs:
            if sla.feeding(m.name, port.name) is None:
                here = endpoint(m.name, port.name)
                yield Diagnostic(
                    code="W407",
                    message=f"input `{here}` is fed by no dataflow",
                    severity=Severity.WARNING,
                    primary=Label(port.span, "unconnected input") if port.span else None,
                    notes=(f"nothing in the SLA gives `{here}` a value",),
                    help=f"add a dataflow `<model>.<output> -> {here}`, or remove"
                    " the port",
                )
        read = {d.output for d in sla.outputs_of(m.name)}
        if not read:
            continue
        for port in m.outputs:
            if port.name not in read:
                here = endpoint(m.name, port.name)
                yield Diagnostic(
                    code="W408",
                    message=f"output `{here}` is read by no dataflow",
                    severity=Severity.WARNING,
                    primary=Label(port.span, "unread output") if port.span else None,
                    help=f"add a dataflow `{here} -> <model>.<input>`, or remove"
                    " the port",
                )
