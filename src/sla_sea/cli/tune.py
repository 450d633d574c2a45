"""``sla allocate MODEL --tune-steps [-o mapping.yaml] [--config-out fixed.xml]``.

The step sizes of the model file's ``tune:`` simulators that keep every
constraint under the master's rule, at the least simulation cost; the SEA the
master then executes (``-o``, else stdout), and the user's configuration with
only those step sizes edited (``--config-out``). The summary goes to stderr:
each change with the latencies it moves. Exit codes: 0 steps found (and
written), 1 none in the ranges (the conflicting constraints named) or none
found in time, 2 bad input, options or a solver failure.
"""

from __future__ import annotations

import argparse
import sys
from fractions import Fraction
from typing import Any

from sla_sea import __version__
from sla_sea.diagnostics import InputError, LoadError

#: Options of `sla allocate` that choose processors, which `--tune-steps` does not.
_PROCESSOR_OPTIONS = (
    "processors",
    "near",
    "config",
    "objective",
    "load_bound",
    "timestep_rule",
    "phases",
    "partitioner",
    "sdp_bound",
    "sea_name",
)


def add_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--tune-steps",
        action="store_true",
        help="choose the step sizes of the model file's `tune:` simulators instead of a mapping",
    )
    p.add_argument(
        "--config-out",
        metavar="FILE",
        help="with --tune-steps: write the configuration with the chosen step sizes here",
    )


def misused(args: argparse.Namespace) -> str | None:
    """An option that does not go with `--tune-steps` (or `--config-out` without it)."""
    if not args.tune_steps:
        return (
            "`--config-out` writes chosen step sizes: give `--tune-steps`"
            if args.config_out
            else None
        )
    for name in _PROCESSOR_OPTIONS:
        value = getattr(args, name, None)
        if value not in (None, False, [], ()):
            flag = "--" + name.replace("_", "-")
            return f"`{flag}` chooses processors; `--tune-steps` runs one processor per simulator"
    for name in ("pin", "together", "apart", "timestep"):
        if getattr(args, name):
            return f"`--{name}` chooses processors; `--tune-steps` runs one processor per simulator"
    if args.at_most or args.exact:
        return "`--tune-steps` runs one processor per simulator: no processor count applies"
    if args.solver == "none":
        return "`--tune-steps` needs a solver: `--solver highs`, `scip` or `cpsat`"
    return None


def run(args: argparse.Namespace) -> int:
    from sla_sea.allocator.progress import Progress  # noqa: PLC0415
    from sla_sea.allocator.tune import TuneError, tune_steps  # noqa: PLC0415
    from sla_sea.app import load_inputs  # noqa: PLC0415

    sla = load_inputs(args.model).sla
    tuning = sla.tuning
    if tuning is None or not tuning.ranges:
        sys.stderr.write(
            f"error: `{args.model}` has no `tune:` section: name the simulators whose step may"
            " change, e.g. `tune: {c: {min: 20, max: 60}}` (docs/format.md)\n"
        )
        return 2
    if args.config_out and tuning.configuration is None:
        sys.stderr.write("error: `--config-out` needs a configuration imported with `structure:`\n")
        return 2
    if args.config_out and tuning.master == "fmpy":
        sys.stderr.write(
            "error: `--config-out`: FMPy reads no step size from the configuration; it runs"
            " every component at the `step_size` it is given, which the summary names (and"
            " `base_step:` beside `master: fmpy` in the model file)\n"
        )
        return 2
    live = not args.quiet and sys.stderr.isatty()
    try:
        with Progress(sys.stderr, live=live) as progress:
            result = tune_steps(
                sla, time_limit=args.time_limit, solver=args.solver or "highs", progress=progress
            )
    except TuneError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return 2
    return _report(args, sla, result)


#: How many ranges, and changes in the mapping's header, are listed by name.
SHOWN = 8


def _range(r: Any) -> str:
    """``p 10/20``, or ``p 10..100 (91 steps)`` for a long range."""
    if len(r.steps) <= 6:
        return f"{r.model} {'/'.join(map(str, r.steps))}"
    return f"{r.model} {r.steps[0]}..{r.steps[-1]} ({len(r.steps)} steps)"


def _span(lo: int, hi: int) -> str:
    return f"{lo}" if lo == hi else f"{lo}..{hi}"


def _latencies(before: Any, after: Any, model: str, unit: str) -> list[str]:
    """The dataflows into and out of ``model``: their latency before and after."""
    now = {d.dataflow: d for d in after.dataflows}
    lines = []
    for d in before.dataflows:
        if model in (d.dataflow.producer, d.dataflow.consumer) and d.dataflow in now:
            new = now[d.dataflow]
            lines.append(
                f"  {d.dataflow.label}: {_span(d.min, d.max)} {unit} ->"
                f" {_span(new.min, new.max)} {unit}"
            )
    return lines


def _verdicts(report: Any) -> str:
    total = len(report.constraints)
    bad = sum(1 for r in report.constraints if not r.ok)
    return "all hold" if not bad else f"{bad} of {total} violated"


def _rule_line(sla: Any) -> str:
    """``under libcosim, base step 0.01 s``: the master whose rule the steps follow."""
    from sla_sea.importers.units import show  # noqa: PLC0415

    tuning = sla.tuning
    # `libcosim (the default for OSP-IS)`: the master is named, and why it is that one.
    name = sla.execution.label if sla.execution is not None else tuning.master
    if tuning.master == "fmpy":
        return f"under {name}, one step for every component"
    base = f", base step {show(tuning.base)}" if tuning.base is not None else ""
    return f"under {name}{base}"


