"""Wall time of the in-process executor and the mosaik engine.

Prints, for R-ROSACE scenario 1 (100 s logical) on three mappings and for a
generated system of 100 models on 8 processors: the wall time of each engine,
the number of processor steps (synchronisation points: one per processor per
timestep), the CPU time of the orchestrator and of the processor processes,
and the mosaik overhead per processor step.

    python benchmarks/bench_engines.py [--rrosace-ms 100000] [--generated-ms 10000]
"""

from __future__ import annotations

import argparse
import resource
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sla_sea.engines.implementation import build_implementations, load_module  # noqa: E402
from sla_sea.engines.inprocess import simulate  # noqa: E402
from sla_sea.engines.mosaik_engine import simulate_mosaik  # noqa: E402
from sla_sea.loader import load_sea, load_sla  # noqa: E402


def bench(
    label: str,
    *,
    model: str,
    mapping: str,
    models: str,
    duration: int,
    record: list[str],
    scenario: int | None,
) -> None:
    sla = load_sla(model)
    sea = load_sea(mapping, sla)
    impls = build_implementations(load_module(models), sla, scenario=scenario)
    t0 = time.perf_counter()
    want = simulate(sla, sea, impls, duration=duration, record=record, provenance=True)
    t1 = time.perf_counter()
    c1 = time.process_time()
    k1 = _children_cpu()
    got = simulate_mosaik(
        model, mapping, models, scenario=scenario, duration=duration, record=record, provenance=True
    )
    t2 = time.perf_counter()
    cpu_orch = time.process_time() - c1
    cpu_lps = _children_cpu() - k1
    steps = sum(-(-duration // p.timestep) for p in sea.processors)
    same = got.traces == want.traces and sorted(got.reads or [], key=repr) == sorted(
        want.reads or [], key=repr
    )
    over = (t2 - t1 - (t1 - t0)) / steps * 1e6
    print(
        f"{label:<34} {len(sea.processors):>3} LPs  inprocess {t1 - t0:7.2f} s  "
        f"mosaik {t2 - t1:7.2f} s (cpu: orchestrator {cpu_orch:6.2f} s, processors "
        f"{cpu_lps:6.2f} s)  {steps:>7} LP steps  "
        f"overhead {over:7.1f} us/LP step  identical={same}"
    )


def _children_cpu() -> float:
    """CPU seconds of the finished processor processes (mosaik waits for them)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rrosace-ms", type=int, default=100_000)
    ap.add_argument("--generated-ms", type=int, default=10_000)
    args = ap.parse_args()
    ros = ROOT / "examples" / "rrosace"
    for mapping in ("centralized", "fcc-reverse-order", "distributed"):
        bench(
            f"R-ROSACE s1 {mapping}",
            model=str(ros / "model.yaml"),
            mapping=str(ros / "mappings" / f"{mapping}.yaml"),
            models=str(ros / "models.py"),
            duration=args.rrosace_ms,
            record=["flight_dynamics.vz"],
            scenario=1,
        )
    from benchmarks.generate import generate

    model_text, mapping_text = generate(100, 8, seed=1)
    with tempfile.TemporaryDirectory() as tmp:
        model = Path(tmp) / "model.yaml"
        mapping = Path(tmp) / "mapping.yaml"
        model.write_text(model_text)
        mapping.write_text(mapping_text)
        bench(
            "generated 100 models / 8 LPs",
            model=str(model),
            mapping=str(mapping),
            models=str(ROOT / "tests" / "mosaik_models.py"),
            duration=args.generated_ms,
            record=[],
            scenario=None,
        )


if __name__ == "__main__":
    main()
