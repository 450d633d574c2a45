"""``sla-check --chains [PATH]``: the chain figures of every path, or of one."""

from __future__ import annotations

import argparse
import os
from dataclasses import replace

from sla_sea.analysis.chains import ChainMetrics, chain_metrics
from sla_sea.diagnostics import AnalysisLimitError, Diagnostic, LoadError
from sla_sea.model import Path
from sla_sea.outcome import Outcome
from sla_sea.render.chains import chain_table
from sla_sea.source import Span


def add_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--chains",
        nargs="?",
        const="",
        default=None,
        metavar="PATH",
        help=(
            "also print the data ages and reaction times of every path of the report, "
            'or of PATH (e.g. --chains "A -> B -> C")'
        ),
    )


def prepare_argv(argv: list[str]) -> list[str]:
    """``--chains`` without a path: keep it from taking the next file name as its value.

    ``sla-check --chains model.yaml mapping.yaml`` would parse ``model.yaml``
    as the option's value; a path has an arrow, a file name does not. A word that
    is neither (``--chains A``) stays the value, so that the path reader says what
    is wrong with it instead of argparse calling it an extra file.
    """
    out = list(argv)
    for i, arg in enumerate(out):
        if arg == "--chains" and (i + 1 == len(out) or _file_like(out[i + 1])):
            out[i] = "--chains="
    return out


def _file_like(word: str) -> bool:
    if "->" in word:
        return False
    return word.startswith("-") or word.endswith((".yaml", ".yml")) or os.path.exists(word)


def with_chains(
    outcomes: list[Outcome], path_text: str, max_instances: int
) -> tuple[list[Outcome], list[Diagnostic]]:
    """Each outcome with the chain figures of its paths (or of ``path_text``)."""
    from sla_sea.loader import parse_path  # noqa: PLC0415 - only with --chains

    out: list[Outcome] = []
    errors: list[Diagnostic] = []
    for o in outcomes:
        if o.report is None:
            out.append(o)
            continue
        sla, sea = o.report.sla, o.report.sea
        paths: list[Path]
        if path_text:
            try:
                paths = [parse_path(path_text, sla, Span.point("--chains"))]
            except LoadError as exc:
                errors.extend(exc.diagnostics)
                return outcomes, errors
        else:
            paths = [p.path for p in o.report.paths]
        items: list[tuple[str, ChainMetrics]] = []
        for path in paths:
            try:
                metrics = chain_metrics(sla, sea, path, max_instances=max_instances)
            except AnalysisLimitError as exc:
                errors.append(exc.diagnostic)
                continue
            items.append((path.label, metrics))
        out.append(replace(o, chains=tuple(items)))
    return out, errors


def chains_text(outcomes: list[Outcome]) -> str:
    """The ``--chains`` section of the text report."""
    parts: list[str] = []
    for o in outcomes:
        if o.report is None or not o.chains:
            continue
        unit = o.report.sla.time_unit
        parts.append(f"\nchain figures of {o.mapping_file} (in {unit}; job chains [from, to])")
        parts.extend(chain_table(o.chains))
    return "\n".join(parts) + ("\n" if parts else "")
