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
from sla_sea.importers.structure import (
    Component,
    Connection,
    Connector,
    Structure,
    Timing,
    flat_name,
)
from sla_sea.importers.units import parse_seconds
from sla_sea.importers.xmlsafe import Element
from sla_sea.loading.reporter import Reporter
from sla_sea.loading.suggest import did_you_mean
from sla_sea.names import endpoint, problem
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


@dataclass(frozen=True, slots=True)
class End:
    """One end of a raw connection: element and connector names, as written."""

    element: str
    connector: str
    span: Span


def time_value(
    text: str, span: Span, what: str, origin: str, report: Reporter, *, zero: bool = False
) -> Timing | None:
    """A positive (non-negative with ``zero``) time in seconds, or an E124 error."""
    value = parse_seconds(text)
    if value is None or value < 0 or (value == 0 and not zero):
        report.error(
            "E124",
            f"{what} `{text}` is not a {'non-negative' if zero else 'positive'} time in seconds",
            span,
            "invalid time",
            help="write a decimal number of seconds, e.g. `0.01` or `1e-3`",
        )
        return None
    return Timing(Fraction(value), span, origin)


def warning(
    code: str, message: str, span: Span, label: str = "", help_text: str | None = None
) -> Diagnostic:
    return Diagnostic(code, message, Severity.WARNING, Label(span, label), help=help_text)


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
        #: Flat name -> (enclosing system's flat name, own name, element kind, span).
        self.claimed: dict[str, tuple[str, str, str, Span]] = {}
        #: Elements and (element, variable) refused for their names: connections naming
        #: them are not reported again.
        self.refused: set[str | tuple[str, str]] = set()

    def valid_name(self, name: str, what: str, span: Span) -> bool:
        """Whether ``name`` can name a model or port (E113 if not: empty, a line break...)."""
        why = problem(name)
        if why is not None:
            self.report.error(
                "E113",
                f"{what} {why}",
                span,
                "invalid name",
                help="a name is any text without line breaks or control characters",
            )
        return why is None

    def claim(self, system: str, name: str, kind: str, span: Span) -> str | None:
        """The flat name of the element ``name`` (a ``kind``) of ``system``; None if refused.

        Every element of every nested system claims its flat name (:func:`flat_name`),
        so that two elements that flatten to one name are refused (E114), both named.
        """
        flat = flat_name(system, name)
        if not self.valid_name(name, f"the name of a {kind}", span):
            self.refused.add(flat)
            return None
        first = self.claimed.get(flat)
        if first is None:
            self.claimed[flat] = (system, name, kind, span)
            return flat
        self.refused.add(flat)  # what connections to it say follows from this clash
        if first[0] == system:
            message = f"two elements of {_system(system)} are called `{name}`"
        else:
            message = (
                f"the {kind} `{name}` of {_system(system)} and the {first[2]} `{first[1]}` of"
                f" {_system(first[0])} are both `{flat}` once nested systems are flattened"
            )
        self.report.error(
            "E114",
            message,
            span,
            "declared again here",
            secondary=[Label(first[3], "first declared here")],
            help="rename one of them: the model of a nested element is named by its systems'"
            " names and its own, joined with `.`",
        )
        return None

    def add(self, component: Component, *, ports_known: bool = True) -> None:
        if not self.valid_name(component.name, "the name of a component", component.span):
            self.refused.add(component.name)
            return
        kept = []
        for c in component.connectors:
            if self.valid_name(c.name, f"a variable name of `{component.name}`", c.span):
                kept.append(c)
            else:
                self.refused.add((component.name, c.name))
        component = replace(component, connectors=tuple(kept))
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

    def _connector(self, end: End, kind: str | None) -> Connector | None:
        if end.element in self.refused or (end.element, end.connector) in self.refused:
            return None  # its name is refused, and reported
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
        if found is None and end.element in self.inferred and kind is not None:
            if not self.valid_name(end.connector, f"a variable name of `{end.element}`", end.span):
                self.refused.add((end.element, end.connector))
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

    def connect(self, a: End, b: End, span: Span, *, directed: bool) -> None:
        """Connect ``a`` and ``b`` (``a`` the start if ``directed``, else by causality)."""
        known_a = a.element in self.ports and a.element not in self.inferred
        known_b = b.element in self.ports and b.element not in self.inferred
        guess_a: str | None = "output"
        if not directed and known_b and not known_a:
            other = self.ports[b.element].get(b.connector)
            guess_a = "input" if other is not None and other.kind == "output" else "output"
        ca = self._connector(a, guess_a)
        cb = self._connector(b, "input" if guess_a == "output" else "output")
        if ca is None or cb is None:
            return
        if not directed and ca.kind == "input" and cb.kind == "output":
            a, b, ca, cb = b, a, cb, ca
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
            return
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
            return
        self.fed[(b.element, b.connector)] = conn
        self.connections.append(conn)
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

    def finish(self, base_step: Timing | None = None, exchange: str = "every-step") -> Structure:
        if self.report.diagnostics:
            raise LoadError([*self.report.diagnostics, *self.warnings])
        components: list[Component] = []
        for name, comp in self.components.items():
            connectors = tuple(self.ports[name].values())
            if name not in self.inferred:
                for c in connectors:
                    if c.kind == "input" and (name, c.name) not in self.fed:
                        self.warnings.append(
                            warning(
                                "W404",
                                f"input `{endpoint(name, c.name)}` is not connected",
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


def _system(flat: str) -> str:
    """How a message names a system by its flat name: ``system `Sub```, the root system."""
    return f"system `{flat}`" if flat else "the root system"


def _article(word: str | None) -> str:
    """``a Real``, ``an Integer``: the type names read as English."""
    word = word or "untyped"
    return f"{'an' if word[:1].lower() in 'aeiou' else 'a'} {word}"
