"""The chosen step sizes, written into the configuration, run in libcosim as predicted.

The issue's example with stamp FMUs (``tests/stamp_cosim.py``: a step starting at
``t`` outputs ``stamp = t``): ``p`` (20 ms) and ``q`` (30 ms) feed ``c`` (50 ms),
``BaseStepSize`` 10 ms, both latencies bounded by 40 ms. libcosim, nobody here's
code, runs the original configuration and the one ``sla allocate --tune-steps``
writes: on the original, ``c`` reads ``p``'s stamps up to 70 ms old and ``q``'s up
to 130 ms old (the failing gate is real); on the fixed file (``c`` at 60 ms, the
only change) every read of ``c`` is exactly 20 ms old from ``p`` and 30 ms old from
``q``, the latencies the search predicted, within the 40 ms bound; and every read
of every simulator is the one the read rule predicts for the mapping it wrote.
"""

from __future__ import annotations

import contextlib
import io
import os
from pathlib import Path

import pytest

pytest.importorskip("libcosimpy")
pytest.importorskip("cvxpy")

from sla_sea.cli import main
from sla_sea.loader import load_sea, load_sla
from tests.stamp_cosim import Connection, Reads, StampSystem, predict, run_libcosim

CONFIG = """<?xml version="1.0" encoding="utf-8"?>
<!-- p and q feed c; libcosim moves values at common step boundaries only -->
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
  <StartTime>0.0</StartTime>
  <BaseStepSize>0.01</BaseStepSize>
  <Algorithm>fixedStep</Algorithm>
  <Simulators>
    <Simulator name="p" source="{fmu}" stepSize="0.02"/>
    <Simulator name="q" source="{fmu}" stepSize="0.03"/>
    <Simulator name="c" source="{fmu}" stepSize="0.05"/>
  </Simulators>
  <Connections>
    <VariableConnection>
      <Variable simulator="p" name="stamp"/>
      <Variable simulator="c" name="in0"/>
    </VariableConnection>
    <VariableConnection>
      <Variable simulator="q" name="stamp"/>
      <Variable simulator="c" name="in1"/>
    </VariableConnection>
  </Connections>
</OspSystemStructure>
"""

MODEL = """sla: tune-libcosim
time_unit: ms
structure: {config}
constraints:
  - {{name: p-fresh, latency: p.stamp -> c.in0, max: 40}}
  - {{name: q-fresh, latency: q.stamp -> c.in1, max: 40}}
tune:
  p: {{min: 10, max: 20}}
  q: {{min: 10, max: 30}}
  c: {{min: 20, max: 60}}
"""

DURATION = 1200  # ms: four hyperperiods of the original (300 ms) after the warm-up


def _ages(reads: Reads, steps: dict[str, int]) -> dict[int, set[int]]:
    """Input of ``c`` -> the ages (read time minus producer step start) of its steady reads."""
    warm = 2 * max(steps.values())
    out: dict[int, set[int]] = {0: set(), 1: set()}
    for (sim, k, t), value in reads.items():
        if sim == "c" and k in out and t >= warm + 300 and value is not None:
            out[k].add(t - value)
    return out


@pytest.fixture
def folders(stamp_fmus: dict[int, Path], tmp_path: Path) -> tuple[Path, Path]:
    original, fixed = tmp_path / "original", tmp_path / "fixed"
    original.mkdir()
    fixed.mkdir()
    fmu = os.path.relpath(stamp_fmus[4], original)
    (original / "OspSystemStructure.xml").write_text(CONFIG.format(fmu=fmu))
    (original / "model.yaml").write_text(MODEL.format(config="OspSystemStructure.xml"))
    return original, fixed


def test_libcosim_runs_the_fixed_file_as_predicted(folders: tuple[Path, Path]) -> None:
    original, fixed = folders
    system = StampSystem(
        {"p": 20, "q": 30, "c": 50},
        (Connection("p", "stamp", "c", 0), Connection("q", "stamp", "c", 1)),
    )
    before = run_libcosim(original, system, DURATION, base=10)
    assert _ages(before, dict(system.steps)) == {0: {20, 70}, 1: {30, 80, 130}}

    with contextlib.redirect_stderr(io.StringIO()) as err:
        code = main(
            [
                "allocate",
                str(original / "model.yaml"),
                "--tune-steps",
                "-o",
                str(fixed / "mapping.yaml"),
                "--config-out",
                str(fixed / "OspSystemStructure.xml"),
            ]
        )
    assert code == 0, err.getvalue()
    text = (original / "OspSystemStructure.xml").read_text()
    assert (fixed / "OspSystemStructure.xml").read_text() == text.replace(
        'stepSize="0.05"', 'stepSize="0.06"'
    )

    tuned = StampSystem({"p": 20, "q": 30, "c": 60}, system.connections)
    after = run_libcosim(fixed, tuned, DURATION, base=10)
    assert _ages(after, dict(tuned.steps)) == {0: {20}, 1: {30}}

    # Read for read: libcosim on the fixed file is the prediction of the mapping written.
    (fixed / "model.yaml").write_text(MODEL.format(config="OspSystemStructure.xml"))
    sla = load_sla(str(fixed / "model.yaml"))
    sea = load_sea(str(fixed / "mapping.yaml"), sla)
    assert {p.name: p.timestep for p in sea.processors} == {"p": 20, "q": 30, "c": 60}
    expected = predict(tuned, sla, sea, DURATION)
    common = set(expected) & set(after)
    assert len(common) == 2 * (DURATION // 60)  # every step of c, both inputs
    assert {k: after[k] for k in common} == {k: expected[k] for k in common}
