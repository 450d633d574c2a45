"""``sla check MODEL MAPPING...`` (also ``sla-check``): the gate."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

from sla_sea.analysis.checker import CheckOptions
from sla_sea.analysis.coincidence import DEFAULT_MAX_PATHS
from sla_sea.app import run_check
from sla_sea.cli.chains import add_option as chains_option
from sla_sea.cli.options import MASTER_CHOICES, base_step
from sla_sea.diagnostics import Diagnostic
from sla_sea.loader import LoadLimits
from sla_sea.outcome import EXIT_USAGE, Outcome, outcome_code
from sla_sea.render import FORMATS as RENDERERS
from sla_sea.render import renderer
from sla_sea.render.protocol import RenderOptions
from sla_sea.render.text import Style, render_diagnostics, summaries
from sla_sea.semantics.chain import DEFAULT_MAX_INSTANCES

if TYPE_CHECKING:
    from sla_sea.masters.plan import MasterChoice

FORMATS = ("auto", *RENDERERS)


def limit(text: str) -> int:
    """An argparse type for a limit: a whole number >= 0 (0 refuses every such analysis)."""
    try:
        value = int(text)
    except ValueError:
        msg = f"expected a whole number, got {text!r}"
        raise argparse.ArgumentTypeError(msg) from None
    if value < 0:
        msg = f"expected a number >= 0, got {value}"
        raise argparse.ArgumentTypeError(msg)
    return value


def add_parser(sub: Any, *, prog: str | None = None) -> None:
    extra = {"prog": prog} if prog else {}
    p: argparse.ArgumentParser = sub.add_parser(
        "check",
        **extra,
        help="check an SLA's constraints under one or more SEA mappings",
        description=(
            "Check every latency and coincidence constraint of MODEL under each MAPPING. "
            "Exit codes: 0 all constraints hold, 1 a constraint is violated, 2 bad input, "
            "3 internal error."
        ),
    )
    p.add_argument("model", help="the SLA file (model.yaml)")
    p.add_argument(
        "mappings",
        nargs="*",
        metavar="mapping",
        help="SEA file(s) (mapping.yaml); none: the SEA of the model's master (structure: only)",
    )
    p.add_argument(
        "--master",
        choices=MASTER_CHOICES,
        help="for a structure: model, the master that runs its configuration: its periods"
        " (and, without a mapping, its SEA) are checked; overrides the file's master:",
    )
    p.add_argument(
        "--base-step",
        type=base_step,
        metavar="SECONDS",
        help="that master's base step (0.01, or 10ms; FMPy: its step_size); overrides base_step:",
    )
    p.add_argument(
        "--format",
        "-f",
        choices=FORMATS,
        default="auto",
        help="report format (auto: github under GITHUB_ACTIONS, else text)",
    )
    p.add_argument("-o", "--output", help="write the report here; errors, summary: stderr")
    p.add_argument("--strict", action="store_true", help="warnings fail the check too")
    p.add_argument("--quiet", "-q", action="store_true", help="print only the summary lines")
    p.add_argument("--no-color", action="store_true", help="never colour the text output")
    p.add_argument(
        "--max-instances",
        type=limit,
        default=DEFAULT_MAX_INSTANCES,
        help=f"refuse analyses that enumerate more instances (default {DEFAULT_MAX_INSTANCES})",
    )
    p.add_argument(
        "--max-paths",
        type=limit,
        default=DEFAULT_MAX_PATHS,
        help=(
            "cap on the simple path pieces enumerated inside one cycle of a `from:` group "
            f"(default {DEFAULT_MAX_PATHS})"
        ),
    )
    chains_option(p)
    _limit_options(p)


def _limit_options(p: argparse.ArgumentParser) -> None:
    """The loader's limits (``LoadLimits``), each with its default in the help."""
    defaults = LoadLimits()
    for flag, default, what in (
        ("--max-bytes", defaults.max_bytes, "refuse input files larger than this, before parsing"),
        ("--max-nodes", defaults.max_nodes, "refuse files with more YAML nodes, aliases expanded"),
        ("--max-depth", defaults.max_depth, "refuse files nested deeper than this"),
        (
            "--max-elements",
            defaults.max_elements,
            "refuse XML documents (SSP, OSP-IS, FMU model descriptions) with more elements",
        ),
    ):
        p.add_argument(flag, type=limit, default=default, help=f"{what} (default {default})")


def _use_color(args: argparse.Namespace, stream: Any) -> bool:
    if args.no_color or os.environ.get("NO_COLOR"):
        return False
    return bool(getattr(stream, "isatty", lambda: False)())


