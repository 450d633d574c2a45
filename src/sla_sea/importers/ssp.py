"""SSP 1.0/2.0 ``.ssd`` (standalone or in an ``.ssp`` zip): components and connections.

Nested systems are flattened: a component ``C`` of the nested system ``Sub``
becomes the model ``Sub.C`` (``structure.flat_name``). Connections that pass through a system's own
connectors or a signal dictionary are followed to the components at both ends,
so each SLA dataflow joins two components. Parameters, geometry and
annotations other than the timing annotation are ignored (listed, never
silently: see ``Structure.ignored``). The timing annotation is OSP's
(``type="com.opensimulationplatform"``): ``osp:FixedStepAlgorithm`` in the
``DefaultExperiment`` gives every component its period (``baseStepSize`` or
``stepSize``), ``osp:StepSizeHint value`` on a component its own.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from sla_sea.importers.checks import Builder, End, time_value, unknown_construct, warning
from sla_sea.importers.fmu import FmuInfo
from sla_sea.importers.structure import Component, Connector, Structure, Timing, flat_name
from sla_sea.importers.xmlsafe import Element
from sla_sea.loading.reporter import Reporter
from sla_sea.source import Span

_OSP = "com.opensimulationplatform"
_PORT_KINDS = ("input", "output")
_PARAMETER_KINDS = ("parameter", "calculatedParameter", "structuralParameter", "constant", "local")
_QUIET = frozenset(
    {
        "Annotations",
        "ElementGeometry",
        "ConnectorGeometry",
        "ConnectionGeometry",
        "SystemGeometry",
        "GraphicalElements",
        "ParameterBindings",
        "MetaData",
        "Signature",
        "Units",
        "Enumerations",
        "Dimension",
    }
)

#: A node of the connection graph: (kind, qualified owner, connector).
_Node = tuple[str, str, str]
FmuReader = Callable[[str], FmuInfo | None]


@dataclass(slots=True)
class _Graph:
    edges: dict[_Node, list[tuple[_Node, Span]]] = field(default_factory=dict)
    #: Every connection in document order, so that dataflows keep the document's order.
    order: list[tuple[_Node, _Node, Span]] = field(default_factory=list)


def read_ssd(root: Element, file: str, fmus: FmuReader) -> Structure:
    """The structure of a parsed ``.ssd``; ``fmus(source)`` reads a component's FMU if present."""
    report = Reporter()
    b = Builder(file, "ssp", report)
    b.warnings.extend(root.notes)
    base = _base_step(root, report)
    graph = _Graph()
    for child in root.children:
        if child.tag not in ("System", "DefaultExperiment") and child.tag not in _QUIET:
            b.warnings.append(unknown_construct(child, "`SystemStructureDescription`"))
    _unused(root, "the SSD", b)
    experiment = root.find("DefaultExperiment")
    if experiment is not None:
        _unused(experiment, "`DefaultExperiment`", b)
    system = root.find("System")
    if system is None:
        report.error(
            "E123",
            "the SSD has no `System`",
            root.span,
            "no system",
            help="an SSD holds one `<ssd:System>` with its elements and connections",
        )
        return b.finish()
    _system(system, "", _Ctx(b, graph, base, fmus))
    _resolve(graph, b)
    return b.finish(base)


def _base_step(root: Element, report: Reporter) -> Timing | None:
    experiment = root.find("DefaultExperiment")
    for algo in _osp_annotations(experiment, "Algorithm"):
        fixed = algo.find("FixedStepAlgorithm")
        if fixed is not None:
            text = fixed.get("baseStepSize") or fixed.get("stepSize") or ""
            return time_value(
                text, fixed.span, "`FixedStepAlgorithm` step", "SSP OSP annotation", report
            )
    return None


def _osp_annotations(element: Element | None, tag: str) -> list[Element]:
    if element is None:
        return []
    holder = element.find("Annotations")
    found: list[Element] = []
    for ann in holder.children if holder is not None else ():
        if ann.tag == "Annotation" and ann.get("type") == _OSP:
            found.extend(ann.findall(tag))
    return found


@dataclass(frozen=True, slots=True)
class _Ctx:
    b: Builder
    g: _Graph
    base: Timing | None
    fmus: FmuReader


