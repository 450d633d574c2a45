"""Fuzzing ``sla check MODEL MAPPING --format json`` in-process.

Law: the exit code is 0, 1 or 2; stdout is one JSON object whose
``exit_code`` is that code; with exit 2 there is at least one error and every
diagnostic has a file, a line and a message. No traceback, no hang.
"""

from __future__ import annotations

from pathlib import Path as FsPath

import pytest
from hypothesis import HealthCheck, given, settings

from sla_sea.cli import main
from tests.fuzz.harness import assert_cli_output, deadline, write_case
from tests.fuzz.strategies import DEGENERATE, GARBAGE, TEXTS, cases

FUZZ = settings(
    max_examples=100,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


def _run(capsys: pytest.CaptureFixture[str], model: str, mapping: str) -> tuple[int, str]:
    capsys.readouterr()
    with deadline():
        code = main(["check", model, mapping, "--format", "json"])
    out, _ = capsys.readouterr()
    return code, out


class TestFuzzCli:
    @FUZZ
    @given(pair=cases())
    def test_any_input_exits_0_1_or_2_with_located_diagnostics(
        self, pair: tuple[str, str], tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """Any generated pair gives a JSON report, or exit 2 with file, line and message."""
        files = write_case(tmp_path, *pair)
        assert_cli_output(*_run(capsys, *files))

    @pytest.mark.parametrize("text", DEGENERATE, ids=repr)
    def test_degenerate_model_file_is_exit_2(
        self, text: str, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """Empty, blank, BOM-only or scalar-only model files are refused with exit 2."""
        files = write_case(tmp_path, text, TEXTS["examples/fig9/partition-1.yaml"])
        code, out = _run(capsys, *files)
        assert code == 2
        assert_cli_output(code, out)

    @pytest.mark.parametrize("junk", GARBAGE, ids=lambda b: b.hex()[:16])
    def test_binary_garbage_mapping_is_exit_2(
        self, junk: bytes, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """A mapping made of binary garbage is refused with exit 2 and located diagnostics."""
        model = tmp_path / "model.yaml"
        model.write_text(TEXTS["examples/fig9/model.yaml"], encoding="utf-8")
        mapping = tmp_path / "mapping.yaml"
        mapping.write_bytes(junk * 3)
        code, out = _run(capsys, str(model), str(mapping))
        assert code == 2
        assert_cli_output(code, out)

    def test_bom_and_crlf_example_still_passes(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """fig9 saved by a Windows editor (BOM + CRLF) checks exactly as the original: exit 0."""
        files = write_case(
            tmp_path,
            "\ufeff" + TEXTS["examples/fig9/model.yaml"].replace("\n", "\r\n"),
            "\ufeff" + TEXTS["examples/fig9/partition-1.yaml"].replace("\n", "\r\n"),
        )
        code, out = _run(capsys, *files)
        assert code == 0
        assert assert_cli_output(code, out)["ok"] is True
