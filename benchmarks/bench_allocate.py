"""Allocator benchmark: time to a verified optimum, or the gap at the time limit.

Runs R-ROSACE on 2 to 4 processors (balanced load, exactly N processors), then
generated systems of 50, 100 and 200 models on 8 processors (fewest
inter-processor dataflows under a load bound). Uses ``benchmarks/generate.py``
when present, otherwise a layered generator of its own (below).

    python benchmarks/bench_allocate.py [--time-limit 60] [--sizes 50 100 200]
"""

from __future__ import annotations

import argparse
import random
import sys
import time
from pathlib import Path as FsPath

from sla_sea.allocator import allocate
from sla_sea.checker import check
from sla_sea.model import (
    CoincidenceConstraint,
    Dataflow,
    LatencyConstraint,
    Model,
    Path,
    Port,
    Sla,
)

ROOT = FsPath(__file__).resolve().parent.parent


def generated(n: int, seed: int) -> Sla:
    """A layered dataflow system: ~1.6 dataflows per model, diamonds with coincidence."""
    rng = random.Random(seed)
    periods = (5, 10, 20, 40)
    layers = max(4, n // 10)
    layer_of = [min(layers - 1, i * layers // n) for i in range(n)]
    ins: dict[int, list[str]] = {i: [] for i in range(n)}
    dfs: list[Dataflow] = []
    for i in range(n):
        if layer_of[i] == 0:
            continue
        prev = [j for j in range(n) if layer_of[j] == layer_of[i] - 1]
        for j in rng.sample(prev, k=min(len(prev), rng.choice((1, 1, 2, 2, 3)))):
            port = f"i{len(ins[i])}"
            ins[i].append(port)
            dfs.append(Dataflow(f"m{j}", "o", f"m{i}", port))
    models = tuple(
        Model(
            f"m{i}",
            rng.choice(periods),
            inputs=tuple(Port(p) for p in ins[i]),
            outputs=(Port("o"),),
            cost=round(rng.uniform(0.2, 2.0), 2),
        )
        for i in range(n)
    )
    sla0 = Sla("gen", "ms", models, tuple(dfs))
    constraints: list[LatencyConstraint | CoincidenceConstraint] = []
    # Coincidence where a consumer reads a producer directly and through a middle model.
    k = 0
    for df in dfs:
        for mid in sla0.inputs_of(df.consumer):
            if mid == df:
                continue
            two = [d for d in sla0.inputs_of(mid.producer) if d.producer == df.producer]
            if two and k < max(2, n // 25):
                constraints.append(
                    CoincidenceConstraint(
                        f"co{k}", df.consumer, paths=(Path((df,)), Path((two[0], mid)))
                    )
                )
                k += 1
    for j, df in enumerate(rng.sample(dfs, k=min(len(dfs), max(2, n // 20)))):
        prod = sla0.model(df.producer)
        constraints.append(LatencyConstraint(f"lat{j}", Path((df,)), max=2 * prod.period))
    return Sla(f"gen{n}", "ms", models, tuple(dfs), tuple(constraints))


def _system(n: int, seed: int) -> Sla:
    gen = ROOT / "benchmarks" / "generate.py"
    if gen.exists():
        import subprocess
        import tempfile

        from sla_sea.loader import load_sla

        with tempfile.TemporaryDirectory() as tmp:
            done = subprocess.run(
                [
                    sys.executable,
                    str(gen),
                    "--models",
                    str(n),
                    "--processors",
                    "8",
                    "--seed",
                    str(seed),
                    "--out",
                    tmp,
                    "--latency-constraints",
                    str(max(2, n // 20)),
                    "--coincidence-constraints",
                    str(max(2, n // 20)),
                ],
                check=False,
                capture_output=True,
            )
            model = FsPath(tmp) / "model.yaml"
            if done.returncode == 0 and model.exists():
                return load_sla(str(model))
    return generated(n, seed)


def _row(label: str, sla: Sla, **kw: object) -> None:
    start = time.perf_counter()
    r = allocate(sla, **kw)  # type: ignore[arg-type]
    wall = time.perf_counter() - start
    verified = r.sea is not None and check(sla, r.sea).ok
    gap = "-" if r.gap is None else f"{r.gap:.2%}"
    value = "-" if r.objective_value is None else f"{r.objective_value:.4g}"
    print(
        f"{label:<28} {r.status:<10} {r.objective:<10} {value:>8} gap {gap:>7} "
        f"{wall:7.2f} s  solves {r.solves:>2} cuts {r.cuts:>3} "
        f"vars {r.details.get('variables')} rows {r.details.get('rows')} "
        f"verified {verified}",
        flush=True,
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--sizes", type=int, nargs="*", default=[50, 100, 200])
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    from sla_sea.loader import load_sla

    rrosace = load_sla(str(ROOT / "examples" / "rrosace" / "model.yaml"))
    print(
        f"R-ROSACE: {len(rrosace.models)} models, {len(rrosace.dataflows)} dataflows, "
        f"{len(rrosace.constraints)} constraints"
    )
    for n in (2, 3, 4):
        _row(f"rrosace balance exact {n}", rrosace, processors=n, objective="balance", exact=True)
        _row(f"rrosace traffic <= {n}", rrosace, processors=n, objective="traffic", load_bound=0.25)
    for n in args.sizes:
        sla = _system(n, args.seed)
        total = sum((m.cost or 0) / m.period for m in sla.models)
        print(
            f"generated: {len(sla.models)} models, {len(sla.dataflows)} dataflows, "
            f"{len(sla.constraints)} constraints, total load {total:.3f}"
        )
        _row(
            f"gen{n} traffic 8 (load<=1.2x)",
            sla,
            processors=8,
            objective="traffic",
            load_bound=1.2 * total / 8,
            time_limit=args.time_limit,
        )
        _row(
            f"gen{n} balance 8", sla, processors=8, objective="balance", time_limit=args.time_limit
        )


if __name__ == "__main__":
    main()
