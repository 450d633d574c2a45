"""``sla example [NAME [DIR]]``: write a bundled example's files where the user can run them.

A wheel carries the repository's ``examples/`` folder as package data
(``sla_sea/examples/``, copied there when the wheel is built: the repository
keeps one copy). They are read through :mod:`importlib.resources` only, so an
installed ``sla_sea`` needs no source tree. An editable install or a source
checkout has no such copy: its examples are the repository's ``examples/``.
"""

from __future__ import annotations

import argparse
import os
import sys
from importlib.resources import files
from pathlib import Path as FsPath
from typing import TYPE_CHECKING, Any

from sla_sea.atomic import AtomicWriteError, write_atomic
from sla_sea.loading.suggest import did_you_mean

if TYPE_CHECKING:  # importlib.resources.abc is 3.11+; annotations only
    from importlib.resources.abc import Traversable

#: Every bundled example: what it is, and the command to try on it (``{dir}``: where it went).
EXAMPLES: dict[str, tuple[str, str]] = {
    "rrosace": (
        "R-ROSACE, the paper's case study: the model, the paper's five mappings, "
        "the Python models and a notebook",
        "sla-check {dir}/model.yaml {dir}/mappings/*.yaml",
    ),
    "fig9": (
        "the paper's Fig. 9: a model and two partitions, the second breaks coincidence",
        "sla-check {dir}/model.yaml {dir}/partition-1.yaml {dir}/partition-2.yaml",
    ),
    "rrosace-osp": (
        "R-ROSACE as an OSP-IS configuration (OspSystemStructure.xml) and its constraints",
        "sla-check {dir}/model.yaml {dir}/mapping.yaml",
    ),
    "rrosace-ssp": (
        "R-ROSACE as an SSP system structure (SystemStructure.ssd) and its constraints",
        "sla-check {dir}/model.yaml {dir}/mapping.yaml",
    ),
    "masters": (
        "one SSP file whose constraint holds under Ecos and FMPy and fails under libcosim",
        "sla-check {dir}/model.yaml --master ecos",
    ),
    "tune-steps": (
        "an OSP-IS system that fails under libcosim, and the step sizes that fix it",
        "sla allocate {dir}/model.yaml --tune-steps --config-out fixed.xml",
    ),
    "rrosace-fmi": (
        "builds R-ROSACE's FMUs with pythonfmu (needs `rrosace` beside it: `sla example all`)",
        "python {dir}/build_fmus.py fmus",
    ),
}

#: Writes every example, each in its own folder under DIR.
ALL = "all"


def add_parser(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser(
        "example",
        help="write a bundled example (R-ROSACE, Fig. 9, ...) into a folder",
        description=(
            "Without NAME, list the examples bundled with sla_sea. With NAME, write its "
            "files into DIR (default: examples/<NAME>, the repository's layout); `all` "
            "writes every example, each in its own folder under DIR (default: examples)."
        ),
    )
    p.add_argument("name", nargs="?", metavar="NAME", help="the example, or `all`")
    p.add_argument("dir", nargs="?", metavar="DIR", help="where its files go")
    p.add_argument("--force", action="store_true", help="overwrite files that exist")


def bundle() -> Traversable:
    """The examples inside the installed package (absent from a source tree)."""
    return files("sla_sea") / "examples"


def run(args: argparse.Namespace) -> int:
    root = bundle()
    if not root.is_dir():
        sys.stderr.write(
            "error: this sla_sea has no bundled examples: it runs from a source tree "
            f"({files('sla_sea')}), whose examples are the repository's `examples/` folder; "
            "an sla_sea installed from a wheel or an sdist has them\n"
        )
        return 2
    if args.name is None:
        width = max(map(len, EXAMPLES))
        for name, (what, _) in EXAMPLES.items():
            sys.stdout.write(f"{name:<{width}}  {what}\n")
        return 0
    if args.name != ALL and args.name not in EXAMPLES:
        hint = did_you_mean(args.name, [*EXAMPLES, ALL])
        known = ", ".join(f"`{n}`" for n in [*EXAMPLES, ALL])
        hint = f"; {hint} " if hint else " "
        sys.stderr.write(f"error: no example `{args.name}`{hint}(one of {known})\n")
        return 2
    if args.name == ALL:
        base = FsPath(args.dir or "examples")
        targets = {name: base / name for name in EXAMPLES}
    else:
        targets = {args.name: FsPath(args.dir or os.path.join("examples", args.name))}
    plan = [(src, dest) for name, d in targets.items() for src, dest in _files(root / name, d)]
    existing = [dest for _, dest in plan if dest.exists()]
    if existing and not args.force:
        more = f" (and {len(existing) - 1} more)" if len(existing) > 1 else ""
        sys.stderr.write(
            f"error: `{existing[0]}` exists{more}; nothing written (--force overwrites)\n"
        )
        return 2
    for src, dest in plan:
        try:
            dest.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            sys.stderr.write(f"error: cannot create `{dest.parent}`: {exc.strerror or exc}\n")
            return 2
        try:
            write_atomic(dest, src.read_bytes())
        except AtomicWriteError as exc:
            sys.stderr.write(f"error: {exc}\n")
            return 2
    for name, d in targets.items():
        count = sum(1 for _, dest in plan if d in dest.parents)
        files_ = "file" if count == 1 else "files"
        sys.stderr.write(f"wrote {count} {files_} of `{name}` into {d}/\n")
        sys.stderr.write(f"  try: {EXAMPLES[name][1].format(dir=d.as_posix())}\n")
    return 0


#: What installing the package adds beside the example files (pip compiles ``models.py``).
NOT_EXAMPLES = ("__pycache__",)


def _files(src: Traversable, dest: FsPath) -> list[tuple[Traversable, FsPath]]:
    """Every file under ``src``, paired with where it goes under ``dest``, sorted."""
    out: list[tuple[Traversable, FsPath]] = []
    for item in sorted(src.iterdir(), key=lambda t: t.name):
        if item.name in NOT_EXAMPLES or item.name.endswith(".pyc"):
            continue
        if item.is_dir():
            out += _files(item, dest / item.name)
        elif item.is_file():
            out.append((item, dest / item.name))
    return out
