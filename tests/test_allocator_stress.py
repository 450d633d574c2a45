"""The allocator under stress: time limits, Ctrl-C and solver failures.

Each case must end in a result (never a traceback): the best verified mapping
found so far, or a plain statement that none was found yet, or the solver's
failure reported as such.
"""

from __future__ import annotations

from pathlib import Path as FsPath
from typing import Any

import pytest

from sla_sea import load_sla
from sla_sea.analysis.checker import is_valid

cp = pytest.importorskip("cvxpy")

from cvxpy.reductions.solvers.solving_chain import SolvingChain  # noqa: E402

from sla_sea.allocator import allocate  # noqa: E402
from sla_sea.cli import main  # noqa: E402

ROOT = FsPath(__file__).resolve().parent.parent
FIG9 = ROOT / "examples" / "fig9" / "model.yaml"
RROSACE = ROOT / "examples" / "rrosace" / "model.yaml"


def _raise(exc: BaseException) -> Any:
    def solve_via_data(*_: object, **__: object) -> object:
        raise exc

    return solve_via_data


class TestCtrlC:
    """Ctrl-C inside HiGHS returns what is known instead of raising."""

    def test_interrupt_before_any_mapping(self, monkeypatch: pytest.MonkeyPatch) -> None:
        """Interrupted in the first solve: status `unknown`, no mapping, and it says why."""
        monkeypatch.setattr(SolvingChain, "solve_via_data", _raise(KeyboardInterrupt()))
        result = allocate(load_sla(FIG9), 2, partitioner="none")
        assert (result.status, result.sea) == ("unknown", None)
        assert result.message == "interrupted before a verified mapping was found"


    def test_interrupt_keeps_the_partitioners_mapping(
        self, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        """Interrupted in the first solve after the partitioner: its verified mapping returns."""
        monkeypatch.setattr(SolvingChain, "solve_via_data", _raise(KeyboardInterrupt()))
        sla = load_sla(RROSACE)
        result = allocate(sla, 3, exact=True, objective="balance")
        assert result.status == "feasible"
        assert result.sea is not None
        assert is_valid(sla, result.sea)
        assert result.message == "interrupted; best verified mapping so far"


class TestSolverFailure:
    """A failing solver is reported, with exit code 2 from the command line."""

    def test_library_reports_the_failure(self, monkeypatch: pytest.MonkeyPatch) -> None:
        """SolverError becomes status `error` and a `solver failure:` message."""
        monkeypatch.setattr(SolvingChain, "solve_via_data", _raise(cp.error.SolverError("boom")))
        result = allocate(load_sla(FIG9), 2, partitioner="none")
        assert (result.status, result.sea) == ("error", None)
        assert result.message == "solver failure: boom"

    def test_cli_exit_code(
        self, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """`sla allocate` exits 2 and names the failure; no traceback reaches the user."""
        monkeypatch.setattr(SolvingChain, "solve_via_data", _raise(cp.error.SolverError("boom")))
        code = main(["allocate", str(FIG9), "--processors", "2", "--partitioner", "none"])
        captured = capsys.readouterr()
        assert code == 2
        assert "solver failure: boom" in captured.out + captured.err
        assert "Traceback" not in captured.out + captured.err


class TestTimeLimit:
    """A time limit bounds the search and keeps what was verified."""

    def test_no_time_left(self) -> None:
        """A budget smaller than the time kept back for verification: nothing found yet."""
        result = allocate(load_sla(RROSACE), 3, time_limit=0.01, partitioner="none")
        assert (result.status, result.sea) == ("unknown", None)
        assert result.message == "time limit reached before a verified mapping was found"

    def test_result_within_limit_is_verified(self) -> None:
        """With a real budget, the mapping returned passes the checker, with a gap reported."""
        sla = load_sla(RROSACE)
        result = allocate(sla, 3, exact=True, objective="balance", time_limit=30.0)
        assert result.sea is not None
        assert is_valid(sla, result.sea)
        assert result.status in ("optimal", "feasible")
        assert result.gap is not None
