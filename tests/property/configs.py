"""Random co-simulation configurations with hostile names, written as the tools write them.

A :class:`System` is components (each with its own name, the nested system it sits in,
its inputs and outputs and its step), the nested systems, and connections output ->
input. It is written as an OSP-IS ``OspSystemStructure.xml`` (FMUs beside it for some
simulators, whose model descriptions then give the ports), as an SSP
``SystemStructure.ssd`` (connections between systems routed through the systems' own
connectors, as SSP tools write them) or, for one component, as a lone ``.fmu``.

Names are drawn from what configurations hold: FMI structured names (``p.e``,
``e[1]``), spaces, quotes, any script, YAML's special words and indicators (``yes``,
``null``, ``1e3``, ``-x``, ``#``, ``:``), names that are only blanks, names over
YAML's 1024-character key limit. This module writes XML with its own escaping
(:func:`xml.sax.saxutils.quoteattr`), independent of the code under test.
"""

from __future__ import annotations

import io
import zipfile
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

from hypothesis import assume
from hypothesis import strategies as st

NASTY = (
    "Sub.C", "p.e", "e[1]", "thrust[1]", "x.y.z", "DP Controller", "Rührwerk", "Δp", "日本",
    "😀", "yes", "No", "null", "~", "true", "on", "y", "1e3", "010", "0x1F", ".inf", "12",
    "-x", "- x", "#", "a #b", ":", "a: b", "? q", "&a", "*a", "!t", "%x", "@x", "`x`", "'",
    "''", '"', '""', 'a"b', '"q"', "a->b", "->", "a,b", "[x]", "{x}", " ", "  lead", "trail ",
    "\t", "a\tb", "a\\b", "<x>", "a&amp;b", "]]>", "::error::x", "%0A", "\ufeffbom", "_",
    "x" * 1100, "a." * 600 + "z",
)  # fmt: skip
#: Text any configuration may hold as a name (no control character, line break, surrogate).
_ANY = st.text(
    st.characters(blacklist_categories=("Cc", "Cs", "Zl", "Zp", "Cn")), min_size=1, max_size=12
)
_PLAIN = st.from_regex(r"[a-z][a-z0-9_]{0,5}", fullmatch=True)
NAMES = st.one_of(st.sampled_from(NASTY), _ANY, _PLAIN)
STEPS_MS = (5, 10, 20, 25)


@dataclass(frozen=True)
class Comp:
    name: str
    system: int  #: index in ``System.systems``; 0 is the root
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    step_ms: int
    fmu: bool  #: OSP: an FMU beside the file gives the ports


@dataclass(frozen=True)
class System:
    comps: tuple[Comp, ...]
    #: (name, parent index) of each system; the root is ("root", -1).
    systems: tuple[tuple[str, int], ...]
    #: (producer, output, consumer, input) by component index and port name.
    flows: tuple[tuple[int, str, int, str], ...]

    def flat(self, i: int) -> str:
        """The component's model name: its systems' names and its own, joined with `.`."""
        c = self.comps[i]
        parts = [c.name]
        s = c.system
        while s > 0:
            parts.append(self.systems[s][0])
            s = self.systems[s][1]
        return ".".join(reversed(parts))


