"""Assembling a :class:`Structure`: references, directions and wiring checked once.

The readers hand over components and raw connections; this module resolves
every reference (with did-you-mean), decides each connection's direction,
refuses output-to-output and input-to-input connections and inputs fed twice,
and warns about type mismatches and unconnected inputs. A component whose FMU
is absent gets its ports from the connections that name them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from fractions import Fraction
from typing import Literal

from sla_sea.diagnostics import Diagnostic, Label, LoadError, Severity
from sla_sea.importers.naming import Naming
from sla_sea.importers.structure import Component, Connection, Connector, Structure, Timing
from sla_sea.importers.units import parse_time, quote
from sla_sea.importers.xmlsafe import Element
from sla_sea.loading.reporter import Reporter
from sla_sea.loading.suggest import did_you_mean
from sla_sea.names import endpoint
from sla_sea.source import Span

#: FMI 2 / SSP 1 type names and their FMI 3 / SSP 2 spellings, for the mismatch warning.
_FAMILY = {
    "Real": "real",
    "Float32": "real",
    "Float64": "real",
    "Integer": "integer",
    "Int8": "integer",
    "UInt8": "integer",
    "Int16": "integer",
    "UInt16": "integer",
    "Int32": "integer",
    "UInt32": "integer",
    "Int64": "integer",
    "UInt64": "integer",
    "Enumeration": "integer",
    "Boolean": "boolean",
    "String": "string",
    "Binary": "binary",
}


NANOSECOND = Fraction(1, 10**9)


@dataclass(frozen=True, slots=True)
class End:
    """One end of a raw connection: element and connector names, as written."""

    element: str
    connector: str
    span: Span


def time_value(
    text: str, span: Span, what: str, origin: str, report: Reporter, *, zero: bool = False
) -> Timing | None:
    """A positive (non-negative with ``zero``) time in seconds, or an E124 error.

    Bounded whatever the text (:func:`~sla_sea.importers.units.parse_time`).
    """
    value = parse_time(text)
    if isinstance(value, Fraction) and 0 < value < NANOSECOND:
        # One rule for every route: libcosim counts whole nanoseconds (this would be 0 ns),
        # and so does the SLA at its finest unit.
        report.error(
            "E126",
            f"{what} `{quote(text)}` is below 1 ns",
            span,
            "below 1 ns",
            help="sla_sea, like libcosim, counts time in whole nanoseconds at the finest:"
            " write at least `1e-9`",
        )
        return None
    if isinstance(value, Fraction) and (value > 0 or (value == 0 and zero)):
        return Timing(value, span, origin)
    kind = "non-negative" if zero else "positive"
    reason = value if isinstance(value, str) else ("it is zero" if value == 0 else "it is negative")
    report.error(
        "E124",
        f"{what} `{quote(text)}` is not a {kind} time in seconds: {reason}",
        span,
        "invalid time",
        help="write a decimal number of seconds, e.g. `0.01` or `1e-3`",
    )
    return None


def warning(
    code: str, message: str, span: Span, label: str = "", help_text: str | None = None
) -> Diagnostic:
    return Diagnostic(code, message, Severity.WARNING, Label(span, label), help=help_text)


def note(
    code: str, message: str, span: Span, label: str = "", help_text: str | None = None
) -> Diagnostic:
    """A located note: how the reader read what the file leaves open (never fails a run)."""
    return Diagnostic(code, message, Severity.NOTE, Label(span, label), help=help_text)


def unknown_construct(element: Element, where: str) -> Diagnostic:
    """W402 for an element the reader does not interpret (never a silent drop)."""
    return warning(
        "W402",
        f"`{element.tag}` in {where} is not interpreted by sla_sea; it is ignored",
        element.span,
        "ignored",
        "check that it does not change the data flow; see the list of supported"
        " elements in the FMI/SSP documentation page",
    )


class Builder:
    """Collects components and connections of one configuration, then checks them."""

    def __init__(self, file: str, format: Literal["osp", "ssp", "fmu"], report: Reporter) -> None:
        self.file = file
        self.format = format
        self.report = report
        self.warnings: list[Diagnostic] = []
        self.ignored: list[str] = []
        self.absent_fmus: list[str] = []
        self.components: dict[str, Component] = {}
        #: Components whose ports are not known (absent FMU): inferred from connections.
        self.inferred: set[str] = set()
        self.ports: dict[str, dict[str, Connector]] = {}
        self.connections: list[Connection] = []
        self.fed: dict[tuple[str, str], Connection] = {}
        #: Connections whose direction came from the element order (no port known).
        self.assumed: list[Connection] = []
        #: Per component, the FMU's calculatedParameters: sources when a connection uses them.
        self.calculated: dict[str, frozenset[str]] = {}
        #: Inputs no model feeds but something else does (the system's own input, a
        #: parameter): what feeds them, for W404.
        self.fed_by: dict[tuple[str, str], str] = {}
        #: The names accepted and refused (E113, E114): `Naming.claim` for nested elements.
        self.names = Naming(report)

    def add(self, component: Component, *, ports_known: bool = True) -> None:
        named = self.names.component(component)
        if named is None:
            return
        component = named
        first = self.components.get(component.name)
        if first is not None:
            self.report.error(
                "E114",
                f"two components are called `{component.name}`",
                component.span,
                "declared again here",
                secondary=[Label(first.span, "first declared here")],
                help="give every component its own name",
            )
            return
        self.components[component.name] = component
        self.ports[component.name] = {c.name: c for c in component.connectors}
        if not ports_known:
            self.inferred.add(component.name)

    def ensure_port(self, component: str, port: Connector) -> None:
        """Declare ``port`` on a component unless it has a connector of that name."""
        ports = self.ports.get(component)
        if ports is not None and port.name not in ports:
            ports[port.name] = port

    def _connector(self, end: End, kind: str | None) -> Connector | None:
        if self.names.skipped(end.element, end.connector):
            return None
        ports = self.ports.get(end.element)
        if ports is None:
            self.report.error(
                "E201",
                f"unknown component `{end.element}` in a connection",
                end.span,
                "no such component",
                help=did_you_mean(end.element, list(self.components)) or "declare it",
            )
            return None
        found = ports.get(end.connector)
        if found is None and end.connector in self.calculated.get(end.element, ()):
            # libcosim connects a calculatedParameter as a source (`connect_variables`).
            found = Connector(end.connector, "output", None, end.span)
            ports[end.connector] = found
        if found is None and end.element in self.inferred and kind is not None:
            if not self.names.port(end.element, end.connector, end.span):
                return None
            found = Connector(end.connector, kind, None, end.span)  # type: ignore[arg-type]
            ports[end.connector] = found
        if found is None:
            self.report.error(
                "E202",
                f"component `{end.element}` has no input or output `{end.connector}`",
                end.span,
                "no such connector",
                help=did_you_mean(end.connector, list(ports))
                or f"`{end.element}` has no input or output of that name",
            )
        return found

    def _known_kind(self, end: End) -> str | None:
        """The kind of a connector whose component's ports are known (its FMU was read)."""
        if end.element in self.inferred:
            return None
        if end.connector in self.calculated.get(end.element, ()):
            return "output"
        port = self.ports.get(end.element, {}).get(end.connector)
        return port.kind if port is not None else None

    def _used_against_order(self, a: End, b: End, span: Span) -> bool:
        """Without FMUs: did an earlier connection make ``a`` an input or ``b`` an output?"""
        seen_a = self.ports.get(a.element, {}).get(a.connector)
        seen_b = self.ports.get(b.element, {}).get(b.connector)
        against = (seen_a is not None and seen_a.kind == "input") or (
            seen_b is not None and seen_b.kind == "output"
        )
        if against:
            end, kind = (
                (a, "input") if seen_a is not None and seen_a.kind == "input" else (b, "output")
            )
            self.warnings.append(
                warning(
                    "W421",
                    f"`{endpoint(a.element, a.connector)}` is listed first, so the element order"
                    " makes it the source, but an earlier connection makes"
                    f" `{endpoint(end.element, end.connector)}` an {kind}: read as"
                    f" `{endpoint(b.element, b.connector)} -> {endpoint(a.element, a.connector)}`",
                    span,
                    "listed against the order",
                    "provide the FMUs (libcosim takes the direction from their causality),"
                    " or list the output first",
                )
            )
        return against

    def connect(self, a: End, b: End, span: Span, *, directed: bool) -> Connection | None:
        """Connect ``a`` and ``b``: ``a`` is the source if ``directed``, else by causality.

        Undirected (OSP-IS), libcosim's rule: the first end is the source if its FMU
        says it is an output, else the second is; without the first's FMU, the second's
        causality decides; without either, the element order does (``assumed``), unless
        an earlier connection already made an end an input or an output (W421).
        """
        by_order = False
        if not directed:
            kind_a, kind_b = self._known_kind(a), self._known_kind(b)
            if kind_a is not None:
                first_is_source = kind_a == "output"
            elif kind_b is not None:
                first_is_source = kind_b != "output"
            else:
                first_is_source = not self._used_against_order(a, b, span)
                by_order = first_is_source
            if not first_is_source:
                a, b = b, a
        ca = self._connector(a, "output")
        cb = self._connector(b, "input")
        if ca is None or cb is None:
            return None
        if ca.kind != "output" or cb.kind != "input":
            wrong = a if ca.kind != "output" else b
            kind = ca.kind if ca.kind != "output" else cb.kind
            self.report.error(
                "E204",
                f"connection `{endpoint(a.element, a.connector)} ->"
                f" {endpoint(b.element, b.connector)}` joins"
                f" {ca.kind} to {cb.kind}",
                wrong.span,
                f"{kind} here",
                help="a connection goes from an output to an input",
            )
            return None
        conn = Connection(a.element, a.connector, b.element, b.connector, span)
        first = self.fed.get((b.element, b.connector))
        if first is not None:
            self.report.error(
                "E206",
                f"input `{endpoint(b.element, b.connector)}` is fed by two connections",
                span,
                "second connection",
                secondary=[Label(first.span, "first connection")],
                help="an input is fed by at most one connection",
            )
            return None
        self.fed[(b.element, b.connector)] = conn
        self.connections.append(conn)
        if by_order:
            self.assumed.append(conn)
        ta, tb = _FAMILY.get(ca.type or ""), _FAMILY.get(cb.type or "")
        if ta and tb and ta != tb:
            self.warnings.append(
                warning(
                    "W405",
                    f"connection `{conn.label}` joins {_article(ca.type)} output"
                    f" to {_article(cb.type)} input",
                    span,
                    "type mismatch",
                    "the master converts or refuses it; connect variables of one type",
                )
            )
        return conn

    def finish(self, base_step: Timing | None = None, exchange: str = "every-step") -> Structure:
        if self.report.diagnostics:
            # With errors, the warnings may explain them; notes (how it was read) would not.
            warnings = [w for w in self.warnings if w.severity is not Severity.NOTE]
            raise LoadError([*self.report.diagnostics, *warnings])
        components: list[Component] = []
        for name, comp in self.components.items():
            connectors = tuple(self.ports[name].values())
            if name not in self.inferred:
                for c in connectors:
                    key = (name, c.name)
                    if c.kind == "input" and key not in self.fed:
                        by = self.fed_by.get(key)
                        self.warnings.append(
                            warning(
                                "W404",
                                f"input `{endpoint(name, c.name)}` is not connected"
                                + (f" to a model: {by}" if by else ""),
                                c.span,
                                "unconnected",
                                "connect it, or ignore this if its start value is meant",
                            )
                        )
            components.append(replace(comp, connectors=connectors))
        return Structure(
            file=self.file,
            format=self.format,
            components=tuple(components),
            connections=tuple(self.connections),
            warnings=tuple(self.warnings),
            ignored=tuple(self.ignored),
            absent_fmus=tuple(self.absent_fmus),
            base_step=base_step,
            exchange="common-steps" if exchange == "common-steps" else "every-step",
        )


def _article(word: str | None) -> str:
    """``a Real``, ``an Integer``: the type names read as English."""
    word = word or "untyped"
    return f"{'an' if word[:1].lower() in 'aeiou' else 'a'} {word}"
