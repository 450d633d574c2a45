"""Allocator benchmark: every method side by side on the same instances and budget.

Rows, per instance and objective: the partitioner's repaired incumbent alone
(``--solver none``), each exact solver alone (``--partitioner none``), and the
default path (partitioner incumbent as warm start, then HiGHS), plus SCIP
with the incumbent. Instances: R-ROSACE on 2-6 processors (every objective),
and the generated systems of ``benchmarks/generate.py`` (seed 1):
gen100 and gen200 on 8 processors, gen1000 on 16; ``traffic`` runs under a
load bound of 1.2 x the mean load. Prints one Markdown table
(``docs/allocation.md`` shows it).

    python benchmarks/bench_allocate.py [--time-limit 60] [--sizes 100 200 1000]
        [--only rrosace|generated] [--methods default highs scip partitioner cpsat cpsat+part]
        [--rrosace-methods default highs cpsat+part] [--objectives traffic balance]
        [--sdp-bound auto|on|off]

The last column gives the solver's own bound and the semidefinite one
(``docs/allocation.md``); the gap is against the larger.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path as FsPath

from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.solve import allocate_with
from sla_sea.allocator.verify import max_load, traffic
from sla_sea.analysis.checker import check
from sla_sea.model import Sla

ROOT = FsPath(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

#: method -> (solver, partitioner)
METHODS = {
    "partitioner": ("none", "auto"),
    "highs": ("highs", "none"),
    "scip": ("scip", "none"),
    "default": ("highs", "auto"),
    "scip+part": ("scip", "auto"),
    "cpsat": ("cpsat", "none"),
    "cpsat+part": ("cpsat", "auto"),
}


def generated(n: int, processors: int, seed: int = 1) -> Sla:
    """The generator's system of ``n`` models, as ``tests/test_allocator.py`` builds it."""
    from generate import generate  # type: ignore[import-not-found]

    from sla_sea.loader import load_sla_text

    k = max(2, n // 20)
    model, _ = generate(n, processors, seed, latency_constraints=k, coincidence_constraints=k)
    return load_sla_text(model, f"gen{n}.yaml")


def row(label: str, method: str, sla: Sla, opts: AllocationOptions) -> None:
    solver, part = METHODS[method]
    opts = AllocationOptions(**{**_fields(opts), "solver": solver, "partitioner": part})
    start = time.perf_counter()
    r = allocate_with(sla, opts)
    wall = time.perf_counter() - start
    ok = r.sea is not None and check(sla, r.sea).ok
    value = "-" if r.objective_value is None else f"{r.objective_value:.4g}"
    gap = "-" if r.gap is None else f"{r.gap:.1%}"
    extra = "-"
    if r.sea is not None:
        extra = f"traffic {traffic(sla, r.sea)}, max load {max_load(sla, r.sea):.4g}"
    inc = r.details.get("incumbent_sea")
    inc_txt = "-"
    if inc is not None:
        inc_txt = f"{traffic(sla, inc)} / {max_load(sla, inc):.4g}"
    own = r.details.get("solver_bound")
    sdp = r.details.get("sdp_bound", r.details.get("pair_bound"))
    bounds = f"{'-' if own is None else f'{own:.4g}'} / {'-' if sdp is None else f'{sdp:g}'}"
    print(
        f"| {label} | {method} | {r.status} | {value} | {gap} | {wall:.1f} | "
        f"{inc_txt} | {extra} | {ok} | {bounds} |",
        flush=True,
    )


def _fields(opts: AllocationOptions) -> dict[str, object]:
    return {k: getattr(opts, k) for k in AllocationOptions.__dataclass_fields__}


def header() -> None:
    print(
        "| instance | method | status | value | gap | s | incumbent traffic / load "
        "| verified mapping | checker | bound: solver / semidefinite (or pair LP) |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--sizes", type=int, nargs="*", default=[100, 200, 1000])
    ap.add_argument("--only", choices=("rrosace", "generated"))
    ap.add_argument("--methods", nargs="*", default=["partitioner", "highs", "scip", "default"])
    ap.add_argument("--rrosace-methods", nargs="*", default=["default", "highs"])
    ap.add_argument("--objectives", nargs="*", default=["traffic", "balance"])
    ap.add_argument("--sdp-bound", choices=("auto", "on", "off"), default="auto")
    args = ap.parse_args()
    from sla_sea.loader import load_sla

    header()
    if args.only != "generated":
        rrosace = load_sla(str(ROOT / "examples" / "rrosace" / "model.yaml"))
        for n in range(2, 7):
            for obj in ("balance", "traffic", "processors"):
                bound = 0.25 if obj == "traffic" else None
                opts = AllocationOptions(
                    processors=n, exact=obj == "balance", objective=obj, load_bound=bound
                )
                for method in args.rrosace_methods:
                    row(f"rrosace {obj} {n}", method, rrosace, opts)
    if args.only == "rrosace":
        return
    for n in args.sizes:
        k = 16 if n >= 1000 else 8
        sla = generated(n, k)
        total = sum((m.cost or 0) / m.period for m in sla.models)
        for obj in args.objectives:
            bound = 1.2 * total / k if obj == "traffic" else None
            opts = AllocationOptions(
                processors=k,
                objective=obj,
                load_bound=bound,
                time_limit=args.time_limit,
                sdp_bound=args.sdp_bound,
            )
            for method in args.methods:
                if n >= 1000 and method in ("highs", "scip", "cpsat"):
                    continue  # see docs/allocation.md: no solver alone gets a mapping here
                row(f"gen{n}x{k} {obj}", method, sla, opts)


if __name__ == "__main__":
    main()
