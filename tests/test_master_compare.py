"""Each master profile against the real master, read for read: Ecos, FMPy, libcosim on SSP.

Random multi-rate systems of stamp FMUs (:mod:`tests.master_cosim`), seeded, are
written as SSP files, imported with ``sla import --master X`` (and, for every
fifth, through ``structure:`` with ``master:``, which must give the same
periods and SEA), and run by the master itself. Every read the master made
(consumer, input, step start), followed along forwarded stamps, must be the
read that ``read_rule`` predicts under the imported SEA, with the imported
initial values. The default run takes the first 50 systems of each sequence;
``-m deep`` (CI) the first 200 (``SLA_MASTER_SYSTEMS`` sets it).

- Ecos (ecospy 0.7.2, in process): hints 5..140 ms, some not multiples of the base
  step and some (70, 140 ms on 10 ms) that Ecos rounds up in floating point, bases
  of 5 and 10 ms, an ``osp:FixedStepAlgorithm`` it ignores;
- FMPy (``simulate_ssp``): hints it ignores, one step of 10 or 20 ms, inputs at 0.0;
- libcosim (libcosimpy 0.0.6, its SSP loader): the default master of an SSP with
  ``osp:FixedStepAlgorithm``, hints rounded down to base steps.
"""

from __future__ import annotations

import contextlib
import io
import os
import random
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("fmpy")

from sla_sea.cli import main as cli_main
from sla_sea.loader import load_sea, load_sla
from tests.master_cosim import (
    HintSystem,
    Reads,
    differences,
    ecos_unavailable,
    predict,
    random_hint_system,
    run_ecos,
    run_fmpy,
    run_libcosim_ssp,
    seen_within,
    write_ssp,
)
from tests.stamp_cosim import Connection

SEED = 20260122
QUICK_SYSTEMS = 50
SYSTEMS = int(os.environ.get("SLA_MASTER_SYSTEMS", "200"))

#: Hints (ms) the random systems draw from: multiples of the bases, others, none.
ECOS_HINTS = (5, 10, 15, 20, 25, 30, 35, 40, 50, 60, 70, 140, None)
LIBCOSIM_HINTS = (5, 10, 15, 20, 25, 30, 40, 50, 60, 70, None)
FMPY_HINTS = (10, 20, 30, 50, None)


def sla_import(ssp: Path, folder: Path, *options: str) -> tuple[Any, Any]:
    """``sla import SSP -o model.yaml --mapping-out mapping.yaml OPTIONS``, both loaded."""
    model, mapping = folder / "model.yaml", folder / "mapping.yaml"
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = cli_main(
            ["import", str(ssp), "-o", str(model), "--mapping-out", str(mapping), *options]
        )
    assert code == 0, err.getvalue()
    sla = load_sla(str(model))
    assert sla.time_unit == "ms"
    return sla, load_sea(str(mapping), sla)


def structure_route(ssp: Path, folder: Path, keys: str) -> tuple[Any, Any]:
    """The same configuration through ``structure:`` and the master's keys: its SLA and SEA."""
    (folder / "structure.yaml").write_text(
        f"sla: stamps\ntime_unit: ms\nstructure: {ssp.name}\n{keys}"
    )
    sla = load_sla(str(folder / "structure.yaml"))
    assert sla.execution is not None
    return sla, sla.execution.sea


@dataclass(frozen=True)
class Bench:
    """One master's comparison: how a system is drawn, how the master runs it."""

    name: str
    draw: Callable[[random.Random], tuple[HintSystem, int, list[str], str]]
    run: Callable[[HintSystem, Path, Path, int, Path], Reads]
    duration: int


