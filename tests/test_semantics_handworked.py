"""Hand-worked answers for the read rule, latencies and coincidence (docs/semantics.md 4-6).

Every expected value below is worked out by hand in the test's docstring from
``docs/semantics.md`` section 4: a consumer at ``t`` reads the latest producer
instance ``t_m`` with ``t_m <= t`` (same processor, producer earlier), ``t_m < t``
(same processor, producer later or itself), or ``t_m + ts_A <= t`` (producer on
another processor ``A``).
"""

from __future__ import annotations

from pathlib import Path as FsPath

import pytest

from sla_sea import check, load_sea_text, load_sla_text
from sla_sea.analysis.latency import dataflow_latency, path_latency
from sla_sea.cli import check_main
from sla_sea.loader import parse_path
from sla_sea.model import Sea, Sla
from sla_sea.semantics.readrule import Placement, read_rule
from sla_sea.source import Span


def system(model: str, mapping: str) -> tuple[Sla, Sea]:
    sla = load_sla_text(model, "model.yaml")
    return sla, load_sea_text(mapping, sla, "mapping.yaml")


def path(sla: Sla, text: str):  # type: ignore[no-untyped-def]
    return parse_path(text, sla, Span.point("test"))


TWO = """
sla: two
time_unit: ms
models:
  A: {{period: {pa}, offset: {oa}, outputs: [o]}}
  B: {{period: {pb}, offset: {ob}, inputs: [i], outputs: [o]}}
dataflows: [A.o -> B.i]
"""


def two(pa: int, pb: int, mapping: str, oa: int = 0, ob: int = 0) -> tuple[Sla, Sea]:
    return system(TWO.format(pa=pa, pb=pb, oa=oa, ob=ob), mapping)


class TestMultiRateAcrossProcessors:
    """Reads across processors, fast to slow and slow to fast."""

    def test_fast_to_slow(self) -> None:
        """A (5 ms, lp1 ts 5) -> B (20 ms, lp2): B@t reads A@t-5, always 5 ms old.

        B@t needs t_A + 5 <= t; A runs every 5, so t_A = t - 5: latency 5 at every
        instance. B@0 needs t_A <= -5: none, the initial value (one warm-up
        instance); steady from B@20.
        """
        sla, sea = two(5, 20, "sea: s\nprocessors: {lp1: [A], lp2: [B]}\n")
        lat = dataflow_latency(sla, sea, sla.dataflows[0])
        assert (lat.min, lat.max) == (5, 5)
        assert lat.rule.placement is Placement.REMOTE
        assert (lat.steady_from, lat.warmup_instances) == (20, 1)
        rule = read_rule(sla, sea, sla.dataflows[0])
        assert [rule.read(t) for t in (0, 20, 40)] == [None, 15, 35]

    def test_slow_to_fast(self) -> None:
        """A (20 ms, lp1 ts 20) -> B (5 ms, lp2 ts 5): latencies 20, 25, 30, 35.

        B@t needs t_A + 20 <= t. B@20 -> A@0 (20), B@25 -> A@0 (25), B@30 -> A@0
        (30), B@35 -> A@0 (35), B@40 -> A@20 (20). B@0..15 read the initial value:
        4 warm-up instances, steady from 20. Min 20, max 35.
        """
        sla, sea = two(20, 5, "sea: s\nprocessors: {lp1: [A], lp2: [B]}\n")
        lat = dataflow_latency(sla, sea, sla.dataflows[0])
        assert (lat.min, lat.max) == (20, 35)
        assert (lat.steady_from, lat.warmup_instances) == (20, 4)
        rule = read_rule(sla, sea, sla.dataflows[0])
        assert [rule.read(t) for t in (15, 20, 25, 35, 40)] == [None, 0, 0, 0, 20]

    def test_offset_producer(self) -> None:
        """A (10 ms, offset 5; lp1 ts 5) -> B (10 ms; lp2 ts 10): B@t reads A@t-5.

        B@0: needs t_A + 5 <= 0, but A first runs at 5: initial value. B@10: t_A <= 5,
        so A@5, latency 5. Every later instance likewise: min = max = 5, steady from 10.
        """
        sla, sea = two(10, 10, "sea: s\nprocessors: {lp1: [A], lp2: [B]}\n", oa=5)
        assert sea.processor("lp1").timestep == 5
        lat = dataflow_latency(sla, sea, sla.dataflows[0])
        assert (lat.min, lat.max, lat.steady_from) == (5, 5, 10)


