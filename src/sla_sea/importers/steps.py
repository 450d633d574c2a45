"""Step sizes as libcosim reads them: seconds to nanoseconds, and a step onto the base step.

libcosim turns every time it reads into whole nanoseconds with
``std::chrono::duration_cast`` of a ``double``: the text's nearest double times
1e9, truncated (``to_duration`` in ``cosim/time.hpp``), so ``4.1`` becomes
4,099,999,999 ns. Its fixed-step algorithm then steps a simulator every
``max(1, floor(step / base))`` base steps, and every base step when the step is
zero (``calculate_decimation_factor`` in ``fixed_step_algorithm.cpp``). This is
the default reading of OSP-IS ``stepSize`` and of SSP ``osp:StepSizeHint``; the
raw values stay on the structure (``Component.hint``) for masters that round
otherwise.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Final

from sla_sea.diagnostics import Diagnostic
from sla_sea.importers.checks import warning
from sla_sea.importers.structure import Timing
from sla_sea.importers.units import show

#: libcosim's base step when an OSP-IS file has no `BaseStepSize` (`osp_config_parser.cpp`).
LIBCOSIM_DEFAULT_BASE: Final = Fraction(1, 10)


def libcosim_nanoseconds(seconds: Fraction) -> int:
    """libcosim's ``to_duration``: the nearest double, times 1e9, truncated toward zero."""
    return int(float(seconds) * 1e9)


def libcosim_factor(step: Fraction, base: Fraction) -> tuple[int, bool]:
    """Base steps per step of a simulator, and whether libcosim warns (not a multiple)."""
    step_ns, base_ns = libcosim_nanoseconds(step), libcosim_nanoseconds(base)
    if step_ns == 0:
        return 1, False
    if base_ns <= 0:  # a base below 1 ns: refused later (E126); round exactly meanwhile
        exact, left = divmod(step, base)
        return max(1, int(exact)), bool(left) or exact < 1
    quot, rem = divmod(step_ns, base_ns)
    return max(1, quot), rem > 0 or quot < 1


def libcosim_period(step: Timing, base: Timing, what: str, warnings: list[Diagnostic]) -> Timing:
    """The period libcosim runs a step of ``step`` at, with W406 where it differs."""
    if step.seconds == 0:
        return Timing(base.seconds, step.span, f"{step.origin} 0 (every base step)")
    factor, warns = libcosim_factor(step.seconds, base.seconds)
    origin = f"{step.origin} rounded by libcosim" if warns else step.origin
    effective = Timing(factor * base.seconds, step.span, origin)
    if warns:
        if step.seconds % base.seconds == 0:
            why = (
                f"is {libcosim_nanoseconds(step.seconds)} ns for libcosim, which truncates the"
                " double to whole nanoseconds: not a multiple of the base step"
                f" ({libcosim_nanoseconds(base.seconds)} ns), so"
            )
        else:
            why = f"is not a multiple of the base step ({show(base.seconds)}):"
        warnings.append(
            warning(
                "W406",
                f"{what} ({show(step.seconds)}) {why} libcosim steps it every"
                f" {show(effective.seconds)}, and so does the SLA",
                step.span,
                "rounded up" if effective.seconds > step.seconds else "rounded down",
                "write a multiple of the base step",
            )
        )
    return effective
