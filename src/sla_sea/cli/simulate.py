"""``sla simulate MODEL MAPPING --models FILE``: run the implementations under an SEA.

Prints the scenario's step-response figures (P1 to P4) against their
requirements, and exits 0 when all hold, 1 otherwise; scenarios without
requirements print the figures without a verdict. Implementations are imported
only from the module the user names with ``--models``. A run that cannot
finish (a model raised: exit 2; a processor stopped answering or its process
died: exit 4) gives no verdict and leaves no trace file.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Mapping
from types import ModuleType
from typing import Any

from sla_sea.app import load_inputs
from sla_sea.atomic import AtomicWriteError, check_writable
from sla_sea.cli.options import assignment, host_port, port_ref, positive_number
from sla_sea.cli.simulate_failures import clear_trace, shown, stopped, user_failure
from sla_sea.cli.simulate_figures import format_metrics, short_run_warning
from sla_sea.diagnostics import LoadError
from sla_sea.engines.faults import DEFAULT_TIMEOUT, ProcessorLostError
from sla_sea.engines.implementation import ImplementationError, build_implementations, load_module
from sla_sea.engines.inprocess import TICKS_PER_SECOND, Run, simulate
from sla_sea.engines.metrics import Scenario
from sla_sea.fmi.runtime import close_all, find_fmus, seed_initial, with_fmus
from sla_sea.fmi.structure_fmus import StructureFmus, structure_fmus
from sla_sea.loading.suggest import did_you_mean
from sla_sea.model import Sea, Sla, Value
from sla_sea.outcome import EXIT_PROCESSOR, EXIT_USAGE
from sla_sea.render.text import Style

#: How long a run without a scenario lasts (no `--models`, or a module without SCENARIOS).
DEFAULT_SECONDS = 10.0


def add_parser(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser(
        "simulate",
        help="run the model implementations under an SEA",
        description=(
            "Run MODEL's implementations under MAPPING with the SEA step semantics. "
            "Exit codes: 0 the scenario's requirements hold (or it has none), "
            "1 a requirement fails, 2 bad input or a model raised, 3 internal error, "
            "4 a processor stopped answering or its process died."
        ),
    )
    p.add_argument("model", help="the SLA file (model.yaml)")
    p.add_argument("mapping", help="the SEA file (mapping.yaml)")
    p.add_argument(
        "--models",
        default=None,
        help="Python file or module with the implementations (it defines build(sla, *, scenario))",
    )
    p.add_argument(
        "--fmus",
        default=None,
        metavar="DIR|FILE,...",
        help=(
            "run models as FMI 2.0/3.0 co-simulation FMUs: a folder of MODEL.fmu files or a "
            "comma-separated list (needs the `fmi` extra); models without one use --models"
        ),
    )
    p.add_argument(
        "--scenario", type=int, default=None, help="scenario number (module's SCENARIOS)"
    )
    p.add_argument(
        "--duration",
        type=positive_number,
        default=None,
        help=f"logical seconds to run (default: the scenario's, {DEFAULT_SECONDS:g} s without one)",
    )
    p.add_argument(
        "--trace", help="write a CSV trace (t in seconds, one column per output); `-`: stdout"
    )
    p.add_argument(
        "--record",
        type=port_ref,
        action="append",
        default=[],
        metavar="MODEL.PORT",
        help=(
            "output to trace (repeatable; default with --trace: every output; "
            "the scenario's signal is always recorded)"
        ),
    )
    p.add_argument(
        "--engine",
        choices=("inprocess", "mosaik"),
        default="inprocess",
        help="in-process executor (default) or one mosaik process per processor",
    )
    p.add_argument(
        "--address",
        type=assignment("PROCESSOR=HOST:PORT", host_port),
        action="append",
        default=[],
        metavar="PROCESSOR=HOST:PORT",
        help="with --engine mosaik: reach an already running processor at this address",
    )
    p.add_argument(
        "--step-timeout",
        type=positive_number,
        default=None,
        metavar="SECONDS",
        help=(
            "how long a processor may take to answer one request (a step) before "
            f"the run stops as failed, exit 4 (default {DEFAULT_TIMEOUT:g})"
        ),
    )


def _fail(message: str) -> int:
    sys.stderr.write(f"error: {message}\n")
    return 2


def _unknown_name(args: argparse.Namespace, sla: Sla, sea: Sea) -> str | None:
    """The first ``--record`` or ``--address`` naming nothing, said before running."""
    outputs = [f"{m.name}.{p.name}" for m in sla.models for p in m.outputs]
    for ref in args.record:
        if ref not in outputs:
            hint = did_you_mean(ref, outputs)
            return f"`--record {ref}`: `{sla.name}` has no such output" + (
                f"; {hint}" if hint else ""
            )
    processors = [p.name for p in sea.processors]
    for item in args.address:
        name = item.partition("=")[0].strip()
        if name not in processors:
            return f"`--address {item}`: `{sea.name}` has no processor `{name}` (it has " + (
                ", ".join(processors) + ")"
            )
    return None


def _simulate_inprocess(
    sla: Sla,
    sea: Sea,
    module: ModuleType | None,
    fmus: Mapping[str, str],
    *,
    scenario: int | None,
    duration: int,
    record: list[str],
    start_values: Mapping[str, Mapping[str, Value]],
    timeout: float,
) -> Run:
    python = build_implementations(module, sla, scenario=scenario) if module else {}
    impls = with_fmus(sla, python, fmus, start_values=start_values)
    try:
        sla = seed_initial(sla, impls)
        return simulate(sla, sea, impls, duration=duration, record=record, timeout=timeout)
    finally:
        # Every exit, Ctrl-C included: FMU instances and their extracted files.
        close_all(impls.values())


def _simulate_mosaik(
    args: argparse.Namespace,
    sla: Sla,
    fmus: Mapping[str, str],
    found: StructureFmus,
    *,
    scenario: int | None,
    duration: int,
    record: list[str],
) -> Run:
    from sla_sea.engines.mosaik_engine import simulate_mosaik  # noqa: PLC0415

    addresses = dict(a.split("=", 1) for a in args.address)
    return simulate_mosaik(
        args.model,
        args.mapping,
        args.models or "",
        scenario=scenario,
        duration=duration,
        record=record,
        provenance=False,
        addresses=addresses or None,
        timeout=args.step_timeout or DEFAULT_TIMEOUT,
        fmus=fmus,
        start_values=found.start_values,
        sla_override=_seeded(sla, fmus, found.start_values),
    )


def _seeded(
    sla: Sla, fmus: Mapping[str, str], start_values: Mapping[str, Mapping[str, Value]]
) -> Sla | None:
    """For mosaik: the SLA with the FMUs' initialised outputs, read once here."""
    if not fmus:
        return None
    probes = with_fmus(sla, {}, fmus, only=list(fmus), start_values=start_values)
    try:
        return seed_initial(sla, probes)
    finally:
        close_all(probes.values())


