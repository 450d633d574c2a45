"""The `tune:` section of a model file: its ranges, and every problem located.

The configuration is the issue's example (``examples/tune-steps``): base step
10 ms, p 20, q 30, c 50 ms. A range allows the multiples of the base step in it.
"""

from __future__ import annotations

import shutil
from fractions import Fraction
from pathlib import Path

import pytest

from sla_sea.diagnostics import LoadError
from sla_sea.loader import load_sla

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "tune-steps"
HEAD = "sla: t\ntime_unit: ms\nstructure: OspSystemStructure.xml\n"


def _load(tmp_path: Path, text: str) -> LoadError | object:
    shutil.copy(EXAMPLE / "OspSystemStructure.xml", tmp_path / "OspSystemStructure.xml")
    (tmp_path / "model.yaml").write_text(text)
    try:
        return load_sla(str(tmp_path / "model.yaml"))
    except LoadError as exc:
        return exc


def _errors(tmp_path: Path, text: str) -> list[tuple[str, int, int, str]]:
    found = _load(tmp_path, text)
    assert isinstance(found, LoadError), "expected errors"
    return [
        (d.code, d.span.line, d.span.column, d.message)  # type: ignore[union-attr]
        for d in found.diagnostics
    ]


def test_ranges_allow_the_multiples_of_the_base_step(tmp_path: Path) -> None:
    sla = _load(tmp_path, HEAD + "tune:\n  c: {min: 15, max: 60}\n  p: {min: 10, max: 10}\n")
    tuning = sla.tuning  # type: ignore[attr-defined]
    assert tuning.master == "libcosim"
    assert tuning.base == Fraction(1, 100)  # libcosim's base step, `BaseStepSize` 0.01
    assert tuning.configuration.endswith("OspSystemStructure.xml")
    assert [(r.model, r.low, r.high, r.steps) for r in tuning.ranges] == [
        ("c", 15, 60, (20, 30, 40, 50, 60)),
        ("p", 10, 10, (10,)),
    ]
    assert tuning.ranges[0].span.line == 5


def test_every_problem_is_located_at_once(tmp_path: Path) -> None:
    errors = _errors(
        tmp_path,
        HEAD
        + "tune:\n"
        + "  cc: {min: 20, max: 60}\n"  # line 5
        + "  p: {min: 30, max: 10}\n"  # line 6
        + "  q: {min: 31, max: 39}\n"  # line 7
        + "  c: {min: 2.5, maxi: 60}\n",  # line 8
    )
    codes = sorted((line, code) for code, line, _, _ in errors)
    assert codes == [(5, "E201"), (6, "E218"), (7, "E218"), (8, "E103"), (8, "E104")]
    messages = {(c, ln): m for c, ln, _, m in errors}
    assert "`tune` names `cc`, which is not a simulator of the configuration" in messages["E201", 5]
    assert "is empty: `min` 30 ms is above `max` 10 ms" in messages["E218", 6]
    assert "31..39 ms, holds no step libcosim runs" in messages["E218", 7]


def test_did_you_mean(tmp_path: Path) -> None:
    found = _load(tmp_path, HEAD + "tune: {cc: {min: 20, max: 60}}\n")
    assert isinstance(found, LoadError)
    assert found.diagnostics[0].help == "did you mean `c`?"


def test_a_model_of_the_model_file_is_no_simulator(tmp_path: Path) -> None:
    text = HEAD + "models: {logger: {period: 10}}\ntune: {logger: {min: 10, max: 20}}\n"
    ((code, line, _, _message),) = _errors(tmp_path, text)
    assert (code, line) == ("E201", 5)
    found = _load(tmp_path, text)
    assert isinstance(found, LoadError)
    assert (
        found.diagnostics[0].help
        == "only the configuration's simulators have a step size to change"
    )


def test_a_simulator_with_an_offset_cannot_be_tuned(tmp_path: Path) -> None:
    text = HEAD + "models: {c: {offset: 10}}\ntune: {c: {min: 20, max: 60}}\n"
    ((code, line, _, message),) = _errors(tmp_path, text)
    assert (code, line) == ("E219", 5)
    assert "`c` has an offset (10 ms)" in message


def test_tune_needs_a_structure_and_a_time_unit(tmp_path: Path) -> None:
    plain = "sla: t\ntime_unit: ms\nmodels: {a: {period: 10}}\ntune: {a: {min: 10, max: 20}}\n"
    ((code, line, _, message),) = _errors(tmp_path, plain)
    assert (code, line) == ("E103", 4)
    assert "needs a `structure:` key" in message
    implicit = "sla: t\nstructure: OspSystemStructure.xml\ntune: {c: {min: 20, max: 60}}\n"
    ((code, line, _, message),) = _errors(tmp_path, implicit)
    assert (code, line) == ("E105", 3)
    assert "which the model file must then state" in message


def test_a_model_file_without_tune_has_none(tmp_path: Path) -> None:
    sla = _load(tmp_path, HEAD)
    assert sla.tuning is None  # type: ignore[attr-defined]


@pytest.mark.parametrize("bad", ["tune: [c]", "tune: {c: 20}", "tune: {c: {min: 0, max: 20}}"])
def test_wrong_shapes(tmp_path: Path, bad: str) -> None:
    ((code, line, _, _message),) = _errors(tmp_path, HEAD + bad + "\n")
    assert line == 4
    assert code in ("E104", "E106")


def test_a_huge_range_is_refused_before_it_is_enumerated(tmp_path: Path) -> None:
    text = HEAD + "tune: {c: {min: 10, max: 9223372036854775807}}\n"
    ((code, line, _, message),) = _errors(tmp_path, text)
    assert (code, line) == ("E218", 4)
    assert "holds more than 1000 steps of 10 ms" in message
