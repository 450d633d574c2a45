"""SSP 1.0/2.0 ``.ssd`` (standalone or in an ``.ssp`` zip): components and connections.

Nested systems are flattened: a component ``C`` of the nested system ``Sub``
becomes the model ``Sub.C`` (``structure.flat_name``). Connections are read by the standard
(:mod:`~sla_sea.importers.ssp_connections`): their direction comes from the
connectors' kinds, and those that pass through systems' own connectors or a
signal dictionary are followed to the components at both ends, so each SLA
dataflow joins two components. Step sizes come from the tools' annotations
(:mod:`~sla_sea.importers.ssp_steps`; SSP itself has none), in this order: a
component's ``osp:StepSizeHint`` (as written: the master's profile rounds it onto
its base step, ``sla_sea.masters``), libcosim's ``osp:FixedStepAlgorithm`` (the
structure's base step), the nearest enclosing system's OMSimulator (or 2018
draft) master step, an OMSimulator 3.x named solver, then the caller's default
(``sla import --step-size``). Parameters, geometry and
other annotations are ignored (listed, never silently: see ``Structure.ignored``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from sla_sea.importers.checks import Builder, note, time_value, unknown_construct, warning
from sla_sea.importers.fmu import FmuInfo
from sla_sea.importers.ssp_connections import KINDS, Declared, Graph, Raw, RawEnd, resolve
from sla_sea.importers.ssp_steps import (
    OSP,
    Step,
    named_solvers,
    osp_annotations,
    osp_base,
    solver_reference,
    system_step,
    variable_step_warning,
)
from sla_sea.importers.structure import Component, Connector, Structure, Timing, flat_name
from sla_sea.importers.units import show
from sla_sea.importers.xmlsafe import Element
from sla_sea.loading.reporter import Reporter
from sla_sea.names import endpoint

_PORT_KINDS = ("input", "output")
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
        "SimulationInformation",
    }
)

FmuReader = Callable[[str], FmuInfo | None]


@dataclass(slots=True)
class _Ctx:
    b: Builder
    g: Graph
    fmus: FmuReader
    #: libcosim's base step (`osp:FixedStepAlgorithm`), and the caller's default step.
    osp: Timing | None
    default: Timing | None
    #: OMSimulator 3.x named solvers of the root.
    solvers: dict[str, Step] = field(default_factory=dict)
    #: Components given the caller's default step, for the note that says so.
    defaulted: list[str] = field(default_factory=list)


@dataclass(frozen=True, slots=True)
class _Enclosing:
    """What the enclosing systems say about their components' step."""

    #: The nearest master's step (OMSimulator `FixedStepMaster`, a draft's), if any.
    master: Step | None = None


def read_ssd(
    root: Element, file: str, fmus: FmuReader, *, default_step: Timing | None = None
) -> Structure:
    """The structure of a parsed ``.ssd``; ``fmus(source)`` reads a component's FMU if present.

    ``default_step`` is the step of components the file gives none (``--step-size``).
    """
    report = Reporter()
    b = Builder(file, "ssp", report)
    b.warnings.extend(root.notes)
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
    ctx = _Ctx(b, Graph(), fmus, osp_base(root, report, b.warnings), default_step)
    ctx.solvers = named_solvers(system, report)
    _system(system, "", ctx, _Enclosing())
    resolve(ctx.g, b)
    # (A component refused for its name is in no note: its error says why.)
    if ctx.defaulted and default_step is not None and ctx.defaulted[0] in b.components:
        b.warnings.append(
            note(
                "N501",
                f"{len(ctx.defaulted)} component(s) (`{ctx.defaulted[0]}` first) step every"
                f" {show(default_step.seconds)}, the `--step-size` given: the configuration"
                " gives them no step size",
                b.components[ctx.defaulted[0]].span,
                "step from `--step-size`",
            )
        )
    # Only libcosim's annotation is a base step: it names libcosim the file's master.
    return b.finish(ctx.osp)


def _system(system: Element, here: str, ctx: _Ctx, outer: _Enclosing) -> None:
    """Read ``system``, whose flat name is ``here`` (``""`` for the root)."""
    b = ctx.b
    enclosing = _step_of(system, here, ctx, outer)
    own: dict[str, Declared] = {}
    for conn in _children(system, "Connectors"):
        kind = conn.get("kind") or ""
        if kind not in KINDS and kind != "unspecified":
            b.warnings.append(
                unknown_construct(conn, f"the connectors of `{here or 'the system'}`")
            )
        own[conn.get("name") or ""] = Declared(kind, _type(conn), conn.span)
    ctx.g.systems[here] = own
    names: dict[str, tuple[str, str]] = {}
    for element in _children(system, "Elements"):
        name = element.get("name") or ""
        # Components and systems claim their flat names; a refused one (E113, E114) is
        # reported there, once.
        if element.tag in ("Component", "System"):
            flat = b.names.claim(here, name, element.tag.lower(), element.span)
        else:
            flat = flat_name(here, name)
        if element.tag == "Component":
            names[name] = ("comp", flat)
            _component(element, flat, ctx, enclosing)
        elif element.tag == "System":
            names[name] = ("sys", flat)
            _system(element, flat, ctx, enclosing)
        elif element.tag == "SignalDictionaryReference":
            names[name] = ("dict", flat_name(here, element.get("dictionary") or ""))
            b.ignored.append(f"signal dictionary reference `{flat}`")
        else:
            b.warnings.append(
                unknown_construct(element, f"the elements of `{here or 'the system'}`")
            )
    ctx.g.elements[here] = names
    for conn in _children(system, "Connections"):
        if conn.tag != "Connection":
            b.warnings.append(unknown_construct(conn, "the connections"))
            continue
        for extra in conn.children:
            if extra.tag not in _QUIET:
                b.ignored.append(f"`{extra.tag}` of the connection at line {extra.span.line}")
        start = RawEnd(conn.get("startElement"), conn.get("startConnector") or "")
        end = RawEnd(conn.get("endElement"), conn.get("endConnector") or "")
        ctx.g.raw.append(Raw(here, start, end, conn.span))
    for child in system.children:
        known = ("Connectors", "Elements", "Connections", "SignalDictionaries")
        if child.tag not in known and child.tag not in _QUIET:
            b.warnings.append(unknown_construct(child, f"system `{here or system.get('name')}`"))
    _unused(system, f"system `{here or system.get('name')}`", b)


