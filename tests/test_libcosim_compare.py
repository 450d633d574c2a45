"""sla_sea's prediction against libcosim, a co-simulation master nobody here wrote.

Every configuration below is an OSP-IS ``OspSystemStructure.xml`` of stamp FMUs
(:mod:`tests.stamp_cosim`), run in libcosim's fixed-step algorithm through
libcosimpy, and imported with ``sla import`` (which writes the SLA and the SEA,
``exchange: common-steps``). Laws:

- every read libcosim performs (consumer, input, step start time) shows the
  producer step that ``sla_sea.semantics.readrule.read_rule`` predicts for the imported SEA,
  also along chains of forwarded stamps (multi-hop provenance): on R-ROSACE's
  topology (15 simulators at 5/10/20 ms, the cross-wired flags) and on random
  multi-rate systems (step sizes 1..6 ms, feedback loops, self-loops, fan-in
  and fan-out: the first 50 of a seeded sequence in the default run, its first
  200 under ``-m deep``, which CI runs; ``SLA_LIBCOSIM_SYSTEMS`` sets the 200);
- the same stamp FMUs run by sla_sea's own executor under the imported SEA read
  what libcosim reads;
- a coincidence constraint that ``sla-check`` reports violated shows, in
  libcosim's stamps, exactly the violating instants, spreads and origins that
  the report gives.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import random
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("libcosimpy")
pytest.importorskip("fmpy")

from sla_sea.cli import main as cli_main
from sla_sea.engines.inprocess import simulate
from sla_sea.fmi.runtime import close_all, with_fmus
from sla_sea.loader import load_sea, load_sla
from tests.stamp_cosim import (
    Connection,
    StampSystem,
    duration_for,
    first_difference,
    one_processor_each,
    predict,
    random_system,
    run_libcosim,
    write_osp,
)

ROOT = Path(__file__).resolve().parents[1]
#: Random systems of the default run; the slow run takes SYSTEMS from the same sequence.
SEED = 20261215
QUICK_SYSTEMS = 50
SYSTEMS = int(os.environ.get("SLA_LIBCOSIM_SYSTEMS", "200"))


def sla_import(osp: Path) -> tuple[Any, Any]:
    """``sla import OSP -o model.yaml --mapping-out mapping.yaml``, then both loaded."""
    model, mapping = osp.parent / "model.yaml", osp.parent / "mapping.yaml"
    with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
        code = cli_main(["import", str(osp), "-o", str(model), "--mapping-out", str(mapping)])
    assert code == 0
    sla = load_sla(str(model))
    assert sla.time_unit == "ms"
    return sla, load_sea(str(mapping), sla)


def rrosace_system() -> StampSystem:
    """R-ROSACE's simulators, periods and dataflows, every output a stamp."""
    sla = load_sla(str(ROOT / "examples" / "rrosace" / "model.yaml"))
    conns = tuple(
        Connection(
            df.producer, "stamp", df.consumer, sla.model(df.consumer).input_names.index(df.input)
        )
        for df in sla.dataflows
    )
    steps = {m.name: m.period for m in sla.models}
    return StampSystem(steps, conns, name="r-rosace")


