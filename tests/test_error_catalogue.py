"""The error catalogue ``docs/errors.md`` is complete, and every code has a trigger.

Laws: (1) every ``"[EW]ddd"`` literal in ``src/sla_sea`` is registered in
``sla_sea.codes.CODES``, and every registered code is a heading of
``docs/errors.md`` with its kebab-case name; (2) for every code the code base
emits, one small input below produces exactly that code, and nothing else,
through the loader or the checker. Codes registered but emitted nowhere
(reserved) are documented as such and have no trigger.
"""

from __future__ import annotations

import re
from pathlib import Path as FsPath

import pytest

from sla_sea.analysis.checker import CheckOptions, check
from sla_sea.codes import CODES
from sla_sea.diagnostics import Diagnostic, LoadError
from sla_sea.loader import LoadLimits, load_sea_text, load_sla, load_sla_text

ROOT = FsPath(__file__).resolve().parents[1]
SRC = ROOT / "src/sla_sea"
DOC = ROOT / "docs/errors.md"
CODE_LITERAL = re.compile(r"[\"']([EWN][0-9]{3})[\"']")

_M = "sla: x\ntime_unit: ms\n"
_AB = _M + "models:\n  A: {period: 10, outputs: [t]}\n  B: {period: 10, inputs: [a]}\n"
_ABF = _AB + "dataflows: [A.t -> B.a]\n"
_ABC = (
    _M + "models:\n  A: {period: 10, outputs: [t]}\n  B: {period: 10, outputs: [t]}\n"
    "  C: {period: 10, inputs: [a, b]}\ndataflows: [A.t -> C.a, B.t -> C.b]\n"
)
_TWO_LPS = "sea: s\nprocessors: {lp1: [A], lp2: [B]}\n"

