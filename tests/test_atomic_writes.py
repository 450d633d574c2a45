"""Every file the tool writes goes through ``write_atomic``; interrupted writes leave no mix.

Laws: (1) ``sla check -o``, ``sla allocate -o``, ``sla simulate --trace`` and
``sla plot -o`` all call :func:`sla_sea.atomic.write_atomic`; (2) a child
killed with SIGKILL in the middle of a write leaves the old file byte for byte,
or no target at all; (3) a target whose directory cannot hold it is exit 2
with a ``cannot write`` message. Tests run as root, which ignores ``chmod``,
so unwritable places are a path under a regular file and ``/proc``.
"""

from __future__ import annotations

import errno
import os
import stat
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path as FsPath

import pytest

import sla_sea.atomic
from sla_sea.atomic import AtomicWriteError, write_atomic
from sla_sea.cli import main

ROOT = FsPath(__file__).resolve().parents[1]
FIG9 = str(ROOT / "examples/fig9/model.yaml")
FIG9_MAP = str(ROOT / "examples/fig9/partition-1.yaml")
SSD = str(ROOT / "examples/masters/SystemStructure.ssd")

FIG9_MODELS = """
from __future__ import annotations


class Clock:
    def step(self, t, inputs):
        return {"t": float(t)}


class Diff:
    def step(self, t, inputs):
        return {"diff": float(inputs.get("a", 0.0)) - float(inputs.get("b", 0.0))}


def build(sla, *, scenario=None):
    return {"A": Clock(), "B": Clock(), "C": Diff()}
"""


def _command(name: str, out: FsPath, tmp_path: FsPath) -> list[str]:
    """The argv of command ``name`` writing its file to ``out``."""
    if name == "check":
        return ["check", FIG9, FIG9_MAP, "--format", "json", "-o", str(out)]
    if name == "allocate":
        pytest.importorskip("cvxpy")
        return ["allocate", FIG9, "--processors", "2", "--exact", "-o", str(out), "-q"]
    if name == "simulate":
        models = tmp_path / "fig9_models.py"
        models.write_text(FIG9_MODELS, encoding="utf-8")
        return [
            "simulate",
            FIG9,
            FIG9_MAP,
            "--models",
            str(models),
            "--duration",
            "0.1",
            "--trace",
            str(out),
            "--record",
            "C.diff",
        ]
    pytest.importorskip("matplotlib")
    return ["plot", FIG9, FIG9_MAP, "-o", str(out), "--to", "40"]


COMMANDS = ("check", "allocate", "simulate", "plot")
SUFFIX = {"check": ".json", "allocate": ".yaml", "simulate": ".csv", "plot": ".svg"}


