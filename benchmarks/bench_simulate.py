"""Wall time of the in-process executor on R-ROSACE scenario 1 (100 s of logical time).

Prints, for each of the paper's mappings, the median wall time over several runs,
the number of model instances run and the time per instance. Run from the
repository root: ``python benchmarks/bench_simulate.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time
from pathlib import Path

from sla_sea import load_sea, load_sla
from sla_sea.engines.implementation import build_implementations, load_module
from sla_sea.engines.inprocess import simulate

ROOT = Path(__file__).resolve().parent.parent
EX = ROOT / "examples" / "rrosace"
MAPPINGS = ("centralized", "distributed", "fcc-in-order", "fcc-reverse-order")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--seconds", type=float, default=100.0)
    args = parser.parse_args()
    module = load_module(str(EX / "models.py"))
    sla = load_sla(EX / "model.yaml")
    duration = round(args.seconds * 1000)
    instances = sum(duration // m.period for m in sla.models)
    print(f"python {platform.python_version()} on {platform.machine()}, {args.repeat} runs each")
    print(f"R-ROSACE scenario 1, {args.seconds:g} s logical, {instances} model instances per run")
    for name in MAPPINGS:
        sea = load_sea(EX / "mappings" / f"{name}.yaml", sla)
        times = []
        for _ in range(args.repeat):
            impls = build_implementations(module, sla, scenario=1)
            t0 = time.perf_counter()
            simulate(sla, sea, impls, duration=duration, record=["flight_dynamics.vz"])
            times.append(time.perf_counter() - t0)
        med = statistics.median(times)
        print(
            f"  {name:20} median {med:6.3f} s  (min {min(times):.3f}, max {max(times):.3f})"
            f"  {med / instances * 1e6:5.2f} us/instance"
        )


if __name__ == "__main__":
    main()