def _system(system: Element, here: str, ctx: _Ctx) -> None:
    """Read ``system``, whose flat name is ``here`` (``""`` for the root)."""
    b, g, base, fmus = ctx.b, ctx.g, ctx.base, ctx.fmus
    for conn in _children(system, "Connectors"):
        if conn.get("kind") not in (*_PORT_KINDS, *_PARAMETER_KINDS):
            b.warnings.append(
                unknown_construct(conn, f"the connectors of `{here or 'the system'}`")
            )
    for element in _children(system, "Elements"):
        name = element.get("name") or ""
        if element.tag in ("Component", "System"):
            flat = b.claim(here, name, element.tag.lower(), element.span)
            if flat is None:
                continue
            if element.tag == "Component":
                _component(element, flat, b, base, fmus)
            else:
                _system(element, flat, ctx)
        elif element.tag == "SignalDictionaryReference":
            b.ignored.append(f"signal dictionary reference `{flat_name(here, name)}`")
        else:
            b.warnings.append(
                unknown_construct(element, f"the elements of `{here or 'the system'}`")
            )
    kinds = {e.get("name") or "": e.tag for e in _children(system, "Elements")}
    dictionaries = {
        e.get("name") or "": e.get("dictionary") or ""
        for e in _children(system, "Elements")
        if e.tag == "SignalDictionaryReference"
    }
    for conn in _children(system, "Connections"):
        if conn.tag != "Connection":
            b.warnings.append(unknown_construct(conn, "the connections"))
            continue
        for extra in conn.children:
            if extra.tag not in _QUIET:
                b.ignored.append(f"`{extra.tag}` of the connection at line {extra.span.line}")
        ends: list[_Node] = []
        for side in ("start", "end"):
            element_name = conn.get(f"{side}Element")
            connector = conn.get(f"{side}Connector") or ""
            if element_name is None:
                ends.append(("sys", here, connector))
            elif kinds.get(element_name) == "System":
                ends.append(("sys", flat_name(here, element_name), connector))
            elif kinds.get(element_name) == "SignalDictionaryReference":
                ends.append(("dict", flat_name(here, dictionaries[element_name]), connector))
            else:
                ends.append(("comp", flat_name(here, element_name), connector))
        g.edges.setdefault(ends[0], []).append((ends[1], conn.span))
        g.order.append((ends[0], ends[1], conn.span))
    for child in system.children:
        known = ("Connectors", "Elements", "Connections", "SignalDictionaries")
        if child.tag not in known and child.tag not in _QUIET:
            b.warnings.append(unknown_construct(child, f"system `{here or system.get('name')}`"))
    _unused(system, f"system `{here or system.get('name')}`", b)


#: What the OSP annotations hold that the reader uses.
_READ_OSP = frozenset({"StepSizeHint", "Algorithm"})


def _unused(element: Element, where: str, b: Builder) -> None:
    """List, for `--verbose`, the quietly skipped children of ``element`` (geometry, units...)."""
    for child in element.children:
        if child.tag not in _QUIET:
            continue
        if child.tag != "Annotations":
            b.ignored.append(f"`{child.tag}` of {where} (line {child.span.line})")
            continue
        for ann in child.children:
            kind = ann.get("type") or "?"
            if kind != _OSP:
                b.ignored.append(f"annotation `{kind}` of {where} (line {ann.span.line})")
                continue
            for inner in ann.children:
                if inner.tag not in _READ_OSP:
                    b.ignored.append(f"OSP `{inner.tag}` of {where} (line {inner.span.line})")


def _children(element: Element, holder: str) -> tuple[Element, ...]:
    found = element.find(holder)
    return found.children if found is not None else ()


def _component(
    element: Element, name: str, b: Builder, base: Timing | None, fmus: FmuReader
) -> None:
    connectors: list[Connector] = []
    for conn in _children(element, "Connectors"):
        kind = conn.get("kind")
        cname = conn.get("name") or ""
        if kind in _PORT_KINDS:
            vtype = next((c.tag for c in conn.children if c.tag not in _QUIET), None)
            connectors.append(Connector(cname, kind, vtype, conn.span))  # type: ignore[arg-type]
        elif kind in _PARAMETER_KINDS:
            b.ignored.append(f"{kind} `{name}.{cname}`")
        else:
            b.warnings.append(
                warning(
                    "W402",
                    f"connector `{name}.{cname}` of kind `{kind}` is not modelled",
                    conn.span,
                    "ignored",
                    "only `input` and `output` connectors carry dataflows",
                )
            )
    period = base
    for hint in _osp_annotations(element, "StepSizeHint"):
        period = time_value(
            hint.get("value") or "", hint.span, "`StepSizeHint`", "SSP OSP annotation", b.report
        )
    source = element.get("source")
    info = fmus(source) if source else None
    if source and info is None:
        b.absent_fmus.append(source)
    if info is not None:
        b.ignored.extend(info.ignored)
    _unused(element, f"component `{name}`", b)
    for conn in _children(element, "Connectors"):
        _unused(conn, f"connector `{name}.{conn.get('name') or ''}`", b)
    known = bool(connectors) or info is not None
    if not connectors and info is not None:
        connectors = list(info.connectors)
    if info is not None:
        b.warnings.extend(info.warnings)
    b.add(
        Component(
            name,
            source,
            tuple(connectors),
            element.span,
            period=period,
            fmu_period=info.period if info else None,
            offset=info.offset if info else None,
        ),
        ports_known=known,
    )


def _resolve(g: _Graph, b: Builder) -> None:
    """Follow every component output through system connectors and dictionaries."""
    for start, target, span in g.order:
        if start[0] == "comp":
            for end, last in _reach(g, target, span, {start}):
                b.connect(
                    End(start[1], start[2], span),
                    End(end[1], end[2], last),
                    last,
                    directed=True,
                )


def _reach(g: _Graph, node: _Node, span: Span, seen: set[_Node]) -> list[tuple[_Node, Span]]:
    if node[0] == "comp":
        return [(node, span)]
    if node in seen:
        return []
    seen.add(node)
    found: list[tuple[_Node, Span]] = []
    for nxt, nspan in g.edges.get(node, ()):
        found.extend(_reach(g, nxt, nspan, seen))
    return found
