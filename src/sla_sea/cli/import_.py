"""``sla import CONFIG -o model.yaml [--mapping-out mapping.yaml] [--master M [--base-step S]]``.

Writes an explicit model file from an SSP, OSP-IS or FMU configuration and,
with ``--mapping-out``, the SEA that the configuration's master executes:
``--master libcosim | ecos | fmpy`` (default: libcosim for OSP-IS and SSP with
``osp:FixedStepAlgorithm``; for other files, one processor per component at
its period). Each model gets that master's effective period; every change the
master makes to what the file asks is a located warning on stderr.
``--step-size`` gives the step of the components the file gives none (SSP has
none of its own). An output that is the configuration, a file it reads, or the
other output is refused before anything is written.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path as FsPath
from typing import TYPE_CHECKING, Any

from sla_sea.cli.options import MASTER_CHOICES, base_step, step_size, whole
from sla_sea.diagnostics import Diagnostic, LoadError, Severity
from sla_sea.loading.files import LoadLimits
from sla_sea.loading.reporter import Reporter
from sla_sea.source import Span

if TYPE_CHECKING:
    from sla_sea.importers.structure import Structure, Timing
    from sla_sea.importers.to_sla import Timed
    from sla_sea.masters.plan import Plan


def add_parser(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser(
        "import",
        help="write model.yaml (and mapping.yaml) from an SSP, OSP-IS or FMU configuration",
        description=(
            "Read CONFIG (.ssp, .ssd, OspSystemStructure.xml or .fmu) and write an explicit "
            "model file, one commented model per component and dataflow per connection; "
            "with --mapping-out, also the SEA that the configuration's master executes."
        ),
    )
    p.add_argument("config", help="the configuration file")
    p.add_argument(
        "-o", "--output", help="the model file to write (default or `-`: stdout, the file alone)"
    )
    p.add_argument("--mapping-out", help="the mapping file to write")
    p.add_argument("--name", help="the SLA's name (default: the configuration's file stem)")
    p.add_argument(
        "--master",
        choices=MASTER_CHOICES,
        help="the co-simulation master that runs CONFIG (default: libcosim for OSP-IS and for"
        " SSP with osp:FixedStepAlgorithm; none for other files)",
    )
    p.add_argument(
        "--base-step",
        type=base_step,
        metavar="SECONDS",
        help="the master's base step, as its command line takes it (0.01) or with a unit"
        " (10ms); for FMPy its one step_size",
    )
    p.add_argument(
        "--step-size",
        type=step_size,
        metavar="STEP",
        help="the step of every component the configuration gives none, e.g. 10ms or 0.01"
        " (seconds); SSP itself has no step size",
    )
    p.add_argument("--verbose", action="store_true", help="list what the reader ignored")
    defaults = LoadLimits()
    for flag, default, what in (
        ("--max-bytes", defaults.max_bytes, "refuse files (and archive members) larger than this"),
        ("--max-elements", defaults.max_elements, "refuse XML documents with more elements"),
        ("--max-depth", defaults.max_depth, "refuse XML documents nested deeper than this"),
    ):
        p.add_argument(flag, type=whole(1), default=default, help=f"{what} (default {default})")


def run(args: argparse.Namespace) -> int:
    from sla_sea.atomic import AtomicWriteError, check_writable, write_atomic  # noqa: PLC0415
    from sla_sea.importers import Timing, read_structure  # noqa: PLC0415
    from sla_sea.importers.to_sla import choose_unit, timings  # noqa: PLC0415
    from sla_sea.importers.yaml_out import mapping_yaml, model_yaml  # noqa: PLC0415
    from sla_sea.masters.plan import merged  # noqa: PLC0415
    from sla_sea.render.text import render_diagnostics  # noqa: PLC0415

    to_stdout = args.output in (None, "-")
    files = [
        *([] if to_stdout else [args.output]),
        *([args.mapping_out] if args.mapping_out else []),
    ]
    if _refused(files, [args.config]):
        return 2
    try:
        # Both outputs before anything is written: no model file without its mapping.
        for target in files:
            check_writable(target)
    except AtomicWriteError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return 2
    limits = LoadLimits(
        max_bytes=args.max_bytes, max_elements=args.max_elements, max_depth=args.max_depth
    )
    step = None
    if args.step_size is not None:
        step = Timing(args.step_size, Span.point("<command line>"), "`--step-size`")
    report = Reporter()
    try:
        structure = read_structure(args.config, limits=limits, step_size=step)
    except LoadError as exc:
        sys.stderr.write(render_diagnostics(exc.diagnostics, exc.sources) + "\n")
        return 2 if any(d.severity is Severity.ERROR for d in exc.diagnostics) else 0
    if _refused(files, [label.split("!")[0] for label in structure.sources]):
        return 2
    plan = _plan(args, structure, report)
    applied = plan.applied(structure) if plan else structure
    unit = None if report.diagnostics else choose_unit(applied, report, _steps(plan))
    notes: list[Diagnostic] = []
    timed = timings(applied, unit, {}, report, notes) if unit else {}
    if unit and plan:
        plan.sea(unit, report)  # E126 if the base step is no whole number of `unit`
    if report.diagnostics or unit is None:
        sys.stderr.write(render_diagnostics(report.diagnostics, structure.sources) + "\n")
        return 2
    config = FsPath(args.config)
    # The SLA's name is the file's as spelt; a stem of blanks is no name (`sla:` refuses it).
    name = args.name or (config.stem if config.stem.strip() else config.name)
    warnings = [*(merged(structure, plan) if plan else structure.warnings), *notes]
    if plan:
        warnings += _future(applied, unit, timed, name, plan)
    if warnings:
        sys.stderr.write(render_diagnostics(warnings, structure.sources) + "\n")
    if args.verbose:
        sys.stderr.write(_verbose(structure))
    model = model_yaml(applied, unit, timed, name, plan)
    try:
        if not to_stdout:
            write_atomic(args.output, model)
        if args.mapping_out:
            write_atomic(args.mapping_out, mapping_yaml(applied, timed, name, plan, unit))
    except AtomicWriteError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return 2
    if to_stdout:
        # Stdout carries the model file alone (`sla import x.ssp > model.yaml`).
        sys.stdout.write(model)
    written = [
        "stdout" if to_stdout else args.output,
        *([args.mapping_out] if args.mapping_out else []),
    ]
    sys.stderr.write(
        f"imported {len(structure.components)} models and {len(structure.connections)}"
        f" dataflows from {os.fspath(args.config)} into {', '.join(written)}"
        f" ({_master_words(plan)})\n"
    )
    return 0


def _same(a: str, b: str) -> bool:
    """Whether two paths name one file (the same path, a link to it, or a hard link)."""
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _refused(outputs: list[str], inputs: list[str]) -> bool:
    """An output would overwrite an input or the other output: say so on stderr."""
    why = None
    if len(outputs) == 2 and _same(outputs[0], outputs[1]):
        why = (
            f"`-o` and `--mapping-out` name the same file `{outputs[0]}`: the mapping would"
            " overwrite the model file; give them different names"
        )
    for out in outputs:
        for read in inputs:
            if why is None and _same(out, read):
                why = (
                    f"the output `{out}` is `{read}`, which the import reads: it would be"
                    " overwritten; write the output elsewhere"
                )
    if why is not None:
        sys.stderr.write(f"error: {why}\n")
    return why is not None


def _verbose(structure: Any) -> str:
    """What the reader took its periods from, what it ignored, and the FMUs it did not find."""
    origins: dict[str, int] = {}
    for c in structure.components:
        timing = c.period or c.fmu_period
        what = timing.origin if timing is not None else "nowhere (E1xx above)"
        origins[what] = origins.get(what, 0) + 1
    lines = ["periods: " + ", ".join(f"{n} from {o}" for o, n in origins.items())]
    lines += [f"ignored: {item}" for item in structure.ignored]
    if not structure.ignored:
        lines.append("ignored: nothing (every element read is used)")
    absent = structure.absent_fmus
    if absent:
        shown = ", ".join(absent[:3]) + (f" and {len(absent) - 3} more" if len(absent) > 3 else "")
        source = (
            "the ports come from the connections (the first `Variable` of each is the output)"
            if structure.format == "osp"
            else "the connectors come from the SSD"
        )
        lines.append(
            f"not found: {len(absent)} FMU{'s' * (len(absent) != 1)} named by `source` "
            f"({shown}): {source}; the periods and start values of the FMUs are not read"
        )
    return "".join(f"{line}\n" for line in lines)


def _plan(args: argparse.Namespace, structure: Structure, report: Reporter) -> Plan | None:
    from sla_sea.masters import plan  # noqa: PLC0415
    from sla_sea.masters.basestep import parse_base_step  # noqa: PLC0415
    from sla_sea.masters.plan import BaseStep  # noqa: PLC0415

    base = None
    if args.base_step is not None:
        seconds = parse_base_step(args.base_step)
        assert seconds is not None  # the option's type refused anything else
        base = BaseStep(seconds, None, f"`--base-step {args.base_step}`")
    chosen = plan(structure, args.master, base, report)
    if chosen is None and base is not None and not report.diagnostics:
        report.error(
            "E128",
            "`--base-step` is a master's, and no master runs this file by default",
            structure.components[0].span if structure.components else Span.point(structure.file),
            "no master",
            help="name the master: `--master libcosim`, `--master ecos` or `--master fmpy`",
        )
    return chosen


def _steps(plan: Plan | None) -> tuple[Timing, ...]:
    return plan.timesteps() if plan else ()


def _master_words(plan: Plan | None) -> str:
    if plan is None:
        return "no master: one processor per component at its period; --master names one"
    from sla_sea.importers.units import show  # noqa: PLC0415

    return f"master: {plan.label}, base step {show(plan.base)}"


def _future(
    structure: Structure, unit: str, timed: Mapping[str, Timed], name: str, plan: Plan
) -> list[Diagnostic]:
    """W410 for the reads of the master's SEA that come from the consumer's future."""
    from sla_sea.analysis.future import future_warnings  # noqa: PLC0415
    from sla_sea.importers.to_sla import dataflows, models  # noqa: PLC0415
    from sla_sea.model import Sla  # noqa: PLC0415

    imported = [plan.with_initial(m) for m in models(structure, timed)]
    sla = Sla(name, unit, tuple(imported), tuple(dataflows(structure)))
    sla = replace(sla, fmus=frozenset(m.name for m in imported))
    sea = plan.sea(unit, Reporter())
    return future_warnings(sla, sea) if sea is not None else []