#: code -> (model text, mapping text or None, load limits); the model text
#: "<missing>" stands for a file that does not exist.
TRIGGERS: dict[str, tuple[str, str | None, LoadLimits]] = {
    "E100": ("<missing>", None, LoadLimits()),
    "E101": (_M + "models: {A: {period: 10}\n", None, LoadLimits()),
    "E102": (_M + "models: {A: {period: 10}}\nmodels: {B: {period: 10}}\n", None, LoadLimits()),
    "E103": (_M + "models: {A: {period: 10, perod: 5}}\n", None, LoadLimits()),
    "E104": (_M + "models: {A: {period: ten}}\n", None, LoadLimits()),
    "E105": (_M + "models: {A: {offset: 0}}\n", None, LoadLimits()),
    "E106": (_M + "models: {A: {period: 0}}\n", None, LoadLimits()),
    "E107": (_M + "models: {A: {period: 10}}\n", None, LoadLimits(max_bytes=20)),
    "E108": (_M + "models: {A: {period: 10}}\n", None, LoadLimits(max_nodes=5)),
    "E109": (_M + "models: {A: {period: 10}}\n", None, LoadLimits(max_depth=2)),
    "E110": (
        _M + "description: !!python/object/apply:os.system echo\nmodels: {A: {period: 10}}\n",
        None,
        LoadLimits(),
    ),
    "E111": ("", None, LoadLimits()),
    "E112": (_M + "models: {A: {period: 10}}\n---\nsla: y\n", None, LoadLimits()),
    "E113": (_M + "models: {'': {period: 10}}\n", None, LoadLimits()),
    "E114": (
        _ABF + "constraints:\n  - {name: c, latency: A -> B, max: 10}\n"
        "  - {name: c, latency: A -> B, max: 20}\n",
        None,
        LoadLimits(),
    ),
    "E115": ("sla: &r [*r]\ntime_unit: ms\nmodels: {A: {period: 10}}\n", None, LoadLimits()),
    "E201": (_AB + "dataflows: [A.t -> Z.a]\n", None, LoadLimits()),
    "E202": (_AB + "dataflows: [A.t -> B.z]\n", None, LoadLimits()),
    "E203": (_AB + "dataflows: [A.t B.a]\n", None, LoadLimits()),
    "E204": (
        _M + "models:\n  A: {period: 10, outputs: [t], inputs: [i]}\n"
        "  B: {period: 10, inputs: [a]}\ndataflows: [A.i -> B.a]\n",
        None,
        LoadLimits(),
    ),
    "E205": (_M + "models: {A: {period: 10, inputs: [a, a]}}\n", None, LoadLimits()),
    "E206": (
        _M + "models:\n  A: {period: 10, outputs: [t, u]}\n  B: {period: 10, inputs: [a]}\n"
        "dataflows: [A.t -> B.a, A.u -> B.a]\n",
        None,
        LoadLimits(),
    ),
    "E207": (_ABF + "constraints: [{name: c, latency: A -> , max: 10}]\n", None, LoadLimits()),
    "E208": (
        _M + "models:\n  A: {period: 10, outputs: [t, u]}\n  B: {period: 10, inputs: [a, b]}\n"
        "dataflows: [A.t -> B.a, A.u -> B.b]\n"
        "constraints: [{name: c, latency: A -> B, max: 10}]\n",
        None,
        LoadLimits(),
    ),
    "E209": (_ABF + "constraints: [{name: c, latency: B -> A, max: 10}]\n", None, LoadLimits()),
    "E210": (
        _ABF + "constraints: [{name: c, latency: A -> B, min: 10, max: 5}]\n",
        None,
        LoadLimits(),
    ),
    "E211": (
        _ABF + "constraints: [{name: c, coincidence: B, paths: [A -> B]}]\n",
        None,
        LoadLimits(),
    ),
    "E212": (_AB, "sea: s\nprocessors: {lp1: [A, B], lp2: [A]}\n", LoadLimits()),
    "E213": (_AB, "sea: s\nprocessors: {lp1: [A]}\n", LoadLimits()),
    "E214": (_AB, "sea: s\nprocessors: {lp1: {order: [A, B], timestep: 3}}\n", LoadLimits()),
    "E215": (_AB, "sea: s\nprocessors: {lp1: [A, B], lp2: []}\n", LoadLimits()),
    "E216": (
        _M + "models: {A: {period: 10, outputs: [t], initial: {t: abc}}}\n",
        None,
        LoadLimits(),
    ),
    "E217": (
        _ABF + "constraints: [{name: c, latency: A -> B, coincidence: B, max: 10}]\n",
        None,
        LoadLimits(),
    ),
    "E301": (_ABF + "constraints: [{name: c, latency: A -> B, max: 5}]\n", _TWO_LPS, LoadLimits()),
    "E302": (
        _ABF + "constraints: [{name: c, latency: A -> B, min: 5}]\n",
        "sea: s\nprocessors: {lp1: [A, B]}\n",
        LoadLimits(),
    ),
    "E303": (
        _ABC + "constraints: [{name: c, coincidence: C, paths: [A -> C, B -> C]}]\n",
        "sea: s\nprocessors: {lp1: [A, C], lp2: [B]}\n",
        LoadLimits(),
    ),
    "E304": (
        _M + "models:\n  A: {period: 7, outputs: [t]}\n  B: {period: 11, inputs: [a]}\n"
        "dataflows: [A.t -> B.a]\nconstraints: [{name: c, latency: A -> B, max: 50}]\n",
        _TWO_LPS,
        LoadLimits(),
    ),
    "W401": (
        _AB + "  C: {period: 10}\ndataflows: [A.t -> B.a]\n"
        "constraints: [{name: c, coincidence: B, from: C}]\n",
        "sea: s\nprocessors: {lp1: [A, B, C]}\n",
        LoadLimits(),
    ),
    "W407": (
        _M + "models: {A: {period: 10, inputs: [a]}}\n",
        "sea: s\nprocessors: {lp1: [A]}\n",
        LoadLimits(),
    ),
    "W408": (
        _M + "models:\n  A: {period: 10, outputs: [t, u]}\n  B: {period: 10, inputs: [a]}\n"
        "dataflows: [A.t -> B.a]\n",
        "sea: s\nprocessors: {lp1: [A, B]}\n",
        LoadLimits(),
    ),
}
_OSP = (
    '<?xml version="1.0"?>\n<OspSystemStructure'
    ' xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure">\n'
)
_SSD = (
    '<ssd:SystemStructureDescription name="s" version="1.0"'
    ' xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"'
    ' xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon">\n<ssd:System name="top">'
    "<ssd:Elements>\n"
    '<ssd:Component name="A" source="a.fmu"><ssd:Connectors>'
    '<ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector>'
    "</ssd:Connectors></ssd:Component>\n"
    '<ssd:Component name="B" source="b.fmu"><ssd:Connectors>'
    '<ssd:Connector name="u" kind="input"><ssc:{b_type}/></ssd:Connector>{extra}'
    "</ssd:Connectors></ssd:Component>\n</ssd:Elements>\n<ssd:Connections>\n"
    '<ssd:Connection startElement="A" startConnector="y" endElement="B" endConnector="u"/>\n'
    "</ssd:Connections></ssd:System>\n<ssd:DefaultExperiment><ssd:Annotations>"
    '<ssc:Annotation type="com.opensimulationplatform"><osp:Algorithm'
    ' xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations">'
    '<osp:FixedStepAlgorithm baseStepSize="0.01"/></osp:Algorithm></ssc:Annotation>'
    "</ssd:Annotations></ssd:DefaultExperiment>\n</ssd:SystemStructureDescription>\n"
)
#: `_SSD` without the OSP annotation: no master by default.
_SSD_PLAIN = _SSD.format(b_type="Real", extra="").split("<ssd:DefaultExperiment>")[0] + (
    "</ssd:SystemStructureDescription>\n"
)
_SSD_NO_MASTER = (
    '<ssd:SystemStructureDescription name="s" version="1.0"'
    ' xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"'
    ' xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"'
    ' xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations">\n'
    '<ssd:System name="top"><ssd:Elements>\n<ssd:Component name="A" source="a.fmu">'
    "{annotations}</ssd:Component>\n</ssd:Elements></ssd:System>\n"
    "</ssd:SystemStructureDescription>\n"
)
_HINT = (
    '<ssd:Annotations><ssc:Annotation type="com.opensimulationplatform">'
    '<osp:StepSizeHint value="{}"/></ssc:Annotation></ssd:Annotations>'
)
_BASE = "<BaseStepSize>0.01</BaseStepSize>\n"
_ONE_SIM = '<Simulators><Simulator name="A" source="a.fmu" stepSize="{step}"/></Simulators>\n'
_STRUCT = "sla: x\ntime_unit: ms\nstructure: {file}\n"
_AB_SEA = "sea: s\nprocessors: {lp1: [A], lp2: [B]}\n"

