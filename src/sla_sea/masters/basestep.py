"""A master's base step as a user writes it: seconds (``0.01``, ``1e-2``) or with a unit (``10ms``).

The masters' own command lines take seconds (Ecos ``--stepSize 0.01``, FMPy's
``step_size=0.01``); a unit suffix is accepted too. The value is kept exact (a
:class:`~fractions.Fraction` of seconds); a master that computes in floating
point gets ``float()`` of it, which is the double nearest the decimal, as
``strtod`` gives the masters.
"""

from __future__ import annotations

import re
from fractions import Fraction

from sla_sea.importers.units import parse_time

#: Seconds per unit suffix.
SUFFIXES: dict[str, Fraction] = {
    "s": Fraction(1),
    "ms": Fraction(1, 1_000),
    "us": Fraction(1, 1_000_000),
    "µs": Fraction(1, 1_000_000),
    "μs": Fraction(1, 1_000_000),
    "ns": Fraction(1, 1_000_000_000),
}
_FORM = re.compile(r"\s*([0-9.eE+-]+)\s*([a-zµμ]*)\s*\Z")
#: Base steps are refused outside [1 ns, 1e6 s].

EXPECTED = "a positive time in seconds (0.01, 1e-2) or with a unit (10ms, 500us)"


def parse_base_step(text: str) -> Fraction | None:
    """``"0.01"``, ``"10ms"``, ``"10 ms"`` -> seconds; None for anything else (or <= 0).

    The number is read by :func:`~sla_sea.importers.units.parse_time`, which bounds
    its digits and exponent on the text: a 100,000-digit value is refused, not turned
    into a number no message can print.
    """
    match = _FORM.match(text)
    if match is None or match.group(2) not in ("", *SUFFIXES):
        return None
    number = parse_time(match.group(1))
    if not isinstance(number, Fraction) or number <= 0:
        return None
    value = number * SUFFIXES.get(match.group(2), Fraction(1))
    if not Fraction(1, 10**9) <= value <= 10**6:
        return None
    return value
