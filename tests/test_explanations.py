"""Explanations that are true for the whole system and independent of listing order.

Every figure below is worked by hand with the read rule: a hop inside one
processor costs 0 when the producer runs first, a hop between processors one
timestep (10) late.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from sla_sea import CheckOptions, check, load_sea, load_sea_text, load_sla, load_sla_text
from sla_sea.analysis.hints import Move, apply_move
from sla_sea.analysis.report import Report
from sla_sea.analysis.verdicts import LatencyResult
from sla_sea.diagnostics import Diagnostic
from sla_sea.loader import LoadError
from sla_sea.model import Sea, Sla

FIVE = """
sla: five
time_unit: ms
models:
  S: {{period: 10, outputs: [y]}}
  A: {{period: 10, inputs: [s], outputs: [y]}}
  J: {{period: 10, inputs: [s, a], outputs: [y]}}
  T: {{period: 10, inputs: [j], outputs: [y]}}
  K: {{period: 10, inputs: [s], outputs: [y]}}
  C: {{period: 10, inputs: [t, k]}}
dataflows:
  - S.y -> A.s
  - A.y -> J.a
  - S.y -> J.s
  - J.y -> T.j
  - T.y -> C.t
  - S.y -> K.s
  - K.y -> C.k
constraints:
  - name: same
    coincidence: C
    paths: [{paths}]
  - name: long
    latency: S -> A -> J -> T -> C
    max: 20
  - name: short
    latency: S -> J -> T -> C
    max: 20
"""

FIVE_SEA = """
sea: five
processors:
  lp1: [S, J]
  lp2: [A]
  lp3: [T]
  lp4: [C]
  lp5: [K]
"""

ORDERS = (
    "S -> A -> J -> T -> C, S -> J -> T -> C, S -> K -> C",
    "S -> K -> C, S -> J -> T -> C, S -> A -> J -> T -> C",
)


def system(model: str, mapping: str) -> tuple[Sla, Sea]:
    sla = load_sla_text(model, "model.yaml")
    return sla, load_sea_text(mapping, sla, "mapping.yaml")


def diagnostic(report: Report, code: str) -> Diagnostic:
    (d,) = [d for d in report.diagnostics if d.code == code]
    return d


class TestDivergenceIgnoresPathOrder:
    """``S -> A -> J -> T -> C`` is 40 old (four remote hops); the two other
    paths are 20 old (``S -> J`` is free on lp1). Of the oldest path's hops,
    ``T.y -> C.t`` and ``J.y -> T.j`` are taken by the newest ``S -> J -> T -> C``
    too: moving them changes nothing. ``S.y -> A.s`` and ``A.y -> J.a`` (10 each)
    are the oldest path's own; the one nearest the consumer is ``A.y -> J.a``.
    Moving ``A`` before ``J`` on lp1 makes both its hops free: 20 = 20 = 20.
    """

    @pytest.mark.parametrize("order", ORDERS)
    def test_blames_the_oldest_paths_own_hop(self, order: str) -> None:
        sla, sea = system(FIVE.format(paths=order), FIVE_SEA)
        report = check(sla, sea)
        e = diagnostic(report, "E303")
        assert "origins differ by 20" in e.message
        assert any("differ at hop `A.y -> J.a`: 10" in n for n in e.notes)
        assert e.help is not None
        assert e.help.startswith("move `A` to processor `lp1`, before `J`")

    @pytest.mark.parametrize("order", ORDERS)
    def test_the_proposed_move_fixes_every_constraint(self, order: str) -> None:
        sla, sea = system(FIVE.format(paths=order), FIVE_SEA)
        assert [r.constraint.name for r in check(sla, sea).constraints if not r.ok] == [
            "same",
            "long",
        ]
        moved = apply_move(sla, sea, Move("A", "J"))
        assert moved is not None
        assert moved.processor("lp1").order == ("S", "A", "J")
        assert check(sla, moved).ok


TWO_CONSTRAINTS = """
sla: trade-off
time_unit: ms
models:
  A: {period: 10, outputs: [t]}
  B: {period: 10, outputs: [t]}
  C: {period: 10, inputs: [a, b]}
  D: {period: 10, inputs: [b]}
dataflows:
  - A.t -> C.a
  - B.t -> C.b
  - B.t -> D.b
constraints:
  - name: c-coincident
    coincidence: C
    paths: [A -> C, B -> C]
  - name: d-fresh
    latency: B -> D
    max: 0
"""

TRADE_OFF_SEA = """
sea: trade-off
processors:
  lp1: [A, C]
  lp2: [B, D]
