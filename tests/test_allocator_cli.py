"""`sla allocate` as a user meets it: N processors, the default objective, the summary,
explanations that name the options, progress, and a deterministic answer."""

from __future__ import annotations

import io
from pathlib import Path as FsPath

import pytest

from sla_sea import load_sla
from sla_sea.allocator.progress import Progress
from sla_sea.analysis.checker import check
from sla_sea.loader import load_sea
from sla_sea.model import LatencyConstraint, Path, Sla

pytest.importorskip("cvxpy")

from sla_sea.allocator import allocate
from sla_sea.allocator.verify import loads, traffic
from sla_sea.cli import main

ROOT = FsPath(__file__).resolve().parent.parent
FIG9 = ROOT / "examples" / "fig9" / "model.yaml"
RROSACE = ROOT / "examples" / "rrosace" / "model.yaml"


class TestProcessorsMeansN:
    def test_three_processors_are_three_non_empty_processors(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """`--processors 3` on R-ROSACE: three non-empty processors, max load 0.2.

        `flight_dynamics` alone has load 1.0 / 5 = 0.2, so no mapping does better
        and the balanced answer uses every processor.
        """
        out = tmp_path / "m.yaml"
        assert main(["allocate", str(RROSACE), "--processors", "3", "-o", str(out)]) == 0
        text = capsys.readouterr().out
        sla = load_sla(RROSACE)
        sea = load_sea(str(out), sla)
        assert len(sea.processors) == 3
        assert all(p.order for p in sea.processors)
        assert check(sla, sea).ok
        assert max(loads(sla, sea).values()) == pytest.approx(0.2)
        # The summary gives each processor's load and the traffic.
        assert "load 0.2)" in text
        assert f"traffic: {traffic(sla, sea)} of 59 dataflows between processors" in text

    def test_at_most_keeps_the_old_meaning(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """With `--at-most` and the traffic objective, Fig. 9 runs on one processor (traffic 0)."""
        out = tmp_path / "m.yaml"
        args = ["allocate", str(FIG9), "-n", "2", "--at-most", "--objective", "traffic"]
        assert main([*args, "-q", "-o", str(out)]) == 0
        capsys.readouterr()
        sea = load_sea(str(out), load_sla(FIG9))
        assert len(sea.processors) == 1


class TestDefaultObjective:
    def test_balance_then_least_traffic(self) -> None:
        """Default objective on Fig. 9, 2 processors: least max load first, then least traffic.

        Fig. 9 has no costs, so every mapping has max load 0; the least traffic
        among those on exactly 2 processors is 1 (C with A, or C with B).
        """
        sla = load_sla(FIG9)
        r = allocate(sla, 2, exact=True)
        assert (r.status, r.objective) == ("optimal", "balance")
        assert r.sea is not None
        assert traffic(sla, r.sea) == 1


class TestExplanationsNameOptions:
    def test_structural_conflict_names_the_option(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """Three models apart on two processors: the message names `--apart A,B,C`."""
        code = main(["allocate", str(FIG9), "--processors", "2", "--apart", "A,B,C"])
        out = capsys.readouterr().out
        assert code == 1
        assert "`--apart A,B,C`" in out

    def test_pins_in_a_constraint_conflict_are_named(self) -> None:
        """Fig. 9 plus zero age on A -> C, with A, C pinned on lp1 and B on lp2.

        Zero age needs A before C on one processor; the coincidence at C then
        needs B's data as fresh, impossible from another processor. Dropping
        the pin of A changes nothing (C's pin keeps A beside C); dropping the
        pin of C (all three may share lp2) or of B (B may join lp1) removes the
        conflict, so those two pins are named.
        """
        sla = load_sla(FIG9)
        ac = sla.dataflows[0]
        zero = LatencyConstraint("zero-age", Path((ac,)), max=0)
        tight = Sla(sla.name, sla.time_unit, sla.models, sla.dataflows, (*sla.constraints, zero))
        r = allocate(tight, 2, pinned={"A": "lp1", "C": "lp1", "B": "lp2"})
        assert r.status == "infeasible"
        assert set(r.conflict) == {"c-coincident", "zero-age"}
        assert set(r.conflict_options) == {"--pin C=lp1", "--pin B=lp2"}
        assert "`--pin C=lp1`" in r.message


class TestDeterminism:
    def test_two_runs_give_the_same_mapping(self) -> None:
        """Same inputs and options, same mapping (fixed seeds, deterministic solvers)."""
        sla = load_sla(RROSACE)
        first = allocate(sla, 4, objective="traffic", load_bound=0.25)
        second = allocate(sla, 4, objective="traffic", load_bound=0.25)
        assert first.sea is not None
        assert second.sea is not None
        assert first.sea.processors == second.sea.processors


class TestProgress:
    def test_line_shows_elapsed_best_bound_and_gap(self) -> None:
        """Best 170 and bound 17: gap (170 - 17) / 170 = 90.0 %."""
        p = Progress(io.StringIO(), live=False)
        p.update("exact search", 170.0, 17.0)
        line = p.line()
        assert "best     170" in line
        assert "bound      17" in line
        assert "gap  90.0%" in line
        assert line.endswith("  exact search")

    def test_not_a_terminal_prints_only_the_summary(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """Captured streams are not terminals: no progress line is drawn."""
        assert main(["allocate", str(FIG9), "--processors", "2"]) == 0
        captured = capsys.readouterr()
        assert "\r" not in captured.err + captured.out
        assert "best verified" not in captured.err


class TestLexicographicRegression:
    def test_least_traffic_among_least_load(self) -> None:
        """m0 -> m1 -> m3 and a lone m2 on two processors; loads 0.25, 0.25, 0.1, 0.

        The least max load is 0.35 (m0 and m1 apart, m2 beside one of them). Among
        those mappings, `{m0}` / `{m1, m2, m3}` or `{m0, m2}` / `{m1, m3}` cut only
        m0 -> m1 (traffic 1); `{m0, m3}` / `{m1, m2}` cuts both (traffic 2). The
        second stage starts from the first stage's mapping, a start HiGHS's
        presolve once turned into a false "optimal" at traffic 2.
        """
        from sla_sea.model import Dataflow, Model, Port

        models = (
            Model("m0", 4, outputs=(Port("o"),), cost=1.0),
            Model("m1", 4, inputs=(Port("i0"),), outputs=(Port("o"),), cost=1.0),
            Model("m2", 10, outputs=(Port("o"),), cost=1.0),
            Model("m3", 20, inputs=(Port("i0"),), outputs=(Port("o"),)),
        )
        d1 = Dataflow("m0", "o", "m1", "i0")
        d2 = Dataflow("m1", "o", "m3", "i0")
        lat = (
            LatencyConstraint("lat0", Path((d1,)), max=10),
            LatencyConstraint("lat1", Path((d2,)), max=10),
        )
        sla = Sla("chain", "ms", models, (d1, d2), lat)
        r = allocate(sla, 2, objective="balance", explain=False)
        assert r.status == "optimal"
        assert r.sea is not None
        assert max(loads(sla, r.sea).values()) == pytest.approx(0.35)
        assert traffic(sla, r.sea) == 1
