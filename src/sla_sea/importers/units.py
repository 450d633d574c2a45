"""Exact times: XML ``xs:double`` seconds -> :class:`Fraction` -> integer ticks.

Step sizes such as ``0.1`` have no exact binary float, and a checker that
rounds would check a system nobody runs. Every time is parsed with
:mod:`decimal` into a :class:`~fractions.Fraction` of seconds, and converted to
the coarsest unit of :data:`sla_sea.model.TIME_UNITS` in which every time is
an integer; a time no unit down to ``ns`` represents is an error.

The text comes from files nobody here wrote, so it is checked lexically before
any arithmetic: exact arithmetic on ``1e-99999999`` (a fraction with a
hundred-million-digit denominator) would take minutes, and a 100,000-digit
mantissa would exceed Python's integer-conversion guard. A time needs far less
than the bounds below: 64-bit logical time in nanoseconds has 19 digits.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from decimal import Decimal
from fractions import Fraction
from typing import Final

from sla_sea.model import TIME_UNITS

#: Ticks per second of each unit.
PER_SECOND: dict[str, int] = {"s": 1, "ms": 1_000, "us": 1_000_000, "ns": 1_000_000_000}
#: Most digits in a time's mantissa (``0.033333333333333333`` has 18; a double's exact
#: expansion needs at most 767, but no tool writes that, and 64 is "far past" any time).
MAX_DIGITS: Final = 64
#: Largest decimal exponent, in magnitude (``1e-9`` is a nanosecond, ``1e18`` s 30 Gyears).
MAX_EXPONENT: Final = 64
#: Largest time in seconds: the 64-bit logical time of the YAML files.
MAX_SECONDS: Final = 2**63 - 1
_NUMBER = re.compile(r"\s*([+-]?)(\d*)(?:\.(\d*))?(?:[eE]([+-]?\d+))?\s*\Z")


def parse_time(text: str) -> Fraction | str:
    """``"2e-2"`` -> ``Fraction(1, 50)``; for bad text, the reason as a phrase.

    Bounded in time and memory whatever the text: the mantissa's digits and the
    exponent are checked on the text before any conversion.
    """
    match = _NUMBER.match(text) if len(text) <= 4 * MAX_DIGITS else None
    if match is None:
        digits = sum(ch.isdigit() for ch in text)
        if digits > MAX_DIGITS:
            return f"it has {digits} digits, more than a time needs ({MAX_DIGITS})"
        return "it is not a decimal number"
    sign, whole, fraction, exponent = match.groups()
    fraction = fraction or ""
    if not whole and not fraction:
        return "it is not a decimal number"
    if len(whole) + len(fraction) > MAX_DIGITS:
        return f"it has {len(whole) + len(fraction)} digits, more than a time needs ({MAX_DIGITS})"
    power = 0
    if exponent is not None:
        if len(exponent.lstrip("+-").lstrip("0")) > 4 or abs(int(exponent)) > MAX_EXPONENT:
            return f"its exponent is far outside what a time needs (at most {MAX_EXPONENT})"
        power = int(exponent)
    shift = power - len(fraction)
    mantissa = int(whole + fraction or "0") * (-1 if sign == "-" else 1)
    value = Fraction(mantissa * 10**shift) if shift >= 0 else Fraction(mantissa, 10**-shift)
    if abs(value) > MAX_SECONDS:
        return "it is larger than 2**63 - 1 seconds"
    return value


def parse_seconds(text: str) -> Fraction | None:
    """``"2e-2"`` -> ``Fraction(1, 50)``; None for text that is not a time (:func:`parse_time`)."""
    value = parse_time(text)
    return value if isinstance(value, Fraction) else None


def quote(text: str, width: int = 24) -> str:
    """``text`` for a message, cut to ``width`` characters (a hostile value can be huge)."""
    text = text.strip()
    if len(text) <= width:
        return text
    return f"{text[:width]}... ({len(text)} characters)"


def to_ticks(seconds: Fraction, unit: str) -> int | None:
    """``seconds`` as an integer count of ``unit``, or None when it is not one."""
    ticks = seconds * PER_SECOND[unit]
    return ticks.numerator if ticks.denominator == 1 else None


def coarsest_unit(times: Iterable[Fraction]) -> str | None:
    """The coarsest unit in which every time is an integer; None if not even ``ns``."""
    values = list(times)
    for unit in TIME_UNITS:
        if all(to_ticks(v, unit) is not None for v in values):
            return unit
    return None


def show(seconds: Fraction) -> str:
    """A time for a message: ``0.02 s``, exactly (``1/3 s`` if it has no decimal form)."""
    for digits in range(19):
        scale, left = divmod(10**digits, seconds.denominator)
        if not left:
            return f"{Decimal(seconds.numerator * scale).scaleb(-digits):f} s"
    if seconds.denominator > 10**18:
        return f"about {float(seconds):.3g} s"
    return f"{seconds} s"
