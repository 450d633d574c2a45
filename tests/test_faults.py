"""A failing processor stops a run at once; it never finishes it wrongly.

Laws, each fault injected for real (``tests/fault_models.py``, on the
paper's Fig. 9 system with one processor per model, ``C`` failing from its
step at 50 ms on):

- a model that raises (or ``build``) ends the run at that instant with the
  user's exception and its place (file, function, line): the same line, exit
  2, on both engines;
- on mosaik, a processor process killed by a signal (by itself, by someone
  else while it steps, or while it waits with no request in flight) is named
  with the signal and the logical instant, exit 4, without waiting for any
  timeout (these tests give a timeout of 10 minutes);
- a processor that hangs (a real hang: it never returns) is named once the
  timeout has passed (2 s here; the default is 30 s), exit 4; in process the
  message also says which model hangs, and where;
- after each fault no processor process of the run is left (read from
  ``/proc``), no verdict is printed, and no trace file exists (an older one at
  that path is removed);
- a processor slower to exit than mosaik's one-second grace is waited for:
  the run completes with the executor's answers and no warning (the suite
  turns warnings into errors); the engine never signals a healthy process.
"""

from __future__ import annotations

import contextlib
import importlib.util
import json
import os
import signal
import statistics
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path as FsPath

import pytest

from sla_sea import load_sea, load_sla
from sla_sea.cli import main
from sla_sea.engines.faults import ModelError, Place, ProcessorLostError, exit_cause, user_place
from sla_sea.engines.implementation import build_implementations, load_module
from sla_sea.engines.inprocess import simulate
from sla_sea.engines.mosaik_engine import PROCESSOR_MODULE, simulate_mosaik
from sla_sea.outcome import EXIT_PROCESSOR, EXIT_USAGE
from tests import fault_models as fm

ROOT = FsPath(__file__).resolve().parents[1]
MODELS = str(ROOT / "tests" / "fault_models.py")
MODEL = ROOT / "examples" / "fig9" / "model.yaml"
#: Long enough never to be what ends a test that expects a death.
NO_TIMEOUT = 600.0

pytestmark = pytest.mark.timeout(300)
needs_mosaik = pytest.mark.skipif(
    importlib.util.find_spec("mosaik") is None, reason="mosaik is not installed"
)
ENGINES = ["inprocess", pytest.param("mosaik", marks=needs_mosaik)]


@pytest.fixture
def mapping(tmp_path: FsPath) -> str:
    """Fig. 9 with one processor per model (timestep 10 ms)."""
    path = tmp_path / "one-per-model.yaml"
    path.write_text(
        "sea: one-per-model\nprocessors:\n  lp_a: [A]\n  lp_b: [B]\n  lp_c: [C]\n",
        encoding="utf-8",
    )
    return str(path)


@pytest.fixture
def markers(tmp_path: FsPath, monkeypatch: pytest.MonkeyPatch) -> FsPath:
    """The folder where processes that reach a fault write their pid (inherited env)."""
    folder = tmp_path / "markers"
    folder.mkdir()
    monkeypatch.setenv("SLA_SEA_TEST_MARKERS", str(folder))
    return folder


