"""FMU model descriptions (FMI 2.0 and 3.0; 1.0 read like 2.0): ports and periods.

``modelDescription.xml`` is read from the ``.fmu`` zip in memory. What the SLA
needs from it: the variables of causality ``input`` and ``output`` with their
types, and a period: an FMI 3 periodic clock (``intervalVariability="constant"``
with ``intervalDecimal``, its ``shiftDecimal`` as the offset) or else the
``DefaultExperiment`` ``stepSize``. Everything else (parameters, locals,
units, model structure) is irrelevant to timing and ignored.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from sla_sea.diagnostics import Diagnostic, Label, LoadError, Severity
from sla_sea.importers.archive import open_archive
from sla_sea.importers.checks import time_value
from sla_sea.importers.structure import Connector, Timing
from sla_sea.importers.xmlsafe import Element, parse_xml
from sla_sea.loading.files import LoadLimits
from sla_sea.loading.reporter import Reporter

_FMI3_TYPES = frozenset(
    {
        "Float32",
        "Float64",
        "Int8",
        "UInt8",
        "Int16",
        "UInt16",
        "Int32",
        "UInt32",
        "Int64",
        "UInt64",
        "Boolean",
        "String",
        "Binary",
        "Enumeration",
    }
)
_FMI2_TYPES = frozenset({"Real", "Integer", "Boolean", "String", "Enumeration"})
_PARAMETERS = ("parameter", "calculatedParameter", "structuralParameter")


@dataclass(frozen=True, slots=True)
class FmuInfo:
    """What an FMU's model description says about timing and ports."""

    label: str
    fmi_version: str
    connectors: tuple[Connector, ...]
    period: Timing | None
    offset: Timing | None
    warnings: tuple[Diagnostic, ...] = ()
    #: The FMU's `modelName` (libcosim finds `<modelName>_OspModelDescription.xml` by it).
    model_name: str = ""
    #: Parameters by causality (`parameter`, `calculatedParameter`, `structuralParameter`):
    #: what an SSP connection to one of them carries (initialisation values).
    others: Mapping[str, str] = field(default_factory=dict)
    #: What the SLA does not use, for `sla import --verbose` ("3 parameters", "units").
    ignored: tuple[str, ...] = ()


def read_fmu(source: str | bytes, label: str, limits: LoadLimits = LoadLimits()) -> FmuInfo:
    """Read ``modelDescription.xml`` from the FMU at ``source`` (a path, or the zip's bytes).

    Raises:
        LoadError: the archive or its model description is unreadable or invalid.
    """
    archive = open_archive(source, label, limits)
    try:
        data = archive.read("modelDescription.xml")
    finally:
        archive.zip.close()
    return describe(parse_xml(data, f"{label}!modelDescription.xml", limits), label)


def describe(root: Element, label: str) -> FmuInfo:
    """The :class:`FmuInfo` of a parsed ``modelDescription.xml``."""
    report = Reporter()
    warnings: list[Diagnostic] = list(root.notes)
    if root.tag != "fmiModelDescription":
        report.error(
            "E123",
            f"`{label}` holds no FMI model description (root element `{root.tag}`)",
            root.span,
            "expected `fmiModelDescription`",
            help="an FMU's modelDescription.xml starts with `<fmiModelDescription ...>`",
        )
        raise LoadError(report.diagnostics)
    version = root.get("fmiVersion", "") or ""
    fmi3 = version.startswith("3")
    connectors: list[Connector] = []
    others: dict[str, str] = {}
    clocks: list[tuple[Timing, Timing | None]] = []
    unused: dict[str, int] = {}
    variables = root.find("ModelVariables")
    for var in variables.children if variables is not None else ():
        if fmi3:
            if var.tag == "Clock":
                clock = _clock(var, report)
                if clock is not None:
                    clocks.append(clock)
                continue
            vtype: str | None = var.tag if var.tag in _FMI3_TYPES else None
        else:
            if var.tag != "ScalarVariable":
                continue
            vtype = next((c.tag for c in var.children if c.tag in _FMI2_TYPES), None)
        causality = var.get("causality")
        name = var.get("name")
        if causality in ("input", "output") and name:
            connectors.append(Connector(name, causality, vtype, var.span))  # type: ignore[arg-type]
        else:
            if causality in _PARAMETERS and name:
                others[name] = causality
            unused[causality or "local"] = unused.get(causality or "local", 0) + 1
    period: Timing | None = None
    offset: Timing | None = None
    if clocks:
        period, offset = clocks[0]
        if len({c[0].seconds for c in clocks}) > 1:
            warnings.append(
                Diagnostic(
                    "W402",
                    f"`{label}` has periodic clocks of different intervals; the first,"
                    f" {period.seconds} s, is its period",
                    Severity.WARNING,
                    Label(clocks[1][0].span, "another interval"),
                    help="give the model's period in the YAML if another clock drives it",
                )
            )
    else:
        experiment = root.find("DefaultExperiment")
        if experiment is not None and experiment.get("stepSize") is not None:
            period = _suggested_step(experiment, label, warnings)
    if report.diagnostics:
        raise LoadError(report.diagnostics)
    ignored = [f"{n} {kind} variable{'s' * (n != 1)} of `{label}`" for kind, n in unused.items()]
    ignored += [
        f"`{child.tag}` of `{label}`"
        for child in root.children
        if child.tag not in ("ModelVariables", "DefaultExperiment", "CoSimulation")
    ]
    return FmuInfo(
        label,
        version,
        tuple(connectors),
        period,
        offset,
        tuple(warnings),
        root.get("modelName") or "",
        others=others,
        ignored=tuple(ignored),
    )


def _clock(var: Element, report: Reporter) -> tuple[Timing, Timing | None] | None:
    if var.get("intervalVariability") != "constant" or var.get("intervalDecimal") is None:
        return None
    period = _seconds(var, "intervalDecimal", "FMI 3 clock `intervalDecimal`", report)
    if period is None:
        return None
    offset = None
    if var.get("shiftDecimal") is not None:
        offset = _seconds(var, "shiftDecimal", "FMI 3 clock `shiftDecimal`", report, zero=True)
    return period, offset


def _suggested_step(experiment: Element, label: str, warnings: list[Diagnostic]) -> Timing | None:
    """The `DefaultExperiment stepSize`: a suggestion that masters of configurations do not
    read, so a bad one is a warning (the period may well come from elsewhere)."""
    scratch = Reporter()
    step = _seconds(experiment, "stepSize", "FMU `DefaultExperiment stepSize`", scratch)
    for problem in scratch.diagnostics:
        warnings.append(
            Diagnostic(
                "W402",
                f"`{label}`: {problem.message}; it is ignored",
                Severity.WARNING,
                problem.primary,
                help="a period from the configuration or the model file does not need it",
            )
        )
    return step


def _seconds(
    element: Element, attr: str, origin: str, report: Reporter, *, zero: bool = False
) -> Timing | None:
    """A positive (or, with ``zero``, non-negative) time attribute, or an E124 error."""
    return time_value(element.get(attr) or "", element.span, f"`{attr}`", origin, report, zero=zero)
