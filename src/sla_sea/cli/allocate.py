"""``sla allocate MODEL --processors N [options] -o mapping.yaml``: find a valid SEA.

Exit codes: 0 a verified mapping was found (and written), 1 none exists or none
was found within the time limit, 2 invalid input or options, or a solver failure.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from sla_sea import __version__
from sla_sea.cli import tune
from sla_sea.cli.options import assignment, name_list, positive_number, whole

OBJECTIVE_TEXT = {
    "traffic": "inter-processor dataflows",
    "balance": "max processor load",
    "processors": "processors used",
    "repair": "models moved",
}
SOLVER_TEXT = {
    "highs": "HiGHS via cvxpy",
    "scip": "SCIP via cvxpy",
    "cpsat": "OR-Tools CP-SAT",
    "none": "no exact search",
}


def _add_count_options(p: argparse.ArgumentParser) -> None:
    """How many processors: exactly N unless `--at-most`."""
    p.add_argument(
        "--processors", "-n", type=whole(1), help="exactly this many processors, none empty"
    )
    p.add_argument(
        "--at-most", action="store_true", help="at most N processors (some may stay unused)"
    )
    p.add_argument(
        "--exact", action="store_true", default=None, help="exactly N processors (the default)"
    )


def _add_timing_options(p: argparse.ArgumentParser) -> None:
    """How the processors' clocks are chosen, and how they exchange values."""
    p.add_argument("--timestep-rule", choices=("gcd", "free"), help="how timesteps are chosen")
    p.add_argument("--phases", action="store_true", default=None, help="processors may get a phase")
    p.add_argument(
        "--exchange",
        choices=("every-step", "common-steps"),
        help="how processors exchange values (common-steps: libcosim's rule; default every-step)",
    )


