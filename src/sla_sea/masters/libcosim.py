"""libcosim's fixed-step algorithm (OSP-IS and SSP): floor rounding, common-step exchange.

libcosim converts every time to integer nanoseconds with
``std::chrono::duration_cast`` from a double, which **truncates**
(``to_duration`` in ``cosim/time.hpp``): ``0.0157`` s becomes 15,699,999 ns.
A simulator steps every ``max(1, step_ns // base_ns)`` base steps
(``calculate_decimation_factor``), ``base_ns`` times that; one without a step
of its own steps at every base step. An OSP-IS file without ``BaseStepSize``
runs at libcosim's default, 0.1 s. A connection's value crosses only at step
boundaries common to both simulators: ``exchange: common-steps``.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Final

from sla_sea.diagnostics import Diagnostic
from sla_sea.importers.structure import Structure, Timing
from sla_sea.importers.units import show
from sla_sea.loading.reporter import Reporter
from sla_sea.masters.plan import (
    BaseStep,
    ModelStep,
    Plan,
    own_step,
    refuse,
    step_warning,
    unused_fmu_step,
    warning,
)
from sla_sea.source import Span

#: ``osp_config_parser``'s base step when the file gives none.
DEFAULT_OSP_BASE = Fraction(1, 10)
NS = 10**9

#: How values cross between components under libcosim (the SEA's `exchange`).
EXCHANGE: Final = "common-steps"

COMMENT = (
    "# What libcosim's fixed-step algorithm executes: every simulator steps on its",
    "# own at its stepSize, and values cross between simulators only at step",
    "# boundaries common to both (the latest multiple of lcm(s_p, s_c)).",
)


def to_ns(seconds: Fraction) -> int:
    """libcosim's ``to_duration``: the double nearest ``seconds``, times 1e9, truncated."""
    return int(float(seconds) * 1e9)


def decimation(step: Fraction, base: Fraction) -> int:
    """How many base steps one step of a simulator lasts: ``max(1, step_ns // base_ns)``."""
    return max(1, to_ns(step) // to_ns(base))


def period(asked: Fraction | None, base: Fraction) -> Fraction:
    """The period libcosim steps a simulator at whose file asks ``asked`` (None: no step
    of its own, so every base step), on base step ``base``."""
    base_ns = to_ns(base)
    return Fraction((1 if asked is None else decimation(asked, base)) * base_ns, NS)


def timestep(step: Fraction, _base: Fraction) -> Fraction:
    """The timestep of a simulator's logical processor: its own step."""
    return step


def plan(
    structure: Structure, base: BaseStep | None, report: Reporter, default_for: str | None
) -> Plan | None:
    """libcosim's execution of ``structure``; None (E128 in ``report``) if it cannot run it."""
    if structure.format == "fmu":
        refuse(
            report,
            structure,
            "libcosim runs OSP-IS and SSP configurations, not a list of FMUs",
            "write an `OspSystemStructure.xml` or an `.ssp` naming the FMUs",
        )
        return None
    warnings: list[Diagnostic] = []
    chosen = _base(structure, base, report, warnings)
    if chosen is None:
        return None
    seconds, span, base_word = chosen
    base_ns = to_ns(seconds)
    if Fraction(base_ns, NS) != seconds:
        warnings.append(
            warning(
                "W406",
                f"libcosim converts {base_word} ({show(seconds)}) to {base_ns} ns by truncation:"
                f" every step is a multiple of {show(Fraction(base_ns, NS))}",
                span,
                "truncated",
                "write a base step whose nanoseconds survive the conversion (0.001, 0.005, 0.01)",
            )
        )
    steps = []
    step_word = "`stepSize`" if structure.format == "osp" else "`StepSizeHint`"
    for c in structure.components:
        asked = own_step(structure, c)
        runs = period(asked.seconds if asked else None, seconds)
        if asked is None:
            unused = unused_fmu_step("libcosim", c, runs)
            warnings.extend([unused] if unused else [])
            origin = "base step (libcosim's step for a simulator without one of its own)"
            timing = Timing(runs, c.period.span if c.period else c.span, origin)
        else:
            rounded = runs != asked.seconds
            origin = f"{asked.origin} as libcosim rounds it" if rounded else asked.origin
            timing = Timing(runs, asked.span, origin)
            if rounded:
                warnings.append(_rounded(c.name, asked, seconds, runs, (step_word, base_word)))
        steps.append(ModelStep(c.name, timing, timestep(runs, seconds)))
    return Plan(
        master="libcosim",
        default_for=default_for,
        steps=tuple(steps),
        exchange=EXCHANGE,
        base=seconds,
        initial={},
        warnings=tuple(warnings),
        comment=COMMENT,
    )


def _base(
    structure: Structure, base: BaseStep | None, report: Reporter, warnings: list[Diagnostic]
) -> tuple[Fraction, Span | None, str] | None:
    """The base step libcosim runs at, where it was written, and its name for messages."""
    if base is not None:
        return base.seconds, base.span, "the base step"
    if structure.base_step is not None:
        word = "`BaseStepSize`" if structure.format == "osp" else "the base step"
        return structure.base_step.seconds, structure.base_step.span, word
    if structure.format == "osp":
        span = Span.point(structure.file)
        warnings.append(
            warning(
                "W406",
                f"the file gives no `BaseStepSize`: libcosim runs it at its default base step,"
                f" {show(DEFAULT_OSP_BASE)}, and so does the SLA",
                span,
                "no base step",
                "write `<BaseStepSize>` in the file",
            )
        )
        return DEFAULT_OSP_BASE, span, "`BaseStepSize`"
    refuse(
        report,
        structure,
        "libcosim needs a base step, and this SSP has no `osp:FixedStepAlgorithm`",
        "give the base step libcosim is run with (`--base-step 0.01`, or `base_step:` beside"
        " `master:`), or add the annotation",
    )
    return None


def _rounded(
    name: str, asked: Timing, base: Fraction, period: Fraction, words: tuple[str, str]
) -> Diagnostic:
    step_word, base_word = words
    what = f"{step_word} of `{name}` ({show(asked.seconds)})"
    if asked.seconds % base == 0:
        return step_warning(
            f"{what} is {asked.seconds // base} base steps, but libcosim truncates it to"
            f" {to_ns(asked.seconds)} ns: it steps `{name}` every {show(period)}, and so does"
            " the SLA",
            asked.span,
            "rounded down by floating point",
            "choose a step whose nanoseconds survive `int(float(step) * 1e9)`, or accept the"
            " shorter step in the constraints",
        )
    if asked.seconds < base:
        return step_warning(
            f"{what} is shorter than {base_word} ({show(base)}): libcosim steps it every"
            f" {show(period)}, and so does the SLA",
            asked.span,
            "rounded up",
            f"write a multiple of {base_word}",
        )
    return step_warning(
        f"{what} is not a multiple of {base_word} ({show(base)}): libcosim steps it every"
        f" {show(period)}, and so does the SLA",
        asked.span,
        "rounded down",
        f"write a multiple of {base_word}",
    )