class TestIntraProcessor:
    """Reads inside one processor: shared memory in the mapping's order."""

    def test_forward_read_is_same_step(self) -> None:
        """A before B on lp1 (both 10 ms): B@t reads A@t, latency 0, no warm-up."""
        sla, sea = two(10, 10, "sea: s\nprocessors: {lp1: [A, B]}\n")
        lat = dataflow_latency(sla, sea, sla.dataflows[0])
        assert (lat.min, lat.max, lat.steady_from, lat.warmup_instances) == (0, 0, 0, 0)
        assert lat.rule.placement is Placement.BEFORE

    def test_backward_read_is_previous_step(self) -> None:
        """B before A on lp1 (both 10 ms): B@t reads A@t-10 (t_A < t), latency 10.

        B@0 has no A instance before it: the initial value, one warm-up instance.
        """
        sla, sea = two(10, 10, "sea: s\nprocessors: {lp1: [B, A]}\n")
        lat = dataflow_latency(sla, sea, sla.dataflows[0])
        assert (lat.min, lat.max, lat.steady_from, lat.warmup_instances) == (10, 10, 10, 1)
        assert lat.rule.placement is Placement.AFTER

    def test_multi_rate_forward(self) -> None:
        """A (10 ms) before B (4 ms) on one processor (ts 2): latencies 0, 4, 8, 2, 6.

        B runs at 0, 4, 8, 12, 16, 20; the latest A with t_A <= t is 0, 0, 0, 10, 10,
        20: latencies 0, 4, 8, 2, 6, 0. Min 0, max 8.
        """
        sla, sea = two(10, 4, "sea: s\nprocessors: {lp1: [A, B]}\n")
        assert sea.processor("lp1").timestep == 2
        lat = dataflow_latency(sla, sea, sla.dataflows[0])
        assert (lat.min, lat.max) == (0, 8)


CHAIN = """
sla: chain
time_unit: ms
models:
  A: {period: 10, outputs: [o]}
  B: {period: 20, inputs: [i], outputs: [o]}
  C: {period: 5, inputs: [i], outputs: [o]}
dataflows: [A.o -> B.i, B.o -> C.i]
constraints:
  - {name: age, latency: A -> B -> C, max: 40}
"""


class TestMultiHopPath:
    """A path's latency composes the read rule hop by hop (formalism 5)."""

    def test_three_models_two_processors(self) -> None:
        """A (10) and C (5) on lp1 (ts 5), B (20) on lp2 (ts 20): path A -> B -> C.

        A -> B: B@t reads A with t_A + 5 <= t, so A@t-10. B -> C: C@t reads B with
        t_B + 20 <= t. B@0 would need A@-10: B@0 carries A's initial value, so C is
        steady once it reads B@20, i.e. from C@40. C@40 -> B@20 -> A@10: 30;
        C@45: 35; C@50: 40; C@55: 45; C@60 -> B@40 -> A@30: 30 again (window
        lcm(10, 20, 5) = 20: four instances). Min 30 (at C@40), max 45 (at C@55).
        The `max: 40` constraint fails at C@55 only: 1 of 4 instances.
        """
        sla, sea = system(CHAIN, "sea: s\nprocessors: {lp1: [A, C], lp2: [B]}\n")
        p = path(sla, "A -> B -> C")
        lat = path_latency(sla, sea, p)
        assert (lat.min, lat.max, lat.steady_from) == (30, 45, 40)
        assert [(i.model, i.time) for i in lat.witness_min.instances] == [
            ("A", 10),
            ("B", 20),
            ("C", 40),
        ]
        assert [(i.model, i.time) for i in lat.witness_max.instances] == [
            ("A", 10),
            ("B", 20),
            ("C", 55),
        ]
        report = check(sla, sea)
        (res,) = report.constraints
        assert not res.ok
        assert (res.violations, res.instances) == (1, 4)
        assert res.violating == ((55, 45),)  # type: ignore[union-attr]
        assert report.diagnostics[0].code == "E301"
        assert "45 > 40" in report.diagnostics[0].message