"""


class TestHelpKeepsTheOtherConstraints:
    """C reads A at age 0 (same processor, A first) and B at age 10 (remote):
    origins differ by 10. The naive fix, moving B before C on lp1, aligns C
    (0 = 0) but makes ``B -> D`` remote: latency 10 > 0 breaks ``d-fresh``.
    The other way, putting A after C, makes C read A@0 and B@0 (aligned) and
    touches no other constraint.
    """

    def test_the_naive_move_breaks_the_other_constraint(self) -> None:
        sla, sea = system(TWO_CONSTRAINTS, TRADE_OFF_SEA)
        moved = apply_move(sla, sea, Move("B", "C"))
        assert moved is not None
        report = check(sla, moved)
        assert {r.constraint.name: r.ok for r in report.constraints} == {
            "c-coincident": True,
            "d-fresh": False,
        }
        (d_fresh,) = [r for r in report.constraints if isinstance(r, LatencyResult)]
        assert d_fresh.latency.max == 10

    def test_help_proposes_the_move_that_keeps_everything(self) -> None:
        sla, sea = system(TWO_CONSTRAINTS, TRADE_OFF_SEA)
        e = diagnostic(check(sla, sea), "E303")
        assert e.help is not None
        assert e.help.startswith("put `A` after `C` on processor `lp1`")
        assert "move `B` to processor `lp1`, before `C` would break `d-fresh`" in e.notes
        moved = apply_move(sla, sea, Move("A", "C", before=False))
        assert moved is not None
        assert check(sla, moved).ok

    def test_without_a_safe_move_help_names_the_allocator(self) -> None:
        """``a-fresh`` (A -> C at most 0) forbids delaying A too: no single move is safe."""
        model = TWO_CONSTRAINTS + "  - name: a-fresh\n    latency: A -> C\n    max: 0\n"
        sla, sea = system(model, TRADE_OFF_SEA)
        e = diagnostic(check(sla, sea), "E303")
        assert e.help is not None
        assert "move `B`" not in e.help and "put `A`" not in e.help
        assert "`sla allocate model.yaml --near mapping.yaml -o repaired.yaml`" in e.help
        assert "move `B` to processor `lp1`, before `C` would break `d-fresh`" in e.notes
        after = apply_move(sla, sea, Move("A", "C", before=False))
        assert after is not None
        assert not {r.constraint.name for r in check(sla, after).violated} - {"a-fresh"}
        assert "a-fresh" in {r.constraint.name for r in check(sla, after).violated}

    def test_a_move_that_keeps_everything_is_still_proposed(self) -> None:
        """Without ``d-fresh`` the naive move is the fix, and is printed."""
        model = TWO_CONSTRAINTS.split("  - name: d-fresh", maxsplit=1)[0]
        sla, sea = system(model, TRADE_OFF_SEA)
        e = diagnostic(check(sla, sea), "E303")
        assert e.help is not None
        assert e.help.startswith("move `B` to processor `lp1`, before `C`")


LOOP = """
sla: loop
time_unit: ms
models:
  A: {{period: 10, inputs: [a], outputs: [y], initial: {{y: 0}}}}
dataflows: [A.y -> A.a]
constraints:
  - name: own
    latency: {path}
    max: 10
"""


class TestSelfLoopLatency:
    """A reads at t its own output of t - 10: latency 10 on the one dataflow."""

    @pytest.mark.parametrize("path", ["[A.y -> A.a]", "A.y -> A.a", "A -> A"])
    def test_one_dataflow_is_a_path(self, path: str) -> None:
        sla, sea = system(LOOP.format(path=path), "sea: l\nprocessors:\n  lp1: [A]\n")
        (r,) = check(sla, sea).constraints
        assert isinstance(r, LatencyResult)
        assert (r.latency.min, r.latency.max, r.ok) == (10, 10, True)

    def test_a_longer_walk_round_the_loop_is_refused(self) -> None:
        with pytest.raises(LoadError) as exc:
            load_sla_text(LOOP.format(path="[A.y -> A.a, A.y -> A.a]"), "model.yaml")
        assert [d.code for d in exc.value.diagnostics] == ["E207"]
        assert "visits `A` twice" in exc.value.diagnostics[0].message


class TestImpossibleMove:
    def test_a_written_timestep_that_does_not_fit_refuses_the_move(self) -> None:
        """lp1 runs at a written timestep 10; B's period 5 would not fit there: the
        naive move of B is impossible and the note says why."""
        model = TWO_CONSTRAINTS.replace("B: {period: 10", "B: {period: 5")
        mapping = "sea: s\nprocessors:\n  lp1: {order: [A, C], timestep: 10}\n  lp2: [B, D]\n"
        sla, sea = system(model, mapping)
        assert apply_move(sla, sea, Move("B", "C")) is None
        e = diagnostic(check(sla, sea), "E303")
        assert any(
            n.startswith("move `B` to processor `lp1`, before `C` is not possible") for n in e.notes
        )


def test_without_explanations_the_verdicts_stay_and_only_their_diagnostics_go() -> None:
    """`CheckOptions(explain=False)` (what `sla-check -q` asks for): the same verdicts,
    figures and other diagnostics; each violated constraint loses its explanation."""
    root = Path(__file__).resolve().parent.parent / "examples" / "rrosace"
    sla = load_sla(root / "model.yaml")
    sea = load_sea(root / "mappings" / "distributed.yaml", sla)
    full = check(sla, sea)
    lean = check(sla, sea, options=CheckOptions(explain=False))
    assert lean.constraints == full.constraints
    assert (lean.ok, lean.dataflows, lean.paths) == (full.ok, full.dataflows, full.paths)
    assert set(lean.diagnostics) <= set(full.diagnostics)
    gone = [d for d in full.diagnostics if d not in lean.diagnostics]
    assert len(gone) == len(full.violated) == 10
    assert all(d.severity.value == "error" for d in gone)