_A_SEA = "sea: s\nprocessors: {lp1: [A]}\n"

_TWO_SIMS = (
    '<Simulators><Simulator name="A" source="a.fmu"/><Simulator name="B" source="b.fmu"/>'
    "</Simulators>\n"
)
_SSD_HEAD = (
    '<ssd:SystemStructureDescription name="s" version="1.0"'
    ' xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"'
    ' xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon">\n'
)
#: Two tools' step sizes: libcosim's base step 10 ms, OMSimulator's master 5 ms.
_SSD_STEPS = (
    _SSD_HEAD + '<ssd:System name="top"><ssd:Elements><ssd:Component name="A" source="a.fmu"/>'
    '</ssd:Elements>\n<ssd:Annotations><ssc:Annotation type="org.openmodelica">'
    '<oms:SimulationInformation xmlns:oms="https://raw.githubusercontent.com/OpenModelica/'
    'OMSimulator/master/schema/oms.xsd">\n<oms:FixedStepMaster description="oms-ma"'
    ' stepSize="0.005"/></oms:SimulationInformation></ssc:Annotation></ssd:Annotations>'
    "</ssd:System>\n<ssd:DefaultExperiment><ssd:Annotations>"
    '<ssc:Annotation type="com.opensimulationplatform"><osp:Algorithm'
    ' xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations">'
    '<osp:FixedStepAlgorithm baseStepSize="0.01"/></osp:Algorithm></ssc:Annotation>'
    "</ssd:Annotations></ssd:DefaultExperiment>\n</ssd:SystemStructureDescription>\n"
)
#: `A.y` feeds the system's own output: the configuration's boundary, no dataflow.
_SSD_OUT = (
    _SSD_STEPS.replace(
        '<ssd:System name="top"><ssd:Elements><ssd:Component name="A" source="a.fmu"/>',
        '<ssd:System name="top"><ssd:Connectors><ssd:Connector name="out" kind="output"/>'
        '</ssd:Connectors><ssd:Elements><ssd:Component name="A" source="a.fmu"><ssd:Connectors>'
        '<ssd:Connector name="y" kind="output"/></ssd:Connectors></ssd:Component>',
    )
    .replace(
        "</ssd:Elements>\n<ssd:Annotations>",
        '</ssd:Elements>\n<ssd:Connections><ssd:Connection startElement="A" startConnector="y"'
        ' endConnector="out"/></ssd:Connections><ssd:Annotations>',
    )
    .replace(' stepSize="0.005"', ' stepSize="0.01"')
)