class TestEveryWriterIsAtomic:
    @pytest.mark.parametrize("name", COMMANDS)
    def test_command_writes_through_write_atomic(
        self,
        name: str,
        tmp_path: FsPath,
        monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str],
    ) -> None:
        """The command's output file is written by exactly one ``write_atomic`` call."""
        calls: list[str] = []
        real: Callable[..., None] = sla_sea.atomic.write_atomic

        def recording(path: str, data: str | bytes) -> None:
            calls.append(str(path))
            real(path, data)

        monkeypatch.setattr(sla_sea.atomic, "write_atomic", recording)
        out = tmp_path / f"out{SUFFIX[name]}"
        code = main(_command(name, out, tmp_path))
        capsys.readouterr()
        assert code in (0, 1)
        assert calls == [str(out)]
        assert out.stat().st_size > 0
        assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []

    @pytest.mark.parametrize("name", COMMANDS)
    def test_unwritable_target_is_exit_2_with_a_message(
        self, name: str, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """A target whose parent is a regular file is exit 2 and ``cannot write `...` ``."""
        blocker = tmp_path / "a-file"
        blocker.write_text("not a directory\n", encoding="utf-8")
        out = blocker / f"out{SUFFIX[name]}"
        code = main(_command(name, out, tmp_path))
        _, err = capsys.readouterr()
        assert code == 2
        assert f"cannot write `{out}`: `{blocker}` is a file, not a folder" in err

    def test_proc_is_unwritable_even_for_root(self, capsys: pytest.CaptureFixture[str]) -> None:
        """``sla check -o /proc/sla-report.json`` is exit 2 with a ``cannot write`` message."""
        code = main(["check", FIG9, FIG9_MAP, "-o", "/proc/sla-report.json"])
        _, err = capsys.readouterr()
        assert code == 2
        assert "cannot write `/proc/sla-report.json`" in err


SLOW_WRITER = r'''
import os, sys, time
import sla_sea.atomic as atomic

real_fdopen = os.fdopen


class Slow:
    """Writes 64 KiB at a time, announcing the first chunk, then dawdling."""

    def __init__(self, fh):
        self.fh = fh

    def write(self, data):
        for i in range(0, len(data), 65536):
            self.fh.write(data[i:i + 65536])
            self.fh.flush()
            if i == 0:
                sys.stdout.write("writing\n")
                sys.stdout.flush()
            time.sleep(0.01)
        return len(data)

    def __getattr__(self, name):
        return getattr(self.fh, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return self.fh.__exit__(*exc)


atomic.os.fdopen = lambda fd, mode: Slow(real_fdopen(fd, mode))
atomic.write_atomic(sys.argv[1], b"N" * (64 * 1024 * 1024))
'''


def _kill_mid_write(target: FsPath) -> None:
    with subprocess.Popen(
        [sys.executable, "-c", SLOW_WRITER, str(target)], stdout=subprocess.PIPE, text=True
    ) as child:
        assert child.stdout is not None
        assert child.stdout.readline() == "writing\n"
        time.sleep(0.05)  # a few more chunks land in the temporary file
        child.kill()
        child.wait(timeout=10)
    assert child.returncode == -9


class TestInterruption:
    def test_sigkill_mid_write_keeps_the_old_file(self, tmp_path: FsPath) -> None:
        """A writer killed with SIGKILL after its first 64 KiB leaves the old report intact."""
        target = tmp_path / "report.json"
        target.write_bytes(b'{"ok": true}\n')
        _kill_mid_write(target)
        assert target.read_bytes() == b'{"ok": true}\n'
        # SIGKILL leaves the (hidden, partial) temporary: never the target.
        leftovers = [p for p in tmp_path.iterdir() if p != target]
        assert len(leftovers) == 1, leftovers
        assert all(p.name.startswith(".report.json.") and p.suffix == ".tmp" for p in leftovers)
        assert all(0 < p.stat().st_size < 64 * 1024 * 1024 for p in leftovers)

    def test_sigkill_mid_write_creates_no_target(self, tmp_path: FsPath) -> None:
        """Killed before the rename, a first write leaves no file under the target's name."""
        target = tmp_path / "mapping.yaml"
        _kill_mid_write(target)
        assert not target.exists()

    def test_keyboard_interrupt_removes_the_temporary(
        self, tmp_path: FsPath, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        """Ctrl-C during ``fsync``: the old file stays and the temporary is deleted."""
        target = tmp_path / "trace.csv"
        target.write_text("old\n", encoding="utf-8")

        def interrupted(fd: int) -> None:
            raise KeyboardInterrupt

        monkeypatch.setattr(os, "fsync", interrupted)
        with pytest.raises(KeyboardInterrupt):
            write_atomic(target, "new\n")
        assert target.read_text(encoding="utf-8") == "old\n"
        assert [p.name for p in tmp_path.iterdir()] == ["trace.csv"]

    def test_missing_directory_raises_atomic_write_error(self, tmp_path: FsPath) -> None:
        """A target in a directory that does not exist is ``AtomicWriteError``, nothing created."""
        with pytest.raises(AtomicWriteError, match=r"the folder `.*nope` does not exist"):
            write_atomic(tmp_path / "nope" / "x.json", "{}")
        assert list(tmp_path.iterdir()) == []


class TestTheTargetsReason:
    """A failed write names why the target cannot be written, never the temporary's error."""

    def test_proc_file_names_its_folder(self, capsys: pytest.CaptureFixture[str]) -> None:
        """``-o /proc/version``: `/proc` takes no new file (not "No such file or directory")."""
        if not os.path.isfile("/proc/version"):
            pytest.skip("no /proc/version here")
        code = main(["check", FIG9, FIG9_MAP, "-o", "/proc/version"])
        err = capsys.readouterr().err
        assert code == 2
        assert "cannot write `/proc/version`: `/proc` takes no new file" in err
        assert "No such file" not in err

    def test_a_folder(self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]) -> None:
        code = main(["check", FIG9, FIG9_MAP, "-o", str(tmp_path)])
        assert code == 2
        assert f"cannot write `{tmp_path}`: it is a folder" in capsys.readouterr().err
        assert list(tmp_path.iterdir()) == []

    def test_a_missing_folder(self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]) -> None:
        out = tmp_path / "reports" / "today" / "r.json"
        code = main(["check", FIG9, FIG9_MAP, "-o", str(out)])
        assert code == 2
        err = capsys.readouterr().err
        assert f"cannot write `{out}`: the folder `{out.parent}` does not exist" in err

    @pytest.mark.parametrize(
        ("code", "reason"),
        [
            (errno.EACCES, "no permission to create a file in"),
            (errno.EPERM, "no permission to create a file in"),
            (errno.EROFS, "is on a read-only file system"),
            (errno.ENOSPC, "no space left on the device"),
        ],
    )
    def test_a_folder_that_refuses_the_file(
        self, code: int, reason: str, tmp_path: FsPath, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        """Root ignores ``chmod``, so the refusal is the kernel's answer, simulated."""

        def refuse(*args: object, **kwargs: object) -> tuple[int, str]:
            raise OSError(code, os.strerror(code), str(tmp_path / ".r.json.x.tmp"))

        monkeypatch.setattr(sla_sea.atomic.tempfile, "mkstemp", refuse)
        with pytest.raises(AtomicWriteError) as info:
            write_atomic(tmp_path / "r.json", "{}")
        assert reason in str(info.value)
        assert ".tmp" not in str(info.value)

    def test_a_pipe_is_fed_not_replaced(self, tmp_path: FsPath) -> None:
        """``-o /dev/stdout`` or a named pipe: written in place, never renamed over."""
        fifo = tmp_path / "fifo"
        os.mkfifo(fifo)
        got: list[bytes] = []
        # A daemon: should the pipe be renamed over, the reader never returns.
        reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()), daemon=True)
        reader.start()
        write_atomic(fifo, "report\n")
        reader.join(timeout=10)
        assert got == [b"report\n"]
        assert stat.S_ISFIFO(fifo.stat().st_mode)
        assert sorted(p.name for p in tmp_path.iterdir()) == ["fifo"]

    def test_a_link_keeps_being_a_link(self, tmp_path: FsPath) -> None:
        real = tmp_path / "store" / "report.json"
        real.parent.mkdir()
        real.write_text("old\n", encoding="utf-8")
        link = tmp_path / "report.json"
        link.symlink_to(real)
        write_atomic(link, "new\n")
        assert link.is_symlink()
        assert real.read_text(encoding="utf-8") == "new\n"


