"""``examples/masters/``: one SSP file whose constraint holds under one master and not another.

The commands of its README, run as a user runs them, with the exit codes and
warnings it states: libcosim (the file's default) violates the latency bound
(E301, W403), Ecos keeps it but reads the sensor's future (W410), FMPy keeps it,
ignores the hints (W406) and zeroes the inputs at t = 0 (W409).
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "masters"


def _check(*args: str) -> tuple[int, dict[str, object]]:
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "sla_sea",
            "check",
            str(EXAMPLE / "model.yaml"),
            *args,
            "-f",
            "json",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert "Traceback" not in run.stderr
    return run.returncode, json.loads(run.stdout)


@pytest.mark.parametrize(
    ("options", "code", "codes", "latency"),
    [
        ((), 1, {"E301", "W403"}, (50, 130)),
        (("--master", "ecos"), 0, {"W406", "W410"}, (10, 50)),
        (("--master", "fmpy", "--base-step", "0.01"), 0, {"W406", "W409"}, (10, 10)),
    ],
)
def test_the_verdict_depends_on_the_master(
    options: tuple[str, ...], code: int, codes: set[str], latency: tuple[int, int]
) -> None:
    exit_code, report = _check(*options)
    assert exit_code == code
    assert {d["code"] for d in report["diagnostics"]} == codes  # type: ignore[index]
    flows = {d["dataflow"]: d for d in report["dataflows"]}  # type: ignore[index]
    measured = flows["sensor.measured -> controller.measured"]
    assert (measured["min"], measured["max"]) == latency


def test_ecos_with_its_base_step_warns_only_of_the_future() -> None:
    """README: W406 (Ecos ignores the file's base step) goes once `--base-step` is given."""
    exit_code, report = _check("--master", "ecos", "--base-step", "0.01")
    assert exit_code == 0
    assert {d["code"] for d in report["diagnostics"]} == {"W410"}  # type: ignore[index]


def test_strict_fails_on_reads_from_the_future() -> None:
    assert _check("--master", "ecos", "--strict")[0] == 1


def test_readme_commands_are_the_tested_ones() -> None:
    """The README shows exactly the three checks above, and the import."""
    text = (EXAMPLE / "README.md").read_text()
    shown = re.findall(r"^    (sla[- ].*?)(?:\s+#.*)?$", text, re.M)
    assert shown == [
        "sla-check examples/masters/model.yaml",
        "sla-check examples/masters/model.yaml --master ecos",
        "sla-check examples/masters/model.yaml --master fmpy --base-step 0.01",
        "sla import examples/masters/SystemStructure.ssd -o model.yaml --mapping-out ecos.yaml"
        " --master ecos --base-step 0.01",
    ]


def test_the_import_writes_ecos_sea(tmp_path: Path) -> None:
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "sla_sea",
            "import",
            str(EXAMPLE / "SystemStructure.ssd"),
            "-o",
            str(tmp_path / "model.yaml"),
            "--mapping-out",
            str(tmp_path / "ecos.yaml"),
            "--master",
            "ecos",
            "--base-step",
            "0.01",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    assert "(master: ecos, base step 0.01 s)" in run.stderr  # the summary: stderr
    assert "sensor: {order: [sensor], timestep: 10}" in (tmp_path / "ecos.yaml").read_text()
