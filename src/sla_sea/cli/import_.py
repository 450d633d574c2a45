"""``sla import CONFIG -o model.yaml [--mapping-out mapping.yaml]``.

Writes an explicit model file from an SSP, OSP-IS or FMU configuration and,
with ``--mapping-out``, the SEA its tool executes (for OSP-IS: libcosim's
fixed-step algorithm, ``exchange: common-steps``).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path as FsPath
from typing import Any

from sla_sea.diagnostics import LoadError, Severity
from sla_sea.loading.files import LoadLimits
from sla_sea.loading.reporter import Reporter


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
    p.add_argument("--verbose", action="store_true", help="list what the reader ignored")


def run(args: argparse.Namespace) -> int:
    from sla_sea.atomic import AtomicWriteError, write_atomic  # noqa: PLC0415
    from sla_sea.importers import read_structure  # noqa: PLC0415
    from sla_sea.importers.to_sla import choose_unit, timings  # noqa: PLC0415
    from sla_sea.importers.yaml_out import mapping_yaml, model_yaml  # noqa: PLC0415
    from sla_sea.render.text import render_diagnostics  # noqa: PLC0415

    report = Reporter()
    try:
        structure = read_structure(args.config, limits=LoadLimits())
    except LoadError as exc:
        sys.stderr.write(render_diagnostics(exc.diagnostics, exc.sources) + "\n")
        return 2 if any(d.severity is Severity.ERROR for d in exc.diagnostics) else 0
    unit = choose_unit(structure, report)
    timed = timings(structure, unit, {}, report) if unit else {}
    if report.diagnostics or unit is None:
        sys.stderr.write(render_diagnostics(report.diagnostics, structure.sources) + "\n")
        return 2
    if structure.warnings:
        sys.stderr.write(render_diagnostics(structure.warnings, structure.sources) + "\n")
    if args.verbose:
        for item in structure.ignored:
            sys.stderr.write(f"ignored: {item}\n")
    config = FsPath(args.config)
    # The SLA's name is the file's as spelt; a stem of blanks is no name (`sla:` refuses it).
    name = args.name or (config.stem if config.stem.strip() else config.name)
    try:
        write_atomic(args.output, model_yaml(structure, unit, timed, name))
        if args.mapping_out:
            write_atomic(args.mapping_out, mapping_yaml(structure, timed, name))
    except AtomicWriteError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return 2
    written = [args.output, *([args.mapping_out] if args.mapping_out else [])]
    sys.stdout.write(
        f"imported {len(structure.components)} models and {len(structure.connections)}"
        f" dataflows from {os.fspath(args.config)} into {', '.join(written)}\n"
    )
    return 0