class TestRefusedBeforeTheWork:
    """An output whose folder is missing is refused before the solve, the drawing, the run or
    the import: exit 2 at once, nothing written (each did the work first, then failed; the
    import left its model file without its mapping)."""

    @pytest.fixture
    def forbidden(self, monkeypatch: pytest.MonkeyPatch) -> list[str]:
        """The work itself fails the test if it is reached."""
        reached: list[str] = []

        def work(name: str) -> Callable[..., object]:
            def refuse(*args: object, **kwargs: object) -> object:
                reached.append(name)
                raise AssertionError(f"{name} ran before the output was refused")

            return refuse

        import sla_sea.allocator.solve
        import sla_sea.cli.simulate
        import sla_sea.importers
        import sla_sea.pictures.plot

        monkeypatch.setattr(sla_sea.allocator.solve, "allocate_with", work("the solve"))
        monkeypatch.setattr(sla_sea.pictures.plot, "render_timeline", work("the drawing"))
        monkeypatch.setattr(sla_sea.cli.simulate, "simulate", work("the run"))
        monkeypatch.setattr(sla_sea.importers, "read_structure", work("the import"))
        return reached

    @pytest.mark.parametrize(
        "argv",
        [
            ["allocate", FIG9, "-n", "2", "-o", "{out}"],
            ["plot", FIG9, FIG9_MAP, "-o", "{out}.png"],
            ["simulate", FIG9, FIG9_MAP, "--models", "{models}", "--trace", "{out}"],
            ["import", SSD, "-o", "{ok}", "--mapping-out", "{out}"],
        ],
        ids=["allocate", "plot", "simulate", "import"],
    )
    def test_a_missing_folder(
        self,
        argv: list[str],
        forbidden: list[str],
        tmp_path: FsPath,
        capsys: pytest.CaptureFixture[str],
    ) -> None:
        if argv[0] in ("allocate", "plot"):
            pytest.importorskip("cvxpy" if argv[0] == "allocate" else "matplotlib")
        models = tmp_path / "fig9_models.py"
        models.write_text(FIG9_MODELS, encoding="utf-8")
        out = tmp_path / "no-such-folder" / "out.yaml"
        ok = tmp_path / "model.yaml"
        args = [a.format(out=out, ok=ok, models=models) for a in argv]
        assert main(args) == 2
        err = capsys.readouterr().err
        assert f"the folder `{out.parent}` does not exist" in err
        assert forbidden == []
        assert sorted(p.name for p in tmp_path.iterdir()) == ["fig9_models.py"]

    def test_check_writable(self, tmp_path: FsPath) -> None:
        from sla_sea.atomic import check_writable

        check_writable(None)
        check_writable("-")
        check_writable(tmp_path / "new.yaml")  # a new file in a folder that exists
        with pytest.raises(AtomicWriteError, match="it is a folder"):
            check_writable(tmp_path)
        (tmp_path / "f").write_text("x", encoding="utf-8")
        with pytest.raises(AtomicWriteError, match="is a file, not a folder"):
            check_writable(tmp_path / "f" / "new.yaml")
