"""Hand-worked chain figures: data ages and reaction times, job by job.

Conventions (``docs/semantics.md`` section 8): a job reads at its instant ``t``;
the last model's job writes at ``t + ts`` of its processor; a consumer job at
``t`` reads the latest producer job ``t_m`` with ``t_m + d <= t`` (``d = ts`` of
the producer's processor across processors or when the producer runs later in
the order, ``0`` when it runs earlier on the same processor). For a backward job
chain ending at the last job ``J_E``:

- reduced data age = write of ``J_E`` - read of the first job;
- data age = write of the job after ``J_E`` (the overwrite) - read of the first job.

For an event just after the read of a first-model job ``J``, the forward job
chain starts at the job after ``J`` and takes, hop by hop, the first job that
reads the previous one (or a later one):

- reaction time = write of the chain's last job - read of ``J``;
- reduced reaction time = write of the chain's last job - read of its first job.

The steady window is the lcm of the path's periods.
"""

from __future__ import annotations

import json
from pathlib import Path as FsPath

import pytest

from sla_sea import chain_metrics, check, load_sea_text, load_sla_text
from sla_sea.analysis.chains import ChainMetrics, forward_chain
from sla_sea.analysis.latency import path_latency
from sla_sea.cli import check_main
from sla_sea.diagnostics import LoadError
from sla_sea.model import Sea, Sla


def system(models: str, dataflows: str, processors: str, path: str) -> tuple[Sla, Sea]:
    sla = load_sla_text(
        "sla: hand\ntime_unit: ms\nmodels:\n"
        + models
        + f"dataflows: [{dataflows}]\n"
        + f"constraints:\n  - {{name: chain, latency: {path}, max: 1000}}\n",
        "model.yaml",
    )
    return sla, load_sea_text("sea: hand\nprocessors:\n" + processors, sla, "mapping.yaml")


def figures(sla: Sla, sea: Sea) -> ChainMetrics:
    c = sla.constraints[0]
    assert c.kind == "latency"
    return chain_metrics(sla, sea, c.path)


def jobs(chain: object) -> list[str]:
    return [str(j) for j in chain.jobs]  # type: ignore[attr-defined]


