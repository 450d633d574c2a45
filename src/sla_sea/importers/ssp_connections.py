"""SSP connections by the standard: direction from the connector kinds, through systems.

"The terms start and end ... do not denote directionality of the data flow";
the kinds and owners of the two connectors do, by the *Allowed Connections*
table of SSP 2.0.1 (:data:`ALLOWED`). A connector's owner is *System* when it is
the enclosing system's own connector (``startElement``/``endElement`` absent, or
empty as OMSimulator writes it) and *Element* when it belongs to a component or a
nested system. So a file written end to start (pyssp does) reads the same as one
written start to end.

Each connection becomes an edge from its source to its destination; a dataflow
is a path from a component's source connector (output, calculatedParameter,
constant, local, inout) through system connectors and signal dictionaries to a
component's destination connector. Connections that carry a parameter (either
end ``parameter`` or ``structuralParameter``) act at initialisation only: they
are listed, not dataflows. A path that ends at a system connector nothing reads
is a note (N502), not a dataflow; an input fed only from the root system's own
input is unconnected (W404, which says so).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Literal

from sla_sea.diagnostics import Diagnostic
from sla_sea.importers.checks import Builder, End, note, warning
from sla_sea.importers.structure import Connector, flat_name
from sla_sea.loading.suggest import did_you_mean
from sla_sea.names import endpoint, quote
from sla_sea.source import Span

Owner = Literal["System", "Element"]
#: A node of the connection graph: ("comp" | "sys" | "dict", qualified owner, connector).
Node = tuple[str, str, str]

#: SSP 2.0.1, "Allowed Connections": (source owner, kind, destination owner, kind).
ALLOWED: frozenset[tuple[str, str, str, str]] = frozenset(
    [("System", k, "System", d) for k in ("structuralParameter", "parameter")
     for d in ("calculatedParameter", "output", "local")]
    + [("System", "input", "System", "output"), ("System", "input", "System", "local")]
    + [("System", "structuralParameter", "Element", d)
       for d in ("structuralParameter", "parameter", "input", "inout")]
    + [("System", "parameter", "Element", d) for d in ("parameter", "input", "inout")]
    + [("System", "input", "Element", d) for d in ("input", "inout")]
    + [("Element", "constant", "Element", d)
       for d in ("structuralParameter", "parameter", "input", "inout")]
    + [("Element", "calculatedParameter", "Element", d) for d in ("parameter", "input", "inout")]
    + [("Element", k, "Element", d) for k in ("output", "local") for d in ("input", "inout")]
    + [("Element", "inout", "Element", "input")]
    + [("Element", "constant", "System", d)
       for d in ("constant", "calculatedParameter", "output", "local")]
    + [("Element", "calculatedParameter", "System", d)
       for d in ("calculatedParameter", "output", "local")]
    + [("Element", k, "System", d)
       for k in ("output", "local", "inout") for d in ("output", "local")]
)  # fmt: skip
KINDS = frozenset(k for row in ALLOWED for k in (row[1], row[3]))
_PARAMETERS = ("parameter", "structuralParameter")


@dataclass(frozen=True, slots=True)
class Declared:
    """A connector as the SSD (or the component's FMU) declares it."""

    kind: str
    type: str | None
    span: Span


@dataclass(frozen=True, slots=True)
class RawEnd:
    """One written end of a connection: the element attribute (None: the system) and connector."""

    element: str | None
    connector: str


@dataclass(frozen=True, slots=True)
class Raw:
    """A connection as written, in the system at path ``system`` ("" for the root)."""

    system: str
    start: RawEnd
    end: RawEnd
    span: Span


@dataclass(slots=True)
class Graph:
    """What the SSD declares: connectors of components and systems, elements, connections."""

    #: Component path -> its connectors; None when neither the SSD nor an FMU declares them.
    components: dict[str, dict[str, Declared] | None] = field(default_factory=dict)
    systems: dict[str, dict[str, Declared]] = field(default_factory=dict)
    #: System path -> element name -> ("comp" | "sys" | "dict", qualified path).
    elements: dict[str, dict[str, tuple[str, str]]] = field(default_factory=dict)
    raw: list[Raw] = field(default_factory=list)


@dataclass(frozen=True, slots=True)
class _End:
    node: Node
    owner: Owner
    #: None: a wild card (a connector nobody declares, a signal dictionary, `unspecified`).
    kind: str | None


@dataclass(slots=True)
class _Edges:
    out: dict[Node, list[tuple[Node, Span]]] = field(default_factory=dict)
    into: set[Node] = field(default_factory=set)
    reversed: list[Raw] = field(default_factory=list)
    #: Edges that leave a component, in document order: dataflows keep the file's order.
    first: list[tuple[Node, Node, Span]] = field(default_factory=list)
    #: System connectors already reported as dead ends (N502), once each.
    noted: set[Node] = field(default_factory=set)


def resolve(g: Graph, b: Builder) -> None:
    """Every dataflow of the SSD, given to the builder; notes and errors located."""
    edges = _Edges()
    for raw in g.raw:
        _orient(raw, g, b, edges)
    for source, nxt, span in edges.first:
        for dest, last in _reach(edges, nxt, span, set(), b):
            _dataflow(source, dest, last, g, b)
    for source, onward in list(edges.out.items()):
        if source[0] == "sys" and source[1] == "" and source not in edges.into:
            for nxt, span in onward:
                for dest, last in _reach(edges, nxt, span, {source}, b):
                    _boundary_input(source, dest, last, b)
    if edges.reversed:
        first = edges.reversed[0]
        b.warnings.append(
            note(
                "N503",
                f"{len(edges.reversed)} connection(s) are written from destination to source"
                f" (`{_show(first.start, first.system)}` is the destination here): the SSP"
                " standard takes the direction from the connectors' kinds, and so does"
                " sla_sea; libcosim, Ecos and OMSimulator 2.x take the start as the source",
                first.span,
                "written end to start",
                "swap start and end for those masters",
            )
        )


def _end(raw: Raw, side: RawEnd, g: Graph, b: Builder) -> _End | None:
    here = raw.system
    if not side.element:  # absent, or "" as OMSimulator writes it: the system's own
        declared = g.systems.get(here, {})
        return _declared(("sys", here, side.connector), "System", declared, raw, b)
    found = g.elements.get(here, {}).get(side.element)
    if found is None:
        names = list(g.elements.get(here, {}))
        b.report.error(
            "E201",
            f"unknown component `{_qualified(here, side.element)}` in a connection",
            raw.span,
            "no such component",
            help=did_you_mean(side.element, names) or "declare it in the system's `Elements`",
        )
        return None
    kind, path = found
    if kind == "dict":
        return _End(("dict", path, side.connector), "Element", None)
    if kind == "sys":
        return _declared(("sys", path, side.connector), "Element", g.systems[path], raw, b)
    connectors = g.components[path]
    if connectors is None:
        return _End(("comp", path, side.connector), "Element", None)
    return _declared(("comp", path, side.connector), "Element", connectors, raw, b)


def _declared(
    node: Node, owner: Owner, connectors: dict[str, Declared], raw: Raw, b: Builder
) -> _End | None:
    found = connectors.get(node[2])
    if found is None:
        what = "system" if node[0] == "sys" else "component"
        name = node[1] or "the system"
        b.report.error(
            "E202",
            f"{what} `{name}` has no connector `{node[2]}`",
            raw.span,
            "no such connector",
            help=did_you_mean(node[2], list(connectors)) or f"declare it in `{name}`'s connectors",
        )
        return None
    kind = found.kind if found.kind in KINDS else None
    return _End(node, owner, kind)


def _candidates(kind: str | None) -> frozenset[str]:
    return KINDS if kind is None else frozenset((kind,))


def _allowed(src: _End, dst: _End) -> bool:
    return any(
        (src.owner, s, dst.owner, d) in ALLOWED
        for s in _candidates(src.kind)
        for d in _candidates(dst.kind)
    )


def _orient(raw: Raw, g: Graph, b: Builder, edges: _Edges) -> None:
    start, end = _end(raw, raw.start, g, b), _end(raw, raw.end, g, b)
    if start is None or end is None:
        return
    forward, backward = _allowed(start, end), _allowed(end, start)
    if not forward and not backward:
        b.report.error(
            "E204",
            f"connection `{_show(raw.start, raw.system)}` - `{_show(raw.end, raw.system)}`"
            f" joins {_describe(start)} and {_describe(end)}: no data can flow between them",
            raw.span,
            "not an allowed connection",
            help="SSP connects a source (an element's output or calculatedParameter, the"
            " system's own input or parameter) to a destination (an element's input or"
            " parameter, the system's own output)",
        )
        return
    if forward and backward and start.kind is None and end.kind is None:
        b.warnings.append(
            note(
                "N503",
                f"connection `{_show(raw.start, raw.system)} -> {_show(raw.end, raw.system)}`"
                " is read as written, start to end: neither end's kind is known",
                raw.span,
                "direction as written",
                "declare the connectors' kinds in the SSD (or provide the FMUs)",
            )
        )
    src, dst = (start, end) if forward else (end, start)
    if not forward:
        edges.reversed.append(raw)
    if src.kind in _PARAMETERS or dst.kind in _PARAMETERS:
        b.ignored.append(
            f"parameter connection `{_show(raw.start, raw.system)} -> "
            f"{_show(raw.end, raw.system)}` at line {raw.span.line} (initialisation only)"
        )
        if dst.node[0] == "comp":
            b.fed_by[(dst.node[1], dst.node[2])] = (
                f"a parameter connection sets it at initialisation (line {raw.span.line})"
            )
        return
    edges.out.setdefault(src.node, []).append((dst.node, raw.span))
    edges.into.add(dst.node)
    if src.node[0] == "comp":
        edges.first.append((src.node, dst.node, raw.span))


def _reach(
    edges: _Edges, node: Node, span: Span, seen: set[Node], b: Builder
) -> Iterator[tuple[Node, Span]]:
    """The component connectors data at ``node`` reaches, each with the last connection."""
    if node[0] == "comp":
        yield node, span
        return
    if node in seen:
        return
    seen.add(node)
    onward = edges.out.get(node)
    if not onward:
        if node not in edges.noted:
            edges.noted.add(node)
            b.warnings.append(_dangling(node, span))
        return
    for nxt, nspan in onward:
        yield from _reach(edges, nxt, nspan, seen, b)


def _dangling(node: Node, span: Span) -> Diagnostic:
    kind, system, connector = node
    if kind == "dict":
        text = f"signal dictionary entry `{connector}` of `{system}`"
        where = "nothing reads it"
    elif system:
        text = f"connector `{connector}` of system `{system}`"
        where = f"nothing on the other side of `{system}` connects to it"
    else:
        text = f"the system's own connector `{connector}`"
        where = "it is the configuration's boundary"
    return note(
        "N502",
        f"data reaches {text} and goes no further ({where}): no dataflow",
        span,
        "ends here",
        "connect it on the other side if a model should read it",
    )


def _boundary_input(source: Node, dest: Node, span: Span, b: Builder) -> None:
    b.fed_by.setdefault(
        (dest[1], dest[2]),
        f"it is fed from the system's own input `{source[2]}` (line {span.line}), from outside"
        " the configuration",
    )


def _dataflow(source: Node, dest: Node, span: Span, g: Graph, b: Builder) -> None:
    roles: tuple[tuple[Node, Literal["input", "output"]], ...] = (
        (source, "output"),
        (dest, "input"),
    )
    for node, role in roles:
        declared = (g.components.get(node[1]) or {}).get(node[2])
        if declared is not None and declared.kind != role:
            if declared.kind == "inout":
                b.warnings.append(
                    warning(
                        "W402",
                        f"connector `{endpoint(node[1], node[2])}` is of kind `inout`, meant for"
                        f" signal dictionaries; it is read as an {role}",
                        declared.span,
                        "inout",
                        f"declare it `{role}`",
                    )
                )
            b.ensure_port(node[1], Connector(node[2], role, declared.type, declared.span))
    b.connect(End(source[1], source[2], span), End(dest[1], dest[2], span), span, directed=True)


def _describe(end: _End) -> str:
    kind = end.kind or "undeclared"
    if end.owner == "System":
        return f"the system's own {kind} `{end.node[2]}`"
    return f"the {kind} `{endpoint(end.node[1], end.node[2])}`"


def _qualified(system: str, element: str) -> str:
    return flat_name(system, element)


def _show(end: RawEnd, system: str) -> str:
    if not end.element:
        return endpoint(system, end.connector) if system else quote(end.connector)
    return endpoint(_qualified(system, end.element), end.connector)
