"""The fuzz property, shared by the test suite and ``scripts/long_fuzz.py``.

For every (model text, mapping text):

- the library path: ``load_sla_text``/``load_sea_text`` then ``check`` either
  returns a report or raises :class:`LoadError`, whose every diagnostic has a
  file, a line >= 1 and a message; nothing else escapes;
- the CLI path: ``sla check MODEL MAPPING --format json`` returns 0, 1 or 2, its
  stdout is one JSON object, and with exit 2 every diagnostic has a file, a line
  and a message;
- neither takes longer than a few seconds (a hang is reported as a failure).
"""

from __future__ import annotations

import contextlib
import io
import json
import signal
from collections.abc import Iterator
from pathlib import Path as FsPath
from types import FrameType
from typing import Any

from sla_sea.analysis.checker import check
from sla_sea.analysis.report import Report
from sla_sea.cli import main
from sla_sea.diagnostics import Diagnostic, LoadError
from sla_sea.loader import load_sea_text, load_sla_text
from tests.fuzz.strategies import as_bytes

#: Wall-clock bound for one input, far above the slowest legitimate case (~50 ms).
SECONDS_PER_INPUT = 10.0


class HangError(Exception):
    """One input took longer than :data:`SECONDS_PER_INPUT`."""


@contextlib.contextmanager
def deadline(seconds: float = SECONDS_PER_INPUT) -> Iterator[None]:
    """Raise :class:`HangError` in the main thread if the block outlives ``seconds``."""

    def on_alarm(signum: int, frame: FrameType | None) -> None:
        raise HangError(f"no answer within {seconds} s")

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def assert_located(diagnostics: tuple[Diagnostic, ...] | list[Diagnostic]) -> None:
    """At least one diagnostic, and every one has a file, a line and a message."""
    assert diagnostics, "an input error without any diagnostic"
    for d in diagnostics:
        assert d.message, d
        assert d.span is not None, f"diagnostic without a position: {d}"
        assert d.span.file, d
        assert d.span.line >= 1, d


def run_library(model: str, mapping: str) -> Report | None:
    """Load and check through the API; ``None`` when the input was refused with diagnostics."""
    try:
        sla = load_sla_text(model, "model.yaml")
        sea = load_sea_text(mapping, sla, "mapping.yaml")
    except LoadError as exc:
        assert_located(exc.diagnostics)
        return None
    report = check(sla, sea)
    # The verdict must agree with the counts it summarises, and the first
    # violation is present exactly when there is one.
    for r in report.constraints:
        assert 0 <= r.violations <= r.instances, r
        assert r.ok == (r.violations == 0), r
        assert (r.first is None) == r.ok, r
    limits = [d for d in report.diagnostics if d.code == "E304"]
    if limits:
        assert_located(limits)
    return report


def assert_cli_output(code: int, stdout: str) -> dict[str, Any]:
    """The exit code is 0, 1 or 2; the JSON is whole; exit 2 carries located diagnostics."""
    assert code in (0, 1, 2), code
    doc: dict[str, Any] = json.loads(stdout)
    assert doc["exit_code"] == code, (doc["exit_code"], code)
    if code == 2:
        diags = doc["diagnostics"]
        errors = [d for d in diags if d["severity"] == "error"]
        assert errors, "exit 2 without an error diagnostic"
        for d in diags:
            assert d["message"], d
            assert d.get("file"), d
            assert isinstance(d.get("line"), int), d
            assert d["line"] >= 1, d
    return doc


def write_case(directory: FsPath, model: str, mapping: str) -> tuple[str, str]:
    """The two texts as files under ``directory`` (raw bytes, garbage kept)."""
    m = directory / "model.yaml"
    p = directory / "mapping.yaml"
    m.write_bytes(as_bytes(model))
    p.write_bytes(as_bytes(mapping))
    return str(m), str(p)


def run_cli(model_file: str, mapping_file: str) -> tuple[int, str]:
    """``sla check`` in-process; its exit code and stdout."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["check", model_file, mapping_file, "--format", "json"])
    return code, out.getvalue()


def run_both(directory: FsPath, model: str, mapping: str) -> None:
    """The whole property for one case (raises ``AssertionError`` or anything unexpected)."""
    with deadline():
        run_library(model, mapping)
    files = write_case(directory, model, mapping)
    with deadline():
        code, stdout = run_cli(*files)
    assert_cli_output(code, stdout)