def _compare(bench: Bench, count: int, tmp_path: Path, fmus: dict[int, Path]) -> int:
    """``count`` systems drawn by ``bench``, each run by its master: the reads compared."""
    rng = random.Random(SEED)
    reads = 0
    for i in range(count):
        system, base, options, keys = bench.draw(rng)
        folder = tmp_path / f"s{i}"
        tree, ssp = write_ssp(system, folder, fmus)
        sla, sea = sla_import(ssp, folder, *options)
        expected = predict(system, sla, sea, bench.duration)
        if i % 5 == 0:
            route = structure_route(ssp, folder, keys)
            assert predict(system, *route, bench.duration) == expected, f"system {i}: routes"
        seen = seen_within(bench.run(system, tree, ssp, base, folder / "tmp"), sla, bench.duration)
        assert differences(expected, seen, bench.name) == [], f"system {i}: {system}"
        reads += len(seen)
    return reads


# --- Ecos --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def ecos() -> None:
    reason = ecos_unavailable()
    if reason is not None:
        pytest.skip(reason)


def _ecos_system(rng: random.Random) -> tuple[HintSystem, int, list[str], str]:
    base = rng.choice((5, 10))
    # The file's own base step, which Ecos ignores (it runs at the one it is given).
    system = random_hint_system(rng, ECOS_HINTS, base=rng.choice((None, 1, 20)))
    return (
        system,
        base,
        ["--master", "ecos", "--base-step", f"{base}ms"],
        (f"master: ecos\nbase_step: {base / 1000}\n"),
    )


def _run_ecos(system: HintSystem, tree: Path, ssp: Path, base: int, tmp: Path) -> Reads:
    return run_ecos(ssp, system, base, ECOS_DURATION, tmp)


ECOS_DURATION = 600
ECOS = Bench("Ecos", _ecos_system, _run_ecos, ECOS_DURATION)


@pytest.mark.usefixtures("ecos")
class TestEcos:
    def test_random_systems(self, stamp_fmus: dict[int, Path], tmp_path: Path) -> None:
        """50 random systems: Ecos's every read is the profile's."""
        reads = _compare(ECOS, QUICK_SYSTEMS, tmp_path, stamp_fmus)
        assert reads > 50 * QUICK_SYSTEMS

    @pytest.mark.deep
    def test_many_random_systems(self, stamp_fmus: dict[int, Path], tmp_path: Path) -> None:
        """The first SYSTEMS of the same sequence (the figures of docs/fmi.md)."""
        reads = _compare(ECOS, SYSTEMS, tmp_path, stamp_fmus)
        print(f"\nEcos: {SYSTEMS} systems, {reads} reads, 0 disagreements")

    def test_the_libcosim_rule_is_refuted(
        self, stamp_fmus: dict[int, Path], tmp_path: Path
    ) -> None:
        """The comparison discriminates: libcosim's SEA of the same file mispredicts Ecos."""
        rng = random.Random(SEED)
        wrong = 0
        for i in range(20):
            system, base, _, _ = _ecos_system(rng)
            system = HintSystem(system.hints, system.connections, base=base)
            folder = tmp_path / f"s{i}"
            tree, ssp = write_ssp(system, folder, stamp_fmus)
            sla, sea = sla_import(ssp, folder, "--master", "libcosim")
            seen = seen_within(_run_ecos(system, tree, ssp, base, folder / "tmp"), sla, 600)
            wrong += predict(system, sla, sea, 600) != seen
        assert wrong >= 10


# --- FMPy --------------------------------------------------------------------------------

FMPY_DURATION = 300


def _fmpy_system(rng: random.Random) -> tuple[HintSystem, int, list[str], str]:
    step = rng.choice((10, 20))
    system = random_hint_system(rng, FMPY_HINTS, base=rng.choice((None, 5)))
    return (
        system,
        step,
        ["--master", "fmpy", "--base-step", str(step / 1000)],
        (f"master: fmpy\nbase_step: {step}ms\n"),
    )


def _run_fmpy(system: HintSystem, tree: Path, ssp: Path, step: int, tmp: Path) -> Reads:
    return run_fmpy(ssp, system, step, FMPY_DURATION)


