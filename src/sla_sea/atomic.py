"""Atomic file writes: a temporary file in the same directory, then a rename.

An interrupted run leaves the previous file intact, never a half-written one.
A failed write says why the *target* cannot be written (its folder is missing,
it is a folder, its folder takes no new file...), not what happened to the
temporary file, whose name the user never typed.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile
from pathlib import Path as FsPath


class AtomicWriteError(Exception):
    """The file cannot be written (permissions, missing directory, full disk)."""


def write_atomic(path: str | os.PathLike[str], data: str | bytes) -> None:
    """Write ``data`` to ``path`` so that readers see the old or the new file, never a mix.

    A symbolic link is followed (the file it names is replaced, the link stays);
    a character device or a pipe (``/dev/null``, ``/dev/stdout``) is written in
    place, since renaming over it would replace the device, not feed it.

    Raises:
        AtomicWriteError: the target or its directory cannot be written, or the write fails.
    """
    shown = FsPath(path)
    payload = data.encode("utf-8") if isinstance(data, str) else data
    kind = _kind(shown)
    if kind == "stream":
        _write_in_place(shown, payload)
        return
    if kind == "folder":
        raise AtomicWriteError(f"cannot write `{shown}`: it is a folder; name a file in it")
    if kind == "block device":
        raise AtomicWriteError(f"cannot write `{shown}`: it is a block device; name a file")
    target = FsPath(os.path.realpath(shown)) if shown.is_symlink() else shown
    directory = target.parent if str(target.parent) else FsPath()
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=directory)
    except OSError as exc:
        raise AtomicWriteError(f"cannot write `{shown}`: {_why(target, exc)}") from exc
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
        raise AtomicWriteError(f"cannot write `{shown}`: {_why(target, exc)}") from exc
    except BaseException:
        # Interrupted (e.g. Ctrl-C): the old file stays, the temporary goes.
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def check_writable(path: str | os.PathLike[str] | None) -> None:
    """Refuse, before any work, a target that cannot be written: no such folder, a folder,
    a block device, a folder without write permission. ``None`` or ``-`` (stdout) passes.

    A command that runs for minutes (a solve, a simulation) calls it first, so that a
    typo in a folder name is told at once, not after the work (nothing written).
    What only a write can tell (``/proc``, a full disk) is still told by :func:`write_atomic`.

    Raises:
        AtomicWriteError: why, in the words :func:`write_atomic` uses.
    """
    if path is None or os.fspath(path) == "-":
        return
    shown = FsPath(path)
    kind = _kind(shown)
    if kind == "stream":
        return
    if kind == "folder":
        raise AtomicWriteError(f"cannot write `{shown}`: it is a folder; name a file in it")
    if kind == "block device":
        raise AtomicWriteError(f"cannot write `{shown}`: it is a block device; name a file")
    target = FsPath(os.path.realpath(shown)) if shown.is_symlink() else shown
    folder = target.parent if str(target.parent) else FsPath(".")
    if not folder.is_dir():
        raise AtomicWriteError(f"cannot write `{shown}`: {_why(target, OSError(errno.ENOENT, ''))}")
    if not os.access(folder, os.W_OK):
        raise AtomicWriteError(f"cannot write `{shown}`: {_why(target, OSError(errno.EACCES, ''))}")


def _kind(path: FsPath) -> str:
    """What ``path`` names now: ``missing``, ``file``, ``folder``, ``stream``, ``block device``."""
    try:
        mode = path.stat().st_mode
    except OSError:
        return "missing"
    if stat.S_ISDIR(mode):
        return "folder"
    if stat.S_ISCHR(mode) or stat.S_ISFIFO(mode):
        return "stream"
    if stat.S_ISBLK(mode):
        return "block device"
    return "file"


def _write_in_place(path: FsPath, payload: bytes) -> None:
    try:
        with open(path, "wb") as fh:
            fh.write(payload)
    except OSError as exc:
        raise AtomicWriteError(f"cannot write `{path}`: {_strerror(exc)}") from exc


def _why(target: FsPath, exc: OSError) -> str:
    """Why ``target`` cannot be written, from the target's side (``exc``: what failed)."""
    folder = target.parent if str(target.parent) else FsPath(".")
    existing = folder
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if existing != folder or not folder.exists():
        if existing.exists() and not existing.is_dir():
            return f"`{existing}` is a file, not a folder"
        return f"the folder `{folder}` does not exist"
    if not folder.is_dir():
        return f"`{folder}` is a file, not a folder"
    if target.is_dir():
        return "it is a folder; name a file in it"
    code = exc.errno
    if code in (errno.EACCES, errno.EPERM):
        return f"no permission to create a file in `{folder}`"
    if code == errno.EROFS:
        return f"`{folder}` is on a read-only file system"
    if code == errno.ENOENT:
        # The folder exists and still refuses a new file: /proc, /sys and the like.
        replaced = f" (a write replaces `{target.name}` by a new file made beside it)"
        return f"`{folder}` takes no new file" + (replaced if target.exists() else "")
    return _strerror(exc)


def _strerror(exc: OSError) -> str:
    text = exc.strerror or str(exc)
    if exc.errno == errno.ENOSPC:
        return "no space left on the device"
    if exc.errno == errno.EDQUOT:
        return "disk quota exceeded"
    return text[:1].lower() + text[1:]