LOOP = """
sla: loop
time_unit: ms
models:
  A: {period: 10, inputs: [fb], outputs: [o]}
  B: {period: 10, inputs: [i], outputs: [o]}
dataflows: [A.o -> B.i, B.o -> A.fb]
constraints:
  - {name: forward, latency: A -> B, max: 10}
  - {name: feedback, latency: B -> A, max: 10}
"""


class TestFeedbackLoop:
    """An algebraic loop is broken by the order: one direction waits a step."""

    def test_loop_on_one_processor(self) -> None:
        """lp1: [A, B]. A -> B same step (0); B -> A previous step (10).

        A@t reads B@t-10 because B runs after A (t_B < t); B@t reads A@t. Both
        within `max: 10`; A@0 reads B's initial value (one warm-up instance).
        """
        sla, sea = system(LOOP, "sea: s\nprocessors: {lp1: [A, B]}\n")
        ab, ba = sla.dataflows
        assert (dataflow_latency(sla, sea, ab).max, dataflow_latency(sla, sea, ba).max) == (0, 10)
        assert dataflow_latency(sla, sea, ba).warmup_instances == 1
        report = check(sla, sea)
        assert report.ok

    def test_loop_across_processors(self) -> None:
        """A on lp1, B on lp2 (ts 10 each): both directions wait one timestep (10).

        With the order [B, A] on one processor instead, A -> B waits (10) and
        B -> A does not (0): the loop is broken on the other side.
        """
        sla, sea = system(LOOP, "sea: s\nprocessors: {lp1: [A], lp2: [B]}\n")
        assert [(r.latency.min, r.latency.max) for r in check(sla, sea).constraints] == [  # type: ignore[union-attr]
            (10, 10),
            (10, 10),
        ]
        sla, sea = system(LOOP, "sea: s\nprocessors: {lp1: [B, A]}\n")
        assert [(r.latency.min, r.latency.max) for r in check(sla, sea).constraints] == [  # type: ignore[union-attr]
            (10, 10),
            (0, 0),
        ]


COMMON = """
sla: fcc
time_unit: ms
models:
  S: {period: 10, outputs: [x]}
  COM: {period: 20, inputs: [x], outputs: [cmd]}
  MON: {period: 20, inputs: [x, cmd], outputs: [ok]}
dataflows: [S.x -> COM.x, S.x -> MON.x, COM.cmd -> MON.cmd]
constraints:
  - name: mon-coincident
    coincidence: MON
    paths: [S -> MON, S -> COM -> MON]
"""


class TestComMonPair:
    """The paper's COM/MON pair (Section VII-C, Fig. 15) in both orders."""

    def test_com_before_mon(self) -> None:
        """S on lp1 (ts 10); lp2 (ts 20): [COM, MON].

        MON@t reads S with t_S + 10 <= t: S@t-10. COM@t reads S@t-10 too, and MON
        reads COM@t (same step). Both paths originate at S@t-10: coincident.
        """
        sla, sea = system(COMMON, "sea: s\nprocessors: {lp1: [S], lp2: [COM, MON]}\n")
        report = check(sla, sea)
        assert report.ok
        (res,) = report.constraints
        assert (res.violations, res.instances, res.max_spread) == (0, 1, 0)  # type: ignore[union-attr]

    def test_mon_before_com(self) -> None:
        """lp2: [MON, COM]. MON@t reads COM@t-20 (COM runs after it), which read S@t-30.

        The direct path brings S@t-10: origins differ by 20 at every MON instance
        (1 of 1 per hyperperiod 20). The delays differ at the hop COM -> MON
        (20: COM runs after MON on lp2); the fix is to put COM before MON.
        """
        sla, sea = system(COMMON, "sea: s\nprocessors: {lp1: [S], lp2: [MON, COM]}\n")
        report = check(sla, sea)
        assert not report.ok
        (res,) = report.constraints
        assert (res.violations, res.instances, res.max_spread) == (1, 1, 20)  # type: ignore[union-attr]
        assert res.violating == ((40, 20),)  # type: ignore[union-attr]
        first = res.first  # type: ignore[union-attr]
        assert first is not None
        assert first.consumer.time == res.steady_from == 40  # type: ignore[union-attr]
        origins = sorted((t.path.label, t.origin.time) for t in first.traces)
        assert origins == [("S -> COM -> MON", 10), ("S -> MON", 30)]
        assert first.divergence is not None
        assert first.divergence.dataflow.label == "COM.cmd -> MON.cmd"
        assert first.divergence.delay == 20
        (diag,) = report.diagnostics
        assert diag.code == "E303"
        assert "origins differ by 20" in diag.message
        assert diag.help is not None
        assert "put `COM` before `MON` on processor `lp2`" in diag.help