FMPY = Bench("FMPy", _fmpy_system, _run_fmpy, FMPY_DURATION)


class TestFmpy:
    def test_random_systems(self, stamp_fmus: dict[int, Path], tmp_path: Path) -> None:
        """50 random systems: FMPy's every read is the profile's, 0.0 at t = 0 included."""
        reads = _compare(FMPY, QUICK_SYSTEMS, tmp_path, stamp_fmus)
        assert reads > 20 * QUICK_SYSTEMS

    @pytest.mark.deep
    def test_many_random_systems(self, stamp_fmus: dict[int, Path], tmp_path: Path) -> None:
        reads = _compare(FMPY, SYSTEMS, tmp_path, stamp_fmus)
        print(f"\nFMPy: {SYSTEMS} systems, {reads} reads, 0 disagreements")


# --- libcosim on SSP ---------------------------------------------------------------------

LIBCOSIM_DURATION = 600


def _libcosim_system(rng: random.Random) -> tuple[HintSystem, int, list[str], str]:
    base = rng.choice((5, 10))
    system = random_hint_system(rng, LIBCOSIM_HINTS, base=base)
    return system, base, [], ""  # the default master of an SSP with osp:FixedStepAlgorithm


def _run_libcosim(system: HintSystem, tree: Path, ssp: Path, base: int, tmp: Path) -> Reads:
    return run_libcosim_ssp(tree, system, base, LIBCOSIM_DURATION)


LIBCOSIM = Bench("libcosim", _libcosim_system, _run_libcosim, LIBCOSIM_DURATION)


class TestLibcosimSsp:
    @pytest.fixture(autouse=True)
    def _libcosim(self) -> None:
        pytest.importorskip("libcosimpy")

    def test_random_systems(self, stamp_fmus: dict[int, Path], tmp_path: Path) -> None:
        """50 random SSP systems: libcosim's SSP loader reads what the default profile says."""
        reads = _compare(LIBCOSIM, QUICK_SYSTEMS, tmp_path, stamp_fmus)
        assert reads > 50 * QUICK_SYSTEMS

    @pytest.mark.deep
    def test_many_random_systems(self, stamp_fmus: dict[int, Path], tmp_path: Path) -> None:
        reads = _compare(LIBCOSIM, SYSTEMS, tmp_path, stamp_fmus)
        print(f"\nlibcosim (SSP): {SYSTEMS} systems, {reads} reads, 0 disagreements")


