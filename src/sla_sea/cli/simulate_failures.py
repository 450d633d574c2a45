"""How ``sla simulate`` reports a run that could not finish (``docs/cli.md``).

A model that raised is the user's failure (exit 2, with the model, its
processor, the instant and the place in the user's code); a processor that
died or stopped answering has exit 4. Either way there is no verdict and no
trace file: the trace path is cleared before the run, so that a file there
afterwards is always a complete run's.
"""

from __future__ import annotations

import sys
from pathlib import Path as FsPath

from sla_sea.engines.faults import ModelError, user_place
from sla_sea.optional import MissingDependencyError


def shown(path: str) -> str:
    """A file as the user sees it: relative to the working directory when inside it."""
    full = FsPath(path).resolve()
    try:
        return str(full.relative_to(FsPath.cwd()))
    except ValueError:
        return path


def user_failure(exc: Exception, engine: str) -> str | None:
    """The message for a failure that is the user's, or None for a bug of ``sla_sea``.

    A model that raised while stepping (:class:`ModelError`) or an exception
    raised through the models module's own code (its ``build``) is the models'
    failure (exit 2, said as such); so are the mosaik engine's errors worded
    for the user (an address nobody answers). Anything else is an internal error.
    """
    if isinstance(exc, MissingDependencyError):
        return None  # the CLI's guard says it in one line
    if isinstance(exc, ModelError):
        return exc.describe(shown)
    if user_place(exc.__traceback__, libraries=False) is not None:
        return ModelError.of(exc).describe(shown)
    if engine == "mosaik" and isinstance(exc, RuntimeError | ValueError | OSError):
        return str(exc)
    return None


def clear_trace(trace: str | None) -> bool:
    """Remove an older trace file before the run; whether there was one.

    The trace is written only when the run completes: whatever is at that path
    afterwards is this run's, never an older one passing for it.

    Raises:
        OSError: the file cannot be removed.
    """
    path = FsPath(trace) if trace and trace != "-" else None  # `-`: stdout
    if path is None or not path.is_file():
        return False
    path.unlink()
    return True


def stopped(code: int, message: str, *, removed: str | None) -> int:
    """A run that could not finish: the message, no verdict, no trace file."""
    note = "no verdict, no trace written"
    if removed:
        note += f" (the older `{removed}` was removed)"
    sys.stderr.write(f"error: {message}\nthe run stopped: {note}\n")
    return code
