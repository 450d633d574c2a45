"""What ``sla-check`` on R-ROSACE costs as a process, against the floor of any such tool.

Usage: ``python benchmarks/bench_startup.py [--pairs 11] [--no-bytecode] [--top 10]``.

The floor is ``python -c "import yaml, argparse, dataclasses, typing"``: what any
Python tool that parses YAML with PyYAML and uses argparse, dataclasses and
typing pays before doing anything. The tool is the installed ``sla-check``
console script (the one beside this interpreter, not a version manager's shim)
on ``examples/rrosace/model.yaml`` with one mapping and ``-q``. Both run as
processes, in alternating pairs (floor, tool), so that a change of load on a
shared machine hits both sides of a pair; the figure is the median over the
pairs of tool / floor, printed with its range, for a mapping where every
constraint holds (``centralized``) and one where ten are violated
(``distributed``, which also builds the explanations).

Both import this checkout (``src/`` first on ``PYTHONPATH``). By default the
package's bytecode is compiled first, as ``pip install`` does, so that the run
measures a start-up and not a compilation; ``--no-bytecode`` runs a copy of the
package without bytecode and with ``PYTHONDONTWRITEBYTECODE=1``, which compiles
every module of ``sla_sea`` at every start (the standard library keeps its
cache). One ``-X importtime`` run per mapping then prints what the check
imports: ``sla_sea`` modules, other modules, third-party packages (expected:
``yaml`` alone, plus whatever ``site`` loads for the environment), the import
time of the ``sla_sea`` modules, and the ``--top`` modules by their own import
time (a module's own time, as ``-X importtime`` reports it, children excluded).
"""

from __future__ import annotations

import argparse
import compileall
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "rrosace"
FLOOR = [sys.executable, "-c", "import yaml, argparse, dataclasses, typing"]
MAPPINGS = ("centralized", "distributed")


def check_command() -> list[str]:
    """The console script beside this interpreter, as a user of the environment runs it."""
    # pyenv's shim on PATH is a bash script that re-resolves the interpreter
    # (about 100 ms by itself); the script beside the interpreter is what it runs.
    beside = Path(sys.executable).parent / "sla-check"
    if beside.exists():
        return [str(beside)]
    found = shutil.which("sla-check")
    return [found] if found else [sys.executable, "-m", "sla_sea", "check"]


def _wall(argv: list[str], env: dict[str, str]) -> float:
    start = time.perf_counter()
    subprocess.run(argv, env=env, capture_output=True, check=False)
    return time.perf_counter() - start


def pairs(tool: list[str], env: dict[str, str], n: int) -> tuple[list[float], list[float]]:
    """``n`` alternating (floor, tool) wall times, after one unrecorded pair."""
    _wall(FLOOR, env), _wall(tool, env)
    floor, check = [], []
    for _ in range(n):
        floor.append(_wall(FLOOR, env))
        check.append(_wall(tool, env))
    return floor, check


def imports(tool: list[str], env: dict[str, str]) -> dict[str, int]:
    """Each module the tool imports, with its own import time (us), from ``-X importtime``."""
    # The same command under this interpreter: a script path, or `-m sla_sea check`.
    argv = tool[1:] if tool[0] == sys.executable else tool
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", *argv],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    modules: dict[str, int] = {}
    for line in proc.stderr.splitlines():
        if line.startswith("import time:") and "|" in line and "cumulative" not in line:
            own, _, name = line.split("|")
            modules[name.strip()] = int(own.removeprefix("import time:"))
    return modules


def describe(modules: dict[str, int], floor: dict[str, int], top: int) -> list[str]:
    own = sorted(m for m in modules if m.split(".")[0] == "sla_sea")
    others = set(modules) - set(own)
    tops = {m.split(".")[0] for m in others}
    third = sorted(t for t in tops - set(sys.stdlib_module_names) if t[0] != "_")
    beyond = sorted(others - set(floor))
    ms = sum(modules[m] for m in own) / 1000
    lines = [
        f"  sla_sea modules imported: {len(own)} ({ms:.1f} ms of import, -X importtime)",
        f"  other modules imported:   {len(others)}, of which {len(beyond)} not in the floor: "
        + (", ".join(beyond) or "-"),
        # `site` imports some for the environment (.pth hooks, sitecustomize), and
        # `copy` probes for Jython's `org.python.core` (a failed import, still listed).
        f"  third-party top-level names: {', '.join(third) or '-'}",
        f"  top {top} by own import time:",
    ]
    ranked = sorted(modules.items(), key=lambda kv: -kv[1])[:top]
    lines += [f"    {us / 1000:6.2f} ms  {name}" for name, us in ranked]
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--pairs", type=int, default=11)
    parser.add_argument("--no-bytecode", action="store_true")
    parser.add_argument("--top", type=int, default=10)
    args = parser.parse_args()
    env = dict(os.environ)
    with tempfile.TemporaryDirectory() as tmp:
        src = ROOT / "src"
        if args.no_bytecode:
            src = Path(tmp)
            shutil.copytree(
                ROOT / "src" / "sla_sea",
                src / "sla_sea",
                ignore=shutil.ignore_patterns("__pycache__"),
            )
            env["PYTHONDONTWRITEBYTECODE"] = "1"
        else:
            compileall.compile_dir(src / "sla_sea", quiet=1)
        env["PYTHONPATH"] = os.pathsep.join([str(src), *filter(None, [env.get("PYTHONPATH")])])
        command = check_command()
        cache = "off (a copy without bytecode)" if args.no_bytecode else "on"
        print(f"command: {' '.join(command)} MODEL MAPPING -q; bytecode cache: {cache}")
        print(f"floor:   {' '.join(FLOOR[1:])}")
        for name in MAPPINGS:
            mapping = EXAMPLE / "mappings" / f"{name}.yaml"
            tool = [*command, str(EXAMPLE / "model.yaml"), str(mapping), "-q"]
            floor, check = pairs(tool, env, args.pairs)
            ratios = [c / f for f, c in zip(floor, check, strict=True)]
            print(
                f"{name}: sla-check / floor = {statistics.median(ratios):.2f} "
                f"(median of {args.pairs} pairs, range {min(ratios):.2f}-{max(ratios):.2f}); "
                f"floor {statistics.median(floor) * 1000:.0f} ms, "
                f"sla-check {statistics.median(check) * 1000:.0f} ms"
            )
            print("\n".join(describe(imports(tool, env), imports(FLOOR, env), args.top)))


if __name__ == "__main__":
    main()