class TestReadForRead:
    """libcosim's reads are the imported SEA's predicted reads."""

    def test_rrosace_topology(self, stamp_fmus: dict[int, Path], tmp_path: Path) -> None:
        system = rrosace_system()
        assert len(system.steps) == 15
        osp = write_osp(system, tmp_path, stamp_fmus)
        sla, sea = sla_import(osp)
        assert sea.exchange == "common-steps"
        duration = duration_for(system)
        seen = run_libcosim(tmp_path, system, duration)
        expected = predict(system, sla, sea, duration)
        assert first_difference(expected, seen) == []
        # Hand-worked: both MONs step every 20 ms (harmonic): a read at t sees
        # the other MON's step at t - 20 ms, whose value libcosim transfers at t.
        rrosace = load_sla(str(ROOT / "examples" / "rrosace" / "model.yaml"))
        flag = ("fcc1_mon", rrosace.model("fcc1_mon").input_names.index("other_master_in_law"))
        assert {t: v for (m, k, t), v in seen.items() if (m, k) == flag and t <= 60} == {
            0: None,  # fcc2_mon's first step (0 ms) is published at 20 ms
            20: 0,
            40: 20,
            60: 40,
        }

    def test_sla_sea_executor_runs_the_stamp_fmus_as_libcosim_does(
        self, stamp_fmus: dict[int, Path], tmp_path: Path
    ) -> None:
        """The same FMUs under sla_sea's executor and the imported SEA: libcosim's reads."""
        system = rrosace_system()
        osp = write_osp(system, tmp_path, stamp_fmus)
        sla, sea = sla_import(osp)
        duration = duration_for(system)
        seen = run_libcosim(tmp_path, system, duration)
        variant = {m: stamp_fmus[system.variant(m)] for m in system.steps}
        impls = with_fmus(sla, {}, {m: str(f) for m, f in variant.items()})
        try:
            run = simulate(sla, sea, impls, duration=duration, provenance=True)
        finally:
            close_all(impls.values())
        assert run.reads is not None
        ours = {
            (r.consumer, int(r.input[2:]), r.time): r.source
            for r in run.reads
            if r.time + system.steps[r.consumer] <= duration
        }
        connected = {(c.consumer, c.k) for c in system.connections}
        theirs = {key: v for key, v in seen.items() if key[:2] in connected}
        assert ours == theirs

    def test_random_systems(self, stamp_fmus: dict[int, Path], tmp_path: Path) -> None:
        """50 random systems; the non-harmonic ones also refute every-step reading."""
        _compare_random(stamp_fmus, tmp_path, count=QUICK_SYSTEMS)

    @pytest.mark.deep
    def test_many_random_systems(self, stamp_fmus: dict[int, Path], tmp_path: Path) -> None:
        """The first SYSTEMS of the same sequence (200: the figures of docs/fmi.md)."""
        _compare_random(stamp_fmus, tmp_path, count=SYSTEMS)


def _compare_random(stamp_fmus: dict[int, Path], tmp_path: Path, *, count: int) -> None:
    rng = random.Random(SEED)
    reads = refuted = 0
    for i in range(count):
        system = random_system(rng)
        folder = tmp_path / f"s{i}"
        osp = write_osp(system, folder, stamp_fmus)
        sla, sea = sla_import(osp)
        duration = duration_for(system)
        seen = run_libcosim(folder, system, duration)
        expected = predict(system, sla, sea, duration)
        assert first_difference(expected, seen) == [], f"system {i}: {system}"
        reads += len(seen)
        naive = predict(system, *one_processor_each(system), duration)
        refuted += naive != seen
    # The test discriminates: the paper's every-step SEA is wrong for many of them.
    assert refuted > count // 10
    assert reads > 100 * count


COINCIDENCE_MODEL = """sla: coincidence
structure: OspSystemStructure.xml
constraints:
  - name: c-coincident
    coincidence: c
    tolerance: 5
    paths:
      - a -> c
      - a -> b.fwd0 -> c
"""


