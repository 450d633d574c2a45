"""Ecos's fixed-step algorithm (SSP): ceiling rounding in doubles, values every base step.

Ecos (``fixed_step_algorithm.cpp``) steps a component every
``max(1, ceil(hint / base))`` base steps, computed in IEEE doubles from the
``osp:StepSizeHint`` text and the base step it is given (the API's
``step_size``, the CLI's ``--stepSize``; it ignores ``osp:FixedStepAlgorithm``):
``0.07 / 0.01`` is ``7.000000000000001``, so a 70 ms hint runs at 80 ms on a
10 ms base. After every base step it copies every connection into every
component's inputs, so a consumer step at ``t`` reads the latest producer step
started strictly before ``t``, and at ``t = 0`` the producer's initialised
output: one logical processor per component whose timestep is the base step,
``exchange: every-step``.
"""

from __future__ import annotations

import math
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

#: How values cross between components under ecos (the SEA's `exchange`).
EXCHANGE: Final = "every-step"

COMMENT = (
    "# What Ecos's fixed-step algorithm executes: every component steps every",
    "# max(1, ceil(hint / base)) base steps (in floating point), and after every",
    "# base step every connection is copied: a consumer step at t reads the latest",
    "# producer step started before t (one processor per component, timestep = base).",
)


def factor(hint: Fraction | None, base: Fraction) -> int:
    """Ecos's decimation factor: ``max(1, ceil(hint / base))`` in doubles; 1 without a hint."""
    if hint is None:
        return 1
    return max(1, math.ceil(float(hint) / float(base)))


def period(asked: Fraction | None, base: Fraction) -> Fraction:
    """The period Ecos steps a component at whose file asks ``asked`` (None: no hint)."""
    return factor(asked, base) * base


def timestep(_step: Fraction, base: Fraction) -> Fraction:
    """The timestep of a component's logical processor: the base step, after which Ecos
    copies every connection."""
    return base


def plan(
    structure: Structure, base: BaseStep | None, report: Reporter, default_for: str | None
) -> Plan | None:
    """Ecos's execution of ``structure``; None (E128 in ``report``) if it cannot run it."""
    if structure.format != "ssp":
        refuse(
            report,
            structure,
            "Ecos runs SSP configurations (`.ssp`, or a folder with `SystemStructure.ssd`) only",
            "describe the system as an SSP, or choose `--master libcosim`",
        )
        return None
    warnings: list[Diagnostic] = []
    file_base = structure.base_step
    if base is None and file_base is None:
        refuse(
            report,
            structure,
            "Ecos needs the base step it is run with (its `--stepSize`): none is given",
            "give it: `--base-step 0.01` (or `base_step:` beside `master:`)",
        )
        return None
    seconds = base.seconds if base is not None else file_base.seconds  # type: ignore[union-attr]
    if file_base is not None and (base is None or base.seconds != file_base.seconds):
        assumed = "" if base is not None else ": this assumes it is run with that `--stepSize`"
        warnings.append(
            warning(
                "W406",
                f"Ecos ignores `osp:FixedStepAlgorithm` ({show(file_base.seconds)}) and runs at"
                f" the base step it is given, {show(seconds)}{assumed}",
                file_base.span,
                "ignored by Ecos",
                "pass the base step to Ecos (`--stepSize`) and to sla_sea (`--base-step`)",
            )
        )
    steps = []
    for c in structure.components:
        asked = own_step(structure, c)
        runs = period(asked.seconds if asked else None, seconds)
        if asked is None:
            unused = unused_fmu_step("Ecos", c, runs)
            warnings.extend([unused] if unused else [])
            origin = "base step (Ecos's step for a component without `StepSizeHint`)"
            timing = Timing(runs, c.span, origin)
        else:
            rounded = runs != asked.seconds
            origin = f"{asked.origin} as Ecos rounds it" if rounded else asked.origin
            timing = Timing(runs, asked.span, origin)
            if rounded:
                warnings.append(_rounded(c.name, asked, seconds, factor(asked.seconds, seconds)))
        steps.append(ModelStep(c.name, timing, timestep(runs, seconds)))
    return Plan(
        master="ecos",
        default_for=default_for,
        steps=tuple(steps),
        exchange=EXCHANGE,
        base=seconds,
        initial={},
        warnings=tuple(warnings),
        comment=COMMENT,
    )


def _rounded(name: str, asked: Timing, base: Fraction, f: int) -> Diagnostic:
    what = f"`StepSizeHint` of `{name}` ({show(asked.seconds)})"
    period = show(f * base)
    if asked.seconds % base == 0:
        quotient = float(asked.seconds) / float(base)
        return step_warning(
            f"{what} is {asked.seconds // base} base steps of {show(base)}, but Ecos computes"
            f" {float(asked.seconds)!r} / {float(base)!r} = {quotient!r} in floating point and"
            f" rounds it up: it steps `{name}` every {period}, and so does the SLA",
            asked.span,
            "rounded up by floating point",
            "choose a base step that divides the hint in binary floating point too (1, 2, 25 or"
            " 50 ms for most hints), or accept the longer step in the constraints",
        )
    shorter = asked.seconds < base
    return step_warning(
        f"{what} is {'shorter than' if shorter else 'not a multiple of'} the base step"
        f" ({show(base)}): Ecos rounds it up to {f} base step{'s' * (f != 1)} and steps"
        f" `{name}` every {period}, and so does the SLA",
        asked.span,
        "rounded up",
        "write a hint that is a multiple of the base step",
    )
