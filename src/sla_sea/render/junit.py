"""JUnit XML: one ``testsuite`` per mapping, one ``testcase`` per constraint.

The layout is the one CI servers read (Jenkins, GitLab ``artifacts:reports:junit``,
GitHub test-report actions): ``testsuites > testsuite > testcase`` with a
``failure`` element for a violated constraint and an ``error`` element for
input errors and analyses that could not run. The failure text is the same
rustc-style explanation as the text report, without colours.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence

from sla_sea.analysis.report import Report
from sla_sea.analysis.verdicts import ConstraintResult
from sla_sea.codes import CODES
from sla_sea.diagnostics import Diagnostic, Severity
from sla_sea.outcome import Outcome
from sla_sea.render.protocol import DEFAULT, RenderOptions
from sla_sea.render.text import render_diagnostic, render_diagnostics


def constraint_diagnostics(report: Report, result: ConstraintResult) -> list[Diagnostic]:
    """The diagnostics that explain ``result`` (they point at its declaration)."""
    span = result.constraint.span
    return [d for d in report.diagnostics if span is not None and d.span == span]


def _unattached(report: Report) -> list[Diagnostic]:
    spans = {r.constraint.span for r in report.constraints if r.constraint.span is not None}
    return [d for d in report.diagnostics if d.span is None or d.span not in spans]


def _case(
    suite: ET.Element, classname: str, name: str, file: str | None, line: int | None
) -> ET.Element:
    case = ET.SubElement(suite, "testcase", classname=classname, name=name, time="0")
    if file is not None:
        case.set("file", file)
    if line is not None:
        case.set("line", str(line))
    return case


def _suite(root: ET.Element, outcome: Outcome, sources: Mapping[str, str]) -> None:
    suite = ET.SubElement(root, "testsuite", name=outcome.mapping_file, time="0")
    classname = outcome.mapping_file
    tests = failures = errors = 0
    report = outcome.report
    if report is None:
        tests, errors = 1, 1
        case = _case(suite, classname, "load inputs", outcome.model_file, None)
        first = outcome.errors[0] if outcome.errors else None
        n = len(outcome.errors)
        err = ET.SubElement(
            case,
            "error",
            message=f"{n} input error{'s' * (n != 1)}" + (f": {first.message}" if first else ""),
            type=first.code if first else "input",
        )
        err.text = render_diagnostics(outcome.errors, sources)
    else:
        for r in report.constraints:
            c = r.constraint
            tests += 1
            file, line = (c.span.file, c.span.line) if c.span else (None, None)
            case = _case(suite, classname, c.name, file, line)
            diags = constraint_diagnostics(report, r)
            if r.ok:
                if diags:
                    out = ET.SubElement(case, "system-out")
                    out.text = render_diagnostics(diags, sources)
                continue
            failures += 1
            head = diags[0] if diags else None
            fail = ET.SubElement(
                case,
                "failure",
                message=head.message if head else f"constraint `{c.name}` is violated",
                type=head.code if head else c.kind,
            )
            fail.text = render_diagnostics(diags, sources) if diags else fail.get("message")
        for d in _unattached(report):
            tests += 1
            span = d.span
            case = _case(
                suite,
                classname,
                f"{d.code} {CODES.get(d.code, '')}".strip(),
                span.file if span else None,
                span.line if span else None,
            )
            if d.severity is Severity.ERROR:
                errors += 1
                el = ET.SubElement(case, "error", message=d.message, type=d.code)
                el.text = render_diagnostic(d, sources)
            else:
                # JUnit has no warnings: keep the test green and the text visible.
                out = ET.SubElement(case, "system-out")
                out.text = render_diagnostic(d, sources)
    suite.set("tests", str(tests))
    suite.set("failures", str(failures))
    suite.set("errors", str(errors))
    suite.set("skipped", "0")


def render(
    outcomes: Sequence[Outcome], sources: Mapping[str, str], options: RenderOptions = DEFAULT
) -> str:
    """The JUnit XML document for every (model, mapping) outcome."""
    del options  # nothing to choose in this format
    root = ET.Element("testsuites", name="sla-check")
    for o in outcomes:
        _suite(root, o, sources)
    for key in ("tests", "failures", "errors"):
        root.set(key, str(sum(int(s.get(key, "0")) for s in root)))
    root.set("time", "0")
    ET.indent(root)
    body = ET.tostring(root, encoding="unicode")
    return f'<?xml version="1.0" encoding="UTF-8"?>\n{body}\n'
