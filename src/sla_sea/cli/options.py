"""Argparse types that refuse a bad option value before any work is done.

argparse names the option in its message (``argument --duration: expected a
number > 0, got '0'``) and exits 2, so each type only says what is expected
and what it got. Types that check a ``NAME=VALUE`` form return the text
unchanged: the commands split it as before.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the checker's start-up loads no `fractions` (a test pins its modules)
    from fractions import Fraction

#: The masters ``--master`` names: ``sla_sea.masters.MASTERS``, spelt here so that parsing
#: the options loads no importer (a test keeps the two equal).
MASTER_CHOICES = ("libcosim", "ecos", "fmpy")


def _fail(expected: str, text: str) -> argparse.ArgumentTypeError:
    return argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")


def whole(minimum: int) -> Callable[[str], int]:
    """A whole number ``>= minimum``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise _fail(f"a whole number >= {minimum}", text) from None
        if value < minimum:
            raise _fail(f"a whole number >= {minimum}", text)
        return value

    parse.__name__ = "whole number"  # argparse's "invalid <name> value" fallback
    return parse


def positive_number(text: str) -> float:
    """A finite number ``> 0`` (seconds, loads)."""
    try:
        value = float(text)
    except ValueError:
        raise _fail("a number > 0", text) from None
    if not math.isfinite(value) or value <= 0:
        raise _fail("a finite number > 0", text)
    return value


def assignment(what: str, value: Callable[[str], object] | None = None) -> Callable[[str], str]:
    """``NAME=VALUE`` with both sides present (and ``VALUE`` accepted by ``value``).

    ``what`` is the form shown to the user, e.g. ``PROCESSOR=TIMESTEP``.
    """

    def parse(text: str) -> str:
        name, sep, rest = text.partition("=")
        if not sep or not name.strip() or not rest.strip():
            raise _fail(what, text)
        if value is not None:
            try:
                value(rest.strip())
            except (argparse.ArgumentTypeError, ValueError) as exc:
                raise argparse.ArgumentTypeError(f"in {text!r}: {exc}") from None
        return text

    return parse


def name_list(text: str) -> str:
    """``A,B[,C...]``: at least two distinct names (a group of one constrains nothing)."""
    names = [n.strip() for n in text.split(",")]
    if len(names) < 2 or not all(names) or len(set(names)) != len(names):
        raise _fail("two or more distinct model names separated by commas, e.g. A,B", text)
    return text


def port_ref(text: str) -> str:
    """``MODEL.PORT``."""
    model, sep, port = text.partition(".")
    if not sep or not model or not port:
        raise _fail("MODEL.PORT", text)
    return text


def host_port(text: str) -> str:
    """``HOST:PORT`` with a TCP port number."""
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise _fail("HOST:PORT with a port from 1 to 65535", text)
    return text


def base_step(text: str) -> str:
    """A master's base step: seconds (``0.01``) or with a unit (``10ms``); kept as written."""
    # Imported only when the option is given: `sla-check` without it loads no master.
    from sla_sea.masters.basestep import EXPECTED, parse_base_step  # noqa: PLC0415

    if parse_base_step(text) is None:
        raise _fail(EXPECTED, text)
    return text


def step_size(text: str) -> Fraction:
    """``sla import --step-size``: seconds (``0.01``) or with a unit (``10ms``), exact.

    The same form and bounds as a master's base step (a hostile exponent is refused
    before any arithmetic).
    """
    from sla_sea.masters.basestep import EXPECTED, parse_base_step  # noqa: PLC0415

    seconds = parse_base_step(text)
    if seconds is None:
        raise _fail(EXPECTED, text)
    return seconds
