"""The argument parser every command is built on: argparse, minus its start-up tax.

argparse's ``HelpFormatter`` imports :mod:`shutil` for the terminal's width as soon
as the first argument is added, and shutil brings ``bz2``, ``lzma``, ``zlib`` and
``fnmatch`` with it: about 4 ms of a 140 ms check, for one number. The width is
read here the way ``shutil.get_terminal_size`` reads it (``COLUMNS``, then the
terminal of stdout, then 80 columns), with the standard library's ``os`` alone.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any


def terminal_columns() -> int:
    """What ``shutil.get_terminal_size().columns`` gives, without importing shutil."""
    try:
        columns = int(os.environ["COLUMNS"])
    except (KeyError, ValueError):
        columns = 0
    if columns <= 0:
        try:
            columns = os.get_terminal_size(sys.__stdout__.fileno()).columns  # type: ignore[union-attr]
        except (AttributeError, ValueError, OSError):
            columns = 0
    return columns if columns > 0 else 80


class HelpFormatter(argparse.HelpFormatter):
    """argparse's formatter, told the width instead of asking shutil."""

    def __init__(
        self,
        prog: str,
        indent_increment: int = 2,
        max_help_position: int = 24,
        width: int | None = None,
    ) -> None:
        if width is None:
            # argparse keeps two columns free on the right of what shutil reports.
            width = terminal_columns() - 2
        super().__init__(prog, indent_increment, max_help_position, width)


class ArgumentParser(argparse.ArgumentParser):
    """An ``argparse.ArgumentParser`` whose help and messages use :class:`HelpFormatter`."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)
