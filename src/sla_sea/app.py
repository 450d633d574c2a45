"""The application layer: how every command reads its input files.

Each file is read once, and the text that is parsed is the text that the
diagnostics quote, so every command reports bad input the same way (snippets,
on stderr, exit 2: the CLI's guard renders :class:`InputError`).
:func:`run_check` is the use case of ``sla check``: its report lists input
errors per mapping, so it returns them as outcomes instead of raising.
Commands that run user code (``sla simulate``) report an exception raised
in that code as the user's, never as bad input nor as an internal error.
:func:`load_allocation` adds ``sla allocate``'s options file, read the same way.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from sla_sea.analysis.checker import CheckOptions, check
from sla_sea.diagnostics import Diagnostic, InputError, Label, LoadError, Severity
from sla_sea.loader import LoadLimits, load_sea_text, load_sla_text, read_source
from sla_sea.model import Sea, Sla
from sla_sea.outcome import MASTER_SEA, Outcome

if TYPE_CHECKING:
    from sla_sea.allocator.config import AllocationOptions
    from sla_sea.masters.plan import MasterChoice


@dataclass(frozen=True, slots=True)
class Inputs:
    """A loaded SLA and its SEAs, with the texts they were read from."""

    sla: Sla
    seas: tuple[Sea, ...]
    sources: Mapping[str, str]


def _reader(sources: dict[str, str], limits: LoadLimits) -> Callable[[str], tuple[str, str]]:
    """Reads a file once and keeps the text its diagnostics will quote in ``sources``."""

    def read(path: str) -> tuple[str, str]:
        file, text = read_source(path, limits=limits)
        # Positions are counted after the parser drops a UTF-8 BOM: quote the same text.
        sources[file] = text.removeprefix("\ufeff")
        return file, text

    return read


def load_inputs(
    model: str,
    mappings: Sequence[str] = (),
    *,
    limits: LoadLimits | None = None,
    master: MasterChoice | None = None,
) -> Inputs:
    """Read and load ``model`` and each of ``mappings`` (checked against it).

    ``master`` (``--master``) overrides the model file's master. Without
    mappings, :func:`master_sea` gives the SEA of that master.

    Raises:
        InputError: every problem of the model, or of every mapping, at once.
    """
    limits = limits or LoadLimits()
    sources: dict[str, str] = {}
    read = _reader(sources, limits)
    try:
        file, text = read(model)
        sla = load_sla_text(text, file, limits=limits, master=master)
    except LoadError as exc:
        # The configuration a `structure:` imports is quoted too (secondary labels).
        raise InputError(exc.diagnostics, {**sources, **exc.sources}) from None
    seas: list[Sea] = []
    problems: list[Diagnostic] = []
    for m in mappings:
        try:
            file, text = read(m)
            seas.append(load_sea_text(text, sla, file, limits=limits))
        except LoadError as exc:
            problems.extend(exc.diagnostics)
    if problems:
        raise InputError(problems, sources)
    return Inputs(sla, tuple(seas), sources)


def load_allocation(
    model: str, near: str | None, config: str | None, *, limits: LoadLimits | None = None
) -> tuple[Inputs, AllocationOptions | None]:
    """``sla allocate``'s inputs: the model, the mapping to repair, the options file.

    Raises:
        InputError: every problem of the options file and of the model (or the
            mapping) at once.
    """
    # The allocator's options: only `sla allocate` pays for importing them.
    from sla_sea.loading.allocation_file import load_options_text  # noqa: PLC0415

    limits = limits or LoadLimits()
    sources: dict[str, str] = {}
    problems: list[Diagnostic] = []
    try:
        inputs: Inputs | None = load_inputs(model, [near] if near else [], limits=limits)
    except InputError as exc:
        inputs, problems, sources = None, list(exc.diagnostics), dict(exc.sources)
    options = None
    if config is not None:
        # With the SLA loaded, a pinned or grouped model it lacks is located too.
        models = inputs.sla.model_names if inputs is not None else None
        try:
            file, text = _reader(sources, limits)(config)
            options = load_options_text(text, file, limits=limits, models=models)
        except LoadError as exc:
            problems.extend(exc.diagnostics)
    if inputs is None or problems:
        raise InputError(problems, {**sources, **(inputs.sources if inputs else {})})
    return inputs, options


def run_check(
    model: str,
    mappings: Sequence[str],
    options: CheckOptions | None = None,
    limits: LoadLimits | None = None,
    master: MasterChoice | None = None,
) -> tuple[list[Outcome], dict[str, str]]:
    """Load and check; every input problem becomes an outcome, never an exception.

    Returns the outcomes (one per mapping, in order) and the texts the
    diagnostics quote. A broken model fails every mapping with its errors.
    Without mappings, the SEA of the model's master is checked (``master``, the
    model file's ``master:``, or the default master of its configuration).
    """
    limits = limits or LoadLimits()
    sources: dict[str, str] = {}
    read = _reader(sources, limits)
    labels = list(mappings) or [MASTER_SEA]
    try:
        file, text = read(model)
        sla = load_sla_text(text, file, limits=limits, master=master)
    except LoadError as exc:
        sources.update(exc.sources)
        failed = [Outcome(model, m, None, exc.diagnostics, model_failed=True) for m in labels]
        return failed, sources
    sources.update(sla.sources)
    if not mappings:
        return [_master_outcome(model, sla, options)], sources
    outcomes: list[Outcome] = []
    for m in mappings:
        try:
            file, text = read(m)
            sea = load_sea_text(text, sla, file, limits=limits)
        except LoadError as exc:
            outcomes.append(Outcome(model, m, None, exc.diagnostics))
            continue
        outcomes.append(Outcome(model, m, check(sla, sea, options=options or CheckOptions())))
    return outcomes, sources


def _no_master(sla: Sla) -> Diagnostic:
    return Diagnostic(
        "E128",
        f"no mapping file is given, and no master runs the model of `{sla.file}`",
        Severity.ERROR,
        Label(sla.span, "no mapping, no master") if sla.span else None,
        help="give a mapping file, or name the master that runs the configuration"
        " (`--master ecos`, or `master:` beside `structure:`)",
    )


def master_sea(inputs: Inputs) -> Sea:
    """The SEA that the master of ``inputs.sla`` executes (a command given no mapping).

    Raises:
        InputError: no master runs the model (E128).
    """
    if inputs.sla.execution is None:
        raise InputError([_no_master(inputs.sla)], inputs.sources)
    return inputs.sla.execution.sea


def _master_outcome(model: str, sla: Sla, options: CheckOptions | None) -> Outcome:
    """The check of the SEA that ``sla``'s master executes, or why there is none."""
    execution = sla.execution
    if execution is None:
        return Outcome(model, MASTER_SEA, None, (_no_master(sla),))
    report = check(sla, execution.sea, options=options or CheckOptions())
    return Outcome(model, f"master {execution.label}", report)
