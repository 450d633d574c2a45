"""What ``sla-check`` on R-ROSACE costs as a process, against the floor of any such tool.

Usage: ``python benchmarks/bench_startup.py [--pairs 11] [--no-bytecode] [--facts]``.

The floor is ``python -c "import yaml, argparse, dataclasses, typing"``: what any
Python tool that parses YAML with PyYAML and uses argparse, dataclasses and
typing pays before doing anything. The tool is the installed ``sla-check``
console script (the one beside this interpreter, not a version manager's shim)
on ``examples/rrosace/model.yaml`` with one mapping and ``-q``. Both run as
processes, in alternating pairs (floor, tool), so that a change of load on a
shared machine hits both sides of a pair; the figure is the median over the
pairs of tool / floor (wall time), printed with its range and with the same
ratio of CPU time (user + system: what the process itself spent, which another
job's load on a shared machine changes much less), for a mapping where every
constraint holds (``centralized``) and one where ten are violated
(``distributed``).

Both import this checkout (``src/`` first on ``PYTHONPATH``). By default the
package's bytecode is compiled first, as ``pip install`` does, so that the run
measures a start-up and not a compilation; ``--no-bytecode`` runs a copy of the
package without bytecode and with ``PYTHONDONTWRITEBYTECODE=1``, which compiles
every module of ``sla_sea`` at every start (the standard library keeps its
cache). ``-X importtime`` (``--importtime-runs`` runs, medians) then shows what the check
imports: ``sla_sea`` modules, other modules, third-party packages (expected:
``yaml`` alone, plus whatever ``site`` loads for the environment), the import
time of the ``sla_sea`` modules, and the ``--top`` modules by their own import
time (a module's own time, as ``-X importtime`` reports it, children excluded).

``--facts`` adds what the interpreter's own options and the environment cost,
each as a median ratio to the floor over alternating pairs: an empty
interpreter, without ``site`` (``-S``), with the frozen standard-library
modules turned off (``-X frozen_modules=off``), the floor plus
``importlib.metadata`` (which older console-script wrappers import to find the
entry point).
"""

from __future__ import annotations

import argparse
import compileall
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterable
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
    return [str(beside)] if beside.exists() else [sys.executable, "-m", "sla_sea", "check"]


def _run(argv: list[str], env: dict[str, str]) -> tuple[float, float]:
    """Wall seconds and CPU seconds (user + system) of one process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(argv, env=env, capture_output=True, check=False)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime


def pairs(
    tool: list[str], env: dict[str, str], n: int
) -> tuple[list[tuple[float, float]], list[tuple[float, float]]]:
    """``n`` alternating (floor, tool) runs (wall, CPU), after one unrecorded pair."""
    _run(FLOOR, env), _run(tool, env)
    floor, check = [], []
    for _ in range(n):
        floor.append(_run(FLOOR, env))
        check.append(_run(tool, env))
    return floor, check


def ratio_line(floor: list[tuple[float, float]], other: list[tuple[float, float]]) -> str:
    """The median ratio of the pairs' wall times, their range, and the same of CPU times."""
    wall = [o[0] / f[0] for f, o in zip(floor, other, strict=True)]
    cpu = [o[1] / f[1] for f, o in zip(floor, other, strict=True)]
    floor_ms = statistics.median(f[0] for f in floor) * 1000
    other_ms = statistics.median(o[0] for o in other) * 1000
    return (
        f"{statistics.median(wall):.2f} (median of {len(wall)} pairs, range "
        f"{min(wall):.2f}-{max(wall):.2f}); CPU time {statistics.median(cpu):.2f} "
        f"({min(cpu):.2f}-{max(cpu):.2f}); floor {floor_ms:.0f} ms, this {other_ms:.0f} ms"
    )


def imports(tool: list[str], env: dict[str, str], runs: int = 1) -> dict[str, int]:
    """Each module the tool imports, with its median own import time (us) over ``runs``."""
    if runs > 1:
        each = [imports(tool, env) for _ in range(runs)]
        return {m: int(statistics.median(r.get(m, 0) for r in each)) for m in each[0]}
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


def _third_party(modules: Iterable[str]) -> set[str]:
    tops = {m.split(".")[0] for m in modules}
    # `copy` probes for Jython's `org.python.core`: a failed import, still listed.
    return {t for t in tops - set(sys.stdlib_module_names) - {"sla_sea", "org"} if t[0] != "_"}


def describe(modules: dict[str, int], floor: dict[str, int], top: int) -> list[str]:
    own = sorted(m for m in modules if m.split(".")[0] == "sla_sea")
    others = set(modules) - set(own)
    # What `site` imports for this environment (.pth hooks, sitecustomize) every process pays.
    site = _third_party(imports([sys.executable, "-c", "pass"], dict(os.environ)))
    third = sorted(_third_party(others) - site)
    beyond = sorted(others - set(floor))
    ms = sum(modules[m] for m in own) / 1000
    lines = [
        f"  sla_sea modules imported: {len(own)} ({ms:.1f} ms of import, -X importtime)",
        f"  other modules imported:   {len(others)}, of which {len(beyond)} not in the floor: "
        + (", ".join(beyond) or "-"),
        f"  third-party packages:     {', '.join(third) or '-'}"
        f" (and site's, in every process: {', '.join(sorted(site)) or '-'})",
        f"  top {top} by own import time:",
    ]
    ranked = sorted(modules.items(), key=lambda kv: -kv[1])[:top]
    lines += [f"    {us / 1000:6.2f} ms  {name}" for name, us in ranked]
    return lines


def facts(env: dict[str, str], n: int) -> None:
    """What interpreter options and the environment cost, as ratios to the floor."""
    cases = {
        "python -c pass": [sys.executable, "-c", "pass"],
        "python -S -c pass (no site)": [sys.executable, "-S", "-c", "pass"],
        "floor, -X frozen_modules=off": [sys.executable, "-X", "frozen_modules=off", *FLOOR[1:]],
        "floor + import importlib.metadata": [*FLOOR[:2], FLOOR[2] + ", importlib.metadata"],
    }
    for name, argv in cases.items():
        print(f"  {name} / floor = {ratio_line(*pairs(argv, env, n))}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--pairs", type=int, default=11)
    parser.add_argument("--no-bytecode", action="store_true")
    parser.add_argument("--top", type=int, default=10)
    parser.add_argument("--importtime-runs", type=int, default=5)
    parser.add_argument("--facts", action="store_true")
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
            print(f"{name}: sla-check / floor = {ratio_line(*pairs(tool, env, args.pairs))}")
            found = imports(tool, env, args.importtime_runs)
            print("\n".join(describe(found, imports(FLOOR, env), args.top)))
        if args.facts:
            print("facts (tool / floor, alternating pairs):")
            facts(env, args.pairs)


if __name__ == "__main__":
    main()