class TestTwoTaskLet:
    """A (10 ms, offset 3) -> B (5 ms), each alone on a processor stepping at its period."""

    def test_phases_3_and_1(self) -> None:
        """A on ``{ts 10, phase 3}``, B on ``{ts 5, phase 1}``.

        A runs at 3, 13, 23...; B at 1, 6, 11, 16, 21, 26... B@t reads A@t_A with
        t_A + 10 <= t. B@11 needs t_A <= 1: none (warm-up). B@16 -> A@3 (age 13),
        B@21 -> A@3 (18), B@26 -> A@13 (13), B@31 -> A@13 (18): window 10, two
        B jobs, steady from 16; L = 13..18.

        Backward chains: (A@3, B@16) writes at 21: reduced data age 21 - 3 = 18,
        overwritten by B@21's write at 26: data age 23. (A@3, B@21) writes at 26:
        23, overwritten at 31: 28. So min/max reduced data age 18/23, max data
        age 28.

        Forward chains (window from A@3, one A job): an event just after A@3's read
        is read by A@13, visible at 23; the first B at or after 23 is B@26, which
        writes at 31: reaction time 31 - 3 = 28, reduced 31 - 13 = 18.

        The LET identities: L_max + T_B = 23, L_max + 2 T_B = 28, reduced reaction
        time L_max + 2 T_B - T_A = 18, L_min + T_B = 18.
        """
        sla, sea = system(
            "  A: {period: 10, offset: 3, outputs: [o]}\n"
            "  B: {period: 5, offset: 1, inputs: [i]}\n",
            "A.o -> B.i",
            "  a: {order: [A], timestep: 10, phase: 3}\n  b: {order: [B], timestep: 5, phase: 1}\n",
            "A -> B",
        )
        lat = path_latency(sla, sea, sla.constraints[0].path)  # type: ignore[union-attr]
        assert (lat.min, lat.max, lat.steady_from) == (13, 18, 16)
        m = figures(sla, sea)
        assert (m.min_reduced_data_age, m.max_reduced_data_age, m.max_data_age) == (18, 23, 28)
        assert (m.max_reaction_time, m.max_reduced_reaction_time) == (28, 18)
        assert jobs(m.witness_max_data_age) == ["A@3", "B@21"]
        assert (m.witness_max_data_age.start, m.witness_max_data_age.end) == (3, 31)
        assert jobs(m.witness_min_reduced_data_age) == ["A@3", "B@16"]
        assert jobs(m.witness_max_reaction_time) == ["A@13", "B@26"]
        assert (m.witness_max_reaction_time.start, m.witness_max_reaction_time.end) == (3, 31)
        assert m.witness_max_reduced_reaction_time.start == 13

    def test_write_lands_on_a_read(self) -> None:
        """B at offset 3 on ``{ts 5, phase 3}``: A@13's write at 23 is read by B@23.

        B runs at 3, 8, 13, 18, 23, 28... B@13 -> A@3 (10), B@18 -> A@3 (15),
        B@23 -> A@13 (10: A@13 becomes visible at 13 + 10 = 23, exactly B@23's
        read, and a write at an instant precedes the reads at that instant),
        B@28 -> A@13 (15). L = 10..15.

        Reduced data ages: (A@3, B@13) 18 - 3 = 15, (A@3, B@18) 23 - 3 = 20;
        data age of (A@3, B@18): overwritten by B@23's write at 28: 25.

        Forward: an event just after A@3's read is read by A@13, visible at 23:
        B@23 reads it (not B@28) and writes at 28: reaction time 28 - 3 = 25,
        reduced 28 - 13 = 15. Had the read at 23 missed the write, both would be
        5 ms longer.
        """
        sla, sea = system(
            "  A: {period: 10, offset: 3, outputs: [o]}\n"
            "  B: {period: 5, offset: 3, inputs: [i]}\n",
            "A.o -> B.i",
            "  a: {order: [A], timestep: 10, phase: 3}\n  b: {order: [B], timestep: 5, phase: 3}\n",
            "A -> B",
        )
        m = figures(sla, sea)
        assert (m.min_reduced_data_age, m.max_reduced_data_age, m.max_data_age) == (15, 20, 25)
        assert (m.max_reaction_time, m.max_reduced_reaction_time) == (25, 15)
        assert jobs(m.witness_max_reaction_time) == ["A@13", "B@23"]
        assert [str(j) for j in forward_chain(sla, sea, sla.constraints[0].path, 13)] == [  # type: ignore[union-attr]
            "A@13",
            "B@23",
        ]


