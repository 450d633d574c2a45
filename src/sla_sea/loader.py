"""The input boundary: ``model.yaml`` -> :class:`Sla`, ``mapping.yaml`` -> :class:`Sea`.

This module and the package behind it, ``sla_sea.loading``, are the only code
that interprets the YAML tree (``docs/format.md`` describes the contract). It
validates everything once, so that downstream code can trust the model's
invariants (``sla_sea.model``), and it reports every problem it can find in a
file in one :class:`~sla_sea.diagnostics.LoadError` rather than stopping at the
first: a broken model is skipped but the others are still checked, and
references to it are not reported again.

This module is the public façade; each job lives in ``sla_sea.loading``:

- ``loading.reporter``: collecting a file's diagnostics and wording their messages;
- ``loading.files``: :class:`LoadLimits`, :func:`read_bounded`, reading a file and
  parsing its text into the YAML tree (``loading.yamlnodes``, ``yamlbuild``, ``yamlread``);
- ``loading.fields``: typed field readers shared by both files, in the contract's words;
- ``loading.endpoints``: dataflow strings, and the graph of models names resolve on;
- ``loading.paths``: path strings and lists, resolved hop by hop on that graph;
- ``loading.sla_file``: the model file (SLA), one module per section (``sla_models``,
  ``sla_dataflows``, ``sla_constraints``, ``sla_coincidence``) over ``sla_reader``;
- ``loading.sea_file``: the mapping file (SEA), checked against its SLA.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

from sla_sea.diagnostics import LoadError
from sla_sea.loading.endpoints import Graph
from sla_sea.loading.files import LoadLimits, bulk_allocation, parse, read_file
from sla_sea.loading.paths import PathReader
from sla_sea.loading.reporter import Reporter
from sla_sea.loading.sea_file import MINIMAL_SEA, SeaLoader
from sla_sea.loading.sla_file import MINIMAL_SLA, SlaLoader
from sla_sea.model import Path, Sea, Sla
from sla_sea.source import Span

if TYPE_CHECKING:
    # Only a `structure:` model loads the masters.
    from sla_sea.masters.plan import MasterChoice

__all__ = [
    "LoadLimits",
    "load_sea",
    "load_sea_text",
    "load_sla",
    "load_sla_text",
    "parse_path",
    "read_source",
]


def load_sla_text(
    text: str,
    file: str = "<model>",
    *,
    limits: LoadLimits = LoadLimits(),
    master: MasterChoice | None = None,
) -> Sla:
    """Read an SLA (a model file) from ``text``; spans name ``file``.

    ``master`` (``sla-check --master``) overrides the model file's ``master:`` and
    ``base_step:`` for a ``structure:`` model.

    Raises:
        LoadError: listing every problem found in the text.
    """
    with bulk_allocation():
        root, report = parse(text, file, limits, MINIMAL_SLA)
        reader = SlaLoader(report, file, limits, master)
        sla = reader.load(root)
    if sla is None or report.diagnostics:
        raise LoadError(report.diagnostics, reader.sources)
    return sla


def load_sea_text(
    text: str, sla: Sla, file: str = "<mapping>", *, limits: LoadLimits = LoadLimits()
) -> Sea:
    """Read an SEA (a mapping file) for ``sla`` from ``text``; spans name ``file``.

    Raises:
        LoadError: listing every problem found in the text.
    """
    with bulk_allocation():
        root, report = parse(text, file, limits, MINIMAL_SEA)
        sea = SeaLoader(report, file, sla).load(root)
    if sea is None or report.diagnostics:
        raise LoadError(report.diagnostics)
    return sea


def read_source(
    path: str | os.PathLike[str], *, limits: LoadLimits = LoadLimits()
) -> tuple[str, str]:
    """The file's name as given and its text, read once within ``limits``.

    Callers that also quote the text (the CLI's snippets) load it with
    :func:`load_sla_text` / :func:`load_sea_text` instead of reading it twice.

    Raises:
        LoadError: the file is missing, unreadable, too large or not UTF-8 (E100, E107).
    """
    return read_file(path, limits)


def load_sla(
    path: str | os.PathLike[str],
    *,
    limits: LoadLimits = LoadLimits(),
    master: MasterChoice | None = None,
) -> Sla:
    """Read the SLA in the model file at ``path`` (named in spans exactly as given).

    Raises:
        LoadError: the file cannot be read, or lists every problem found in it.
    """
    file, text = read_file(path, limits)
    return load_sla_text(text, file, limits=limits, master=master)


def load_sea(path: str | os.PathLike[str], sla: Sla, *, limits: LoadLimits = LoadLimits()) -> Sea:
    """Read the SEA in the mapping file at ``path``, checked against ``sla``.

    Raises:
        LoadError: the file cannot be read, or lists every problem found in it.
    """
    file, text = read_file(path, limits)
    return load_sea_text(text, sla, file, limits=limits)


def parse_path(text: str, sla: Sla, span: Span, *, simple: bool = False) -> Path:
    """Resolve a path written as ``A -> B.x -> C`` against ``sla``'s dataflows.

    ``span`` is where the text was written (e.g. a command-line option); when
    it starts the text on one line, diagnostics point at the offending step.
    With ``simple``, a path that visits a model twice is refused, as in a
    constraint.

    Raises:
        LoadError: the path cannot be read or resolved.
    """
    report = Reporter()
    single_line = "\n" not in text and span.line == span.end_line
    point_or_exact = span.end_column == span.column or span.end_column - span.column == len(text)

    def locate(start: int, end: int) -> Span:
        if single_line and point_or_exact:
            col = span.column + start
            return Span(span.file, span.line, col, span.line, span.column + max(end, start + 1))
        return span

    path = PathReader(report, Graph.of_sla(sla)).text(text, locate, span, simple=simple)
    if path is None:
        if not report.diagnostics:  # pragma: no cover - every failure reports
            report.error("E207", f"invalid path `{text}`", span)
        raise LoadError(report.diagnostics)
    return path