class TestHandWorked:
    """The profiles' surprises, each seen in the master that has it."""

    @pytest.mark.usefixtures("ecos")
    def test_ecos_reads_the_future_and_rounds_70_ms_up(
        self, stamp_fmus: dict[int, Path], tmp_path: Path
    ) -> None:
        """p (50 ms hint) -> c (20 ms), p -> q (70 ms hint), base 10 ms.

        Ecos steps q every 80 ms (0.07 / 0.01 = 7.000000000000001); c's step at 60 ms
        reads p's step [50, 100): the state at 100 ms, 40 ms ahead (W410).
        """
        system = HintSystem(
            {"p": 50, "c": 20, "q": 70},
            (Connection("p", "stamp", "c", 0), Connection("p", "stamp", "q", 0)),
        )
        _, ssp = write_ssp(system, tmp_path, stamp_fmus)
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            cli_main(
                [
                    "import",
                    str(ssp),
                    "-o",
                    str(tmp_path / "m.yaml"),
                    "--master",
                    "ecos",
                    "--base-step",
                    "0.01",
                ]
            )
        assert "0.07 / 0.01 = 7.000000000000001" in err.getvalue()
        assert "by up to 40 ms" in err.getvalue()
        seen = run_ecos(ssp, system, 10, 240, tmp_path / "tmp")
        assert sorted(t for (comp, _, t) in seen if comp == "q") == [0, 80, 160]
        assert {t: v for (comp, _, t), v in seen.items() if comp == "c" and t <= 120} == {
            0: None,
            20: 0,
            40: 0,
            60: 50,
            80: 50,
            100: 50,
            120: 100,
        }

    def test_libcosim_truncates_and_defaults(
        self, stamp_fmus: dict[int, Path], tmp_path: Path
    ) -> None:
        """OSP-IS: stepSize 0.0157 on a 0.0001 s base runs every 15.6 ms (15,699,999 ns
        truncated); without `BaseStepSize`, a 10 ms simulator runs every 100 ms."""
        pytest.importorskip("libcosimpy")
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimObserver import CosimObserver

        from tests.stamp_cosim import StampSystem, osp_xml

        cases = (
            ("<BaseStepSize>0.0001</BaseStepSize>", "0.0157", 400, 15_600),
            ("", "0.01", 3, 100_000),
        )
        for i, (base, step, base_steps, period_us) in enumerate(cases):
            folder = tmp_path / f"osp{i}"
            folder.mkdir()
            xml = osp_xml(StampSystem({"p": 1}, ()), folder, stamp_fmus)
            xml = xml.replace("<BaseStepSize>0.001</BaseStepSize>", base)
            xml = xml.replace('stepSize="0.001"', f'stepSize="{step}"')
            (folder / "OspSystemStructure.xml").write_text(xml)
            code, _ = _quiet_import(folder / "OspSystemStructure.xml", folder / "m.yaml")
            assert code == 0
            sla = load_sla(str(folder / "m.yaml"))
            ticks = {"us": 1, "ms": 1000, "s": 1_000_000}[sla.time_unit]
            assert sla.model("p").period * ticks == period_us
            ex = CosimExecution.from_osp_config_file(str(folder))
            observer = CosimObserver.create_last_value()
            ex.add_observer(observer)
            ref = {v.name.decode(): v.reference for v in ex.slave_variables(0)}["stamp"]
            starts = set()
            for _ in range(base_steps):
                ex.step(1)
                starts.add(round(observer.last_real_values(0, [ref])[0] * 1_000_000))
            assert sorted(t for t in starts if t >= 0)[:2] == [0, period_us]

    def test_fmpy_miswires_an_unconnected_input(
        self, stamp_fmus: dict[int, Path], tmp_path: Path
    ) -> None:
        """c declares in0 (fed by p) and in1 (fed by nothing): W411, and FMPy feeds in1
        from p, the producer of the connection it found before."""
        system = HintSystem({"p": None, "c": None}, (Connection("p", "stamp", "c", 0),))
        tree, ssp = write_ssp(system, tmp_path, stamp_fmus)
        xml = (
            (tree / "SystemStructure.ssd")
            .read_text()
            .replace(
                '<ssd:Connector name="in0" kind="input"><ssc:Real/></ssd:Connector>',
                '<ssd:Connector name="in0" kind="input"><ssc:Real/></ssd:Connector>'
                '<ssd:Connector name="in1" kind="input"><ssc:Real/></ssd:Connector>',
            )
        )
        import zipfile

        with zipfile.ZipFile(ssp, "w") as z:
            z.writestr("SystemStructure.ssd", xml)
            z.write(stamp_fmus[4], "resources/Stamp4.fmu")
        code, err = _quiet_import(
            ssp, tmp_path / "m.yaml", "--master", "fmpy", "--base-step", "0.01"
        )
        assert code == 0 and "warning[W411]: input connector `c.in1`" in err
        wide = HintSystem(system.hints, (*system.connections, Connection("p", "stamp", "c", 1)))
        seen = run_fmpy(ssp, wide, 10, 50)
        assert [seen[("c", 1, t)] for t in (0, 10, 20)] == ["0.0", 0, 10]


def _quiet_import(config: Path, model: Path, *options: str) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = cli_main(["import", str(config), "-o", str(model), *options])
    return code, err.getvalue()
