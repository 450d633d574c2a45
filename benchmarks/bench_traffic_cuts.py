"""The ``traffic`` bound with and without the pair families (``allocator/pairs.py``).

For each variant and instance (the generated systems of
``benchmarks/generate.py``, seed 1, 8 processors, load bound 1.2 x the mean),
prints: the MILP's size, its linear relaxation's bound, HiGHS's dual bound
after the root node (``mip_max_nodes = 1``; HiGHS called directly), and with
``--full`` the default path of ``sla allocate`` (KaHIP's incumbent, then HiGHS
through cvxpy) within the time limit: its verified value, final bound and gap.
Variants: which pair families the MILP gets (``base``: none, ``stars``,
``triangles``, ``both``; forced on whatever the size), and ``pair-lp``: the
default (no rows in the MILP at these sizes, the pair LP's bound of
``pairs_bound.py`` beside the solver's); only ``pair-lp`` uses that bound.

    python benchmarks/bench_traffic_cuts.py [--sizes 100 200] [--variants base both]
        [--root-limit 60] [--full] [--time-limit 60]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path as FsPath
from typing import Any

import highspy
import numpy as np

from sla_sea.allocator import pairs, pairs_bound, solve
from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.encoding import model_load
from sla_sea.allocator.milp import Milp
from sla_sea.allocator.problem import build_problem
from sla_sea.allocator.solve import allocate_with
from sla_sea.analysis.checker import check

ROOT = FsPath(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

#: variant -> (families in the MILP, forced on at every size)
VARIANTS: dict[str, tuple[tuple[str, ...], bool]] = {
    "base": ((), True),
    "stars": (("stars",), True),
    "triangles": (("triangles",), True),
    "both": (("triangles", "stars"), True),
    "pair-lp": (("triangles", "stars"), False),
}
DEFAULT_MAX = pairs.MILP_MAX_MODELS


def highs_model(milp: Milp, relax: bool) -> Any:
    """``milp`` as a HiGHS model (integrality dropped with ``relax``)."""
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("random_seed", 0)
    inf = highspy.kHighsInf
    n = len(milp.names)
    cost = np.zeros(n)
    for k, v in milp.objective.items():
        cost[k] = v
    h.addVars(n, np.array(milp.lower), np.array(milp.upper))
    h.changeColsCost(n, np.arange(n, dtype=np.int32), cost)
    for coeffs, lo, hi, _ in milp.rows:
        idx = np.array(list(coeffs), dtype=np.int32)
        val = np.array(list(coeffs.values()))
        h.addRow(-inf if lo is None else lo, inf if hi is None else hi, len(idx), idx, val)
    if not relax:
        ints = np.array([i for i in range(n) if milp.binary[i]], dtype=np.int32)
        h.changeColsIntegrality(
            len(ints), ints, np.array([highspy.HighsVarType.kInteger] * len(ints))
        )
    return h


def lp_bound(milp: Milp, limit: float) -> tuple[float, float]:
    start = time.perf_counter()
    h = highs_model(milp, relax=True)
    h.setOptionValue("time_limit", limit)
    h.run()
    if h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
        return float("nan"), time.perf_counter() - start
    return h.getInfo().objective_function_value + milp.constant, time.perf_counter() - start


def root_bound(milp: Milp, limit: float) -> tuple[float, float]:
    start = time.perf_counter()
    h = highs_model(milp, relax=False)
    h.setOptionValue("mip_max_nodes", 1)
    h.setOptionValue("time_limit", limit)
    h.run()
    return h.getInfo().mip_dual_bound + milp.constant, time.perf_counter() - start


def instance(n: int) -> tuple[Any, AllocationOptions]:
    from bench_allocate import generated  # type: ignore[import-not-found]

    sla = generated(n, 8)
    mean = sum(model_load(sla, m) for m in sla.model_names) / 8
    opts = AllocationOptions(
        processors=8, exact=False, objective="traffic", load_bound=1.2 * mean
    )
    return sla, opts


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="*", default=[100, 200])
    ap.add_argument("--variants", nargs="*", default=list(VARIANTS))
    ap.add_argument("--root-limit", type=float, default=60.0)
    ap.add_argument("--no-root", action="store_true")
    ap.add_argument("--full", action="store_true")
    ap.add_argument("--time-limit", type=float, default=60.0)
    args = ap.parse_args()
    print("| instance | variant | columns | rows | LP bound | LP s | root bound | root s "
          "| verified | final bound | gap | s |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for n in args.sizes:
        sla, opts = instance(n)
        procs = tuple(f"lp{i + 1}" for i in range(8))
        for variant in args.variants:
            pairs.FAMILIES, forced = VARIANTS[variant]
            pairs.MILP_MAX_MODELS = 10**9 if forced else DEFAULT_MAX
            solve.pair_bound = (lambda *a: None) if forced else pairs_bound.pair_bound  # type: ignore[assignment]
            milp = build_problem(sla, opts, procs).milp
            if not forced:
                start = time.perf_counter()
                lp = pairs_bound.pair_bound(sla, opts, None) or float("nan")
                lp_s = time.perf_counter() - start
            else:
                lp, lp_s = lp_bound(milp, args.root_limit)
            root, root_s = (float("nan"), 0.0)
            if not args.no_root and forced:
                root, root_s = root_bound(milp, args.root_limit)
            full = "- | - | - | -"
            if args.full:
                start = time.perf_counter()
                r = allocate_with(sla, AllocationOptions(
                    **{**_fields(opts), "time_limit": args.time_limit}))
                wall = time.perf_counter() - start
                ok = r.sea is not None and check(sla, r.sea).ok
                v = r.objective_value
                bound = "-" if v is None or r.gap is None else f"{v * (1 - r.gap):.1f}"
                gap = "-" if r.gap is None else f"{r.gap:.1%}"
                full = f"{v if ok else '-'} | {bound} | {gap} | {wall:.1f}"
            print(f"| gen{n}x8 | {variant} | {len(milp.names)} | {len(milp.rows)} | "
                  f"{lp:.1f} | {lp_s:.1f} | {root:.1f} | {root_s:.1f} | {full} |", flush=True)


def _fields(opts: AllocationOptions) -> dict[str, object]:
    return {k: getattr(opts, k) for k in AllocationOptions.__dataclass_fields__}


if __name__ == "__main__":
    main()
