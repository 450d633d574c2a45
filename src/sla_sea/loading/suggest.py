"""Did-you-mean suggestions for misspelt keys and names.

Typos are the most common input error, and a message that names the intended
word saves the user a trip to the documentation. Matching is difflib's ratio,
after an exact case-insensitive match (``Period`` is surely ``period``).
"""

from __future__ import annotations

from collections.abc import Iterable

#: Below this similarity a suggestion is more likely to confuse than help.
CUTOFF = 0.6


def closest(word: str, candidates: Iterable[str], *, cutoff: float = CUTOFF) -> str | None:
    """The candidate most similar to ``word``, or ``None`` if none is close."""
    pool = [c for c in candidates if c != word]
    lowered = word.lower()
    for c in pool:
        if c.lower() == lowered:
            return c
    # difflib is loaded by the first misspelt name: input that loads cleanly,
    # the usual case, never needs it.
    import difflib  # noqa: PLC0415

    matches = difflib.get_close_matches(word, pool, n=1, cutoff=cutoff)
    return matches[0] if matches else None


def did_you_mean(word: str, candidates: Iterable[str]) -> str | None:
    """``did you mean `x`?`` for the closest candidate, or ``None``."""
    match = closest(word, candidates)
    return f"did you mean `{match}`?" if match is not None else None


class Suggester:
    """Suggestions from one fixed set of candidates, cached per word.

    A model with thousands of names can misspell the same reference many
    times; each distinct word is compared against the candidates only once.
    """

    __slots__ = ("_cache", "_candidates")

    def __init__(self, candidates: Iterable[str]) -> None:
        self._candidates = tuple(candidates)
        self._cache: dict[str, str | None] = {}

    def closest(self, word: str) -> str | None:
        """The candidate most similar to ``word``, or ``None``."""
        if word not in self._cache:
            self._cache[word] = closest(word, self._candidates)
        return self._cache[word]

    def did_you_mean(self, word: str) -> str | None:
        """``did you mean `x`?`` or ``None``."""
        match = self.closest(word)
        return f"did you mean `{match}`?" if match is not None else None
