"""Step sizes in an SSD: SSP itself has none, so every one is a tool's annotation.

SSP 1.0 and 2.0 give no step size (``DefaultExperiment`` holds only start and
stop times: the step "depends on the master algorithm"). What the tools write,
and how each is read here:

- libcosim (``type="com.opensimulationplatform"``): ``osp:FixedStepAlgorithm
  baseStepSize`` under ``DefaultExperiment``, the base step of every component;
  ``osp:StepSizeHint value`` on a component, as written (libcosim's profile,
  ``sla_sea.masters.libcosim``, rounds it down onto the base step; Ecos's up).
- OMSimulator 2.x (``type="org.openmodelica"``, with or without the
  ``oms:Annotations`` wrapper): ``oms:SimulationInformation`` on a system, holding
  ``oms:FixedStepMaster stepSize`` (a co-simulation master: its step is the
  communication period of every component below it, nested systems included),
  ``oms:VariableStepMaster`` (an adaptive communication step: read as its
  ``maximumStepSize``, W420) or ``oms:VariableStepSolver`` (a system of
  model-exchange FMUs integrated by one solver: they exchange with the rest at the
  enclosing master's step, W420; a root solver's ``maximumStepSize`` is the step,
  exact for ``euler``).
- OMSimulator 3.x: named solvers, ``oms:SimulationInformation name= method=
  fixedStepSize=`` in the root's annotation, referred to by ``name`` from a
  component's own annotation.
- The 2018 drafts: ``ssd:SimulationInformation`` as a child of the system, or
  ``osp:SimulationInformation`` in a ``type="org.open-simulation-platform"``
  annotation, holding ``FixedStepMaster stepSize`` like OMSimulator's.
"""

from __future__ import annotations

from dataclasses import dataclass

from sla_sea.diagnostics import Diagnostic
from sla_sea.importers.checks import time_value, warning
from sla_sea.importers.structure import Timing
from sla_sea.importers.units import show
from sla_sea.importers.xmlsafe import Element
from sla_sea.loading.reporter import Reporter

OSP = "com.opensimulationplatform"
#: Annotation types whose `SimulationInformation` gives a system's step.
_STEP_TYPES = ("org.openmodelica", "org.open-simulation-platform")
_MASTERS = ("FixedStepMaster", "VariableStepMaster")
_SOLVERS = ("VariableStepSolver", "FixedStepSolver")
#: OMSimulator 3.x methods: a fixed step (`fixedStepSize`) or an adaptive one.
_FIXED_METHODS = ("oms_ma", "euler")


@dataclass(frozen=True, slots=True)
class Step:
    """What one annotation says: the step the SLA uses, and whether a master sets it."""

    timing: Timing
    #: A co-simulation master (its step is the exchange period below it), not a solver.
    master: bool
    #: False when the tool adapts the step: the SLA then assumes `timing` (W420).
    exact: bool
    #: The tool's name for it, for messages: "OMSimulator `VariableStepSolver` (cvode)".
    what: str
    element: Element


def typed_annotations(element: Element | None, types: tuple[str, ...]) -> list[Element]:
    """The ``Annotation`` elements of these types under ``element``'s ``Annotations``."""
    if element is None:
        return []
    holder = element.find("Annotations")
    return [
        a
        for a in (holder.children if holder is not None else ())
        if a.tag == "Annotation" and a.get("type") in types
    ]


def osp_annotations(element: Element | None, tag: str) -> list[Element]:
    """The children called ``tag`` of ``element``'s OSP annotations."""
    return [e for a in typed_annotations(element, (OSP,)) for e in a.findall(tag)]


def osp_base(root: Element, report: Reporter, warnings: list[Diagnostic]) -> Timing | None:
    """libcosim's base step: ``osp:FixedStepAlgorithm baseStepSize`` of the default experiment."""
    for algo in osp_annotations(root.find("DefaultExperiment"), "Algorithm"):
        fixed = algo.find("FixedStepAlgorithm")
        if fixed is None:
            continue
        text = fixed.get("baseStepSize")
        if text is None and fixed.get("stepSize") is not None:
            text = fixed.get("stepSize") or ""
            warnings.append(
                warning(
                    "W402",
                    "`FixedStepAlgorithm` has `stepSize` but no `baseStepSize`: libcosim reads"
                    " only `baseStepSize` (and refuses the file); `stepSize` is read as the"
                    " base step",
                    fixed.span,
                    "not read by libcosim",
                    'write `baseStepSize="..."`',
                )
            )
        return time_value(
            text or "",
            fixed.span,
            "`FixedStepAlgorithm` `baseStepSize`",
            "OSP `FixedStepAlgorithm baseStepSize`",
            report,
        )
    return None


