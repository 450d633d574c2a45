"""FMPy's ``fmpy.ssp.simulation.simulate_ssp``: one step for all, Jacobi, inputs at 0.0.

``simulate_ssp(filename, step_size=h)`` steps every component at every ``h``
(hints and the FMUs' default experiments are not read), and copies the
connections only after all of them have stepped: a step at ``t`` reads the
producer's step at ``t - h``. Every connector starts at ``0.0`` and every
declared input connector is written before every step, so at ``t = 0`` a
connected input reads 0.0, not its producer's initialised output: the producer
outputs that feed them get ``initial: 0``. The SEA: one logical processor per
component, timestep and period ``h``, ``exchange: every-step``.
FMPy 0.3 mis-wires a declared input connector that no connection feeds
(``ssd.get_connections``); it reads only an ``.ssp`` archive (a folder fails at once).
"""

from __future__ import annotations

from fractions import Fraction
from typing import Final

from sla_sea.diagnostics import Diagnostic
from sla_sea.importers.structure import Connection, Structure, Timing
from sla_sea.importers.units import show
from sla_sea.loading.reporter import Reporter
from sla_sea.masters.plan import (
    BaseStep,
    ModelStep,
    Plan,
    own_step,
    refuse,
    step_warning,
    warning,
)
from sla_sea.names import endpoint
from sla_sea.source import Span

#: ``simulate_ssp``'s ``step_size`` when none is given: ``stop_time * 1e-2``, stop_time 1 s.
DEFAULT_STEP = Fraction(1, 100)

#: How values cross between components under fmpy (the SEA's `exchange`).
EXCHANGE: Final = "every-step"

COMMENT = (
    "# What FMPy's simulate_ssp executes: every component steps at every step_size,",
    "# and connections are copied after all of them stepped (Jacobi): a step at t",
    "# reads the producer's step at t - step_size; connected inputs read 0.0 at t = 0.",
)


def period(_asked: Fraction | None, base: Fraction) -> Fraction:
    """The period FMPy steps a component at, whatever its file asks: the one ``step_size``."""
    return base


def timestep(step: Fraction, _base: Fraction) -> Fraction:
    """The timestep of a component's logical processor: the one step."""
    return step


def plan(
    structure: Structure, base: BaseStep | None, report: Reporter, default_for: str | None
) -> Plan | None:
    """FMPy's execution of ``structure``; None (E128 in ``report``) if it cannot run it."""
    if structure.format != "ssp":
        refuse(
            report,
            structure,
            "FMPy's `simulate_ssp` runs SSP archives (`.ssp`) only",
            "describe the system as an SSP, or choose `--master libcosim`",
        )
        return None
    warnings: list[Diagnostic] = []
    h = base.seconds if base is not None else DEFAULT_STEP
    if base is None:
        warnings.append(
            warning(
                "W406",
                f"FMPy steps every component at the `step_size` it is given; none is given here:"
                f" its default, {show(h)} (1 % of the default `stop_time`, 1 s)",
                Span.point(structure.file),
                "step size assumed",
                "give the step it is run with: `--base-step 0.01` (or `base_step:`)",
            )
        )
    file_base = structure.base_step
    if file_base is not None and file_base.seconds != h:
        warnings.append(
            warning(
                "W406",
                f"FMPy ignores `osp:FixedStepAlgorithm` ({show(file_base.seconds)}): it steps"
                f" every component at its `step_size`, {show(h)}",
                file_base.span,
                "ignored by FMPy",
                "run FMPy with the step the file means, and give it to sla_sea (`--base-step`)",
            )
        )
    steps = []
    for c in structure.components:
        asked = own_step(structure, c) or c.fmu_period
        if asked is not None and asked.seconds != h:
            warnings.append(
                step_warning(
                    f"FMPy ignores the step `{c.name}` asks for ({show(asked.seconds)}): it steps"
                    f" every component every {show(h)}, and so does the SLA",
                    asked.span,
                    "ignored by FMPy",
                    "run FMPy with the step this component needs, or accept it in the constraints",
                )
            )
        runs = period(asked.seconds if asked else None, h)
        steps.append(ModelStep(c.name, Timing(runs, c.span, "FMPy `step_size`"), timestep(runs, h)))
    warnings.extend(_zeroed(structure.connections))
    warnings.extend(_unfed(structure))
    return Plan(
        master="fmpy",
        default_for=default_for,
        steps=tuple(steps),
        exchange=EXCHANGE,
        base=h,
        initial={(c.start, c.output): 0.0 for c in structure.connections},
        warnings=tuple(warnings),
        comment=COMMENT,
    )


def _zeroed(connections: tuple[Connection, ...]) -> list[Diagnostic]:
    """W409 once per producer output: its consumers read 0.0 at t = 0."""
    readers: dict[tuple[str, str], list[Connection]] = {}
    for conn in connections:
        readers.setdefault((conn.start, conn.output), []).append(conn)
    found = []
    for (start, output), conns in readers.items():
        inputs = ", ".join(f"`{endpoint(c.end, c.input)}`" for c in conns)
        found.append(
            warning(
                "W409",
                f"FMPy writes 0.0 into {inputs} before the first step, not the initialised"
                f" output of `{endpoint(start, output)}`: the SLA gives"
                f" `{endpoint(start, output)}` `initial: 0`",
                conns[0].span,
                "reads 0.0 at t = 0",
                "make the consumers cope with 0.0 at the start, or run under a master that"
                " transfers initialised outputs",
            )
        )
    return found


def _unfed(structure: Structure) -> list[Diagnostic]:
    """W411 for a declared input connector that no connection feeds (it replaces the
    reader's W404 there: see :func:`~sla_sea.masters.plan.merged`)."""
    fed = {(c.end, c.input) for c in structure.connections}
    return [
        warning(
            "W411",
            f"input connector `{endpoint(comp.name, port.name)}` is declared but not connected:"
            " FMPy 0.3"
            " either stops (UnboundLocalError in `get_connections`) or feeds it from the"
            " producer of the connection it found before it",
            port.span,
            "mis-wired by FMPy",
            "connect it, or remove the connector from the `.ssd` (its FMU keeps its start value)",
        )
        for comp in structure.components
        for port in comp.inputs
        # Connectors its FMU gave (the `.ssd` declares none) are not FMPy's connectors.
        if (comp.name, port.name) not in fed and port.span.file == structure.file
    ]
