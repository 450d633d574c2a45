"""OSP-IS ``OspSystemStructure.xml``: libcosim's simulators, step sizes and connections.

Read: ``BaseStepSize``, ``Simulators/Simulator`` (``name``, ``source``,
``stepSize``, ``InitialValues``), ``Connections/VariableConnection`` (and the
older ``VariableConnections/ScalarConnection``). A simulator's ports come from
its FMU's model description when the ``source`` file exists; otherwise from
the connections that name it, the first ``Variable`` of a connection being the
output. Group, signal and function connections are reported (W402), never
silently dropped. libcosim's fixed-step algorithm transfers values only at
step boundaries common to both simulators: the structure says so in
``exchange = "common-steps"``.
"""

from __future__ import annotations

import os

from sla_sea.importers.checks import Builder, End, time_value, unknown_construct, warning
from sla_sea.importers.fmu import read_fmu
from sla_sea.importers.ospgroups import Group, pair, read_groups
from sla_sea.importers.structure import Component, Connector, Structure, Timing
from sla_sea.importers.xmlsafe import Element
from sla_sea.loading.files import LoadLimits
from sla_sea.loading.reporter import Reporter
from sla_sea.source import Span

_TOP = frozenset(
    {"StartTime", "EndTime", "BaseStepSize", "Algorithm", "Simulators", "Functions", "Connections"}
)
_IGNORED_TOP = frozenset({"PlugSocketConnections", "BondConnections"})
_GROUPS = ("SignalConnection", "SignalGroupConnection", "SumConnection")


def read_osp(root: Element, file: str, folder: str, limits: LoadLimits) -> Structure:
    """The structure of a parsed ``OspSystemStructure.xml``; FMUs resolved from ``folder``."""
    report = Reporter()
    b = Builder(file, "osp", report)
    b.warnings.extend(root.notes)
    base: Timing | None = None
    for child in root.children:
        if child.tag == "BaseStepSize":
            base = time_value(
                child.text, child.span, "`BaseStepSize`", "OSP `BaseStepSize`", report
            )
        elif child.tag == "Algorithm" and child.text not in ("", "fixedStep"):
            b.warnings.append(
                warning(
                    "W402",
                    f"algorithm `{child.text}` is not libcosim's fixed-step algorithm; the"
                    " prediction assumes `fixedStep`",
                    child.span,
                    "other algorithm",
                )
            )
        elif child.tag in ("StartTime", "EndTime"):
            why = (
                "the SLA's time starts at 0"
                if child.tag == "StartTime"
                else "the run's length is `sla simulate --duration`"
            )
            b.ignored.append(f"`{child.tag}` {child.text} (line {child.span.line}): {why}")
        elif child.tag in _IGNORED_TOP:
            b.ignored.append(f"`{child.tag}` (line {child.span.line}): not a data flow")
        elif child.tag not in _TOP:
            if child.tag == "VariableConnections":
                continue
            b.warnings.append(unknown_construct(child, "`OspSystemStructure`"))
    simulators = root.find("Simulators")
    groups: dict[str, dict[str, Group] | None] = {}
    for sim in simulators.children if simulators is not None else ():
        if sim.tag != "Simulator":
            b.warnings.append(unknown_construct(sim, "`Simulators`"))
            continue
        _simulator(sim, b, base, folder, limits=limits, groups=groups)
    functions = root.find("Functions")
    for fn in functions.children if functions is not None else ():
        b.warnings.append(unknown_construct(fn, "`Functions` (functions are not modelled)"))
    for conn in _connections(root):
        if conn.tag == "VariableGroupConnection":
            _group_connection(conn, b, groups)
        else:
            _connection(conn, b)
    return b.finish(base, "common-steps")


def _connections(root: Element) -> list[Element]:
    found: list[Element] = []
    for tag in ("Connections", "VariableConnections"):
        holder = root.find(tag)
        if holder is not None:
            found.extend(holder.children)
    return found