class TestThreeTasks:
    """Three-task chains: LET-shaped with three phases, and one with a shared processor."""

    def test_let_three_phases(self) -> None:
        """A (20, offset 5) -> B (10, offset 2) -> C (5), each on ``{ts T, phase offset}``.

        A: 5, 25, 45...; B: 2, 12, 22, 32, 42, 52...; C: 0, 5, 10...
        B@t reads A with t_A <= t - 20; C@t reads B with t_B <= t - 10.
        The first B with a produced input is B@32 (-> A@5), the first C reading it
        is C@45: steady from 45, window 20, four C jobs:
        C@45 -> B@32 -> A@5 (L 40), C@50 -> B@32 -> A@5 (45),
        C@55 -> B@42 -> A@5 (50), C@60 -> B@42 -> A@5 (55); then C@65 -> B@52 -> A@25 (40).

        Reduced data ages L + 5: 45..60. Max data age: (A@5, B@42, C@60), overwritten by
        C@65's write at 70: 65.
        Forward (one A job per window, from A@5): an event just after A@5's read is
        read by A@25, visible at 45; the first B at or after 45 is B@52, visible at
        62; the first C at or after 62 is C@65, which writes at 70: reaction time
        70 - 5 = 65, reduced 70 - 25 = 45.
        """
        sla, sea = system(
            "  A: {period: 20, offset: 5, outputs: [o]}\n"
            "  B: {period: 10, offset: 2, inputs: [i], outputs: [o]}\n"
            "  C: {period: 5, inputs: [i]}\n",
            "A.o -> B.i, B.o -> C.i",
            "  a: {order: [A], timestep: 20, phase: 5}\n"
            "  b: {order: [B], timestep: 10, phase: 2}\n"
            "  c: [C]\n",
            "A -> B -> C",
        )
        m = figures(sla, sea)
        assert (m.min_reduced_data_age, m.max_reduced_data_age, m.max_data_age) == (45, 60, 65)
        assert (m.max_reaction_time, m.max_reduced_reaction_time) == (65, 45)
        assert jobs(m.witness_max_data_age) == ["A@5", "B@42", "C@60"]
        assert jobs(m.witness_max_reaction_time) == ["A@25", "B@52", "C@65"]
        assert (m.window, m.backward_from, m.forward_from) == (20, 45, 5)

    def test_shared_processor(self) -> None:
        """A (10) before B (20) on lp1 (ts 10); C (5, offset 2) on lp2 ``{ts 5, phase 2}``.

        B@t reads A@t (same processor, A first: written at t, read at t). C@t reads
        B with t_B + 10 <= t. C: 2, 7, 12...; C@12 -> B@0 -> A@0 (12), C@17 -> B@0
        (17), C@22 -> B@0 (22), C@27 -> B@0 (27), C@32 -> B@20 -> A@20 (12): window
        20, L = 12..27.

        Reduced data ages L + 5 = 17..32; max data age: (A@0, B@0, C@27),
        overwritten by C@32's write at 37: 37.
        Forward, window from the first A at or after the latest offset (2): A@10
        and A@20. After A@10: A@20 -> B@20 (same step) -> C@32 (20 + 10 <= 32),
        writes 37: 27. After A@20: A@30 -> B@40 -> C@52, writes 57: 37, the
        maximum (equal to the max data age); reduced 57 - 30 = 27.
        """
        sla, sea = system(
            "  A: {period: 10, outputs: [o]}\n"
            "  B: {period: 20, inputs: [i], outputs: [o]}\n"
            "  C: {period: 5, offset: 2, inputs: [i]}\n",
            "A.o -> B.i, B.o -> C.i",
            "  lp1: {order: [A, B], timestep: 10}\n  lp2: {order: [C], timestep: 5, phase: 2}\n",
            "A -> B -> C",
        )
        m = figures(sla, sea)
        assert (m.min_reduced_data_age, m.max_reduced_data_age, m.max_data_age) == (17, 32, 37)
        assert (m.max_reaction_time, m.max_reduced_reaction_time) == (37, 27)
        assert jobs(m.witness_max_reaction_time) == ["A@30", "B@40", "C@52"]
        assert m.witness_max_reaction_time.start == 20