#: code -> files written beside `model.yaml` (the model is then loaded from disk).
FILES: dict[str, dict[str, str]] = {
    "E120": {"OspSystemStructure.xml": _OSP + "<BaseStepSize>0.01</BaseStepSize>\n"},
    "E121": {
        "OspSystemStructure.xml": '<?xml version="1.0"?>\n<!DOCTYPE x [<!ENTITY a "b">]>\n'
        "<OspSystemStructure/>\n"
    },
    "E122": {"system.ssp": "this is not a zip archive\n"},
    "E123": {"other.xml": "<Something/>\n"},
    "E124": {
        "OspSystemStructure.xml": _OSP + _ONE_SIM.format(step="-1") + "</OspSystemStructure>\n"
    },
    # An SSP without `osp:FixedStepAlgorithm` names no master: periods are the file's.
    "E125": {"SystemStructure.ssd": _SSD_NO_MASTER.format(annotations="")},
    "E126": {"SystemStructure.ssd": _SSD_NO_MASTER.format(annotations=_HINT.format("1e-10"))},
    "E127": {
        "OspSystemStructure.xml": _OSP
        + _BASE
        + _ONE_SIM.format(step="0.01")
        + "</OspSystemStructure>\n"
    },
    "E128": {
        "OspSystemStructure.xml": _OSP
        + _BASE
        + _ONE_SIM.format(step="0.01")
        + "</OspSystemStructure>\n"
    },
    "W402": {
        "OspSystemStructure.xml": _OSP
        + _BASE
        + _ONE_SIM.format(step="0.01")
        + '<Functions><LinearTransformation name="f" factor="2" offset="0"/></Functions>\n'
        + "</OspSystemStructure>\n"
    },
    "W406": {
        "OspSystemStructure.xml": _OSP
        + "<BaseStepSize>0.01</BaseStepSize>\n"
        + _ONE_SIM.format(step="0.025")
        + "</OspSystemStructure>\n"
    },
    "E218": {
        "OspSystemStructure.xml": _OSP
        + "<BaseStepSize>0.01</BaseStepSize>\n"
        + _ONE_SIM.format(step="0.01")
        + "</OspSystemStructure>\n"
    },
    "E219": {"SystemStructure.ssd": _SSD.format(b_type="Real", extra="")},
    "W404": {
        "SystemStructure.ssd": _SSD.format(
            b_type="Real", extra='<ssd:Connector name="v" kind="input"><ssc:Real/></ssd:Connector>'
        )
    },
    "W405": {"SystemStructure.ssd": _SSD.format(b_type="Integer", extra="")},
    "W409": {"SystemStructure.ssd": _SSD_PLAIN},
    "W410": {"SystemStructure.ssd": _SSD_PLAIN},
    "W411": {
        "SystemStructure.ssd": _SSD_NO_MASTER.format(
            annotations='<ssd:Connectors><ssd:Connector name="v" kind="input"/></ssd:Connectors>'
        )
    },
    "W420": {
        "OspSystemStructure.xml": _OSP
        + _BASE
        + "<Algorithm>ecco</Algorithm>\n"
        + '<Simulators><Simulator name="A" source="a.fmu"/></Simulators>\n'
        + "</OspSystemStructure>\n"
    },
    "W421": {
        "OspSystemStructure.xml": _OSP
        + _BASE
        + _TWO_SIMS
        + '<Connections><VariableConnection><Variable simulator="A" name="y" causality="input"/>'
        + '<Variable simulator="B" name="u"/></VariableConnection></Connections>\n'
        + "</OspSystemStructure>\n"
    },
    "W422": {"SystemStructure.ssd": _SSD_STEPS},
    "N501": {
        "OspSystemStructure.xml": _OSP
        + _BASE
        + _ONE_SIM.format(step="0.0")
        + "</OspSystemStructure>\n"
    },
    "N502": {"SystemStructure.ssd": _SSD_OUT},
    "N503": {
        "OspSystemStructure.xml": _OSP
        + _BASE
        + _TWO_SIMS
        + '<Connections><VariableConnection><Variable simulator="A" name="y"/>'
        + '<Variable simulator="B" name="u"/></VariableConnection></Connections>\n'
        + "</OspSystemStructure>\n"
    },
}
TRIGGERS.update(
    {
        "E120": (_STRUCT.format(file="OspSystemStructure.xml"), None, LoadLimits()),
        "E121": (_STRUCT.format(file="OspSystemStructure.xml"), None, LoadLimits()),
        "E122": (_STRUCT.format(file="system.ssp"), None, LoadLimits()),
        "E123": (_STRUCT.format(file="other.xml"), None, LoadLimits()),
        "E124": (_STRUCT.format(file="OspSystemStructure.xml"), None, LoadLimits()),
        "E125": (_STRUCT.format(file="SystemStructure.ssd"), None, LoadLimits()),
        "E126": ("sla: x\nstructure: SystemStructure.ssd\n", None, LoadLimits()),
        "E128": (
            _STRUCT.format(file="OspSystemStructure.xml") + "master: ecos\nbase_step: 0.01\n",
            None,
            LoadLimits(),
        ),
        "E127": (
            _STRUCT.format(file="OspSystemStructure.xml") + "models: {A: {period: 20}}\n",
            None,
            LoadLimits(),
        ),
        "E218": (
            _STRUCT.format(file="OspSystemStructure.xml") + "tune: {A: {min: 25, max: 29}}\n",
            None,
            LoadLimits(),
        ),
        "E219": (
            _STRUCT.format(file="SystemStructure.ssd") + "tune: {A: {min: 10, max: 20}}\n",
            None,
            LoadLimits(),
        ),
        "W402": (
            _STRUCT.format(file="OspSystemStructure.xml"),
            "sea: s\nprocessors: {lp1: [A]}\n",
            LoadLimits(),
        ),
        "W403": (
            _M + "models:\n  A: {period: 20, outputs: [t]}\n  B: {period: 50, inputs: [a]}\n"
            "dataflows: [A.t -> B.a]\n",
            "sea: s\nexchange: common-steps\nprocessors: {lp1: [A], lp2: [B]}\n",
            LoadLimits(),
        ),
        # The loader's (and `sla import`'s): a report says W407 for the same input.
        "W404": (_STRUCT.format(file="SystemStructure.ssd"), None, LoadLimits()),
        "W406": (
            _STRUCT.format(file="OspSystemStructure.xml"),
            "sea: s\nprocessors: {lp1: [A]}\n",
            LoadLimits(),
        ),
        "W405": (_STRUCT.format(file="SystemStructure.ssd"), _AB_SEA, LoadLimits()),
        "W409": (
            _STRUCT.format(file="SystemStructure.ssd") + "master: fmpy\nbase_step: 0.01\n",
            _AB_SEA,
            LoadLimits(),
        ),
        "W410": (
            _STRUCT.format(file="SystemStructure.ssd") + "periods: {A: 50, B: 20}\n",
            "sea: s\nprocessors: {lp1: {order: [A], timestep: 10},"
            " lp2: {order: [B], timestep: 10}}\n",
            LoadLimits(),
        ),
        # The loader's, like W404: a report also says W407 for the input.
        "W411": (
            _STRUCT.format(file="SystemStructure.ssd") + "master: fmpy\nbase_step: 0.01\n",
            None,
            LoadLimits(),
        ),
        "W420": (_STRUCT.format(file="OspSystemStructure.xml"), _A_SEA, LoadLimits()),
        "W421": (_STRUCT.format(file="OspSystemStructure.xml"), _AB_SEA, LoadLimits()),
        "W422": (_STRUCT.format(file="SystemStructure.ssd"), _A_SEA, LoadLimits()),
        "N501": (_STRUCT.format(file="OspSystemStructure.xml"), _A_SEA, LoadLimits()),
        "N502": (_STRUCT.format(file="SystemStructure.ssd"), _A_SEA, LoadLimits()),
        "N503": (_STRUCT.format(file="OspSystemStructure.xml"), _AB_SEA, LoadLimits()),
    }
)

