"""The names of a configuration's elements, each checked once, nested ones flattened once.

A model is named as its configuration spells it (:mod:`sla_sea.names`); what a name
may not be (empty, a line break: :func:`sla_sea.names.problem`) is refused here with
E113, at the element. Nested SSP elements are named by :func:`flat_name`, and every
component and system claims its flat name, so that two elements that flatten to one
name (a root component ``Sub.C`` and the ``C`` of system ``Sub``) are refused with
E114, both named. A refused name is reported once: the builder then skips it, and the
connections to it, silently.
"""

from __future__ import annotations

from dataclasses import replace

from sla_sea.diagnostics import Label
from sla_sea.importers.structure import Component, flat_name
from sla_sea.loading.reporter import Reporter
from sla_sea.names import problem
from sla_sea.source import Span


class Naming:
    """The names one configuration's builder has accepted and refused."""

    def __init__(self, report: Reporter) -> None:
        self.report = report
        #: Flat name -> (enclosing system's flat name, own name, element kind, span).
        self.claimed: dict[str, tuple[str, str, str, Span]] = {}
        #: Elements and (element, variable) refused for their names.
        self.refused: set[str | tuple[str, str]] = set()

    def valid(self, name: str, what: str, span: Span) -> bool:
        """Whether ``name`` can name a model or port (E113 if not)."""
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

    def claim(self, system: str, name: str, kind: str, span: Span) -> str:
        """The flat name of the element ``name`` (a ``kind``) of the system ``system``."""
        flat = flat_name(system, name)
        if not self.valid(name, f"the name of a {kind}", span):
            self.refused.add(flat)
            return flat
        first = self.claimed.get(flat)
        if first is None:
            self.claimed[flat] = (system, name, kind, span)
            return flat
        self.refused.add(flat)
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
        return flat

    def component(self, component: Component) -> Component | None:
        """``component`` without the variables whose names are refused; None if its own is."""
        if component.name in self.refused:
            return None  # refused when it claimed its name, and reported
        if not self.valid(component.name, "the name of a component", component.span):
            self.refused.add(component.name)
            return None
        kept = []
        for c in component.connectors:
            if self.valid(c.name, f"a variable name of `{component.name}`", c.span):
                kept.append(c)
            else:
                self.refused.add((component.name, c.name))
        return replace(component, connectors=tuple(kept))

    def port(self, element: str, connector: str, span: Span) -> bool:
        """Whether a variable only a connection names can be a port of ``element``."""
        if self.valid(connector, f"a variable name of `{element}`", span):
            return True
        self.refused.add((element, connector))
        return False

    def skipped(self, element: str, connector: str) -> bool:
        """Whether a connection's end names what was refused (and reported) already."""
        return element in self.refused or (element, connector) in self.refused


def _system(flat: str) -> str:
    """How a message names a system by its flat name: ``system `Sub```, the root system."""
    return f"system `{flat}`" if flat else "the root system"