FIG9 = """
sla: fig9
time_unit: ms
models:
  A: {period: 10, outputs: [t]}
  B: {period: 10, outputs: [t]}
  C: {period: 10, inputs: [a, b], outputs: [diff]}
dataflows: [A.t -> C.a, B.t -> C.b]
constraints:
  - name: c-coincident
    coincidence: C
    paths: [A -> C, B -> C]
  - {name: age, latency: A -> C, max: 10}
"""


class TestFig9:
    """The paper's Fig. 9: two partitions of A, B -> C."""

    def test_first_partition_coincides(self) -> None:
        """lp1: [A, B], lp2: [C]: both paths cross one boundary, C@t reads A@t-10, B@t-10.

        C[lt+1] = A[lt] - B[lt] = 0: origins equal at every instance.
        """
        sla, sea = system(FIG9, "sea: p1\nprocessors: {lp1: [A, B], lp2: [C]}\n")
        assert check(sla, sea).ok

    def test_second_partition_differs_by_one_step(self) -> None:
        """lp1: [A, C], lp2: [B]: C@t reads A@t (same step) but B@t-10 (remote).

        C[lt+1] = A[lt+1] - B[lt] = 1 step: the origins differ by 10 at every
        instance; the hop that differs is B.t -> C.b (10, across processors).
        """
        sla, sea = system(FIG9, "sea: p2\nprocessors: {lp1: [A, C], lp2: [B]}\n")
        report = check(sla, sea)
        assert not report.ok
        res = report.constraints[0]
        assert (res.violations, res.instances) == (1, 1)
        first = res.first  # type: ignore[union-attr]
        assert first is not None
        assert first.spread == 10
        assert first.divergence is not None
        assert first.divergence.dataflow.label == "B.t -> C.b"
        assert report.constraints[1].ok


class TestEmptyFromGroup:
    """A `from:` group with no path holds trivially, and says so (W401)."""

    MODEL = """
sla: empty
time_unit: ms
models:
  A: {period: 10, outputs: [t]}
  B: {period: 10, outputs: [t]}
  C: {period: 10, inputs: [a], outputs: [o]}
dataflows: [A.t -> C.a]
constraints:
  - {name: nothing, coincidence: C, from: B}
"""

    def test_warning(self) -> None:
        """B reaches C by no path: the group holds and W401 warns."""
        sla, sea = system(self.MODEL, "sea: s\nprocessors: {lp1: [A, B, C]}\n")
        report = check(sla, sea)
        assert report.ok
        (w,) = report.diagnostics
        assert (w.code, w.severity.value) == ("W401", "warning")
        assert "no simple path leads from `B` to `C`" in w.message

    def test_strict_fails_on_the_warning(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """Exit 0 by default, 1 under --strict (warnings fail the gate)."""
        model = tmp_path / "model.yaml"
        mapping = tmp_path / "mapping.yaml"
        model.write_text(self.MODEL)
        mapping.write_text("sea: s\nprocessors: {lp1: [A, B, C]}\n")
        assert check_main([str(model), str(mapping)]) == 0
        assert check_main([str(model), str(mapping), "--strict"]) == 1
        assert "warning[W401]" in capsys.readouterr().out
