"""What one check run ends in, and the exit code it earns (``docs/cli.md``).

An :class:`Outcome` is what one (model, mapping) run produced: a report, or
the input errors that prevented it. The exit-code policy of every command
lives here too: 0 every constraint holds, 1 a constraint is violated, 2 bad
input or usage, 3 an internal error, 4 a run stopped because a processor
stopped answering or its process died (``sla simulate``). 1 means a violation
and nothing else, so only :func:`outcome_code` returns it. The command line and the reports
that state the code (JSON, HTML) both read it here, below both of them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from sla_sea.diagnostics import Diagnostic, Severity

if TYPE_CHECKING:
    from sla_sea.analysis.chains import ChainMetrics
    from sla_sea.analysis.report import Report


@dataclass(frozen=True, slots=True)
class Outcome:
    """The result for one (model, mapping) pair: exactly one of report or errors."""

    model_file: str
    mapping_file: str
    report: Report | None
    errors: tuple[Diagnostic, ...] = ()
    #: ``sla-check --chains``: (path label, figures) of the paths asked for.
    chains: tuple[tuple[str, ChainMetrics], ...] = ()
    #: The model file itself failed to load: the mapping was not even read.
    model_failed: bool = False

    @property
    def diagnostics(self) -> tuple[Diagnostic, ...]:
        return self.report.diagnostics if self.report is not None else self.errors


EXIT_OK = 0
EXIT_VIOLATED = 1
EXIT_USAGE = 2
EXIT_INTERNAL = 3
#: A run stopped: a processor did not answer in time or (mosaik) its process
#: died or closed its connection. Never a verdict (that would be 0 or 1).
EXIT_PROCESSOR = 4


def outcome_code(outcome: Outcome, *, strict: bool = False) -> int:
    """The exit code of one run; ``strict``: a warning fails it too."""
    if outcome.report is None:
        return EXIT_USAGE
    diags = outcome.report.diagnostics
    if any(d.code == "E304" for d in diags):  # an analysis refused by a limit: a usage problem
        return EXIT_USAGE
    if not outcome.report.ok:
        return EXIT_VIOLATED
    if strict and any(d.severity is Severity.WARNING for d in diags):
        return EXIT_VIOLATED
    return EXIT_OK
