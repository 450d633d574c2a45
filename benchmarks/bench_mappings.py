"""Better `traffic` mappings: several partitions repaired, and what each gives.

For gen100 and gen200 on 8 processors (seed 1, load bound 1.2 x the mean),
partitions KaHIP (each preconfiguration, several seeds, several imbalances)
and METIS (several seeds), repairs each with the checker-guided local search
of ``incumbent.py``, and prints per partition: the cut before the repair, the
verified traffic after it, and the times. Prints one Markdown table, and the
best verified partition per instance.

    python benchmarks/bench_mappings.py [--sizes 100 200] [--seeds 8]
        [--modes fast eco strong fastsocial ecosocial strongsocial] [--fractions 0.7 0.85]

``--fractions``: the share of the load bound's room given to the partitioner
as its imbalance (the allocator's pool uses 0.7 and 0.85).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path as FsPath

ROOT = FsPath(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_allocate import generated  # noqa: E402

from sla_sea.allocator import incumbent as inc_mod  # noqa: E402
from sla_sea.allocator.config import AllocationOptions  # noqa: E402
from sla_sea.allocator.encoding import model_load  # noqa: E402
from sla_sea.allocator.partition import (  # noqa: E402
    KAHIP_MODES,
    Graph,
    dataflow_graph,
    edge_cut,
    partition,
)
from sla_sea.allocator.verify import traffic  # noqa: E402
from sla_sea.analysis.checker import check  # noqa: E402


def blocks_of(  # noqa: PLR0917 - the partition's knobs
    graph: Graph, k: int, imbalance: float, lib: str, seed: int, mode: str
) -> list[int]:
    return partition(graph, k, imbalance, lib, seed, mode if lib == "kahip" else "strong")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="*", default=[100, 200])
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--modes", nargs="*", default=list(KAHIP_MODES))
    ap.add_argument("--fractions", type=float, nargs="*", default=[0.7, 0.85])
    args = ap.parse_args()
    print(
        "| instance | library | mode | imbalance | seed | cut | repaired traffic "
        "| part s | repair s |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for n in args.sizes:
        k = 8
        sla = generated(n, k)
        loads = [model_load(sla, m) for m in sla.model_names]
        total = sum(loads)
        bound = 1.2 * total / k
        opts = AllocationOptions(processors=k, objective="traffic", load_bound=bound)
        procs = tuple(f"lp{i + 1}" for i in range(k))
        graph = dataflow_graph(sla, loads)
        best = None
        runs = []
        for frac in args.fractions:
            imb = max(0.001, (bound * k / total - 1) * frac)
            for mode in args.modes:
                runs += [("kahip", mode, imb, s) for s in range(1, args.seeds + 1)]
            runs += [("metis", "-", imb, s) for s in range(1, args.seeds + 1)]
        for lib, mode, imb, seed in runs:
            t = time.perf_counter()
            blocks = blocks_of(graph, k, imb, lib, seed, mode)
            ps = time.perf_counter() - t
            cut = edge_cut(graph, blocks)
            t = time.perf_counter()
            found = inc_mod._attempt(
                sla,
                opts,
                procs,
                deadline=time.perf_counter() + 30,
                blocks=(blocks, cut),
                slack=None,
            )
            rs = time.perf_counter() - t
            val = "-"
            if found is not None:
                assert check(sla, found[0]).ok
                val = str(traffic(sla, found[0]))
                if best is None or int(val) < best[0]:
                    best = (int(val), lib, mode, seed, imb)
            print(
                f"| gen{n}x{k} | {lib} | {mode} | {imb:.3f} | {seed} | {cut} | {val} "
                f"| {ps:.3f} | {rs:.2f} |",
                flush=True,
            )
        print(f"best gen{n}: {best}", flush=True)


if __name__ == "__main__":
    main()