#: What the tools' annotations hold that the reader uses (`ssp_steps`), by type.
_READ = {
    OSP: frozenset({"StepSizeHint", "Algorithm"}),
    "org.openmodelica": frozenset({"SimulationInformation", "Annotations"}),
    "org.open-simulation-platform": frozenset({"SimulationInformation"}),
}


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
            if kind not in _READ:
                b.ignored.append(f"annotation `{kind}` of {where} (line {ann.span.line})")
                continue
            for inner in ann.children:
                if inner.tag not in _READ[kind]:
                    b.ignored.append(f"`{inner.tag}` of {where} ({kind}, line {inner.span.line})")


def _step_of(system: Element, here: str, ctx: _Ctx, outer: _Enclosing) -> _Enclosing:
    """The enclosing step for this system's components, with W420/W422 where due."""
    step = system_step(system, ctx.b.report)
    if step is None:
        return outer
    where = f"system `{here}`" if here else "the root system"
    if step.master:
        if ctx.osp is not None and step.timing.seconds != ctx.osp.seconds:
            ctx.b.warnings.append(
                warning(
                    "W422",
                    f"{step.what} gives {where} a step of {show(step.timing.seconds)}, and"
                    f" libcosim's `FixedStepAlgorithm` a base step of {show(ctx.osp.seconds)}:"
                    " the SLA uses libcosim's",
                    step.element.span,
                    "another step size",
                    "remove the annotation of the master that will not run the file",
                )
            )
        if not step.exact:
            ctx.b.warnings.append(variable_step_warning(step, where, step.timing))
        return _Enclosing(step)
    # A solver: its components exchange at the enclosing master's step, if any.
    period = outer.master.timing if outer.master is not None else step.timing
    if not step.exact or outer.master is not None:
        ctx.b.warnings.append(variable_step_warning(step, where, period))
    if outer.master is not None:
        return outer
    return _Enclosing(Step(step.timing, True, step.exact, step.what, step.element))


def _children(element: Element, holder: str) -> tuple[Element, ...]:
    found = element.find(holder)
    return found.children if found is not None else ()


def _type(conn: Element) -> str | None:
    return next((c.tag for c in conn.children if c.tag not in _QUIET), None)


def _component(element: Element, name: str, ctx: _Ctx, enclosing: _Enclosing) -> None:
    b = ctx.b
    connectors: list[Connector] = []
    declared: dict[str, Declared] = {}
    for conn in _children(element, "Connectors"):
        kind = conn.get("kind") or ""
        cname = conn.get("name") or ""
        declared[cname] = Declared(kind, _type(conn), conn.span)
        if kind in _PORT_KINDS:
            connectors.append(Connector(cname, kind, _type(conn), conn.span))  # type: ignore[arg-type]
        elif kind in KINDS:
            b.ignored.append(f"{kind} `{endpoint(name, cname)}`")
        elif kind != "unspecified":
            b.warnings.append(
                warning(
                    "W402",
                    f"connector `{endpoint(name, cname)}` of kind `{kind}` is not modelled",
                    conn.span,
                    "ignored",
                    "SSP connector kinds are input, output, parameter, calculatedParameter,"
                    " structuralParameter, constant, local, inout and unspecified",
                )
            )
    source = element.get("source")
    info = ctx.fmus(source) if source else None
    if source and info is None:
        b.absent_fmus.append(source)
    if info is not None:
        b.ignored.extend(info.ignored)
    _unused(element, f"component `{name}`", b)
    for conn in _children(element, "Connectors"):
        _unused(conn, f"connector `{endpoint(name, conn.get('name') or '')}`", b)
    known = bool(declared) or info is not None
    if not declared and info is not None:
        connectors = list(info.connectors)
        declared = {c.name: Declared(c.kind, c.type, c.span) for c in info.connectors}
        declared.update((n, Declared(k, None, element.span)) for n, k in info.others.items())
    if info is not None:
        b.warnings.extend(info.warnings)
    ctx.g.components[name] = declared if known else None
    period = _period(element, name, ctx, enclosing)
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


def _period(element: Element, name: str, ctx: _Ctx, enclosing: _Enclosing) -> Timing | None:
    """A component's period by the precedence of the module's docstring, as written."""
    master = enclosing.master.timing if enclosing.master is not None else None
    reference = solver_reference(element)
    if reference is not None and reference in ctx.solvers:
        named = ctx.solvers[reference]
        if not named.exact:
            ctx.b.warnings.append(variable_step_warning(named, f"component `{name}`", named.timing))
        master = master or named.timing
    base = ctx.osp or master or ctx.default
    for written in osp_annotations(element, "StepSizeHint"):
        hint = time_value(
            written.get("value") or "",
            written.span,
            f"`StepSizeHint` of `{name}`",
            "SSP `osp:StepSizeHint`",
            ctx.b.report,
            zero=True,
        )
        if hint is not None and hint.seconds > 0:
            return hint  # a zero hint is every base step, as no hint (`ssp_loader.cpp`)
    if base is ctx.default and base is not None:
        ctx.defaulted.append(name)
    return base
