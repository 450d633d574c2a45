"""Coverage-guided fuzzing of the configuration readers with atheris (optional, not in CI).

Usage::

    pip install atheris
    python fuzz/atheris_importers.py -atheris_runs=100000 [corpus_dir]

The first input byte picks the file kind (OSP-IS, SSD, FMI 3 model description);
the rest is the file, or, when it starts with ``#``, a number written into every
time of a seed configuration (``stepSize``, ``BaseStepSize``, ``baseStepSize``,
``intervalDecimal``), so that hostile numbers (huge exponents, long digit
strings) reach every reader. The property is the test suite's
(``tests/fuzz/test_fuzz_importers.py``): a structure, or ``LoadError`` whose
diagnostics are all located; any other exception, or a hang past atheris's
timeout, is a finding.
"""

from __future__ import annotations

import re
import sys
import tempfile
from pathlib import Path as FsPath

import atheris

with atheris.instrument_imports():
    from sla_sea.diagnostics import LoadError
    from sla_sea.importers import read_structure
    from sla_sea.loader import LoadLimits

ROOT = FsPath(__file__).resolve().parents[1]
SEEDS = (
    ("OspSystemStructure.xml", (ROOT / "examples/rrosace-osp/OspSystemStructure.xml").read_bytes()),
    ("SystemStructure.ssd", (ROOT / "examples/rrosace-ssp/SystemStructure.ssd").read_bytes()),
    (
        "m.xml",
        b'<fmiModelDescription fmiVersion="3.0" modelName="m"><ModelVariables>'
        b'<Clock name="c" valueReference="2" intervalVariability="constant"'
        b' intervalDecimal="0.01"/></ModelVariables></fmiModelDescription>',
    ),
)
TIMES = re.compile(rb'((?:stepSize|baseStepSize|intervalDecimal)=")[^"]*(")|(<BaseStepSize>)[^<]*')
LIMITS = LoadLimits(max_bytes=1 << 20, max_elements=20_000, max_depth=50)


def _with_number(seed: bytes, number: bytes) -> bytes:
    return TIMES.sub(lambda m: (m.group(1) or m.group(3)) + number + (m.group(2) or b""), seed)


def one_input(data: bytes) -> None:
    if not data:
        return
    name, seed = SEEDS[data[0] % len(SEEDS)]
    body = data[1:]
    text = _with_number(seed, body[1:]) if body.startswith(b"#") else body
    with tempfile.TemporaryDirectory() as tmp:
        path = FsPath(tmp) / name
        path.write_bytes(text)
        try:
            read_structure(path, limits=LIMITS)
        except LoadError as exc:
            for d in exc.diagnostics:
                if d.span is None or not d.span.file or d.span.line < 1 or not d.message:
                    raise AssertionError(f"unlocated diagnostic: {d}") from None


def main() -> None:
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
