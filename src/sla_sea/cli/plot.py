"""``sla plot MODEL [MAPPING] -o timeline.svg|png``: draw the predicted execution.

Without a mapping, the SEA of the model's master is drawn (a ``structure:``
model, ``--master``), as ``sla-check`` checks it.

The picture format comes from the extension of ``-o``. matplotlib is imported
only when this command runs (``pip install sla_sea[plot]``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path as FsPath
from typing import Any

from sla_sea.cli.options import add_master_options, master_choice, whole
from sla_sea.diagnostics import LoadError
from sla_sea.optional import require
from sla_sea.source import Span


def add_parser(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser(
        "plot",
        help="draw the predicted execution timeline",
        description=(
            "Draw the predicted execution of MODEL under MAPPING (without one, the SEA of "
            "the model's master): one lane per processor, "
            "one box per model instance, arrows from each read to the producer instance it "
            "reads. By default every violated constraint is drawn at its first violating "
            "instance (a latency: its worst chain), on a linear time axis."
        ),
    )
    p.add_argument("model", help="the SLA file (model.yaml)")
    p.add_argument(
        "mapping",
        nargs="?",
        help="the SEA file (mapping.yaml); without it, the SEA of the model's master"
        " (a structure: model)",
    )
    add_master_options(p, "drawn")
    p.add_argument("-o", "--output", required=True, help="picture file: .svg or .png")
    p.add_argument("--from", dest="start", type=whole(0), help="first logical time drawn")
    p.add_argument("--to", dest="stop", type=whole(0), help="logical time where drawing stops")
    p.add_argument(
        "--path",
        action="append",
        default=[],
        help='draw the reads along this path, e.g. "A -> B -> C" (repeatable)',
    )
    p.add_argument(
        "--constraint",
        action="append",
        default=None,
        help="draw this constraint (repeatable); default: every violated constraint",
    )
    p.add_argument("--title", help="title above the picture")
    p.add_argument(
        "--involved-only",
        action="store_true",
        help="draw only the processors that the drawn paths touch (compact for many LPs)",
    )
    p.add_argument(
        "--compress",
        action="store_true",
        help="one column per step instant instead of a linear time axis (a broken axis)",
    )


def run(args: argparse.Namespace) -> int:
    from sla_sea.analysis.checker import check  # noqa: PLC0415
    from sla_sea.app import load_inputs, master_sea  # noqa: PLC0415
    from sla_sea.diagnostics import InputError  # noqa: PLC0415
    from sla_sea.loader import parse_path  # noqa: PLC0415

    # Before any work: without matplotlib nothing can be drawn (exit 2, one line).
    require("matplotlib", purpose="`sla plot`", extra="plot")
    ext = FsPath(args.output).suffix.lower().lstrip(".")
    if ext not in ("svg", "png"):
        sys.stderr.write(
            f"error: cannot tell the picture format from `{args.output}`\n"
            "  = help: name the output `timeline.svg` or `timeline.png`\n"
        )
        return 2
    from sla_sea.atomic import AtomicWriteError, check_writable, write_atomic  # noqa: PLC0415

    try:
        check_writable(args.output)  # before the drawing, which can take seconds
    except AtomicWriteError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return 2
    mappings = [args.mapping] if args.mapping is not None else []
    inputs = load_inputs(args.model, mappings, master=master_choice(args))
    sla = inputs.sla
    sea = inputs.seas[0] if inputs.seas else master_sea(inputs)
    sources = dict(inputs.sources)
    try:
        paths = []
        for i, text in enumerate(args.path):
            # The option text is the "file" the diagnostics quote.
            where = "--path" if len(args.path) == 1 else f"--path[{i + 1}]"
            sources[where] = text
            paths.append(parse_path(text, sla, Span.point(where, 1, 1)))
    except LoadError as exc:
        raise InputError(exc.diagnostics, sources) from None
    from sla_sea.pictures.plot import PlotError, render_timeline  # noqa: PLC0415
    from sla_sea.pictures.timeline import Timeline  # noqa: PLC0415

    report = check(sla, sea)
    try:
        data = render_timeline(
            Timeline(sla, sea, report=report),
            ext,
            start=args.start,
            stop=args.stop,
            paths=paths,
            constraints=args.constraint,
            title=args.title,
            involved_only=args.involved_only,
            compress=args.compress,
        )
    except PlotError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return 2
    try:
        write_atomic(args.output, data)
    except AtomicWriteError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return 2
    sys.stderr.write(f"wrote {args.output} ({len(data)} bytes)\n")
    return 0