@contextmanager
def _long_integers() -> Iterator[None]:
    """Lets figures of any size be printed while a report is rendered.

    Python refuses int->str beyond 4300 digits (a guard against parsing hostile
    numbers, which the loader has already done). The hyperperiod of a few
    hundred coprime 64-bit periods is longer than that, and is still a true
    figure of the report (found by fuzzing).
    """
    get = getattr(sys, "get_int_max_str_digits", None)
    if get is None:  # pragma: no cover - Python without the guard
        yield
        return
    previous = get()
    sys.set_int_max_str_digits(0)
    try:
        yield
    finally:
        sys.set_int_max_str_digits(previous)


def render(
    fmt: str, outcomes: list[Outcome], sources: dict[str, str], options: RenderOptions
) -> str:
    """The report of ``outcomes`` in format ``fmt`` (``auto`` already resolved)."""
    with _long_integers():
        return renderer(fmt)(outcomes, sources, options)


def _master(args: argparse.Namespace) -> MasterChoice | None:
    """``--master`` and ``--base-step`` as the loader takes them (None: the file's choice)."""
    if args.master is None and args.base_step is None:
        return None
    # Only with the options: `sla-check` alone loads no master.
    from sla_sea.masters.basestep import parse_base_step  # noqa: PLC0415
    from sla_sea.masters.plan import BaseStep, MasterChoice  # noqa: PLC0415

    base = None
    if args.base_step is not None:
        seconds = parse_base_step(args.base_step)
        assert seconds is not None  # the option's type refused anything else
        base = BaseStep(seconds, None, f"`--base-step {args.base_step}`")
    return MasterChoice(args.master, base)


def run(args: argparse.Namespace) -> int:
    fmt = args.format
    if fmt == "auto":
        fmt = "github" if os.environ.get("GITHUB_ACTIONS") == "true" else "text"
    # `-q` text prints the verdicts alone: the explanations of the violations (and
    # the moves their `help:` would propose) are never shown, so they are not built;
    # the verdicts and the exit code do not depend on them.
    verdicts_only = args.quiet and fmt == "text" and not args.output
    options = CheckOptions(
        max_instances=args.max_instances, max_paths=args.max_paths, explain=not verdicts_only
    )
    limits = LoadLimits(
        max_bytes=args.max_bytes,
        max_nodes=args.max_nodes,
        max_depth=args.max_depth,
        max_elements=args.max_elements,
    )
    if args.chains is not None:
        from sla_sea.cli import chains  # noqa: PLC0415 - only with --chains
    outcomes, sources = run_check(
        args.model, list(args.mappings), options, limits, master=_master(args)
    )
    color = _use_color(args, sys.stdout)
    style = Style(color=color)
    code = max(outcome_code(o, strict=args.strict) for o in outcomes)
    if args.chains is not None:
        outcomes, errors = chains.with_chains(outcomes, args.chains, args.max_instances)
        if errors:
            sys.stderr.write(render_diagnostics(errors, sources, style) + "\n")
            return EXIT_USAGE
    to_file = bool(args.output) and args.output != "-"
    if to_file or fmt not in ("text", "github"):
        # The terminal gets what a person reads: the located input errors and the
        # summaries, on stderr, so that stdout (or the file) holds the report alone.
        sys.stderr.write(_for_people(outcomes, sources, args))
    if to_file:
        from sla_sea.atomic import AtomicWriteError, write_atomic  # noqa: PLC0415

        body = render(fmt, outcomes, sources, RenderOptions())
        if args.chains is not None and fmt == "text":
            body += chains.chains_text(outcomes)
        try:
            write_atomic(args.output, body)
        except AtomicWriteError as exc:
            sys.stderr.write(f"error: {exc}\n")
            return EXIT_USAGE
        return code
    sys.stdout.write(render(fmt, outcomes, sources, RenderOptions(color=color, quiet=args.quiet)))
    if args.chains is not None and fmt == "text":
        sys.stdout.write(chains.chains_text(outcomes))
    return code


def _for_people(outcomes: list[Outcome], sources: dict[str, str], args: argparse.Namespace) -> str:
    """The input errors with their snippets (each once), then one summary line per mapping."""
    style = Style(color=_use_color(args, sys.stderr))
    parts: list[str] = []
    shown: set[tuple[Diagnostic, ...]] = set()
    for o in outcomes:
        if o.report is None and o.errors not in shown and not args.quiet:
            shown.add(o.errors)
            parts.append(render_diagnostics(o.errors, sources, style) + "\n\n")
    return "".join(parts) + summaries(outcomes, style)