def processors_left() -> list[int]:
    """This process's children that run a processor (zombies included: not reaped)."""
    me = os.getpid()
    found: list[int] = []
    for entry in FsPath("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmdline = (entry / "cmdline").read_bytes()
        except OSError:
            continue
        ppid = int(stat.rpartition(")")[2].split()[1])
        if ppid == me and PROCESSOR_MODULE.encode() in cmdline:
            found.append(int(entry.name))
    return found


@pytest.fixture(autouse=True)
def no_processor_left() -> Iterator[None]:
    """Every test here ends with no processor process of its own left."""
    assert processors_left() == []
    yield
    assert processors_left() == []


def wait_for(path: FsPath) -> int:
    deadline = time.monotonic() + 120
    while not path.exists():
        assert time.monotonic() < deadline, f"{path.name} never appeared"
        time.sleep(0.02)
    return int(path.read_text(encoding="utf-8"))


def zombie(pid: int) -> bool:
    try:
        return FsPath(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[0] == "Z"
    except OSError:
        return True


def wait_idle(pid: int) -> None:
    """Until process ``pid`` waits for a request: blocked in epoll, its CPU time still."""
    deadline = time.monotonic() + 120
    seen: list[tuple[str, str]] = []
    while len(seen) < 4 or len(set(seen[-4:])) > 1 or seen[-1][0] != "do_epoll_wait":
        assert time.monotonic() < deadline, f"process {pid} never settled"
        stat = FsPath(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()
        seen.append((FsPath(f"/proc/{pid}/wchan").read_text(), " ".join(stat[11:13])))
        time.sleep(0.25)


@contextlib.contextmanager
def background(action: Callable[[], None]) -> Iterator[None]:
    """Run ``action`` in a thread while the block runs; its failure fails the test."""
    errors: list[BaseException] = []

    def target() -> None:
        try:
            action()
        except BaseException as exc:  # re-raised in the test's thread
            errors.append(exc)

    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    try:
        yield
    finally:
        thread.join(timeout=120)
    if errors:
        raise errors[0]


def run(mapping: str, scenario: int, timeout: float = NO_TIMEOUT) -> object:
    return simulate_mosaik(
        str(MODEL),
        mapping,
        MODELS,
        scenario=scenario,
        duration=200,
        record=["C.diff"],
        provenance=False,
        timeout=timeout,
    )


def raise_line() -> int:
    lines = FsPath(MODELS).read_text(encoding="utf-8").splitlines()
    return 1 + next(i for i, line in enumerate(lines) if "raise ValueError" in line)


class TestUserException:
    """A model that raises: the user's error, with its place, on both engines."""

    @needs_mosaik
    def test_mosaik_reports_the_exception_and_its_place(self, mapping: str) -> None:
        with pytest.raises(ModelError) as caught:
            run(mapping, fm.RAISES)
        failure = caught.value
        assert (failure.model, failure.processor, failure.time) == ("C", "lp_c", fm.FAULT_AT)
        assert (failure.error, failure.message) == ("ValueError", "negative altitude")
        assert failure.place == Place(MODELS, "Faulty.step", raise_line())

    def test_inprocess_reports_the_same(self, mapping: str) -> None:
        sla = load_sla(MODEL)
        sea = load_sea(mapping, sla)
        impls = build_implementations(load_module(MODELS), sla, scenario=fm.RAISES)
        with pytest.raises(ModelError) as caught:
            simulate(sla, sea, impls, duration=200)
        failure = caught.value
        assert (failure.model, failure.processor, failure.time) == ("C", "lp_c", fm.FAULT_AT)
        assert failure.place == Place(MODELS, "Faulty.step", raise_line())
        assert isinstance(failure.__cause__, ValueError)

    @pytest.mark.parametrize("engine", ENGINES)
    def test_command_line(
        self,
        engine: str,
        mapping: str,
        tmp_path: FsPath,
        capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch,
    ) -> None:
        """Exit 2, one line naming model, processor, instant and place; no trace, no verdict."""
        monkeypatch.chdir(ROOT)  # the place is shown relative to the working directory
        trace = tmp_path / "trace.csv"
        trace.write_text("t\n0.0\n", encoding="utf-8")  # an older run's
        argv = [
            "simulate", str(MODEL), mapping, "--models", MODELS, "--scenario", str(fm.RAISES),
            "--duration", "0.2", "--trace", str(trace), "--engine", engine,
        ]  # fmt: skip
        assert main(argv) == EXIT_USAGE
        out, err = capsys.readouterr()
        assert out == ""
        assert err == (
            "error: model `C` on processor `lp_c` raised ValueError: negative altitude at "
            f"t = 0.05 s (in `Faulty.step`, tests/fault_models.py, line {raise_line()})\n"
            f"the run stopped: no verdict, no trace written (the older `{trace}` was removed)\n"
        )
        assert not trace.exists()


    def test_trace_to_stdout(
        self, mapping: str, tmp_path: FsPath, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch,
    ) -> None:
        """``--trace -``: nothing on stdout either, and a file named ``-`` is not touched."""
        monkeypatch.chdir(tmp_path)
        (tmp_path / "-").write_text("keep", encoding="utf-8")
        argv = [
            "simulate", str(MODEL), mapping, "--models", MODELS, "--scenario", str(fm.RAISES),
            "--duration", "0.2", "--trace", "-",
        ]  # fmt: skip
        assert main(argv) == EXIT_USAGE
        out, err = capsys.readouterr()
        assert out == ""
        assert err.endswith("\nthe run stopped: no verdict, no trace written\n")
        assert (tmp_path / "-").read_text(encoding="utf-8") == "keep"

    @pytest.mark.parametrize("engine", ENGINES)
    def test_build_fails(
        self,
        engine: str,
        mapping: str,
        capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch,
    ) -> None:
        """``build`` raising (in each processor process on mosaik): the same line, exit 2."""
        monkeypatch.chdir(ROOT)
        argv = [
            "simulate", str(MODEL), mapping, "--models", MODELS, "--scenario", str(fm.BUILD),
            "--duration", "0.2", "--engine", engine,
        ]  # fmt: skip
        assert main(argv) == EXIT_USAGE
        out, err = capsys.readouterr()
        line = 1 + FsPath(MODELS).read_text(encoding="utf-8").splitlines().index(
            '        raise ValueError(f"no such scenario: {scenario}")'
        )
        assert (out, err) == (
            "",
            "error: the models module raised ValueError: no such scenario: 6 "
            f"(in `build`, tests/fault_models.py, line {line})\n"
            "the run stopped: no verdict, no trace written\n",
        )


@needs_mosaik
class TestDeadProcessor:
    """A processor process that dies is named at once, with its signal and instant."""

    def test_killed_by_itself_during_its_step(self, mapping: str) -> None:
        with pytest.raises(ProcessorLostError) as caught:
            run(mapping, fm.KILLS)
        failure = caught.value
        assert failure.processor == "lp_c"
        assert failure.cause == "was killed by SIGKILL"
        assert (failure.time, failure.during) == (fm.FAULT_AT, True)
        assert str(failure).startswith(
            "processor `lp_c` was killed by SIGKILL during its step at t = 0.05 s"
        )

    def test_killed_from_outside_while_stepping(self, mapping: str, markers: FsPath) -> None:
        """SIGKILL to the process of ``C`` while it is in its step at 50 ms."""
        killed: list[int] = []

        def killer() -> None:
            pid = wait_for(markers / "C.pid")
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

        with background(killer), pytest.raises(ProcessorLostError) as caught:
            run(mapping, fm.BLOCKS)
        assert killed
        failure = caught.value
        assert (failure.processor, failure.cause) == ("lp_c", "was killed by SIGKILL")
        assert (failure.time, failure.during) == (fm.FAULT_AT, True)

    def test_killed_while_waiting(self, mapping: str, markers: FsPath) -> None:
        """``B`` has no request in flight (``C`` holds the run) when it is killed.

        ``B`` may run one step ahead of its consumer ``C`` (mosaik's lazy
        stepping), no further: once ``C`` hangs, ``B`` finishes what it may
        and waits in ``epoll_wait`` for a request that does not come.
        """

        def killer() -> None:
            wait_for(markers / "C.pid")
            pid = wait_for(markers / "B.pid")
            wait_idle(pid)
            os.kill(pid, signal.SIGKILL)

        with background(killer), pytest.raises(ProcessorLostError) as caught:
            run(mapping, fm.BLOCKS)
        failure = caught.value
        assert (failure.processor, failure.cause) == ("lp_b", "was killed by SIGKILL")
        assert failure.during is False
        assert failure.time is not None and failure.time >= fm.FAULT_AT - 10

    def test_command_line(
        self, mapping: str, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        trace = tmp_path / "trace.csv"
        argv = [
            "simulate", str(MODEL), mapping, "--models", MODELS, "--scenario", str(fm.KILLS),
            "--duration", "0.2", "--trace", str(trace), "--engine", "mosaik",
        ]  # fmt: skip
        assert main(argv) == EXIT_PROCESSOR
        out, err = capsys.readouterr()
        assert out == ""
        first, second = err.splitlines()
        assert first.startswith(
            "error: processor `lp_c` was killed by SIGKILL during its step at t = 0.05 s; "
            "every processor had completed the instants before t = "
        )
        assert second == "the run stopped: no verdict, no trace written"
        assert not trace.exists()


class TestSilentProcessor:
    """A processor that stops answering is named after the timeout, never before."""

    @needs_mosaik
    def test_hang_is_detected_by_the_timeout(self, mapping: str) -> None:
        with pytest.raises(ProcessorLostError) as caught:
            run(mapping, fm.HANGS, timeout=2.0)
        failure = caught.value
        assert (failure.processor, failure.cause) == ("lp_c", "did not answer within 2 s")
        assert (failure.time, failure.during) == (fm.FAULT_AT, True)

    @needs_mosaik
    def test_command_line(self, mapping: str, capsys: pytest.CaptureFixture[str]) -> None:
        argv = [
            "simulate", str(MODEL), mapping, "--models", MODELS, "--scenario", str(fm.HANGS),
            "--duration", "0.2", "--engine", "mosaik", "--step-timeout", "2",
        ]  # fmt: skip
        assert main(argv) == EXIT_PROCESSOR
        out, err = capsys.readouterr()
        assert out == ""
        assert err.startswith(
            "error: processor `lp_c` did not answer within 2 s during its step at t = 0.05 s"
        )


    @pytest.mark.timeout(300, method="thread")  # SIGALRM stays free for the deadline
    def test_inprocess_hang_is_told_where_it_hangs(
        self,
        mapping: str,
        capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch,
    ) -> None:
        """In process, the step is interrupted where it hangs: the model and its line, exit 4."""
        monkeypatch.chdir(ROOT)
        argv = [
            "simulate", str(MODEL), mapping, "--models", MODELS, "--scenario", str(fm.HANGS),
            "--duration", "0.2", "--step-timeout", "2",
        ]  # fmt: skip
        assert main(argv) == EXIT_PROCESSOR
        out, err = capsys.readouterr()
        line = 1 + FsPath(MODELS).read_text(encoding="utf-8").splitlines().index(
            "        time.sleep(60)"
        )
        assert (out, err) == (
            "",
            "error: processor `lp_c` did not answer within 2 s during its step at t = 0.05 s; "
            "every processor had completed the instants before t = 0.05 s; model `C` was "
            f"running, in `hang` (tests/fault_models.py, line {line})\n"
            "the run stopped: no verdict, no trace written\n",
        )
        # The deadline is gone with the run.
        assert signal.getsignal(signal.SIGALRM) == signal.SIG_DFL
        assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)

    def test_inprocess_leaves_a_taken_alarm_alone(self, mapping: str) -> None:
        """Where SIGALRM is someone else's, the run sets no deadline and keeps off it."""
        sla = load_sla(MODEL)
        sea = load_sea(mapping, sla)
        impls = build_implementations(load_module(MODELS), sla, scenario=fm.SLOW)

        def mine(signum: int, frame: object) -> None:
            raise AssertionError("the run touched SIGALRM")

        previous = signal.signal(signal.SIGALRM, mine)
        try:
            run = simulate(sla, sea, impls, duration=200, timeout=30)
            assert signal.getsignal(signal.SIGALRM) is mine
        finally:
            signal.signal(signal.SIGALRM, previous)
        assert len(run.times) == 20


class TestShutdown:
    """A clean end waits for every process, however slow its exit."""

    @needs_mosaik
    def test_slow_exit_is_waited_for(self, mapping: str) -> None:
        """Each process takes 1.5 s to exit (mosaik alone would warn after 1 s)."""
        got = run(mapping, fm.SLOW)
        sla = load_sla(MODEL)
        sea = load_sea(mapping, sla)
        impls = build_implementations(load_module(MODELS), sla, scenario=fm.SLOW)
        want = simulate(sla, sea, impls, duration=200, record=["C.diff"])
        assert got.traces == want.traces  # type: ignore[attr-defined]
        assert got.times == want.times  # type: ignore[attr-defined]

    @needs_mosaik
    def test_killing_the_engine_kills_its_processors(self, mapping: str, markers: FsPath) -> None:
        """The orchestrator SIGKILLed while ``C`` hangs: no processor outlives it (Linux)."""
        code = (
            "from sla_sea.engines.mosaik_engine import simulate_mosaik\n"
            f"simulate_mosaik({str(MODEL)!r}, {mapping!r}, {MODELS!r}, scenario={fm.BLOCKS},"
            " duration=200, record=[], provenance=False, timeout=600)\n"
        )
        engine = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT)
        try:
            pids = [wait_for(markers / "C.pid"), wait_for(markers / "B.pid")]
        finally:
            engine.kill()
            engine.wait()
        deadline = time.monotonic() + 60
        while any(FsPath(f"/proc/{pid}").exists() and not zombie(pid) for pid in pids):
            assert time.monotonic() < deadline, "a processor outlived the engine"
            time.sleep(0.05)

    @needs_mosaik
    def test_unreachable_address(self, mapping: str) -> None:
        with pytest.raises(ProcessorLostError, match=r"processor `lp_b` could not be reached"):
            simulate_mosaik(
                str(MODEL),
                mapping,
                MODELS,
                scenario=None,
                duration=200,
                record=[],
                provenance=False,
                addresses={"lp_b": "127.0.0.1:1"},
            )


class TestFaultValues:
    """The failures' own rules: how an exit reads, where the user's code is, the wire form."""

    def test_exit_causes(self) -> None:
        assert exit_cause(-signal.SIGKILL) == "was killed by SIGKILL"
        assert exit_cause(-signal.SIGSEGV) == "was killed by SIGSEGV"
        assert exit_cause(1) == "exited with code 1"

    def test_the_users_frame_wins_over_a_library_one(self) -> None:
        """``statistics.mean([])`` raises in the standard library: the place is the caller's."""
        def users_code() -> float:
            return statistics.mean([])

        with pytest.raises(statistics.StatisticsError) as caught:
            users_code()
        place = ModelError.of(caught.value).place
        assert place is not None
        assert (place.file, place.function) == (__file__, users_code.__qualname__)
        assert place.line == users_code.__code__.co_firstlineno + 1

    def test_a_library_frame_only_with_libraries(self) -> None:
        try:
            json.loads("{")
        except ValueError as exc:
            tb = exc.__traceback__
            assert tb is not None
            inner = tb.tb_next  # from json's own frames on: no frame of the user's
        place = user_place(inner)
        assert place is not None and place.file.endswith("json/decoder.py")
        assert user_place(inner, libraries=False) is None

    def test_model_error_crosses_the_wire(self) -> None:
        failure = ModelError(
            error="ValueError",
            message="negative altitude",
            place=Place("/x/models.py", "Cables.step", 12),
            model="cables",
            processor="lp_cables",
            time=5000,
            time_unit="ms",
        )
        back = ModelError.from_wire(json.loads(json.dumps(failure.to_wire())))
        assert back.describe() == failure.describe() == (
            "model `cables` on processor `lp_cables` raised ValueError: negative altitude "
            "at t = 5 s (in `Cables.step`, /x/models.py, line 12)"
        )

    def test_what_a_processor_exception_means(self) -> None:
        """The user's failure as data, the user's input, or a bug of ``sla_sea`` (exit 3)."""
        from sla_sea.engines.implementation import ImplementationError
        from sla_sea.engines.mosaik_wire import ProcessorInternalError, ReportedError, received

        model = ModelError(error="ValueError", message="x", place=None, model="C", time=5)
        got = received("lp_c", "ReportedError", str(ReportedError(model.to_wire())))
        assert isinstance(got, ModelError) and got.describe() == model.describe()
        data = {"kind": "input", "message": "no model `C` in `m.py`"}
        got = received("lp_c", "ReportedError", str(ReportedError(data)))
        assert isinstance(got, ImplementationError) and str(got) == "no model `C` in `m.py`"
        got = received("lp_c", "KeyError", "'lp9'")
        assert isinstance(got, ProcessorInternalError)
        assert str(got) == "processor `lp_c` raised KeyError: 'lp9'"
