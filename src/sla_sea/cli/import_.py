"""``sla import CONFIG -o model.yaml [--mapping-out mapping.yaml]``.

Writes an explicit model file from an SSP, OSP-IS or FMU configuration and,
with ``--mapping-out``, the SEA its tool executes (for OSP-IS: libcosim's
fixed-step algorithm, ``exchange: common-steps``). ``--step-size`` gives the
step of components the file gives none (SSP has none of its own). An output
that is the configuration, a file it reads, or the other output is refused
before anything is written.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path as FsPath
from typing import Any

from sla_sea.cli.options import step_size, whole
from sla_sea.diagnostics import Diagnostic, LoadError, Severity
from sla_sea.loading.files import LoadLimits
from sla_sea.loading.reporter import Reporter
from sla_sea.source import Span


def add_parser(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser(
        "import",
        help="write model.yaml (and mapping.yaml) from an SSP, OSP-IS or FMU configuration",
        description=(
            "Read CONFIG (.ssp, .ssd, OspSystemStructure.xml or .fmu) and write an explicit "
            "model file, one commented model per component and dataflow per connection; "
            "with --mapping-out, also the SEA that the configuration's tool executes."
        ),
    )
    p.add_argument("config", help="the configuration file")
    p.add_argument("-o", "--output", required=True, help="the model file to write")
    p.add_argument("--mapping-out", help="the mapping file to write")
    p.add_argument("--name", help="the SLA's name (default: the configuration's file stem)")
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
    from sla_sea.atomic import AtomicWriteError, write_atomic  # noqa: PLC0415
    from sla_sea.importers import Timing, read_structure  # noqa: PLC0415
    from sla_sea.importers.to_sla import choose_unit, timings  # noqa: PLC0415
    from sla_sea.importers.yaml_out import mapping_yaml, model_yaml  # noqa: PLC0415
    from sla_sea.render.text import render_diagnostics  # noqa: PLC0415

    outputs = [args.output, *([args.mapping_out] if args.mapping_out else [])]
    clash = _clash(outputs, [args.config])
    if clash:
        sys.stderr.write(f"error: {clash}\n")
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
    clash = _clash(outputs, [label.split("!")[0] for label in structure.sources])
    if clash:
        sys.stderr.write(f"error: {clash}\n")
        return 2
    unit = choose_unit(structure, report)
    notes: list[Diagnostic] = []
    timed = timings(structure, unit, {}, report, notes) if unit else {}
    if report.diagnostics or unit is None:
        sys.stderr.write(render_diagnostics(report.diagnostics, structure.sources) + "\n")
        return 2
    if structure.warnings or notes:
        shown = [*structure.warnings, *notes]
        sys.stderr.write(render_diagnostics(shown, structure.sources) + "\n")
    if args.verbose:
        for item in structure.ignored:
            sys.stderr.write(f"ignored: {item}\n")
    name = args.name or _ident(FsPath(args.config).stem)
    try:
        write_atomic(args.output, model_yaml(structure, unit, timed, name))
        if args.mapping_out:
            write_atomic(args.mapping_out, mapping_yaml(structure, timed, name))
    except AtomicWriteError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return 2
    sys.stdout.write(
        f"imported {len(structure.components)} models and {len(structure.connections)}"
        f" dataflows from {os.fspath(args.config)} into {', '.join(outputs)}\n"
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


def _clash(outputs: list[str], inputs: list[str]) -> str | None:
    """Why these outputs cannot be written: one overwrites an input or the other output."""
    if len(outputs) == 2 and _same(outputs[0], outputs[1]):
        return (
            f"`-o` and `--mapping-out` name the same file `{outputs[0]}`: the mapping would"
            " overwrite the model file; give them different names"
        )
    for out in outputs:
        for read in inputs:
            if _same(out, read):
                return (
                    f"the output `{out}` is `{read}`, which the import reads: it would be"
                    " overwritten; write the output elsewhere"
                )
    return None


def _ident(stem: str) -> str:
    text = "".join(ch if ch.isalnum() or ch == "_" else "_" for ch in stem)
    return text if text and not text[0].isdigit() else f"_{text}"
