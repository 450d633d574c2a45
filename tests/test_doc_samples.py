"""Every console sample in ``docs/`` and ``README.md`` is what the tool prints.

A sample is a ```` ```console ```` block: ``$ command`` lines (``\\`` continues a
line, ``# exit N`` states the exit code, ``$ cd DIR`` changes folder), each
followed by the lines it prints. The command runs (in-process, from a scratch
folder where ``examples/`` is the repository's) and its output must be the
sample, where a line ``...`` stands for any number of lines, a line ending in
``...`` for any end of line, and a duration ``1.93 s`` for any duration. The
sample is the terminal: what the command writes to stdout and to stderr, in the
order written, unless the command redirects a stream (``> FILE`` sends stdout to
the file, ``2>/dev/null`` drops stderr), as a shell would. A
command shown without output must still exit 0 or 1 (or its ``# exit N``)
without a traceback; so must every ``sla`` line of the ``sh`` blocks whose files
exist (``bash`` blocks, such as the mosaik runs, are not run here).
"""

from __future__ import annotations

import contextlib
import glob
import io
import os
import re
import shlex
from dataclasses import dataclass
from pathlib import Path as FsPath

import pytest

from sla_sea.cli import main

ROOT = FsPath(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```(\w+)\n(.*?)^```", re.MULTILINE | re.DOTALL)
DURATION = re.escape("1.93 s").replace("1\\.93", "[0-9.]+")


@dataclass(frozen=True)
class Sample:
    page: str
    cwd: str
    command: str
    expected: tuple[str, ...]
    exit_code: int | None
    shown: bool  # the sample shows output (False: a command only)


def _commands(page: FsPath, body: str, *, console: bool) -> list[Sample]:
    out: list[Sample] = []
    cwd = "."
    lines = body.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        i += 1
        if console and not line.startswith("$ "):
            continue
        command = line[2:] if console else line
        while command.endswith("\\") and i < len(lines):
            command = command[:-1] + " " + lines[i].strip()
            i += 1
        command, _, comment = command.partition("  #")
        expected: list[str] = []
        while console and i < len(lines) and not lines[i].startswith("$ "):
            expected.append(lines[i])
            i += 1
        m = re.search(r"exit (\d)", comment)
        code = int(m.group(1)) if m else None
        name = str(page.relative_to(ROOT))
        # `pip install ... && sla-check ...`: the sla part of a chain runs too.
        for part in command.split(" && "):
            words = shlex.split(part)
            if words and words[0] == "cd":
                cwd = words[1]
            elif words and words[0] in ("sla", "sla-check"):
                out.append(Sample(name, cwd, part, tuple(expected), code, bool(expected)))
    return out


def _samples() -> list[Sample]:
    found: list[Sample] = []
    for page in PAGES:
        for lang, body in FENCE.findall(page.read_text(encoding="utf-8")):
            if lang == "console":
                found += _commands(page, body, console=True)
            elif lang == "sh":
                found += _commands(page, body, console=False)
    return found


SAMPLES = _samples()


def _pattern(line: str) -> str:
    """A line as a regex: a trailing ``...`` is any rest; every ``N.NN s`` is any duration."""
    tail = line.endswith("...")
    parts = re.split(r"(\d+\.\d+ s)\b", line[:-3] if tail else line)
    body = "".join(DURATION if i % 2 else re.escape(p) for i, p in enumerate(parts))
    return body + (".*" if tail else "")


def matches(expected: list[str], actual: list[str]) -> bool:
    """``actual`` is ``expected`` with each ``...`` line standing for any lines."""
    regex = ""
    for line in expected:
        regex += r"(?:.*\n)*?" if line.strip() == "..." else _pattern(line) + r"\n"
    return re.fullmatch(regex, "".join(f"{a}\n" for a in actual)) is not None


@dataclass(frozen=True)
class Streams:
    """Where a sample's command sends its streams: ``> FILE``, ``2>/dev/null``."""

    stdout_file: str | None = None
    stderr_shown: bool = True


def _argv(sample: Sample, scratch: FsPath) -> tuple[list[str], Streams]:
    words = shlex.split(sample.command.replace("/tmp/", f"{scratch}/"))
    argv = words[1:] if words[0] == "sla" else ["check", *words[1:]]
    expanded: list[str] = []
    stdout_file: str | None = None
    stderr_shown = True
    i = 0
    while i < len(argv):
        w = argv[i]
        i += 1
        if w == ">":
            stdout_file, i = argv[i], i + 1
        elif w.startswith(">"):
            stdout_file = w[1:]
        elif w == "2>/dev/null":
            stderr_shown = False
        else:
            expanded += sorted(glob.glob(w)) if "*" in w else [w]
    return expanded, Streams(stdout_file, stderr_shown)


def run_sample(argv: list[str], streams: Streams) -> tuple[int, str, str]:
    """``(exit code, what the terminal shows, what was dropped)``, as a shell runs it."""
    terminal, file_out, dropped = io.StringIO(), io.StringIO(), io.StringIO()
    out = file_out if streams.stdout_file else terminal
    err = terminal if streams.stderr_shown else dropped
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    if streams.stdout_file:
        FsPath(streams.stdout_file).write_text(file_out.getvalue(), encoding="utf-8")
    return code, terminal.getvalue(), dropped.getvalue() + file_out.getvalue()


@pytest.fixture(scope="module")
def scratch(tmp_path_factory: pytest.TempPathFactory) -> FsPath:
    """A folder whose ``examples`` is the repository's (outputs stay out of the tree)."""
    folder = tmp_path_factory.mktemp("samples")
    (folder / "examples").symlink_to(ROOT / "examples")
    return folder


def test_samples_found() -> None:
    """The pages do hold samples (a broken parser must not pass by finding none)."""
    assert sum(s.shown for s in SAMPLES) >= 5
    assert any(s.page == "docs/cli.md" for s in SAMPLES)


@pytest.mark.parametrize("sample", SAMPLES, ids=lambda s: f"{s.page}: {s.command[:50]}")
def test_sample_is_what_the_tool_prints(
    sample: Sample,
    scratch: FsPath,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    """The documented command prints the documented lines (and never a traceback)."""
    monkeypatch.chdir(scratch / sample.cwd)
    monkeypatch.delenv("GITHUB_ACTIONS", raising=False)
    monkeypatch.setenv("NO_COLOR", "1")
    argv, streams = _argv(sample, scratch)
    inputs = [a for a in argv if a.endswith(".yaml") and not a.startswith(str(scratch))]
    if not sample.shown and not all(os.path.exists(a) for a in inputs):
        pytest.skip("placeholder file names (model.yaml, mapping.yaml)")
    code, shown, dropped = run_sample(argv, streams)
    out = capsys.readouterr()
    assert "Traceback" not in out.out + out.err + shown + dropped
    assert code == sample.exit_code if sample.exit_code is not None else code in (0, 1)
    if sample.shown:
        expected = [line.replace("/tmp/", f"{scratch}/") for line in sample.expected]
        actual = shown.splitlines()
        assert matches(expected, actual), "\n".join(actual)


def test_redirections(tmp_path: FsPath) -> None:
    """``> FILE`` takes stdout off the terminal; ``2>/dev/null`` drops stderr."""
    sample = Sample("x", ".", "sla-check a.yaml b.yaml > /tmp/r.txt 2>/dev/null", (), 0, False)
    argv, streams = _argv(sample, tmp_path)
    assert argv == ["check", "a.yaml", "b.yaml"]
    assert streams == Streams(f"{tmp_path}/r.txt", stderr_shown=False)


def test_matching_rules() -> None:
    """``...`` lines skip lines, ``...`` at a line's end skips its rest, durations vary."""
    assert matches(["a", "...", "d"], ["a", "b", "c", "d"])
    assert matches(["a", "..."], ["a"])
    assert not matches(["a", "d"], ["a", "b", "d"])
    assert matches(["took 1.93 s, then..."], ["took 0.46 s, then more"])
    assert not matches(["a"], ["a", "b"])


def _agrees(sample: object, actual: object, where: str = "$") -> list[str]:
    """Where ``sample`` differs from ``actual``; ``"..."`` stands for anything, lists may be cut."""
    if sample == "...":
        return []
    if isinstance(sample, dict):
        if not isinstance(actual, dict):
            return [where]
        return [
            p
            for k, v in sample.items()
            if k != "..."
            for p in (_agrees(v, actual[k], f"{where}.{k}") if k in actual else [f"{where}.{k}"])
        ]
    if isinstance(sample, list):
        if not isinstance(actual, list) or len(sample) > len(actual):
            return [where]
        return [p for i, v in enumerate(sample) for p in _agrees(v, actual[i], f"{where}[{i}]")]
    return [] if sample == actual else [f"{where}: {sample!r} != {actual!r}"]


def test_json_sample_of_cli_md(capsys: pytest.CaptureFixture[str]) -> None:
    """The JSON report shown in docs/cli.md is fig9 partition 2's, field for field."""
    import json

    text = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
    sample = json.loads(next(b for lang, b in FENCE.findall(text) if lang == "json"))
    cwd = os.getcwd()
    try:
        os.chdir(ROOT)
        code = main(["check", str(sample["model"]), str(sample["mapping"]), "--format", "json"])
    finally:
        os.chdir(cwd)
    assert code == sample["exit_code"]
    assert _agrees(sample, json.loads(capsys.readouterr().out)) == []
