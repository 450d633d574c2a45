"""Collecting a file's diagnostics, and the small helpers that word their messages."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Final

from sla_sea.diagnostics import Diagnostic, Label
from sla_sea.source import Span

#: How many names a message lists before "and N more".
_LIST_LIMIT: Final = 8


def code(text: str) -> str:
    return f"`{text}`"


def names(names: Sequence[str], limit: int = _LIST_LIMIT) -> str:
    shown = ", ".join(f"`{n}`" for n in names[:limit])
    rest = len(names) - limit
    return shown + (f" and {rest} more" if rest > 0 else "")


def point(span: Span) -> Span:
    return Span.point(span.file, span.line, span.column)


class Reporter:
    """Collects diagnostics for one file."""

    def __init__(self) -> None:
        self.diagnostics: list[Diagnostic] = []

    def error(
        self,
        code: str,
        message: str,
        span: Span,
        label: str = "",
        *,
        help: str | None = None,
        secondary: Iterable[Label] = (),
        notes: Iterable[str] = (),
    ) -> None:
        self.diagnostics.append(
            Diagnostic(
                code=code,
                message=message,
                primary=Label(span, label),
                secondary=tuple(secondary),
                notes=tuple(notes),
                help=help,
            )
        )

    @property
    def count(self) -> int:
        return len(self.diagnostics)