def _structure_fmus(model_file: str) -> StructureFmus:
    try:
        return structure_fmus(model_file)
    except (LoadError, OSError, ValueError):
        # The model file loaded already: an unreadable structure here only
        # means that there is no FMU to take from it.
        return StructureFmus()


def _implementations(
    args: argparse.Namespace, found: StructureFmus
) -> tuple[ModuleType | None, dict[str, str], str]:
    """The models module, the FMUs to run (``--models``, ``--fmus``, else ``structure:``'s)
    and where the FMUs come from, as the header says it."""
    if args.models is None and args.fmus is None and not found.fmus:
        msg = "give the implementations: --models FILE, --fmus DIR, or both"
        raise ImplementationError(msg)
    module = load_module(args.models) if args.models is not None else None
    fmus = {m: str(f) for m, f in find_fmus(args.fmus).items()} if args.fmus else {}
    origin = f"from `--fmus {args.fmus}`"
    if not fmus and found.fmus:
        fmus = found.fmus
        origin = "named by the model file's `structure:`"
    return module, fmus, origin


def _duration(args: argparse.Namespace, sla: Sla, scenario: Scenario | None) -> int | str:
    """The run's length in ticks, or what is wrong with ``--duration``."""
    seconds = (
        args.duration
        if args.duration is not None
        else (scenario.duration if scenario else DEFAULT_SECONDS)
    )
    duration = round(seconds * TICKS_PER_SECOND[sla.time_unit])
    if duration < 1:
        return f"`--duration {seconds:g}`: shorter than one tick (1 {sla.time_unit})"
    if scenario is not None and seconds <= scenario.step_time:
        # The figures are measured from the step on: a run that ends first measures nothing.
        return (
            f"`--duration {seconds:g}`: scenario {scenario.number}'s step is at "
            f"{scenario.step_time:g} s, so the run would end before it; give a longer "
            f"`--duration` or leave it out (the scenario runs {scenario.duration:g} s)"
        )
    return duration