@st.composite
def systems(draw: st.DrawFn, *, nested: bool) -> System:
    n = draw(st.integers(1, 4))
    n_sys = draw(st.integers(0, 2)) if nested else 0
    sys_names = draw(st.lists(NAMES, min_size=n_sys, max_size=n_sys, unique=True))
    tree: list[tuple[str, int]] = [("root", -1)]
    for k, name in enumerate(sys_names):
        tree.append((name, draw(st.integers(0, k))))
    names = draw(st.lists(NAMES, min_size=n, max_size=n, unique=True))
    comps = []
    for name in names:
        ports = draw(st.lists(NAMES, min_size=1, max_size=4, unique=True))
        k = draw(st.integers(0, len(ports)))
        comps.append(
            Comp(
                name,
                draw(st.integers(0, len(tree) - 1)),
                tuple(ports[:k]),
                tuple(ports[k:]),
                draw(st.sampled_from(STEPS_MS)),
                draw(st.booleans()),
            )
        )
    flows = []
    fed: set[tuple[int, str]] = set()
    for _ in range(draw(st.integers(0, 2 * n))):
        p, c = draw(st.integers(0, n - 1)), draw(st.integers(0, n - 1))
        if not comps[p].outputs or not comps[c].inputs:
            continue
        out = draw(st.sampled_from(comps[p].outputs))
        inp = draw(st.sampled_from(comps[c].inputs))
        if (c, inp) not in fed:
            fed.add((c, inp))
            flows.append((p, out, c, inp))
    system = System(tuple(comps), tuple(tree), tuple(flows))
    # A clash of flat names is refused (E114, tested on its own): draw names that do not.
    flat = [system.flat(i) for i in range(n)] + [_flat_system(tree, s) for s in range(1, len(tree))]
    assume(len(set(flat)) == len(flat))
    return system


def _flat_system(tree: tuple[tuple[str, int], ...] | list[tuple[str, int]], s: int) -> str:
    parts = []
    while s > 0:
        parts.append(tree[s][0])
        s = tree[s][1]
    return ".".join(reversed(parts))


def seconds(ms: int) -> str:
    return f"{ms / 1000:g}"


def fmu(name: str, inputs: tuple[str, ...], outputs: tuple[str, ...], step_ms: int) -> bytes:
    """An FMI 2.0 FMU holding only its model description."""
    causal = [(v, "input") for v in inputs] + [(v, "output") for v in outputs]
    variables = "".join(
        f"<ScalarVariable name={quoteattr(v)} valueReference=\"{i}\" causality=\"{c}\"><Real/>"
        "</ScalarVariable>"
        for i, (v, c) in enumerate(causal)
    )
    md = (
        f'<?xml version="1.0" encoding="UTF-8"?>\n<fmiModelDescription fmiVersion="2.0"'
        f' modelName={quoteattr(name)} guid="g"><CoSimulation modelIdentifier="m"/>'
        f'<DefaultExperiment stepSize="{seconds(step_ms)}"/>'
        f"<ModelVariables>{variables}</ModelVariables></fmiModelDescription>"
    )
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        zf.writestr("modelDescription.xml", md.encode())
    return buf.getvalue()


def osp(system: System) -> tuple[str, dict[str, bytes]]:
    """The ``OspSystemStructure.xml`` text, and the FMUs beside it by file name."""
    sims, fmus = [], {}
    for i, c in enumerate(system.comps):
        sims.append(
            f"<Simulator name={quoteattr(c.name)} source=\"f{i}.fmu\""
            f' stepSize="{seconds(c.step_ms)}"/>'
        )
        if c.fmu:
            fmus[f"f{i}.fmu"] = fmu(c.name, c.inputs, c.outputs, c.step_ms)
    conns = "".join(
        f"<VariableConnection><Variable simulator={quoteattr(system.comps[p].name)}"
        f" name={quoteattr(o)}/><Variable simulator={quoteattr(system.comps[c].name)}"
        f" name={quoteattr(k)}/></VariableConnection>"
        for p, o, c, k in system.flows
    )
    text = (
        '<?xml version="1.0" encoding="UTF-8"?>\n<OspSystemStructure'
        ' xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure">'
        f"<BaseStepSize>0.005</BaseStepSize><Simulators>{''.join(sims)}</Simulators>"
        f"<Connections>{conns}</Connections></OspSystemStructure>"
    )
    return text, fmus


def _chain(tree: tuple[tuple[str, int], ...], s: int) -> list[int]:
    """``s`` and its enclosing systems, innermost first, the root last."""
    out = [s]
    while s > 0:
        s = tree[s][1]
        out.append(s)
    return out