def add_parser(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser(
        "allocate",
        help="search partitions and mappings that satisfy every constraint (ILP)",
        description=(
            "Choose a processor and an order for every model of MODEL so that every latency "
            "and coincidence constraint holds (verified by the checker). Exit codes: 0 found, "
            "1 infeasible or not found in time, 2 bad input or solver failure."
        ),
    )
    p.add_argument("model", help="the SLA file (model.yaml)")
    _add_count_options(p)
    p.add_argument(
        "--objective",
        choices=("traffic", "balance", "processors"),
        help="what to minimise (default balance: max load, then traffic)",
    )
    p.add_argument(
        "--load-bound", type=positive_number, help="max load (sum of cost/period) per processor"
    )
    p.add_argument(
        "--pin",
        type=assignment("MODEL=PROCESSOR"),
        action="append",
        default=[],
        metavar="MODEL=PROCESSOR",
        help="pin a model",
    )
    p.add_argument(
        "--together",
        type=name_list,
        action="append",
        default=[],
        metavar="A,B",
        help="models sharing a processor",
    )
    p.add_argument(
        "--apart",
        type=name_list,
        action="append",
        default=[],
        metavar="A,B",
        help="models on different processors",
    )
    p.add_argument(
        "--timestep",
        type=assignment("PROCESSOR=TIMESTEP", whole(1)),
        action="append",
        default=[],
        metavar="PROCESSOR=TS",
        help="fix a timestep",
    )
    _add_timing_options(p)
    p.add_argument(
        "--time-limit", type=positive_number, metavar="SECONDS", help="solver time budget"
    )
    p.add_argument(
        "--solver", choices=("highs", "scip", "cpsat", "none"), help="exact search (default highs)"
    )
    p.add_argument(
        "--partitioner",
        choices=("auto", "kahip", "metis", "none"),
        help="first verified mapping from a graph partitioner (default auto)",
    )
    p.add_argument(
        "--sdp-bound",
        choices=("auto", "on", "off"),
        help="semidefinite lower bound on the traffic (default auto: when it fits the budget)",
    )
    p.add_argument("--config", metavar="FILE", help="allocation options file (allocation.yaml)")
    p.add_argument(
        "--near", metavar="MAPPING", help="repair: the valid mapping closest to this one"
    )
    p.add_argument("--sea-name", help="name of the generated SEA")
    p.add_argument("-o", "--output", help="write the mapping here (default, `-`: stdout)")
    p.add_argument("--quiet", "-q", action="store_true", help="print only the outcome line")
    tune.add_options(p)


def _pairs(items: list[str], what: str) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key or not value:
            msg = f"`--{what} {item}`: expected NAME=VALUE"
            raise ValueError(msg)
        out[key.strip()] = value.strip()
    return out


def _timesteps(items: list[str]) -> dict[str, int]:
    out: dict[str, int] = {}
    for key, value in _pairs(items, "timestep").items():
        if not value.isdigit() or int(value) < 1:
            msg = f"`--timestep {key}={value}`: the timestep must be a positive integer"
            raise ValueError(msg)
        out[key] = int(value)
    return out


def _groups(items: list[str]) -> tuple[tuple[str, ...], ...]:
    return tuple(tuple(x.strip() for x in g.split(",") if x.strip()) for g in items)


def _check_numbers(args: argparse.Namespace) -> str | None:
    if args.processors is not None and args.processors < 1:
        return "`--processors` must be at least 1"
    for name in ("time_limit", "load_bound"):
        v = getattr(args, name)
        if v is not None and not v > 0:
            return f"`--{name.replace('_', '-')}` must be a positive number, not {v:g}"
    return None


def run(args: argparse.Namespace) -> int:
    from sla_sea.allocator import AllocationError  # noqa: PLC0415 - lazy solver stack
    from sla_sea.optional import MissingDependencyError  # noqa: PLC0415

    try:
        return _run(args)
    except (AllocationError, MissingDependencyError, ValueError) as exc:
        sys.stderr.write(f"error: {exc}\n")
        return 2


def _options(args: argparse.Namespace, near: Any, config: Any) -> Any:
    from sla_sea.allocator import AllocationOptions  # noqa: PLC0415

    base = config or AllocationOptions()
    pins = _pairs(args.pin, "pin")
    timesteps = _timesteps(args.timestep)
    processors: Any = args.processors
    if processors is None and near is not None and not args.config:
        processors = len(near.processors)
    if processors is None and not args.config:
        msg = "give `--processors N` (or `processors:` in `--config`)"
        raise ValueError(msg)
    # `--processors N` means N processors; `--at-most` restores "up to N".
    exact = False if args.at_most else (True if args.processors is not None else args.exact)
    return base.merged(
        processors=processors,
        exact=exact,
        objective=args.objective,
        load_bound=args.load_bound,
        pinned={**base.pinned, **pins} if pins else None,
        together=base.together + _groups(args.together) if args.together else None,
        apart=base.apart + _groups(args.apart) if args.apart else None,
        timesteps={**base.timesteps, **timesteps} if timesteps else None,
        timestep_rule=args.timestep_rule,
        phases=args.phases,
        exchange=args.exchange,
        time_limit=args.time_limit,
        sea=args.sea_name,
        solver=args.solver,
        partitioner=args.partitioner,
        sdp_bound=args.sdp_bound,
    )


def _run(args: argparse.Namespace) -> int:
    from sla_sea.allocator.progress import Progress  # noqa: PLC0415
    from sla_sea.allocator.solve import allocate_with  # noqa: PLC0415
    from sla_sea.app import load_allocation  # noqa: PLC0415
    from sla_sea.atomic import AtomicWriteError, check_writable  # noqa: PLC0415
    from sla_sea.optional import require  # noqa: PLC0415

    # Before any work: the solver stack is an extra (exit 2, one line naming it).
    for name in ("numpy", "scipy", "cvxpy", "highspy"):
        require(name, purpose="`sla allocate`", extra="allocate")
    problem = _check_numbers(args) or tune.misused(args)
    if problem:
        sys.stderr.write(f"error: {problem}\n")
        return 2
    try:
        # Before the solve, which can take minutes: an output that cannot be written.
        check_writable(args.output)
        check_writable(getattr(args, "config_out", None))
    except AtomicWriteError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return 2
    if args.tune_steps:
        return tune.run(args)
    # Bad input (the options file too): the same located report with snippets as
    # every command (app layer).
    inputs, config = load_allocation(args.model, args.near, args.config)
    sla = inputs.sla
    near = inputs.seas[0] if args.near else None
    opts = _options(args, near, config)
    live = not args.quiet and sys.stderr.isatty()
    with Progress(sys.stderr, live=live) as progress:
        result = allocate_with(sla, opts, near=near, progress=progress)
    code = _report(args, sla, opts, near, result)
    warning = _costless(sla, opts, near)
    if warning and result.sea is not None and not args.quiet:
        sys.stderr.write(warning)
    return code


def _costless(sla: Any, opts: Any, near: Any) -> str | None:
    """The warning when no model has a cost: every load is 0, so loads decide nothing."""
    if any(m.cost for m in sla.models):
        return None
    meant = []
    if opts.objective == "balance" and near is None:
        meant.append("`balance` had nothing to balance (the mapping has the least traffic)")
    if opts.load_bound is not None:
        meant.append(f"`--load-bound {opts.load_bound:g}` bounds nothing")
    if not meant:
        return None
    first = sla.models[0]
    return (
        f"warning: no model of `{sla.name}` has a `cost`, so every load is 0: "
        + " and ".join(meant)
        + f"; give each model the time one run takes, in {sla.time_unit}, under `models:` "
        f"(e.g. `{first.name}: {{period: {first.period}, cost: 1}}`)\n"
    )


def _bounds(result: Any) -> tuple[str, ...]:
    """The solver's bound beside the traffic bound that ran (the gap uses the better)."""
    for key, name in (("sdp", "semidefinite"), ("pair", "pair LP")):
        value = result.details.get(f"{key}_bound")
        if value is not None:
            own = result.details.get("solver_bound")
            shown = "-" if own is None else f"{own:.4g}"
            secs = result.details.get(f"{key}_seconds", 0.0)
            # The solver's bound is on the MILP objective, whose tie-break terms
            # (below one unit) can put it above the value: say so, or it reads wrong.
            line = f"bounds: solver {shown} (with the tie-break terms)"
            return (f"{line}, {name} {value:g} ({secs:.2f} s)",)
    return ()


def _conflict(result: Any) -> str:
    """The constraints that cannot hold even alone, the joint conflict, the options."""
    alone = result.conflict_alone
    joint = [c for c in result.conflict if c not in alone]
    lines = [
        f"{head}: " + ", ".join(f"`{c}`" for c in names)
        for head, names in (
            ("cannot hold even alone", alone),
            ("conflicting constraints", joint),
            ("conflicting options", result.conflict_options),
        )
        if names
    ]
    return "".join(f"{line}\n" for line in lines)


def _report(args: argparse.Namespace, sla: Any, opts: Any, near: Any, result: Any) -> int:
    from sla_sea.allocator import render_mapping  # noqa: PLC0415
    from sla_sea.allocator.verify import loads, traffic  # noqa: PLC0415
    from sla_sea.atomic import AtomicWriteError, write_atomic  # noqa: PLC0415

    # Stdout carries the mapping alone (`sla allocate ... > mapping.yaml`):
    # every summary, note and explanation goes to stderr.
    out = sys.stderr.write
    gap = "n/a" if result.gap is None else f"{result.gap:.2%}"
    solver = SOLVER_TEXT.get(opts.solver, opts.solver)
    stats = (
        f"solver {solver}, status {result.solver_status}, {result.seconds:.2f} s, "
        f"{result.solves} solve{'s' * (result.solves != 1)}, {result.cuts} cut"
        f"{'s' * (result.cuts != 1)}, gap {gap}"
    )
    if result.sea is None:
        out(f"no mapping: {result.message}\n")
        out(_conflict(result))
        out(f"{stats}\n")
        return 2 if result.status == "error" else 1
    what = OBJECTIVE_TEXT[result.objective]
    value = result.objective_value
    shown = f"{value:g}" if value is not None else "?"
    if result.distance is not None:
        shown = f"{result.distance.moves} moved, {result.distance.flips} order change" + (
            "s" if result.distance.flips != 1 else ""
        )
    header = (
        f"generated by `sla allocate` (sla_sea {__version__}) from {args.model}",
        f"objective: {result.objective} ({what}) = {shown}",
        f"solver: {solver}, {result.status} (solver status {result.solver_status}), "
        f"gap {gap}; verified by the checker",
        *((f"note: {result.message}",) if result.message else ()),
    )
    bounds = _bounds(result)
    text = render_mapping(result.sea, (*header, *bounds))
    if not args.quiet:
        if near is not None:
            out(f"repair of {args.near}: {shown}\n")
            for line in result.moves or ("nothing to change: the mapping already holds",):
                out(f"  - {line}\n")
        load = loads(sla, result.sea)
        for p in result.sea.processors:
            ph = f", phase {p.phase}" if p.phase else ""
            out(
                f"{p.name} (timestep {p.timestep}{ph}, load {load[p.name]:.4g}): "
                f"{', '.join(p.order)}\n"
            )
        used = {p.name for p in result.sea.processors}
        for p in near.processors if near is not None else ():
            if p.name not in used:
                out(f"{p.name}: empty (the repair moved every model away; kept listed)\n")
        n_df = sum(1 for df in sla.dataflows if df.producer != df.consumer)
        out(
            f"traffic: {traffic(sla, result.sea)} of {n_df} dataflows between processors; "
            f"max load {max(load.values(), default=0.0):.4g}\n"
        )
    for line in bounds if not args.quiet else ():
        out(f"{line}\n")
    out(f"{result.status}: {result.objective} ({what}) = {shown}; {stats}\n")
    if result.message:
        out(f"note: {result.message}\n")
    if args.output and args.output != "-":
        try:
            write_atomic(args.output, text)
        except AtomicWriteError as exc:
            sys.stderr.write(f"error: {exc}\n")
            return 2
        if not args.quiet:
            out(f"wrote {args.output}\n")
    else:
        sys.stdout.write(text)
    return 0
