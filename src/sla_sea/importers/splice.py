"""Editing one attribute value of an XML document in place, in the document's own style.

Two pure helpers for writing step sizes back (``writeback.py``): where an
attribute's value lies in a start tag (byte offsets, quotes respected: ``>`` is
legal inside an attribute value), and a time written the way the value it
replaces was written (``0.05`` -> ``0.06``, ``5e-2`` -> ``6e-2``, ``0.050`` ->
``0.060``). Every other byte of the document stays as it was.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from decimal import Decimal
from fractions import Fraction

_SPACE = b" \t\r\n"
_NUMBER = re.compile(
    r"(?P<lead>\s*)(?P<sign>\+?)(?P<int>\d*)(?P<dot>\.?)(?P<frac>\d*)"
    r"(?:(?P<e>[eE])(?P<esign>[+-]?)(?P<exp>\d+))?(?P<trail>\s*)\Z"
)


@dataclass(frozen=True, slots=True)
class Attribute:
    """An attribute of a start tag: its name as written, and its value's byte span."""

    name: str
    start: int
    end: int

    @property
    def local(self) -> str:
        return self.name.rpartition(":")[2]


@dataclass(frozen=True, slots=True)
class StartTag:
    """A start tag's attributes, and where a new attribute would go (after the last one)."""

    attributes: tuple[Attribute, ...]
    insert_at: int

    def find(self, local: str) -> Attribute | None:
        return next((a for a in self.attributes if a.local == local), None)


def start_tag(data: bytes, offset: int) -> StartTag | None:
    """The start tag at ``offset`` (its ``<``), or None if it does not read as one."""
    if data[offset : offset + 1] != b"<":
        return None
    i = offset + 1
    while i < len(data) and data[i] not in _SPACE and data[i : i + 1] not in (b"/", b">"):
        i += 1
    insert_at = i
    found: list[Attribute] = []
    while True:
        while i < len(data) and data[i] in _SPACE:
            i += 1
        if i >= len(data):
            return None
        if data[i : i + 1] in (b"/", b">"):
            return StartTag(tuple(found), insert_at)
        name_start = i
        while i < len(data) and data[i] not in _SPACE and data[i : i + 1] != b"=":
            i += 1
        name = data[name_start:i].decode("ascii", "replace")
        while i < len(data) and data[i] in _SPACE:
            i += 1
        if data[i : i + 1] != b"=":
            return None
        i += 1
        while i < len(data) and data[i] in _SPACE:
            i += 1
        quote = data[i : i + 1]
        if quote not in (b'"', b"'"):
            return None
        end = data.find(quote, i + 1)
        if end < 0:
            return None
        found.append(Attribute(name, i + 1, end))
        i = end + 1
        insert_at = i


def _decimal(value: Fraction, digits: int) -> str:
    """``value`` (a terminating decimal) with at least ``digits`` after the point."""
    needed = 0
    while (value * 10**needed).denominator != 1:
        needed += 1
    places = max(needed, digits)
    scaled = value * 10**places
    return f"{Decimal(scaled.numerator).scaleb(-places):f}"


def styled(seconds: Fraction, original: str | None) -> str:
    """``seconds`` written like ``original`` (its exponent, decimals, padding); plain if none."""
    m = _NUMBER.match(original or "")
    if original is None or m is None or not (m["int"] or m["frac"]):
        return _decimal(seconds, 0)
    lead, trail = m["lead"], m["trail"]
    digits = len(m["frac"]) if m["dot"] else 0
    if m["e"]:
        exp = int(m["esign"] + m["exp"])
        mantissa_was = Fraction(Decimal(f"{m['int'] or 0}.{m['frac'] or 0}"))
        if 1 <= mantissa_was < 10:
            # A normalised mantissa stays normalised: 5e-2 -> 6e-2, 1.5e0, not 150e-2.
            exp = 0
            while seconds / Fraction(10) ** exp >= 10:
                exp += 1
            while seconds / Fraction(10) ** exp < 1:
                exp -= 1
        mantissa = _decimal(seconds / Fraction(10) ** exp, digits)
        sign = "-" if exp < 0 else ("+" if m["esign"] == "+" else "")
        if m["dot"] and "." not in mantissa:
            mantissa += "."
        body = f"{mantissa}{m['e']}{sign}{abs(exp):0{len(m['exp'])}d}"
    else:
        body = _decimal(seconds, digits)
        if m["dot"] and "." not in body:
            body += "."
    if not m["int"] and body.startswith("0."):
        body = body[1:]
    return f"{lead}{m['sign']}{body}{trail}"
