"""The allocator under libcosim's rule (``exchange: common-steps``), on hand-worked systems.

``A`` (period 20) feeds ``B`` (period 50), latency at most 40. At every step, ``A``
alone on a processor at 20 and ``B`` on one at 50 read 20..30 ms old data. Under
libcosim's rule the same mapping reads only at the multiples of lcm(20, 50) =
100: 20..70 ms, which breaks the bound. So with exactly two processors and the
gcd rule (timesteps 20 and 50) no mapping exists; with free timesteps, ``A``'s
processor at 10 (which divides 20 and 50: harmonic, so no wait for a common
step) gives delay 10 and latencies 10..20; on one processor, ``A`` before ``B``
(timestep 10) reads in the same step: 0..10.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from sla_sea.analysis.checker import check
from sla_sea.cli import main
from sla_sea.loader import load_sea, load_sla_text
from sla_sea.model import (
    Dataflow,
    LatencyConstraint,
    Model,
    Port,
    Processor,
    Sea,
    Sla,
)
from sla_sea.model import Path as FlowPath

pytest.importorskip("cvxpy")

from sla_sea.allocator import allocate

DF = Dataflow("A", "t", "B", "a")
SLA = Sla(
    "ab",
    "ms",
    (Model("A", 20, outputs=(Port("t"),)), Model("B", 50, inputs=(Port("a"),))),
    (DF,),
    (LatencyConstraint("fresh", FlowPath((DF,)), max=40),),
)


def _latency(sea: Sea) -> tuple[int, int]:
    (d,) = check(SLA, sea).dataflows
    return d.min, d.max


def test_every_step_splits_the_two_models() -> None:
    result = allocate(SLA, 2, exact=True)
    assert result.status == "optimal" and result.sea is not None
    assert result.sea.exchange == "every-step"
    assert _latency(result.sea) == (20, 30)


def test_common_steps_with_the_gcd_rule_has_no_two_processor_mapping() -> None:
    result = allocate(SLA, 2, exact=True, exchange="common-steps")
    assert result.status == "infeasible"
    assert result.conflict == ("fresh",)
    assert result.cuts == 0  # the MILP knew: its rows are libcosim's rule


def test_common_steps_with_free_timesteps_slows_nobody_down() -> None:
    result = allocate(SLA, 2, exact=True, exchange="common-steps", timestep_rule="free")
    assert result.status == "optimal" and result.sea is not None
    assert result.sea.exchange == "common-steps"
    assert result.cuts == 0
    steps = {p.order: p.timestep for p in result.sea.processors}
    assert steps in ({("A",): 10, ("B",): 50}, {("A",): 20, ("B",): 10})
    assert _latency(result.sea) in ((10, 20), (20, 30))
    assert check(SLA, result.sea).ok


def test_common_steps_on_one_processor() -> None:
    result = allocate(SLA, 2, exchange="common-steps")
    assert result.status == "optimal" and result.sea is not None
    (proc,) = result.sea.processors
    assert (proc.order, proc.timestep) == (("A", "B"), 10)
    assert _latency(result.sea) == (0, 10)


def test_repair_keeps_libcosim_rule() -> None:
    """The imported libcosim SEA (one processor each) fails; the repair moves one model."""
    near = Sea(
        "libcosim",
        (Processor("lpA", ("A",), 20), Processor("lpB", ("B",), 50)),
        exchange="common-steps",
    )
    assert _latency(near) == (20, 70)
    result = allocate(SLA, near=near)
    assert result.status == "optimal" and result.sea is not None
    assert result.sea.exchange == "common-steps"
    assert result.distance is not None and result.distance.moves == 1
    assert check(SLA, result.sea).ok


def test_cli_option_and_written_mapping(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    model = tmp_path / "model.yaml"
    model.write_text(
        "sla: ab\ntime_unit: ms\nmodels:\n  A: {period: 20, outputs: [t]}\n"
        "  B: {period: 50, inputs: [a]}\ndataflows: [A.t -> B.a]\n"
        "constraints: [{name: fresh, latency: A -> B, max: 40}]\n"
    )
    out = tmp_path / "mapping.yaml"
    code = main(
        [
            "allocate",
            str(model),
            "-n",
            "2",
            "--exchange",
            "common-steps",
            "--timestep-rule",
            "free",
            "-o",
            str(out),
        ]
    )
    capsys.readouterr()
    assert code == 0
    assert "exchange: common-steps" in out.read_text()
    sla = load_sla_text(model.read_text(), str(model))
    sea = load_sea(str(out), sla)
    assert sea.exchange == "common-steps"
    assert check(sla, sea).ok
    code = main(["allocate", str(model), "-n", "2", "--exchange", "common-steps"])
    assert code == 1
    assert "`fresh` cannot hold" in capsys.readouterr().err
