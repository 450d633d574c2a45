"""What ``sla simulate`` prints of a scenario: P1 to P4 against the requirements.

A figure whose window the run does not cover is "not measured", with the window
it needs (see :mod:`sla_sea.engines.metrics`); the verdict is that of the
requirements measured.
"""

from __future__ import annotations

from collections.abc import Mapping

from sla_sea.engines.inprocess import Run
from sla_sea.engines.metrics import Scenario, Verdict, evaluate
from sla_sea.render.text import Style


def format_metrics(
    scenario: Scenario, run: Run, until: float, style: Style
) -> tuple[str, bool]:
    """The figures against the requirements (the run ends at ``until`` seconds);
    ``ok``: no measured requirement fails."""
    times = run.seconds()
    values = [float(v) for v in run.traces[scenario.signal]]  # type: ignore[arg-type]
    m = evaluate(scenario, times, values, until=until)
    lines = [
        f"scenario {scenario.number} ({scenario.name}, {scenario.duration:g} s): "
        f"{scenario.description}",
        f"signal `{scenario.signal}`: {scenario.start} -> {scenario.command}",
    ]
    figures: Mapping[str, tuple[str, float | None, str]] = {
        "settling_time": ("P1 settling time (+-5 %)", m.settling_time, "s"),
        "overshoot": ("P2 overshoot", m.overshoot, "%"),
        "rise_time": ("P3 rise time (10-90 %)", m.rise_time, "s"),
        "steady_state_error": ("P4 steady-state error", m.steady_state_error, "%"),
    }
    verdicts: dict[str, Verdict] = {v.requirement.metric: v for v in m.verdicts or ()}
    for metric, (label, value, unit) in figures.items():
        shown = "n/a" if value is None else f"{value:.2f} {unit}"
        v = verdicts.get(metric)
        needs = m.unmeasured.get(metric)
        if v is None:
            tail = f"  (needs {_window(needs)})" if needs else ""
            lines.append(f"  {label:28} {shown}{tail}".rstrip())
        elif v.passed is None:
            lines.append(
                f"  {label:28} {shown:12} not measured: needs {_window(v.needs)} "
                f"({v.requirement.description})"
            )
        else:
            mark = style.ok("met") if v.passed else style.error("NOT MET")
            lines.append(f"  {label:28} {shown:12} {mark} ({v.requirement.description})")
    passed = m.passed
    if passed is None:
        lines.append("no requirements defined for this scenario: figures only")
        return "\n".join(lines) + "\n", True
    measured = [v for v in m.verdicts or () if v.passed is not None]
    if not measured:
        lines.append("no requirement measured: the run is shorter than their windows")
    elif not passed:
        lines.append("a requirement is not met")
    elif len(measured) < len(m.verdicts or ()):
        lines.append(
            f"{len(measured)} of {len(m.verdicts or ())} requirements measured, all met; "
            f"the others need a run to {scenario.end:g} s"
        )
    else:
        lines.append("all requirements met")
    return "\n".join(lines) + "\n", passed


def _window(span: tuple[float, float] | None) -> str:
    return "" if span is None else f"{span[0]:g}-{span[1]:g} s"


def short_run_warning(scenario: Scenario, seconds: float) -> str | None:
    """The warning for a run that ends before the scenario's measurements do."""
    if seconds >= scenario.end - 1e-9:
        return None
    return (
        f"warning: the run ({seconds:g} s) is shorter than scenario {scenario.number} "
        f"({scenario.end:g} s): a requirement whose window it does not cover is not "
        "measured; leave `--duration` out to run the whole scenario\n"
    )
