"""What the sdist and the wheel in DIST hold, checked against the repository.

    python3 .ci/check_dist.py DIST

The wheel: the package's tracked files, the examples byte for byte as
``sla_sea/examples/`` (from ``examples/``, chosen by ``setup.py``), the JSON
schemas, the licence, and nothing else (no tests, no docs). The sdist: every
file git tracks (so the tests and docs run from it), plus the metadata the
build generates. Prints a summary of both; exits 1 on the first difference.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
import tarfile
import zipfile
from collections import Counter
from pathlib import Path

import tomllib

ROOT = Path(__file__).resolve().parent.parent
#: Files the sdist build writes beside the tracked ones.
GENERATED = {"PKG-INFO", "setup.cfg"}


def _setup_module() -> object:
    spec = importlib.util.spec_from_file_location("sla_sea_setup", ROOT / "setup.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # not __main__: setup() does not run
    return module


def _tracked() -> list[str]:
    """The files of the working tree that git does not ignore (in CI: the tracked ones)."""
    out = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return sorted(out.splitlines())


def fail(message: str) -> None:
    print(f"check_dist: {message}", file=sys.stderr)
    raise SystemExit(1)


def check_wheel(wheel: Path, version: str) -> None:
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        info = f"sla_sea-{version}.dist-info"
        examples = [p.as_posix() for p in _setup_module().example_files()]  # type: ignore[attr-defined]
        for rel in examples:
            data = z.read(f"sla_sea/examples/{rel}") if f"sla_sea/examples/{rel}" in names else None
            if data != (ROOT / "examples" / rel).read_bytes():
                fail(
                    f"the wheel's sla_sea/examples/{rel} is missing or differs from examples/{rel}"
                )
        package = [
            p.removeprefix("src/")
            for p in _tracked()
            if p.startswith("src/sla_sea/") and "__pycache__" not in p
        ]
        missing = [p for p in package if p not in names]
        if missing:
            fail(f"the wheel lacks {missing[:5]}")
        expected = {
            *package,
            *(f"sla_sea/examples/{rel}" for rel in examples),
            *(f"{info}/{n}" for n in ("METADATA", "WHEEL", "RECORD", "entry_points.txt")),
            f"{info}/top_level.txt",
            f"{info}/licenses/LICENSE",
        }
        extra = sorted(names - expected)
        if extra:
            fail(f"the wheel has files it should not: {extra[:10]}")
        metadata = z.read(f"{info}/METADATA").decode()
        for line in (f"Version: {version}", "License-Expression: MIT", "License-File: LICENSE"):
            if line not in metadata.splitlines():
                fail(f"the wheel's METADATA lacks `{line}`")
        entry_points = z.read(f"{info}/entry_points.txt").decode()
        for script in ("sla = sla_sea.cli:entry_sla", "sla-check = sla_sea.cli:entry_check"):
            if script not in entry_points:
                fail(f"the wheel lacks the entry point `{script}`")
        kinds = Counter(
            "examples"
            if n.startswith("sla_sea/examples/")
            else "schemas"
            if n.startswith("sla_sea/schemas/")
            else "metadata"
            if n.startswith(info)
            else "package"
            for n in names
        )
        size = sum(i.file_size for i in z.infolist())
    print(
        f"wheel {wheel.name}: {wheel.stat().st_size / 1024:.0f} KiB, {len(names)} files "
        f"({size / 1024:.0f} KiB unpacked): {kinds['package']} of the package, "
        f"{kinds['examples']} example files, {kinds['schemas']} schemas, "
        f"{kinds['metadata']} metadata (LICENSE included)"
    )


def check_sdist(sdist: Path, version: str) -> None:
    prefix = f"sla_sea-{version}/"
    with tarfile.open(sdist) as t:
        members = {m.name.removeprefix(prefix) for m in t.getmembers() if m.isfile()}
    generated = {m for m in members if m in GENERATED or m.startswith("src/sla_sea.egg-info/")}
    tracked = set(_tracked())
    if members - generated != tracked:
        fail(
            f"the sdist differs from the tracked files: missing {sorted(tracked - members)[:10]}, "
            f"extra {sorted(members - generated - tracked)[:10]}"
        )
    tops = Counter(m.split("/")[0] if "/" in m else "(top level)" for m in tracked)
    print(
        f"sdist {sdist.name}: {sdist.stat().st_size / 1024:.0f} KiB, every tracked file "
        f"({len(tracked)}: " + ", ".join(f"{k} {v}" for k, v in sorted(tops.items())) + ")"
    )


def main(argv: list[str]) -> int:
    dist = Path(argv[0])
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    wheels = sorted(dist.glob("*.whl"))
    sdists = sorted(dist.glob("*.tar.gz"))
    if [w.name for w in wheels] != [f"sla_sea-{version}-py3-none-any.whl"] or len(sdists) != 1:
        fail(f"expected one pure-Python wheel and one sdist of {version} in {dist}")
    check_wheel(wheels[0], version)
    check_sdist(sdists[0], version)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
