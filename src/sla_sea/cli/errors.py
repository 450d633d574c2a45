"""What every command does with a failure it did not handle itself.

Exit codes are a contract (``docs/cli.md``, decided in
:mod:`sla_sea.outcome`). A missing optional package is a usage problem
(exit 2, one line naming the extra); any other exception escaping a command is
a bug in ``sla_sea`` (exit 3, one paragraph; ``--debug`` adds the traceback).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence

from sla_sea import __version__
from sla_sea.diagnostics import InputError
from sla_sea.optional import MissingDependencyError
from sla_sea.outcome import EXIT_INTERNAL, EXIT_USAGE

#: The option that turns an internal error's paragraph into a traceback.
DEBUG_FLAG = "--debug"



def add_debug_option(parser: argparse.ArgumentParser) -> None:
    """Every command accepts ``--debug`` (it is read before parsing; see :func:`guarded`)."""
    parser.add_argument(
        DEBUG_FLAG,
        action="store_true",
        help="on an internal error (exit 3), print the traceback",
    )


def internal_error_message(exc: BaseException, *, hint: bool = True) -> str:
    """The one paragraph a user sees for a bug in ``sla_sea``."""
    text = " ".join(str(exc).split())
    what = type(exc).__name__ + (f": {text}" if text else "")
    tail = f"; rerun with {DEBUG_FLAG} for the traceback" if hint else ""
    return f"internal error in sla_sea {__version__}: {what}{tail}\n"


def _render_input_error(exc: InputError) -> str:
    from sla_sea.render.text import Style, render_diagnostics  # noqa: PLC0415

    tty = bool(getattr(sys.stderr, "isatty", lambda: False)())
    style = Style(color=tty and not os.environ.get("NO_COLOR"))
    return render_diagnostics(exc.diagnostics, exc.sources, style) + "\n"


def guarded(run: Callable[[], int], argv: Sequence[str]) -> int:
    """``run()``'s exit code, with every escaping exception mapped to its exit code.

    ``argv`` is scanned for ``--debug`` before parsing, so that a failure
    anywhere (even while building the parsers) honours it. ``SystemExit``
    (argparse's usage errors, ``--help``) becomes its code; bad input files
    (:class:`~sla_sea.diagnostics.InputError`) are rendered with their snippets on stderr
    (exit 2); ``KeyboardInterrupt``
    and ``BrokenPipeError`` are left to the process entry point.
    """
    debug = DEBUG_FLAG in argv
    try:
        return run()
    except SystemExit as exc:
        code = exc.code
        if code is None:
            return 0
        if isinstance(code, int):
            return code
        sys.stderr.write(f"{code}\n")
        return EXIT_USAGE
    except MissingDependencyError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return EXIT_USAGE
    except InputError as exc:
        sys.stderr.write(_render_input_error(exc))
        return EXIT_USAGE
    except (KeyboardInterrupt, BrokenPipeError):
        raise
    except Exception as exc:
        if debug:
            # The interpreter's own printer (in C): the `traceback` module, with
            # `linecache`, `tokenize` and `textwrap`, stays out of every run that works.
            sys.__excepthook__(type(exc), exc, exc.__traceback__)
        sys.stderr.write(internal_error_message(exc, hint=not debug))
        return EXIT_INTERNAL
