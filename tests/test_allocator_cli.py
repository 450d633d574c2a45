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
        text = capsys.readouterr().err  # the summary is for people: stderr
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
        out = capsys.readouterr().err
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


def _two_monitors() -> Sla:
    """A feeds B, C and D; C and D each compare A's value direct and through B.

    With exactly 4 processors every model is alone: `A -> C` has one remote
    hop (delay 10) and `A -> B -> C` two (delay 20), so each coincidence breaks
    on its own, whatever the order; with fewer processors both can hold.
    """
    from sla_sea.model import CoincidenceConstraint, Dataflow, Model, Port

    models = (
        Model("A", 10, outputs=(Port("t"),)),
        Model("B", 10, inputs=(Port("a"),), outputs=(Port("t"),)),
        Model("C", 10, inputs=(Port("a"), Port("b"))),
        Model("D", 10, inputs=(Port("a"), Port("b"))),
    )
    ab, ac = Dataflow("A", "t", "B", "a"), Dataflow("A", "t", "C", "a")
    bc = Dataflow("B", "t", "C", "b")
    ad, bd = Dataflow("A", "t", "D", "a"), Dataflow("B", "t", "D", "b")
    c = CoincidenceConstraint("c-at-C", "C", paths=(Path((ac,)), Path((ab, bc))))
    d = CoincidenceConstraint("c-at-D", "D", paths=(Path((ad,)), Path((ab, bd))))
    return Sla("monitors", "ms", models, (ab, ac, bc, ad, bd), (c, d))


class TestWhatIsTrue:
    """The summary says what is true: which constraints conflict, what the solver proved."""

    def test_every_constraint_that_cannot_hold_alone_is_named(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """Both coincidences break alone on 4 processors: both named (deletion filtering
        alone keeps the last one it tries, and named only `c-at-D`)."""
        r = allocate(_two_monitors(), 4, exact=True)
        assert r.status == "infeasible"
        assert r.conflict_alone == ("c-at-C", "c-at-D")
        assert r.conflict == ("c-at-C", "c-at-D")
        assert r.conflict_options == ("--processors 4",)
        assert r.message == (
            "neither `c-at-C` nor `c-at-D` can hold with exactly 4 processors, even alone"
        )

    def test_cpsat_says_what_it_proved(self) -> None:
        """CP-SAT on R-ROSACE, 3 processors, no time limit: no "time limit" claimed.

        CP-SAT's OPTIMAL is for its integer restriction of the MILP; the max load
        0.2 (`flight_dynamics` alone: 1.0 / 5) meets its lower bound, so the load
        is proven least, the traffic at that load is not.
        """
        pytest.importorskip("ortools")
        r = allocate(load_sla(RROSACE), 3, solver="cpsat")
        assert r.status == "feasible"
        assert r.solver_status == "OPTIMAL"
        assert "time limit" not in r.message
        assert "CP-SAT reports OPTIMAL on its integer model" in r.message
        assert "so it is optimal for the max load" in r.message
        assert r.gap == pytest.approx(0.0)

    def test_scip_at_its_gap_is_optimal(self) -> None:
        """SCIP stopping at the relative gap it was given is "optimal", like HiGHS."""
        pytest.importorskip("pyscipopt")
        r = allocate(load_sla(RROSACE), 3, solver="scip")
        assert (r.status, r.message) == ("optimal", "")

    def test_balance_without_costs_warns(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """Fig. 9 has no `cost`: every load is 0 and balancing compared nothing."""
        assert main(["allocate", str(FIG9), "-n", "2", "-o", str(tmp_path / "m.yaml")]) == 0
        err = capsys.readouterr().err
        assert (
            "warning: no model of `fig9` has a `cost`, so every load is 0: `balance` had "
            "nothing to balance (the mapping has the least traffic); give each model the time "
            "one run takes, in ms, under `models:` (e.g. `A: {period: 10, cost: 1}`)"
        ) in err

    def test_costs_given_no_warning(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        assert main(["allocate", str(RROSACE), "-n", "3", "-o", str(tmp_path / "m.yaml")]) == 0
        assert "warning:" not in capsys.readouterr().err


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
