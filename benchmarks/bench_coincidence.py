"""A ``from:`` coincidence on layered meshes: origin propagation against enumeration.

Usage: ``python benchmarks/bench_coincidence.py [--budget 30]``.

The baseline is the contract taken literally: enumerate every simple path
(:func:`sla_sea.analysis.graph.simple_paths`), trace each one (``Chain``) at every
steady consumer instance, and collect the distinct origins. The fast side is
:func:`sla_sea.analysis.coincidence.check_coincidence`. Both run in the same process on
the same meshes, deeper and deeper, until the baseline exceeds ``--budget``
seconds; their verdicts are compared, and the ratio is measured there. Then the
fast side alone runs on meshes of 1,000 models (10^62 paths and more).
"""

from __future__ import annotations

import argparse
import sys
import time
import tracemalloc
from math import lcm
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from generate import generate

from sla_sea.analysis.coincidence import CoincidenceResult, check_coincidence
from sla_sea.analysis.graph import simple_paths
from sla_sea.analysis.pathdag import path_dag
from sla_sea.loader import load_sea_text, load_sla_text
from sla_sea.model import CoincidenceConstraint, Sea, Sla
from sla_sea.semantics.chain import Chain
from sla_sea.semantics.clock import hyperperiod


def baseline(sla: Sla, sea: Sea, group: CoincidenceConstraint) -> tuple[int, int, int, int]:
    """(paths, violating instances per window, max spread, path-instance traces) by enumeration.

    Streams: one pass over the paths for the window and the warm-up end, a
    second that traces each path at every instance and keeps, per instance,
    the oldest and newest origin (memory stays flat however many paths).
    """
    assert group.source is not None
    consumer = sla.model(group.consumer)
    window = consumer.period
    steady = consumer.offset
    n = 0
    for p in simple_paths(sla, group.source, group.consumer, inputs=group.inputs):
        tr = Chain.of(sla, sea, p)
        window = lcm(window, tr.window)
        steady = max(steady, tr.steady_from)
        n += 1
    count = window // consumer.period
    lo: list[int | None] = [None] * count
    hi: list[int | None] = [None] * count
    for p in simple_paths(sla, group.source, group.consumer, inputs=group.inputs):
        tr = Chain.of(sla, sea, p)
        for k in range(count):
            o = tr.origin(steady + k * consumer.period)
            assert o is not None
            a_, b_ = lo[k], hi[k]
            lo[k] = o if a_ is None or o < a_ else a_
            hi[k] = o if b_ is None or o > b_ else b_
    spreads = [
        (b - a) if a is not None and b is not None else 0 for a, b in zip(lo, hi, strict=True)
    ]
    bad = sum(s > group.tolerance for s in spreads)
    return n, bad, max(spreads), n * count


def _system(
    models: int, width: int, fan_in: int, seed: int
) -> tuple[Sla, Sea, CoincidenceConstraint]:
    model, mapping = generate(
        models, 4, seed, mesh_from=True, mesh_width=width, fan_in=fan_in, feedback=0.1
    )
    sla = load_sla_text(model, "model.yaml")
    sea = load_sea_text(mapping, sla, "mapping.yaml")
    group = sla.constraints[0]
    assert isinstance(group, CoincidenceConstraint)
    return sla, sea, group


def fast(sla: Sla, sea: Sea, group: CoincidenceConstraint) -> tuple[CoincidenceResult, float, int]:
    """(result, seconds, peak traced MiB) of the propagation."""
    tracemalloc.start()
    t0 = time.perf_counter()
    res = check_coincidence(sla, sea, group, hyperperiod=hyperperiod(sla, sea))
    dt = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return res, dt, peak


def side_by_side(budget: float) -> list[dict[str, object]]:
    """Meshes 4 wide, fan-in 3, ever deeper, until the baseline takes over ``budget`` s."""
    rows: list[dict[str, object]] = []
    depth = 2
    while True:
        sla, sea, group = _system(2 + 4 * depth, 4, 3, seed=depth)
        res, t_fast, _ = fast(sla, sea, group)
        t0 = time.perf_counter()
        n_paths, bad, spread, traces = baseline(sla, sea, group)
        t_base = time.perf_counter() - t0
        h = hyperperiod(sla, sea)
        agree = (
            n_paths == res.path_count
            and spread == res.max_spread
            and bad * (res.instances // max(1, _window_count(sla, group))) == res.violations
        )
        rows.append(
            {
                "models": len(sla.models),
                "paths": n_paths,
                "baseline_s": t_base,
                "fast_s": t_fast,
                "ratio": t_base / t_fast,
                "traces": traces,
                "agree": agree,
                "H": h,
            }
        )
        if t_base > budget:
            return rows
        depth += 1


def _window_count(sla: Sla, group: CoincidenceConstraint) -> int:
    assert group.source is not None
    dag = path_dag(sla, group.source, group.consumer, inputs=group.inputs)
    consumer = sla.model(group.consumer)
    w = consumer.period
    for m in dag.models:
        w = lcm(w, sla.model(m).period)
    return w // consumer.period


def large() -> list[dict[str, object]]:
    """The fast side alone on 1,000-model meshes."""
    rows: list[dict[str, object]] = []
    for width in (10, 30):
        sla, sea, group = _system(1000, width, 4, seed=1)
        res, dt, peak = fast(sla, sea, group)
        rows.append(
            {
                "models": len(sla.models),
                "width": width,
                "paths": res.path_count,
                "fast_s": dt,
                "peak_mib": peak / 2**20,
                "ok": res.ok,
                "distinct_origins": len(res.first.traces) if res.first else 0,
            }
        )
    return rows


def print_side_by_side(rows: list[dict[str, object]]) -> None:
    print("`from:` coincidence, enumeration baseline vs origin propagation (same run):")
    head = f"{'models':>6} {'paths':>9} {'traces':>10} {'baseline s':>10} {'fast s':>8}"
    print(f"  {head} {'ratio':>8} agree")
    for r in rows:
        print(
            f"  {r['models']:>6} {r['paths']:>9} {r['traces']:>10} {r['baseline_s']:>10.3f} "
            f"{r['fast_s']:>8.4f} {r['ratio']:>8.0f} {r['agree']}"
        )


def print_large(rows: list[dict[str, object]]) -> None:
    print("`from:` coincidence on 1,000-model meshes (propagation only):")
    for r in rows:
        print(
            f"  width {r['width']:>3}: {float(str(r['paths'])):.2e} simple paths, "
            f"{r['fast_s']:.2f} s, peak {r['peak_mib']:.0f} MiB (tracemalloc), "
            f"{'holds' if r['ok'] else 'violated'}, {r['distinct_origins']} distinct origins "
            "at the first violation"
        )


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--budget", type=float, default=60.0, help="stop when the baseline exceeds it")
    a = ap.parse_args()
    print_side_by_side(side_by_side(a.budget))
    print_large(large())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