def _simulator(
    sim: Element,
    b: Builder,
    base: Timing | None,
    folder: str,
    *,
    limits: LoadLimits,
    groups: dict[str, dict[str, Group] | None],
) -> None:
    name = sim.get("name")
    if not name:
        b.report.error(
            "E124",
            "a `Simulator` has no `name`",
            sim.span,
            "no name",
            help='write `<Simulator name="..." source="model.fmu"/>`',
        )
        return
    period: Timing | None = base
    step = sim.get("stepSize")
    if step is not None:
        # As written: libcosim's rounding to base steps is its profile's (sla_sea.masters).
        period = time_value(step, sim.span, f"`stepSize` of `{name}`", "OSP `stepSize`", b.report)
    source = sim.get("source")
    connectors: tuple[Connector, ...] = ()
    fmu_period = offset = None
    known = False
    path = os.path.join(folder, source) if source and "://" not in source else None
    model_name = os.path.splitext(os.path.basename(source or ""))[0]
    if path is not None and os.path.isfile(path):
        info = read_fmu(path, source or path, limits)
        connectors, fmu_period, offset, known = info.connectors, info.period, info.offset, True
        b.warnings.extend(info.warnings)
        b.ignored.extend(info.ignored)
        model_name = info.model_name or model_name
        # Only with the FMU: a group's variables need their causality to be connected.
        described = f"{model_name}_OspModelDescription.xml"
        for where in (os.path.dirname(path), folder):
            groups[name] = read_groups(os.path.join(where, described), limits)
            if groups[name] is not None:
                break
    if source and not known:
        b.absent_fmus.append(source)
    initial: list[tuple[str, str, Span]] = []
    values = sim.find("InitialValues")
    for iv in values.children if values is not None else ():
        var = iv.get("variable")
        typed = iv.children[0] if iv.children else None
        if iv.tag != "InitialValue" or var is None or typed is None:
            b.warnings.append(unknown_construct(iv, f"the initial values of `{name}`"))
            continue
        initial.append((var, typed.get("value") or "", iv.span))
    for child in sim.children:
        if child.tag != "InitialValues":
            b.warnings.append(unknown_construct(child, f"simulator `{name}`"))
    b.add(
        Component(
            name,
            source,
            connectors,
            sim.span,
            period=period,
            fmu_period=fmu_period,
            offset=offset,
            initial=tuple(initial),
        ),
        ports_known=known,
    )


def _connection(conn: Element, b: Builder) -> None:
    if conn.tag == "VariableConnection":
        ends = [v for v in conn.children if v.tag == "Variable"]
        if len(ends) != 2 or any(not v.get("simulator") or not v.get("name") for v in ends):
            b.report.error(
                "E124",
                "a `VariableConnection` needs two `Variable` elements with `simulator` and `name`",
                conn.span,
                "incomplete connection",
                help='write `<Variable simulator="A" name="y"/>` twice',
            )
            return
        a, z = (End(v.get("simulator") or "", v.get("name") or "", v.span) for v in ends)
        b.connect(a, z, conn.span, directed=False)
    elif conn.tag == "ScalarConnection":
        src, dst = conn.find("Source"), conn.find("Target")
        if src is None or dst is None:
            b.warnings.append(unknown_construct(conn, "the connections"))
            return
        a = End(src.get("simulator") or "", src.get("endpoint") or "", src.span)
        z = End(dst.get("simulator") or "", dst.get("endpoint") or "", dst.span)
        b.connect(a, z, conn.span, directed=True)
    elif conn.tag in _GROUPS:
        b.warnings.append(
            warning(
                "W402",
                f"`{conn.tag}` is not supported: its variables are not connected in the SLA",
                conn.span,
                "not supported",
                "write the connections it stands for as `VariableConnection`s, or add them"
                " as `dataflows` in the model file",
            )
        )
    else:
        b.warnings.append(unknown_construct(conn, "the connections"))


def _group_connection(
    conn: Element, b: Builder, groups: dict[str, dict[str, Group] | None]
) -> None:
    """libcosim's rule: nested groups paired by position, then variables, by causality."""
    ends = [v for v in conn.children if v.tag == "VariableGroup"]
    if len(ends) != 2 or any(not v.get("simulator") or not v.get("name") for v in ends):
        b.report.error(
            "E124",
            "a `VariableGroupConnection` needs two `VariableGroup` elements with `simulator`"
            " and `name`",
            conn.span,
            "incomplete connection",
            help='write `<VariableGroup simulator="A" name="port"/>` twice',
        )
        return
    (sa, na), (sb, nb) = ((v.get("simulator") or "", v.get("name") or "") for v in ends)
    ga, gb = groups.get(sa), groups.get(sb)
    if ga is None or gb is None:
        missing = sa if ga is None else sb
        b.warnings.append(
            warning(
                "W402",
                f"`VariableGroupConnection` `{sa}.{na}` <-> `{sb}.{nb}` is not connected: it"
                f" needs the FMU of `{missing}` and its `_OspModelDescription.xml`",
                conn.span,
                "not resolved",
                "provide the FMUs beside the configuration, or write the connections as"
                " `VariableConnection`s or `dataflows` in the model file",
            )
        )
        return
    pairs = pair(ga, na, gb, nb)
    if isinstance(pairs, str):
        b.report.error(
            "E124",
            f"variable groups `{sa}.{na}` and `{sb}.{nb}` do not match: {pairs}",
            conn.span,
            "groups of different sizes",
            help="libcosim pairs nested groups and variables by position",
        )
        return
    for va, vb in pairs:
        b.connect(End(sa, va, ends[0].span), End(sb, vb, ends[1].span), conn.span, directed=False)

