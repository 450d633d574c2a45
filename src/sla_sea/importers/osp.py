"""OSP-IS ``OspSystemStructure.xml``: libcosim's simulators, step sizes and connections.

Read: ``BaseStepSize``, ``Algorithm`` (``ecco``: one adaptive step, read as
fixed at ``EccoConfiguration/StepSize``), ``Simulators/Simulator`` (``name``,
``source``, ``stepSize`` as written, zero being every base step as when it is
absent; the master's profile rounds it, ``sla_sea.masters``; ``InitialValues``),
``Connections/VariableConnection`` (and the older
``VariableConnections/ScalarConnection``). A simulator's ports come from its
FMU's model description when the ``source`` file exists; otherwise from the
connections that name it. A connection's direction is libcosim's
(``connect_variables``): the first ``Variable``'s causality in its FMU; without
the FMUs, the element order, said in a note. ``causality`` attributes are hints
(W421 where they contradict); in a power bond they are ECCO's roles, not the
data direction. Group, signal and function connections are reported (W402),
never silently dropped. libcosim's fixed-step algorithm transfers values only at
step boundaries common to both simulators: the structure says so in
``exchange = "common-steps"``.
"""

from __future__ import annotations

import os

from sla_sea.importers.checks import Builder, End, note, time_value, unknown_construct, warning
from sla_sea.importers.fmu import read_fmu
from sla_sea.importers.ospgroups import Group, pair, read_groups
from sla_sea.importers.structure import Component, Connection, Connector, Structure, Timing
from sla_sea.importers.units import quote, show
from sla_sea.importers.xmlsafe import Element
from sla_sea.loading.files import LoadLimits
from sla_sea.loading.reporter import Reporter
from sla_sea.names import endpoint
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
    base = _base_step(root, b.report)
    ecco: Timing | None = None
    for child in root.children:
        if child.tag == "Algorithm" and child.text.lower() == "ecco":
            ecco = _ecco(root, child, base, b)
        elif child.tag == "Algorithm" and child.text.lower() not in ("", "fixedstep"):
            b.warnings.append(
                warning(
                    "W402",
                    f"algorithm `{child.text}` is not one libcosim knows (`fixedStep`, `ecco`);"
                    " the prediction assumes `fixedStep`",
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
            if child.tag in ("VariableConnections", "EccoConfiguration"):
                continue
            b.warnings.append(unknown_construct(child, "`OspSystemStructure`"))
    simulators = root.find("Simulators")
    groups: dict[str, dict[str, Group] | None] = {}
    for sim in simulators.children if simulators is not None else ():
        if sim.tag != "Simulator":
            b.warnings.append(unknown_construct(sim, "`Simulators`"))
            continue
        _simulator(sim, b, ecco or base, folder, limits=limits, groups=groups, ecco=ecco)
    functions = root.find("Functions")
    for fn in functions.children if functions is not None else ():
        b.warnings.append(unknown_construct(fn, "`Functions` (functions are not modelled)"))
    bonds: set[str] = set()
    for conn in _connections(root):
        if conn.tag == "VariableGroupConnection":
            _group_connection(conn, b, groups)
        else:
            _connection(conn, b, bonds)
    if bonds:
        b.ignored.append(
            f"power bonds {', '.join(sorted(bonds))}: the `causality` attributes of their"
            " `Variable`s are ECCO's bond roles, not the data direction (taken from the FMUs)"
        )
    _assumed_note(b.assumed, b)
    return b.finish(base, "common-steps")


def _base_step(root: Element, report: Reporter) -> Timing | None:
    """`BaseStepSize` (without it, libcosim's profile runs its default, 0.1 s)."""
    element = root.find("BaseStepSize")
    if element is None:
        return None
    return time_value(element.text, element.span, "`BaseStepSize`", "OSP `BaseStepSize`", report)


def _ecco(root: Element, algorithm: Element, base: Timing | None, b: Builder) -> Timing | None:
    """ECCO steps every simulator at one adaptive step: read as fixed at its initial value."""
    config = root.find("EccoConfiguration")
    bounds: dict[str, Timing | None] = {}
    for tag in ("StepSize", "MinimumStepSize", "MaximumStepSize"):
        element = config.find(tag) if config is not None else None
        bounds[tag] = (
            time_value(element.text, element.span, f"`{tag}`", f"ECCO `{tag}`", b.report)
            if element is not None
            else None
        )
    step = bounds["StepSize"] or base
    if step is None:
        return None  # libcosim refuses ecco without its configuration; the base step decides
    low, high = bounds["MinimumStepSize"], bounds["MaximumStepSize"]
    between = f" between {show(low.seconds)} and {show(high.seconds)}" if low and high else ""
    b.warnings.append(
        warning(
            "W420",
            f"algorithm `ecco` adapts one common step{between} as the simulation runs: the SLA"
            f" assumes every simulator steps every {show(step.seconds)} (its initial"
            " `StepSize`), and ignores the simulators' `stepSize` as ECCO does",
            algorithm.span,
            "variable step",
            "the verdicts hold for that fixed step only; check the bounds of the adaptive step"
            " with the model file's `periods`",
        )
    )
    return Timing(step.seconds, step.span, "ECCO `StepSize` (assumed fixed)")


def _assumed_note(assumed: list[Connection], b: Builder) -> None:
    if not assumed:
        return
    b.warnings.append(
        note(
            "N503",
            f"{len(assumed)} connection(s) read in element order, the first `Variable` as the"
            f" source (`{assumed[0].label}` first): libcosim takes the direction from the FMUs'"
            " causality, and their FMUs are absent",
            assumed[0].span,
            "direction from the element order",
            "put the FMUs beside the configuration to read the direction libcosim uses",
        )
    )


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
    ecco: Timing | None,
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
    period = _step(sim, name, base, b, ecco=ecco is not None)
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
        b.calculated[name] = frozenset(
            v for v, causality in info.others.items() if causality == "calculatedParameter"
        )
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


def _step(sim: Element, name: str, base: Timing | None, b: Builder, *, ecco: bool) -> Timing | None:
    """A simulator's own step as written (the master's profile rounds it), else the base.

    ``stepSize="0.0"`` is every base step, as an absent `stepSize` is: libcosim reads
    both as `duration::zero()` (`osp_config_parser.cpp`).
    """
    step = sim.get("stepSize")
    if step is None or ecco:
        return base
    what = f"`stepSize` of `{name}`"
    asked = time_value(step, sim.span, what, "OSP `stepSize`", b.report, zero=True)
    if asked is None or asked.seconds != 0:
        return asked
    b.warnings.append(
        note(
            "N501",
            f'`stepSize="{quote(step)}"` of `{name}`: libcosim steps it every base step'
            + (f" ({show(base.seconds)})" if base is not None else ""),
            sim.span,
            "every base step",
            "write the step size, or leave `stepSize` out, which means the same",
        )
    )
    return base


def _connection(conn: Element, b: Builder, bonds: set[str]) -> None:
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
        made = b.connect(a, z, conn.span, directed=False)
        bond = conn.get("powerBond")
        if bond:
            bonds.add(f"`{bond}`")
        elif made is not None and _check_hints(ends, made, b) and made in b.assumed:
            b.assumed.remove(made)  # the W421 says how it was read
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


def _check_hints(ends: list[Element], made: Connection, b: Builder) -> bool:
    """W421 where a `Variable`'s own `causality` attribute contradicts the direction read."""
    contradicted = False
    for var in ends:
        said = var.get("causality")
        name = (var.get("simulator"), var.get("name"))
        role = "output" if name == (made.start, made.output) else "input"
        if said in ("input", "output") and said != role:
            b.warnings.append(
                warning(
                    "W421",
                    f"`{endpoint(name[0] or '', name[1] or '')}` says `causality=\"{said}\"`,"
                    f" but the connection is read as `{made.label}`, which makes it an {role}",
                    var.span,
                    "contradicts the direction read",
                    "libcosim takes the direction from the FMUs' causality, not from this"
                    " attribute; correct the attribute, or the FMU",
                )
            )
            contradicted = True
    return contradicted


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
                f"`VariableGroupConnection` `{endpoint(sa, na)}` <-> `{endpoint(sb, nb)}` is not"
                f" connected: it"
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
            f"variable groups `{endpoint(sa, na)}` and `{endpoint(sb, nb)}` do not match: {pairs}",
            conn.span,
            "groups of different sizes",
            help="libcosim pairs nested groups and variables by position",
        )
        return
    for va, vb in pairs:
        b.connect(End(sa, va, ends[0].span), End(sb, vb, ends[1].span), conn.span, directed=False)
