"""Graph partitioners compared: KaHIP (``kaffpa``, strong) and METIS (``pymetis``).

For each generated system (``benchmarks/generate.py``, seed 1) and objective,
prints the partition's cut (inter-processor dataflows), its max load over the
mean, its time, and what the checker-guided repair makes of it (verified
traffic and max load, repair time). ``traffic`` asks for the 1.2 x mean load
bound; ``balance`` for a 1 % imbalance.

    python benchmarks/bench_partition.py [--sizes 100 200 1000]
"""

from __future__ import annotations

import argparse
import time

from bench_allocate import generated  # type: ignore[import-not-found]

from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.encoding import model_load
from sla_sea.allocator.incumbent import find_incumbent
from sla_sea.allocator.partition import dataflow_graph, edge_cut, partition
from sla_sea.allocator.verify import max_load, traffic
from sla_sea.analysis.checker import check


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="*", default=[100, 200, 1000])
    args = ap.parse_args()
    print(
        "| instance | objective | library | cut | max load / mean | s | repaired traffic "
        "| repaired max load | repair s | checker |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for n in args.sizes:
        k = 16 if n >= 1000 else 8
        sla = generated(n, k)
        loads = [model_load(sla, m) for m in sla.model_names]
        mean = sum(loads) / k
        procs = tuple(f"lp{i + 1}" for i in range(k))
        for obj in ("traffic", "balance"):
            bound = 1.2 * mean if obj == "traffic" else None
            opts = AllocationOptions(processors=k, objective=obj, load_bound=bound)
            for method in ("kahip", "metis"):
                t = time.perf_counter()
                graph = dataflow_graph(sla, loads)
                blocks = partition(graph, k, 0.14 if obj == "traffic" else 0.01, method)
                secs = time.perf_counter() - t
                per = [0.0] * k
                for i, b in enumerate(blocks):
                    per[b] += loads[i]
                t = time.perf_counter()
                inc = find_incumbent(sla, opts, procs, time.perf_counter() + 30, (method,))
                rsecs = time.perf_counter() - t
                rep = ("-", "-", "-")
                if inc is not None:
                    rep = (
                        str(traffic(sla, inc.sea)),
                        f"{max_load(sla, inc.sea):.4g}",
                        str(check(sla, inc.sea).ok),
                    )
                print(
                    f"| gen{n}x{k} | {obj} | {method} | {edge_cut(graph, blocks)} | "
                    f"{max(per) / mean:.3f} | {secs:.3f} | {rep[0]} | {rep[1]} | "
                    f"{rsecs:.2f} | {rep[2]} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
