"""Atomic file writes: a temporary file in the same directory, then a rename.

An interrupted run leaves the previous file intact, never a half-written one.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path as FsPath


class AtomicWriteError(Exception):
    """The file cannot be written (permissions, missing directory, full disk)."""


def write_atomic(path: str | os.PathLike[str], data: str | bytes) -> None:
    """Write ``data`` to ``path`` so that readers see the old or the new file, never a mix.

    Raises:
        AtomicWriteError: the directory is missing or not writable, or the write fails.
    """
    target = FsPath(path)
    directory = target.parent if str(target.parent) else FsPath()
    payload = data.encode("utf-8") if isinstance(data, str) else data
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=directory)
    except OSError as exc:
        msg = f"cannot write `{target}`: {exc.strerror or exc}"
        raise AtomicWriteError(msg) from exc
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(payload)
            fh.flush()
            os.fsync(fh.fileno())
        if target.exists():
            # Keep the permissions of the file being replaced.
            os.chmod(tmp, target.stat().st_mode & 0o7777)
        else:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except OSError as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        msg = f"cannot write `{target}`: {exc.strerror or exc}"
        raise AtomicWriteError(msg) from exc
    except BaseException:
        # Interrupted (e.g. Ctrl-C): the old file stays, the temporary goes.
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
