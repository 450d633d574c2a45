"""Where the start-up of ``sla-check`` on R-ROSACE goes, measured inside the process.

Usage: ``python benchmarks/profile_startup.py [--runs 9]``.

Each run is a fresh interpreter (this checkout's ``src/`` first on the path,
bytecode compiled) that measures its own CPU time (``time.process_time``, which
other jobs on a shared machine change much less than wall time): the floor's imports
(``yaml, argparse, dataclasses, typing``); the import of the checker path
(``sla_sea.cli.check``), split into the creation of dataclasses (the time spent
in ``dataclasses``' class processing), regular-expression compilation, and the
rest (module bodies, the import system); building the argument parsers and
parsing; loading and checking (``app.run_check``); rendering the ``-q`` text;
and the cyclic garbage collector's time over all of it; and the ``--top``
modules by their own CPU time at import (what ``-X importtime`` reports as a
module's own time, in CPU time, so that another job's time slices do not land
in whichever module is running). Medians over
``--runs``. Then, in this process, what one dataclass costs to create under
each decorator option the code could use (5 fields, 200 classes each).
"""

from __future__ import annotations

import argparse
import compileall
import json
import os
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "rrosace"

CHILD = r"""
import gc, json, sys, time
import _frozen_importlib as bootstrap
t = time.process_time
# Each module's own CPU time, its imports excluded: -X importtime's figure in CPU time.
own, stack = {}, []
load = bootstrap._load_unlocked
def timed_load(spec):
    stack.append([t(), 0.0])
    try:
        return load(spec)
    finally:
        start, children = stack.pop()
        total = t() - start
        own[spec.name] = total - children
        if stack:
            stack[-1][1] += total
bootstrap._load_unlocked = timed_load
spent = {"gc": 0.0, "dataclasses": 0.0, "re": 0.0}
started = []
gc.callbacks.append(
    lambda phase, info: started.append(t()) if phase == "start"
    else spent.__setitem__("gc", spent["gc"] + t() - started.pop())
)
t0 = t()
import yaml, argparse, dataclasses, typing, re
t1 = t()

def timed(module, name, key):
    inner = getattr(module, name)
    def wrapper(*args, **kwargs):
        s = t()
        try:
            return inner(*args, **kwargs)
        finally:
            spent[key] += t() - s
    setattr(module, name, wrapper)

timed(dataclasses, "_process_class", "dataclasses")
timed(re, "_compile", "re")
import sla_sea.cli as cli
import sla_sea.cli.check as check
t2 = t()
classes = sum(
    1 for name, m in list(sys.modules.items()) if name.startswith("sla_sea")
    for v in vars(m).values()
    if isinstance(v, type) and dataclasses.is_dataclass(v) and v.__module__ == name
)
# The command as it runs, with its two phases timed where `run` calls them.
marks = {}
def mark(name, inner):
    def wrapper(*args, **kwargs):
        marks.setdefault(name + " start", t())
        try:
            return inner(*args, **kwargs)
        finally:
            marks[name] = t()
    return wrapper
check.run = mark("run", check.run)
check.run_check = mark("run_check", check.run_check)
check.render = mark("render", check.render)
cli.check_main(sys.argv[1:])
print(t1 - t0, t2 - t1, spent["dataclasses"], spent["re"], classes, marks["run start"] - t2,
      marks["run_check"] - marks["run_check start"], marks["render"] - marks["render start"],
      spent["gc"], file=sys.stderr)
print(json.dumps(own), file=sys.stderr)
"""


def fields_class(**options: bool) -> None:
    @dataclass(**options)
    class A:
        """Five fields, as the domain's records have."""

        a: int
        b: str
        c: int = 0
        d: int = 1
        e: str | None = None


def named_tuple() -> None:
    class A(NamedTuple):
        a: int
        b: str
        c: int = 0
        d: int = 1
        e: str | None = None


def per_class(make: object, n: int = 200) -> float:
    start = time.process_time()
    for _ in range(n):
        make()  # type: ignore[operator]
    return (time.process_time() - start) / n * 1000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=9)
    parser.add_argument("--top", type=int, default=10)
    args = parser.parse_args()
    compileall.compile_dir(ROOT / "src" / "sla_sea", quiet=1)
    env = dict(
        os.environ,
        PYTHONPATH=os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]),
    )
    names = (
        "floor imports",
        "import of sla_sea.cli.check",
        "  of which dataclass creation",
        "  of which regex compilation",
        "classes",
        "argparse: build the parsers, parse",
        "load and check (app.run_check)",
        "render the -q text",
        "garbage collector, all phases",
    )
    for mapping in ("centralized", "distributed"):
        argv = [str(EXAMPLE / "model.yaml"), str(EXAMPLE / "mappings" / f"{mapping}.yaml"), "-q"]
        rows: list[list[float]] = []
        owns: list[dict[str, float]] = []
        for _ in range(args.runs):
            out = subprocess.run(
                [sys.executable, "-c", CHILD, *argv],
                env=env,
                capture_output=True,
                text=True,
                check=True,
            )
            figures, modules = out.stderr.splitlines()[-2:]
            rows.append([float(x) for x in figures.split()])
            owns.append(json.loads(modules))
        print(f"{mapping} (median of {args.runs} processes):")
        for i, name in enumerate(names):
            value = statistics.median(r[i] for r in rows)
            shown = f"{value:.0f}" if name == "classes" else f"{value * 1000:6.1f} ms"
            print(f"  {name:40s} {shown}")
        median = {m: statistics.median(o.get(m, 0.0) for o in owns) for m in owns[0]}
        print(f"  top {args.top} modules by own CPU time at import (their imports excluded):")
        for m, value in sorted(median.items(), key=lambda kv: -kv[1])[: args.top]:
            print(f"    {value * 1000:6.2f} ms  {m}")
    print("one dataclass of 5 fields, created (ms of CPU time):")
    cases = {
        "@dataclass(frozen=True, slots=True)": lambda: fields_class(frozen=True, slots=True),
        "@dataclass(frozen=True)": lambda: fields_class(frozen=True),
        "@dataclass(slots=True)": lambda: fields_class(slots=True),
        "@dataclass(frozen=True, slots=True, eq=False)": lambda: fields_class(
            frozen=True, slots=True, eq=False
        ),
        "typing.NamedTuple": named_tuple,
    }
    for name, make in cases.items():
        per_class(make, 20)
        print(f"  {name:46s} {per_class(make):.3f}")


if __name__ == "__main__":
    main()
