"""Collecting a file's diagnostics, and the small helpers that word their messages."""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Sequence
from dataclasses import replace
from typing import Final

from sla_sea.diagnostics import Diagnostic, Label
from sla_sea.source import Span

#: How many names a message lists before "and N more".
_LIST_LIMIT: Final = 8
#: How many consequences one error lists as notes before "and N more".
_CONSEQUENCE_LIMIT: Final = 5


def code(text: str) -> str:
    return f"`{text}`"


def names(names: Sequence[str], limit: int = _LIST_LIMIT) -> str:
    shown = ", ".join(f"`{n}`" for n in names[:limit])
    rest = len(names) - limit
    return shown + (f" and {rest} more" if rest > 0 else "")


def point(span: Span) -> Span:
    return Span.point(span.file, span.line, span.column)


class Reporter:
    """Collects diagnostics for one file.

    An error can have consequences: a dataflow that fails to load leaves the
    paths that use it without a hop, a misspelt name is misspelt again further
    on. Those are notes on the error that causes them (:meth:`consequence`,
    :meth:`error_once`), never errors of their own, so that the count of
    errors is the count of things to fix.
    """

    def __init__(self) -> None:
        self.diagnostics: list[Diagnostic] = []
        self._consequences: dict[int, int] = {}
        self._first: dict[Hashable, int] = {}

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
    ) -> int:
        """Add an error; returns its index, for :meth:`consequence`."""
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
        return len(self.diagnostics) - 1

    def consequence(self, cause: int, note: str) -> None:
        """Say ``note`` on the error at index ``cause`` (at most a few, then how many more)."""
        seen = self._consequences.get(cause, 0) + 1
        self._consequences[cause] = seen
        d = self.diagnostics[cause]
        if seen <= _CONSEQUENCE_LIMIT:
            self.diagnostics[cause] = replace(d, notes=(*d.notes, note))
            return
        extra = seen - _CONSEQUENCE_LIMIT
        # The count note is the last one once it exists: it is updated in place.
        kept = d.notes if extra == 1 else d.notes[:-1]
        more = f"and {extra} more place{'s' * (extra != 1)} like these"
        self.diagnostics[cause] = replace(d, notes=(*kept, more))

    def error_once(
        self,
        key: Hashable,
        code: str,
        message: str,
        span: Span,
        label: str = "",
        *,
        help: str | None = None,
    ) -> int:
        """An error the first time ``key`` goes wrong; a note on that first error afterwards."""
        first = self._first.get(key)
        if first is None:
            first = self.error(code, message, span, label, help=help)
            self._first[key] = first
            return first
        self.consequence(first, f"the same name is written at line {span.line} too")
        return first

    @property
    def count(self) -> int:
        return len(self.diagnostics)