#: The checker's instance bound for the triggers: E304's pair needs 7 instances.
OPTIONS = CheckOptions(max_instances=5)


def emitted_codes() -> set[str]:
    """Code literals in the sources, except the registry itself."""
    found: set[str] = set()
    for path in SRC.rglob("*.py"):
        if path.name != "codes.py":
            found.update(CODE_LITERAL.findall(path.read_text(encoding="utf-8")))
    return found


def documented() -> dict[str, str]:
    """``## E101 `yaml-syntax` `` headings of docs/errors.md -> the name they give."""
    heads = re.findall(r"^## ([EWN][0-9]{3}) `([a-z0-9-]+)`", DOC.read_text(encoding="utf-8"), re.M)
    return dict(heads)


def diagnostics_for(code: str, tmp_path: FsPath) -> tuple[Diagnostic, ...]:
    model, mapping, limits = TRIGGERS[code]
    try:
        if model == "<missing>":
            load_sla(tmp_path / "missing.yaml", limits=limits)
        if code in FILES:
            for name, text in {**FILES[code], "model.yaml": model}.items():
                (tmp_path / name).write_text(text, encoding="utf-8")
            sla = load_sla(tmp_path / "model.yaml", limits=limits)
        else:
            sla = load_sla_text(model, "model.yaml", limits=limits)
        if mapping is None:
            return sla.warnings
        sea = load_sea_text(mapping, sla, "mapping.yaml", limits=limits)
    except LoadError as exc:
        return exc.diagnostics
    return check(sla, sea, options=OPTIONS).diagnostics