def _decision(source: str, members: tuple[str, ...]) -> str:
    """``p, q (OMSimulator `FixedStepMaster` `stepSize`)``: a step several simulators take."""
    more = f" and {len(members) - SHOWN} more" if len(members) > SHOWN else ""
    return f"{', '.join(members[:SHOWN])}{more} ({source})"


def _summary(args: argparse.Namespace, sla: Any, result: Any) -> list[str]:
    unit = sla.time_unit
    tuning = sla.tuning
    ranges = ", ".join(_range(r) for r in tuning.ranges[:SHOWN])
    if len(tuning.ranges) > SHOWN:
        ranges += f" and {len(tuning.ranges) - SHOWN} more"
    lines = [f"steps {_rule_line(sla)}: {ranges} {unit}"]
    if result.steps is None:
        lines.append(f"no steps: {result.message}")
        if result.conflict:
            lines.append("conflicting constraints: " + ", ".join(f"`{c}`" for c in result.conflict))
        return lines
    sources = {r.model: r.source for r in tuning.ranges}
    for model, old, new in result.changes:
        members = result.members.get(model, (model,))
        what = _decision(sources.get(model, model), members) if len(members) > 1 else model
        lines.append(f"{what}: {old} {unit} -> {new} {unit}")
        moved = (ln for m in members for ln in _latencies(result.before, result.report, m, unit))
        lines.extend(dict.fromkeys(moved))
        if tuning.master == "fmpy":
            from sla_sea.importers.units import PER_SECOND  # noqa: PLC0415

            seconds = Fraction(new, PER_SECOND[unit])
            lines.append(
                f"  run FMPy with `step_size={float(seconds)!r}`"
                f" (`base_step: {float(seconds)!r}` beside `master: fmpy`)"
            )
    if not result.changes:
        lines.append("no step changes: the current steps already keep every constraint")
    lines.append(
        f"constraints: {_verdicts(result.before)} before, {_verdicts(result.report)} after"
    )
    before, after = float(result.cost_before), float(result.cost)
    change = f" ({(after - before) / before:+.1%})" if before else ""
    lines.append(f"simulation cost sum(cost/step): {before:.6g} -> {after:.6g} per {unit}{change}")
    return lines


def _report(args: argparse.Namespace, sla: Any, result: Any) -> int:
    from sla_sea.allocator import render_mapping  # noqa: PLC0415
    from sla_sea.atomic import AtomicWriteError, write_atomic  # noqa: PLC0415

    err = sys.stderr.write
    for line in _summary(args, sla, result) if not args.quiet else ():
        err(f"{line}\n")
    gap = "n/a" if result.gap is None else f"{result.gap:.2%}"
    ties = (
        "fewest changes among the least-cost steps"
        if result.exact_ties
        else "ties within 1e-7 of the least cost count as equal"
    )
    stats = (
        f"{result.solves} solve{'s' * (result.solves != 1)}, {result.cuts} cut"
        f"{'s' * (result.cuts != 1)}, {result.seconds:.2f} s, gap {gap}"
    )
    if result.steps is None:
        err(f"{result.status}: {stats}\n")
        return 2 if result.status == "error" else 1
    proven = f"least cost proven, {ties}" if result.status == "optimal" else "least cost not proven"
    err(f"{result.status}: {proven}; {stats}; verified by the checker\n")
    if result.message:
        err(f"note: {result.message}\n")
    changed = ", ".join(
        f"{_decision('one step', result.members[m]) if len(result.members.get(m, ())) > 1 else m}"
        f" {a} -> {b}"
        for m, a, b in result.changes[:SHOWN]
    )
    if len(result.changes) > SHOWN:
        changed += f" and {len(result.changes) - SHOWN} more"
    header = (
        f"generated by `sla allocate --tune-steps` (sla_sea {__version__}) from {args.model}",
        f"what {result.master} executes with the chosen steps"
        + (f" (the configuration {args.config_out})" if args.config_out else ""),
        f"changed: {changed or 'none'} {sla.time_unit}",
        f"{result.status}, gap {gap}; verified by the checker",
    )
    text = render_mapping(result.sea, header)
    try:
        if args.config_out:
            _write_config(args, sla, result)
        if args.output:
            write_atomic(args.output, text)
            if not args.quiet:
                err(f"wrote {args.output}\n")
        else:
            sys.stdout.write(text)
    except AtomicWriteError as exc:
        err(f"error: {exc}\n")
        return 2
    return 0


def _write_config(args: argparse.Namespace, sla: Any, result: Any) -> None:
    from sla_sea.importers.units import PER_SECOND  # noqa: PLC0415
    from sla_sea.importers.writeback import describe, write_steps  # noqa: PLC0415

    per = PER_SECOND[sla.time_unit]
    seconds = {
        member: Fraction(new, per)
        for m, _old, new in result.changes
        for member in result.members.get(m, (m,))
    }
    config = sla.tuning.configuration
    try:
        edits = write_steps(config, seconds, args.config_out, expected=sla.sources)
    except LoadError as exc:
        raise InputError(exc.diagnostics, {**sla.sources, **exc.sources}) from None
    if not args.quiet:
        count = f"{len(edits)} value{'s' * (len(edits) != 1)} changed"
        sys.stderr.write(f"wrote {args.config_out} ({count}; {config} untouched)\n")
        for edit in edits:
            sys.stderr.write(f"  {edit.model}: {describe(edit)}\n")