class TestReports:
    """The figures reach the JSON report, the records and ``sla-check --chains``."""

    MODEL = (
        "sla: two\ntime_unit: ms\nmodels:\n"
        "  A: {period: 10, offset: 3, outputs: [o]}\n"
        "  B: {period: 5, offset: 3, inputs: [i]}\n"
        "dataflows: [A.o -> B.i]\n"
        "constraints:\n  - {name: age, latency: A -> B, max: 15}\n"
    )
    MAPPING = (
        "sea: let\nprocessors:\n"
        "  a: {order: [A], timestep: 10, phase: 3}\n"
        "  b: {order: [B], timestep: 5, phase: 3}\n"
    )

    def test_json_and_records(self) -> None:
        """The JSON ``chain`` object of the write-on-read system (figures above)."""
        sla = load_sla_text(self.MODEL, "model.yaml")
        report = check(sla, load_sea_text(self.MAPPING, sla, "mapping.yaml"))
        chain = report.to_dict()["constraints"][0]["chain"]
        assert {k: chain[k] for k in chain if k not in ("witnesses", "window")} == {
            "max_data_age": 25,
            "max_reduced_data_age": 20,
            "min_reduced_data_age": 15,
            "max_reaction_time": 25,
            "max_reduced_reaction_time": 15,
        }
        w = chain["witnesses"]["max_reaction_time"]
        assert w == {
            "direction": "forward",
            "start": 3,
            "end": 28,
            "length": 25,
            "jobs": [{"model": "A", "time": 13}, {"model": "B", "time": 23}],
        }
        row = report.to_records("constraints")[0]
        assert (row["chain_max_data_age"], row["chain_max_reduced_reaction_time"]) == (25, 15)
        (chains,) = report.to_records("chains")
        assert (chains["name"], chains["path"], chains["max_reaction_time"]) == (
            "age",
            "A -> B",
            25,
        )

    def test_cli_chains(
        self, tmp_path: pytest.TempPathFactory, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """``--chains`` before the files takes no file as its path; ``--chains PATH`` in JSON."""
        model = tmp_path / "model.yaml"  # type: ignore[operator]
        mapping = tmp_path / "mapping.yaml"  # type: ignore[operator]
        model.write_text(self.MODEL)
        mapping.write_text(self.MAPPING)
        assert check_main(["--chains", str(model), str(mapping), "--no-color"]) == 0
        out = capsys.readouterr().out
        assert "A -> B  15..20            25            25            15" in out
        assert check_main([str(model), str(mapping), "--chains", "A -> B", "-f", "json"]) == 0
        data = json.loads(capsys.readouterr().out)
        assert data["chains"][0]["path"] == "A -> B"
        assert data["chains"][0]["max_reaction_time"] == 25
        assert check_main([str(model), str(mapping), "--chains", "B -> A"]) == 2
        assert "E209" in capsys.readouterr().err


class TestTwoMeasures:
    """A latency of 0..0 beside a data age of 20: the report says why both hold."""

    def test_the_line_that_explains_them(self, capsys: pytest.CaptureFixture[str]) -> None:
        """Fig. 9, partition 2: A runs before C on lp1 (timestep 10), so `A -> C` has latency 0;
        C@0's output stands until C@10 writes at 10 + 10: data age 0 + 10 + 10 = 20."""
        fig9 = str(FsPath(__file__).resolve().parent.parent / "examples" / "fig9") + "/"
        assert check_main([fig9 + "model.yaml", fig9 + "partition-2.yaml", "--no-color"]) == 1
        lines = capsys.readouterr().out.splitlines()
        assert lines[-1] == (
            "  latency 0..0 but max data age 20 (`age`): the latency ends when the last model "
            "reads the data, the data age when that model's output is overwritten: 0 + 10 "
            "(period of `C`) + 10 (its processor's timestep) = 20; see docs/semantics.md, section 8"
        )

    def test_no_line_when_the_latency_is_not_zero(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """Partition 1: `A -> C` crosses processors (latency 10), nothing to explain."""
        fig9 = str(FsPath(__file__).resolve().parent.parent / "examples" / "fig9") + "/"
        assert check_main([fig9 + "model.yaml", fig9 + "partition-1.yaml", "--no-color"]) == 0
        assert "latency 0..0 but" not in capsys.readouterr().out


class TestPhaseLoading:
    """``phase`` in the mapping: steps at phase + k * timestep."""

    M = (
        "sla: x\ntime_unit: ms\nmodels:\n"
        "  A: {period: 10, offset: 3}\n  B: {period: 20, offset: 13}\n"
    )

    def load(self, processors: str) -> Sea:
        sla = load_sla_text(self.M, "model.yaml")
        return load_sea_text("sea: s\nprocessors:\n" + processors, sla, "mapping.yaml")

    def codes(self, processors: str) -> list[str]:
        with pytest.raises(LoadError) as exc:
            self.load(processors)
        return [d.code for d in exc.value.diagnostics]

    def test_phase_and_default_timestep(self) -> None:
        """Offsets 3 and 13 with phase 3: the default timestep is gcd(10, 20, 0, 10) = 10."""
        sea = self.load("  lp: {order: [A, B], phase: 3}\n")
        p = sea.processors[0]
        assert (p.timestep, p.phase) == (10, 3)
        assert [t for t in range(40) if p.steps_at(t)] == [3, 13, 23, 33]

    def test_offset_off_the_steps(self) -> None:
        """Timestep 10 with phase 0 cannot run A at 3 (E214); the help names phase 3.

        With phase 5, 3 - 5 is no multiple of 10 either (E214).
        """
        sla = load_sla_text(self.M, "model.yaml")
        with pytest.raises(LoadError) as exc:
            load_sea_text(
                "sea: s\nprocessors:\n  lp: {order: [A, B], timestep: 10}\n", sla, "m.yaml"
            )
        (d,) = exc.value.diagnostics
        assert d.code == "E214"
        assert d.help is not None and "`phase: 3`" in d.help
        assert self.codes("  lp: {order: [A, B], timestep: 10, phase: 5}\n") == ["E214"]

    def test_phase_not_below_timestep(self) -> None:
        """A phase of 13 with timestep 10 is out of range (E106); a negative one too."""
        assert self.codes("  lp: {order: [A, B], timestep: 10, phase: 13}\n") == ["E106"]
        assert self.codes("  lp: {order: [A, B], timestep: 10, phase: -1}\n") == ["E106"]