def _scenario(
    args: argparse.Namespace, module: ModuleType | None
) -> tuple[Scenario | None, str | None]:
    """The scenario to run (or none), or what is wrong with ``--scenario``."""
    scenarios: Mapping[int, Scenario] = getattr(module, "SCENARIOS", {})
    if args.scenario is not None and module is None:
        return None, (
            f"`--scenario {args.scenario}`: scenarios come from the models module; "
            "give `--models FILE` (its `SCENARIOS`), or leave `--scenario` out"
        )
    if args.scenario is None and not scenarios:
        return None, None
    number = args.scenario if args.scenario is not None else min(scenarios, default=1)
    if scenarios and number not in scenarios:
        return None, (
            f"`--scenario {number}`: unknown scenario; `{args.models}` defines "
            + ", ".join(str(k) for k in sorted(scenarios))
        )
    return scenarios.get(number), None


def run(args: argparse.Namespace) -> int:
    inputs = load_inputs(args.model, [args.mapping])
    sla, (sea,) = inputs.sla, inputs.seas
    found = _structure_fmus(args.model)
    try:
        module, fmus, origin = _implementations(args, found)
    except ImplementationError as exc:
        return _fail(str(exc))
    scenario, problem = _scenario(args, module)
    if problem:
        return _fail(problem)
    duration = _duration(args, sla, scenario)
    if isinstance(duration, str):
        return _fail(duration)
    record = list(args.record)
    if args.trace and not record:
        # A trace without --record holds every output: what one compares with
        # another simulator's trace is rarely known in advance.
        record = [f"{m.name}.{p.name}" for m in sla.models for p in m.outputs]
    if scenario is not None and scenario.signal not in record:
        record.insert(0, scenario.signal)
    problem = _unknown_name(args, sla, sea)
    if problem:
        return _fail(problem)
    number = scenario.number if scenario else args.scenario
    try:
        check_writable(args.trace)  # before the run: its trace would be lost after it
    except AtomicWriteError as exc:
        return _fail(str(exc))
    try:
        removed = args.trace if clear_trace(args.trace) else None
    except OSError as exc:
        return _fail(f"`--trace {args.trace}`: cannot replace the older file: {exc.strerror}")
    try:
        if args.engine == "mosaik":
            result = _simulate_mosaik(
                args, sla, fmus, found, scenario=number, duration=duration, record=record
            )
        else:
            result = _simulate_inprocess(
                sla,
                sea,
                module,
                fmus,
                scenario=number,
                duration=duration,
                record=record,
                start_values=found.start_values,
                timeout=args.step_timeout or DEFAULT_TIMEOUT,
            )
    except ImplementationError as exc:
        return _fail(str(exc))
    except ProcessorLostError as exc:
        return stopped(EXIT_PROCESSOR, exc.describe(shown), removed=removed)
    except Exception as exc:
        message = user_failure(exc, args.engine)
        if message is None:
            raise  # a bug of sla_sea: the CLI's guard makes it exit 3
        return stopped(EXIT_USAGE, message, removed=removed)
    seconds = duration / TICKS_PER_SECOND[sla.time_unit]
    return _report(args, sla, sea, result, scenario, seconds=seconds, fmus=(len(fmus), origin))


def _report(
    args: argparse.Namespace,
    sla: Sla,
    sea: Sea,
    result: Run,
    scenario: Scenario | None,
    *,
    seconds: float,
    fmus: tuple[int, str],
) -> int:
    """The trace, the header and the figures; the exit code of the measured requirements.

    With ``--trace -`` the CSV is the result on stdout, and what a person reads
    goes to stderr.
    """
    people = sys.stderr if args.trace == "-" else sys.stdout
    if args.trace == "-":
        sys.stdout.write(result.to_csv())
    elif args.trace:
        from sla_sea.atomic import write_atomic  # noqa: PLC0415

        try:
            write_atomic(args.trace, result.to_csv())
        except AtomicWriteError as exc:
            return _fail(str(exc))
    n = len(sea.processors)
    count, origin = fmus
    ran = f"; {count} of {len(sla.models)} models as FMUs {origin}" if count else ""
    people.write(
        f"simulated {seconds:g} s of `{sla.name}` on `{sea.name}` "
        f"({n} processor{'s' * (n != 1)}, engine {args.engine}{ran})\n"
    )
    if scenario is None:
        return 0
    warning = short_run_warning(scenario, seconds)
    if warning:
        sys.stderr.write(warning)
    text, ok = format_metrics(scenario, result, seconds, Style(color=people.isatty()))
    people.write(text)
    return 0 if ok else 1