class TestCatalogue:
    def test_every_emitted_code_is_registered(self) -> None:
        """No source file uses a code that ``CODES`` does not list."""
        assert emitted_codes() - set(CODES) == set()

    def test_every_registered_code_is_documented_with_its_name(self) -> None:
        """docs/errors.md has one ``## CODE `name` `` heading per code of ``CODES``, same name."""
        assert documented() == CODES

    def test_headings_are_in_code_order(self) -> None:
        """The catalogue lists codes in ascending order of their numbers (E1xx-E3xx, W4xx,
        N5xx), so a reader can scan it."""
        heads = list(documented())
        assert heads == sorted(heads, key=lambda code: code[1:])

    def test_every_emitted_code_has_a_trigger(self) -> None:
        """Each code the code base can emit has an input below; reserved codes have none."""
        assert set(TRIGGERS) == emitted_codes()

    def test_reserved_codes_are_marked_reserved(self) -> None:
        """Exactly the registered codes that nothing emits say "Reserved" in their section."""
        text = DOC.read_text(encoding="utf-8")
        sections = {s[:4]: s for s in text.split("\n## ")[1:]}
        reserved = {code for code, body in sections.items() if "Reserved" in body}
        assert reserved == set(CODES) - emitted_codes()


class TestTriggers:
    @pytest.mark.parametrize("code", sorted(TRIGGERS))
    def test_input_produces_exactly_that_code(self, code: str, tmp_path: FsPath) -> None:
        """The trigger's diagnostics are all of that code, each located and worded."""
        diags = diagnostics_for(code, tmp_path)
        assert [d.code for d in diags] == [code]
        (d,) = diags
        assert d.message
        assert d.span is not None
        assert d.span.line >= 1
        assert not d.message.endswith(".")