class TestCoincidenceVerdict:
    """``sla-check``'s violation, instant for instant, in libcosim's stamps."""

    def test_predicted_violation_seen(
        self, stamp_fmus: dict[int, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """a (3 ms) feeds c (5 ms) directly and through b (2 ms), which forwards a's stamp.

        c's step at t reads a directly on in0 and, on in1, the stamp of a that b
        read; the constraint allows the two origins to differ by 5 ms.
        """
        system = StampSystem(
            {"a": 3, "b": 2, "c": 5},
            (
                Connection("a", "stamp", "b", 0),
                Connection("a", "stamp", "c", 0),
                Connection("b", "fwd0", "c", 1),
            ),
        )
        osp = write_osp(system, tmp_path, stamp_fmus)
        sla_import(osp)
        (tmp_path / "constraints.yaml").write_text(COINCIDENCE_MODEL)
        code = cli_main(
            [
                "check",
                str(tmp_path / "constraints.yaml"),
                str(tmp_path / "mapping.yaml"),
                "--format",
                "json",
            ]
        )
        report = json.loads(capsys.readouterr().out)
        assert code == 1
        (verdict,) = report["constraints"]
        assert not verdict["ok"]
        window, start = verdict["window"], verdict["steady_from"]
        predicted = {v["time"]: v["spread"] for v in verdict["violating_instances"]}
        duration = start + 3 * window + 5
        seen = run_libcosim(tmp_path, system, duration)
        spreads: dict[int, int] = {}
        for t in range(start, duration - 5 + 1, 5):
            direct, via_b = seen[("c", 0, t)], seen[("c", 1, t)]
            assert direct is not None and via_b is not None
            spreads[t] = abs(direct - via_b)
        violating = {t: s for t, s in spreads.items() if s > 5}
        assert violating, "libcosim shows no violation"
        assert violating == {
            t: predicted[start + (t - start) % window]
            for t in spreads
            if start + (t - start) % window in predicted
        }
        first = verdict["first_violation"]
        origins = {o["path"]: o["origin"]["time"] for o in first["origins"]}
        assert origins == {
            "a -> c": seen[("c", 0, first["time"])],
            "a -> b.fwd0 -> c": seen[("c", 1, first["time"])],
        }


class TestStructureFmus:
    """``sla simulate`` on a ``structure:`` runs its FMUs with its initial values."""

    def test_automatic_fmus_and_start_values(
        self, stamp_fmus: dict[int, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """p (2 ms) -> q (3 ms); q's unconnected ``in3`` starts at 7.5 ms (OSP InitialValues).

        Hand-worked:

        q forwards it on ``fwd3`` at every step, in libcosim and under sla_sea;
        ``fwd0`` carries p's stamp read under the common-steps rule:
        lcm(2, 3) = 6, so q's steps at 0, 3 see nothing yet (p's output as
        initialised, -1, in both masters), those at 6, 9 see p's step at 4 ms,
        those at 12, 15 p's step at 10 ms.
        """
        system = StampSystem(
            {"p": 2, "q": 3},
            (Connection("p", "stamp", "q", 0),),
            inputs={"q": 4},
            initial={"q": {"in3": 0.0075}},
        )
        osp = write_osp(system, tmp_path, stamp_fmus)
        sla_import(osp)
        (tmp_path / "structure.yaml").write_text(
            "sla: structure\nstructure: OspSystemStructure.xml\n"
        )
        trace = tmp_path / "trace.csv"
        code = cli_main(
            [
                "simulate",
                str(tmp_path / "structure.yaml"),
                str(tmp_path / "mapping.yaml"),
                "--duration",
                "0.018",
                "--trace",
                str(trace),
                "--record",
                "q.fwd0",
                "--record",
                "q.fwd3",
            ]
        )
        assert code == 0
        assert "; 2 of 2 models as FMUs named by the model file's `structure:`)" in (
            capsys.readouterr().out.splitlines()[0]
        )
        rows = trace.read_text().splitlines()
        assert rows[0] == "t,q.fwd0,q.fwd3"
        by_t = {round(float(r.split(",")[0]) * 1000): r.split(",")[1:] for r in rows[1:]}
        assert {t: float(v[0]) for t, v in by_t.items() if t % 3 == 0} == {
            0: -1.0,
            3: -1.0,
            6: 0.004,
            9: 0.004,
            12: 0.010,
            15: 0.010,
        }
        assert {float(v[1]) for v in by_t.values()} == {0.0075}
        seen = run_libcosim(tmp_path, system, 18)
        assert {t: v for (m, k, t), v in seen.items() if (m, k) == ("q", 0)} == {
            0: None,
            3: None,
            6: 4,
            9: 4,
            12: 10,
            15: 10,
        }
        assert {v for (m, k, _), v in seen.items() if (m, k) == ("q", 3)} == {8}
