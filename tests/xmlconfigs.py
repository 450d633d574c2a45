"""Builders of small SSP, OSP-IS and FMU files of our own, for the reader tests.

Each builder writes one construct the way the public files write it (the FMI
page lists the files studied); none of those files is copied here.
"""

from __future__ import annotations

import io
import zipfile
from pathlib import Path as FsPath

from sla_sea.importers import Structure, read_structure

SSD_NS = (
    'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"'
    ' xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"'
    ' xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations"'
    ' xmlns:oms="https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"'
)
OSP_NS = 'xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure"'
#: libcosim's base step annotation (10 ms), so that only the construct under test matters.
OSP_BASE = (
    '<ssd:DefaultExperiment><ssd:Annotations><ssc:Annotation type="com.opensimulationplatform">'
    '<osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{base}"/></osp:Algorithm>'
    "</ssc:Annotation></ssd:Annotations></ssd:DefaultExperiment>"
)


def connector(name: str, kind: str, vtype: str = "Real") -> str:
    return f'<ssd:Connector name="{name}" kind="{kind}"><ssc:{vtype}/></ssd:Connector>'


def component(name: str, *connectors: str, extra: str = "") -> str:
    """``<ssd:Component>`` with these connectors (``connector(...)`` texts)."""
    held = f"<ssd:Connectors>{''.join(connectors)}</ssd:Connectors>" if connectors else ""
    return f'<ssd:Component name="{name}" source="{name}.fmu">{held}{extra}</ssd:Component>\n'


def connection(start: str | None, sc: str, end: str | None, ec: str) -> str:
    """``start``/``end`` None: the attribute left out; "": written empty (OMSimulator)."""
    s = f' startElement="{start}"' if start is not None else ""
    e = f' endElement="{end}"' if end is not None else ""
    return f'<ssd:Connection{s} startConnector="{sc}"{e} endConnector="{ec}"/>\n'


def system(
    name: str, elements: str, connections: str = "", connectors: str = "", annotation: str = ""
) -> str:
    held = f"<ssd:Connectors>{connectors}</ssd:Connectors>" if connectors else ""
    conns = f"<ssd:Connections>\n{connections}</ssd:Connections>" if connections else ""
    return (
        f'<ssd:System name="{name}">{held}<ssd:Elements>\n{elements}</ssd:Elements>\n'
        f"{conns}{annotation}</ssd:System>\n"
    )


def ssd(root_system: str, *, base: str | None = "0.01", version: str = "1.0") -> str:
    experiment = OSP_BASE.format(base=base) if base is not None else ""
    return (
        f'<?xml version="1.0" encoding="UTF-8"?>\n<ssd:SystemStructureDescription {SSD_NS}'
        f' name="t" version="{version}">\n{root_system}{experiment}\n'
        "</ssd:SystemStructureDescription>\n"
    )


def oms_annotation(inner: str, *, wrapper: bool = True) -> str:
    """OMSimulator 2.x's system annotation, with or without the `oms:Annotations` wrapper."""
    body = f"<oms:SimulationInformation>{inner}</oms:SimulationInformation>"
    if wrapper:
        body = f"<oms:Annotations>{body}</oms:Annotations>"
    return (
        '<ssd:Annotations><ssc:Annotation type="org.openmodelica">'
        f"{body}</ssc:Annotation></ssd:Annotations>"
    )


def osp(
    simulators: str, connections: str = "", *, base: str | None = "0.01", extra: str = ""
) -> str:
    held = f"<BaseStepSize>{base}</BaseStepSize>\n" if base is not None else ""
    conns = f"<Connections>\n{connections}</Connections>\n" if connections else ""
    return (
        f'<?xml version="1.0"?>\n<OspSystemStructure {OSP_NS}>\n{held}{extra}'
        f"<Simulators>\n{simulators}</Simulators>\n{conns}</OspSystemStructure>\n"
    )


def simulator(name: str, step: str | None = None) -> str:
    step_attr = f' stepSize="{step}"' if step is not None else ""
    return f'<Simulator name="{name}" source="{name}.fmu"{step_attr}/>\n'


def variable_connection(a: tuple[str, str], b: tuple[str, str], attrs: str = "") -> str:
    return (
        f'<VariableConnection{attrs}><Variable simulator="{a[0]}" name="{a[1]}"/>'
        f'<Variable simulator="{b[0]}" name="{b[1]}"/></VariableConnection>\n'
    )


def fmu(
    variables: dict[str, str], *, step: str | None = None, name: str = "m", version: str = "2.0"
) -> bytes:
    """An FMU holding only ``modelDescription.xml``: variables by name -> causality."""
    rows = "".join(
        f'<ScalarVariable name="{v}" valueReference="{i}" causality="{c}"><Real/></ScalarVariable>'
        for i, (v, c) in enumerate(variables.items())
    )
    experiment = f'<DefaultExperiment startTime="0" stepSize="{step}"/>' if step else ""
    text = (
        f'<fmiModelDescription fmiVersion="{version}" modelName="{name}" guid="g">{experiment}'
        f"<ModelVariables>{rows}</ModelVariables></fmiModelDescription>"
    )
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        zf.writestr("modelDescription.xml", text)
    return buf.getvalue()


def read(tmp_path: FsPath, text: str, name: str = "SystemStructure.ssd", **kw: object) -> Structure:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return read_structure(path, **kw)  # type: ignore[arg-type]


def flows(structure: Structure) -> list[str]:
    return [c.label for c in structure.connections]


def codes(structure: Structure) -> list[str]:
    return [d.code for d in structure.warnings]
