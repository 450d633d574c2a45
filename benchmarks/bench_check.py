"""``sla-check`` wall time and peak memory: R-ROSACE end to end, and generated systems.

Usage: ``python benchmarks/bench_check.py [--sizes 100,1000,10000] [--runs 5]``.

R-ROSACE runs ``sla-check`` as a process (start-up included), median of
``--runs``. Each generated size runs in a fresh child process so that its
peak RSS (``ru_maxrss``) is its own; the child reports load and check times
and the instances the analyses examined.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))


def bench_rrosace(runs: int) -> list[dict[str, object]]:
    """Median wall time of ``sla-check model.yaml mapping.yaml`` per R-ROSACE mapping."""
    model = ROOT / "examples" / "rrosace" / "model.yaml"
    # The console script next to this interpreter is what a user of this
    # environment runs; a version manager's shim on PATH (pyenv's is a bash
    # script that re-resolves the interpreter) would add its own ~100 ms.
    beside = Path(sys.executable).parent / "sla-check"
    exe = str(beside) if beside.exists() else shutil.which("sla-check")
    cmd = [exe] if exe else [sys.executable, "-m", "sla_sea", "check"]
    print(
        f"  command: {cmd[0]}; bytecode cache: "
        f"{'off (PYTHONDONTWRITEBYTECODE)' if os.environ.get('PYTHONDONTWRITEBYTECODE') else 'on'}"
    )
    out: list[dict[str, object]] = []
    for mapping in sorted((ROOT / "examples" / "rrosace" / "mappings").glob("*.yaml")):
        times = []
        code = 0
        for _ in range(runs):
            t0 = time.perf_counter()
            proc = subprocess.run(
                [*cmd, str(model), str(mapping), "-q"],
                capture_output=True,
                check=False,
            )
            times.append(time.perf_counter() - t0)
            code = proc.returncode
        out.append(
            {"mapping": mapping.name, "median_ms": 1000 * statistics.median(times), "exit": code}
        )
    return out


def _one(models: int, processors: int, constraints: int, periods: str) -> dict[str, object]:
    from generate import generate

    from sla_sea.analysis.checker import check
    from sla_sea.loader import load_sea_text, load_sla_text

    lat = constraints * 7 // 10
    model, mapping = generate(
        models,
        processors,
        seed=1,
        periods=periods,
        latency_constraints=lat,
        coincidence_constraints=constraints - lat,
    )
    t0 = time.perf_counter()
    sla = load_sla_text(model, "model.yaml")
    sea = load_sea_text(mapping, sla, "mapping.yaml")
    t1 = time.perf_counter()
    report = check(sla, sea)
    t2 = time.perf_counter()
    return {
        "models": models,
        "dataflows": len(sla.dataflows),
        "processors": len(sea.processors),
        "constraints": len(sla.constraints),
        "periods": periods,
        "hyperperiod": report.hyperperiod,
        "load_s": t1 - t0,
        "check_s": t2 - t1,
        "violated": sum(not r.ok for r in report.constraints),
        "instances_per_H": sum(r.instances for r in report.constraints),
        "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def bench_generated(sizes: list[int], periods: str) -> list[dict[str, object]]:
    """Load and check time, peak memory, for generated systems (one child process each)."""
    out: list[dict[str, object]] = []
    for n in sizes:
        processors = 16 if n >= 10_000 else max(2, n // 100)
        constraints = n // 10
        proc = subprocess.run(
            [sys.executable, __file__, "--child", f"{n},{processors},{constraints},{periods}"],
            capture_output=True,
            text=True,
            check=True,
        )
        out.append(json.loads(proc.stdout))
    return out


def print_rrosace(rows: list[dict[str, object]]) -> None:
    print("R-ROSACE, `sla-check` as a process (median):")
    for r in rows:
        print(f"  {r['mapping']:<26} {r['median_ms']:7.1f} ms   exit {r['exit']}")


def print_generated(rows: list[dict[str, object]]) -> None:
    print("generated systems (load + check in one process; peak RSS of that process):")
    print(
        f"  {'models':>7} {'dataflows':>9} {'procs':>5} {'constr':>6} {'periods':>10} "
        f"{'H':>6} {'load s':>7} {'check s':>7} {'total s':>7} {'peak MiB':>8} "
        f"{'inst/H':>9} {'viol':>5}"
    )
    for r in rows:
        total = float(r["load_s"]) + float(r["check_s"])  # type: ignore[arg-type]
        print(
            f"  {r['models']:>7} {r['dataflows']:>9} {r['processors']:>5} {r['constraints']:>6} "
            f"{r['periods']:>10} {r['hyperperiod']:>6} {r['load_s']:>7.2f} {r['check_s']:>7.2f} "
            f"{total:>7.2f} {r['peak_rss_mib']:>8.0f} {r['instances_per_H']:>9} {r['violated']:>5}"
        )


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="100,1000,10000")
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--child", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        n, p, c, periods = a.child.split(",")
        print(json.dumps(_one(int(n), int(p), int(c), periods)))
        return 0
    print_rrosace(bench_rrosace(a.runs))
    sizes = [int(s) for s in a.sizes.split(",")]
    print_generated(bench_generated(sizes, "harmonic") + bench_generated(sizes, "automotive"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
