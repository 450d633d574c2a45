"""Coverage-guided fuzzing of the loader and checker with atheris (optional, not run in CI).

Usage::

    pip install atheris
    python fuzz/atheris_loader.py -atheris_runs=100000 [corpus_dir]

The input bytes are split at the first NUL: the part before is the model
file, the part after the mapping file (fig9's partition 1 if there is no NUL).
The property is the one of ``tests/fuzz/harness.py``: a report, or
``LoadError`` whose diagnostics are all located; any other exception is a
finding and atheris saves the input.
"""

from __future__ import annotations

import sys
from pathlib import Path as FsPath

import atheris

with atheris.instrument_imports():
    from sla_sea.analysis.checker import check
    from sla_sea.diagnostics import LoadError
    from sla_sea.loader import load_sea_text, load_sla_text

ROOT = FsPath(__file__).resolve().parents[1]
DEFAULT_MAPPING = (ROOT / "examples/fig9/partition-1.yaml").read_text(encoding="utf-8")


def one_input(data: bytes) -> None:
    model_bytes, _, mapping_bytes = data.partition(b"\x00")
    model = model_bytes.decode("utf-8", errors="surrogateescape")
    mapping = (
        mapping_bytes.decode("utf-8", errors="surrogateescape")
        if mapping_bytes
        else DEFAULT_MAPPING
    )
    try:
        sla = load_sla_text(model, "model.yaml")
        sea = load_sea_text(mapping, sla, "mapping.yaml")
    except LoadError as exc:
        for d in exc.diagnostics:
            if d.span is None or not d.span.file or d.span.line < 1 or not d.message:
                raise AssertionError(f"unlocated diagnostic: {d}") from None
        return
    check(sla, sea)


def main() -> None:
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