#: Who wrote a `SimulationInformation`, by the annotation type that holds it.
_TOOLS = {"org.openmodelica": "OMSimulator", "org.open-simulation-platform": "OSP draft"}


def _information(element: Element) -> list[tuple[str, Element]]:
    """``SimulationInformation`` elements and their tool: the draft's child, or annotated."""
    found = [("SSP draft", e) for e in element.findall("SimulationInformation")]
    for ann in typed_annotations(element, _STEP_TYPES):
        tool = _TOOLS[ann.get("type") or ""]
        wrapper = ann.find("Annotations")
        for holder in (ann, wrapper) if wrapper is not None else (ann,):
            found.extend((tool, e) for e in holder.findall("SimulationInformation"))
    return found


def system_step(system: Element, report: Reporter) -> Step | None:
    """The step a system's own annotations give (2.x masters and solvers, the drafts)."""
    for tool, info in _information(system):
        for child in info.children:
            if child.tag in _MASTERS or child.tag in _SOLVERS:
                return _step(child, tool, report)
    return None


def _step(element: Element, tool: str, report: Reporter) -> Step | None:
    tag = element.tag
    description = element.get("description") or ""
    what = f"`{tag}`" + (f" ({description})" if description else "")
    fixed = tag == "FixedStepMaster" or (tag == "FixedStepSolver" and element.get("stepSize"))
    attr = "stepSize" if fixed else "maximumStepSize"
    exact = bool(fixed) or description == "euler"
    if element.get(attr) is None:
        report.error(
            "E124",
            f"{what} has no `{attr}`",
            element.span,
            "no step size",
            help=f'write `{attr}="0.001"`',
        )
        return None
    timing = time_value(element.get(attr) or "", element.span, f"{what} `{attr}`", "", report)
    if timing is None:
        return None
    return Step(
        Timing(timing.seconds, element.span, f"{tool} {what} `{attr}`"),
        tag in _MASTERS,
        exact,
        f"{tool} {what}",
        element,
    )


def named_solvers(system: Element, report: Reporter) -> dict[str, Step]:
    """OMSimulator 3.x: the root's named solvers, ``SimulationInformation name= method=``."""
    solvers: dict[str, Step] = {}
    for _tool, info in _information(system):
        name, method = info.get("name"), info.get("method")
        if not name or not method:
            continue
        fixed = method in _FIXED_METHODS
        attr = "fixedStepSize" if fixed else "maximumStepSize"
        if info.get(attr) is None:
            continue  # OMSimulator's own default then: not in the file
        what = f"`{attr}`"
        timing = time_value(info.get(attr) or "", info.span, what, "", report)
        if timing is not None:
            label = f"OMSimulator solver `{name}` ({method})"
            solvers[name] = Step(
                Timing(timing.seconds, info.span, f"{label} {what}"), True, fixed, label, info
            )
    return solvers


def solver_reference(component: Element) -> str | None:
    """The named solver a component (or nested system) refers to (OMSimulator 3.x)."""
    for _tool, info in _information(component):
        if info.get("name") and not info.get("method"):
            return info.get("name")
    return None


def variable_step_warning(step: Step, where: str, period: Timing) -> Diagnostic:
    """W420: the tool adapts the step; say what the SLA assumes instead."""
    if step.master:
        text = (
            f"{step.what} adapts the communication step of {where} as the simulation runs:"
            f" the SLA assumes its components step every {show(period.seconds)}"
            " (its `maximumStepSize`, the largest step it takes)"
        )
    elif step.timing.seconds == period.seconds:
        text = (
            f"{where} is integrated by a variable-step solver, {step.what}: the SLA assumes"
            f" its components step every {show(period.seconds)} (its `maximumStepSize`)"
        )
    else:
        text = (
            f"{where} is integrated by a variable-step solver, {step.what}: its components"
            " exchange values with the rest of the system at the enclosing master's step,"
            f" {show(period.seconds)}, which is their period in the SLA; among themselves"
            " the solver couples them continuously, which the SLA does not model"
        )
    return warning(
        "W420",
        text,
        step.element.span,
        "variable step",
        "the verdicts hold for that step only; for the connections inside, put the"
        " components on one processor in that order",
    )