def _route(
    system: System, flow: tuple[int, str, int, str], k: int
) -> tuple[list[tuple[int, str]], list[tuple[int, str]]]:
    """The connections (system, XML attributes) that carry ``flow`` through the systems'
    own connectors (up from the producer's system, across, down to the consumer's), and
    those connectors (system, XML element)."""
    p, out, c, inp = flow
    tree = system.systems
    up, down = _chain(tree, system.comps[p].system), _chain(tree, system.comps[c].system)
    common = next(s for s in up if s in down)
    up, down = up[: up.index(common)], down[: down.index(common)]
    wires: list[tuple[int, str]] = []
    own: list[tuple[int, str]] = []
    # (element, connector) of the current source, seen from the system it sits in.
    src = (quoteattr(system.comps[p].name), quoteattr(out))
    for s in up:
        conn = quoteattr(f"o{k}")
        wires.append((s, f"startElement={src[0]} startConnector={src[1]} endConnector={conn}"))
        own.append((s, f'<ssd:Connector name={conn} kind="output"/>'))
        src = (quoteattr(tree[s][0]), conn)
    dst = (quoteattr(system.comps[c].name), quoteattr(inp))
    below: list[tuple[int, str]] = []
    for s in down:
        conn = quoteattr(f"i{k}")
        below.append((s, f"startConnector={conn} endElement={dst[0]} endConnector={dst[1]}"))
        own.append((s, f'<ssd:Connector name={conn} kind="input"/>'))
        dst = (quoteattr(tree[s][0]), conn)
    across = f"startElement={src[0]} startConnector={src[1]} endElement={dst[0]}"
    wires.append((common, f"{across} endConnector={dst[1]}"))
    return wires + below, own


def ssd(system: System) -> str:
    """The ``SystemStructure.ssd`` text: OSP step-size annotations, nested systems."""
    tree = system.systems
    connections: dict[int, list[str]] = {s: [] for s in range(len(tree))}
    connectors: dict[int, list[str]] = {s: [] for s in range(len(tree))}
    for k, flow in enumerate(system.flows):
        wires, own = _route(system, flow, k)
        for s, attrs in wires:
            connections[s].append(f"<ssd:Connection {attrs}/>")
        for s, element in own:
            connectors[s].append(element)
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n<ssd:SystemStructureDescription name="s"'
        ' version="1.0" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"'
        ' xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"'
        ' xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations">'
        f"{_system_xml(system, 0, connections, connectors)}"
        "<ssd:DefaultExperiment><ssd:Annotations><ssc:Annotation"
        ' type="com.opensimulationplatform"><osp:Algorithm><osp:FixedStepAlgorithm'
        ' baseStepSize="0.005"/></osp:Algorithm></ssc:Annotation></ssd:Annotations>'
        "</ssd:DefaultExperiment></ssd:SystemStructureDescription>"
    )


def _system_xml(
    system: System, s: int, connections: dict[int, list[str]], connectors: dict[int, list[str]]
) -> str:
    elements = [_component_xml(c) for c in system.comps if c.system == s]
    elements += [
        _system_xml(system, t, connections, connectors)
        for t in range(1, len(system.systems))
        if system.systems[t][1] == s
    ]
    own = f"<ssd:Connectors>{''.join(connectors[s])}</ssd:Connectors>" if connectors[s] else ""
    return (
        f"<ssd:System name={quoteattr(system.systems[s][0])}>{own}"
        f"<ssd:Elements>{''.join(elements)}</ssd:Elements>"
        f"<ssd:Connections>{''.join(connections[s])}</ssd:Connections></ssd:System>"
    )


def _component_xml(c: Comp) -> str:
    ports = "".join(
        f"<ssd:Connector name={quoteattr(p)} kind=\"{kind}\"><ssc:Real/></ssd:Connector>"
        for kind, names in (("input", c.inputs), ("output", c.outputs))
        for p in names
    )
    return (
        f"<ssd:Component name={quoteattr(c.name)} source=\"c.fmu\"><ssd:Connectors>{ports}"
        "</ssd:Connectors><ssd:Annotations><ssc:Annotation type=\"com.opensimulationplatform\">"
        f"<osp:StepSizeHint value=\"{seconds(c.step_ms)}\"/></ssc:Annotation></ssd:Annotations>"
        "</ssd:Component>"
    )
