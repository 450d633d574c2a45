"""What a renderer is given besides the outcomes, and its protocol.

Every renderer is ``render(outcomes, sources, options) -> str``: the outcome of
each run (:class:`sla_sea.outcome.Outcome`), the texts its diagnostics quote,
and the :class:`RenderOptions`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TypeAlias

from sla_sea.outcome import Outcome


@dataclass(frozen=True, slots=True)
class RenderOptions:
    """What a renderer may be asked besides the outcomes (formats ignore what they lack)."""

    #: ANSI colours (text only; the CLI decides from the terminal and ``NO_COLOR``).
    color: bool = False
    #: Only the summary lines (text only).
    quiet: bool = False


DEFAULT = RenderOptions()

#: ``render(outcomes, sources, options) -> str``; ``sources`` maps file names to the
#: texts the diagnostics quote.
Renderer: TypeAlias = Callable[[Sequence[Outcome], Mapping[str, str], RenderOptions], str]
