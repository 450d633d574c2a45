"""The semidefinite traffic bound: each solver and relaxation, its time, the gap it gives.

For the generated systems (seed 1) on 8 processors (16 at 1 000 models) under
the 1.2 x mean load bound, solves the relaxation of ``sla_sea.allocator.sdp``
(``Y`` symmetric, ``diag Y = 1``, ``k Y - J`` semidefinite, each model's block
within the load bound; "strong": also ``Y >= 0`` on every pair) with SCS
(first-order, ``sla allocate``'s choice) or Clarabel (interior point), both
through cvxpy. Each row gives the solver's own value, the rigorous bound made
from its multipliers (``safe_bound``: valid whatever the accuracy), that bound
rounded up, and the gap it gives against the best verified mapping (the
partitioner's, computed here with ``--solver none``). The MILP's bound is in
``bench_allocate.py``'s last column.

    python benchmarks/bench_sdp_bound.py [--sizes 40 100 200] [--variants scs-strong scs-weak
        clarabel-weak clarabel-strong] [--time-limit S]
"""

from __future__ import annotations

import argparse
import math
import time

from bench_allocate import generated  # type: ignore[import-not-found]

from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.encoding import model_load
from sla_sea.allocator.sdp import SdpInstance, instance, safe_bound, whole_bound
from sla_sea.allocator.sdp_solve import sdp_duals, solve_sdp
from sla_sea.allocator.solve import allocate_with

#: ``scs-triangles``: what ``sla allocate`` runs (strong form, then triangle rounds).
VARIANTS = ("scs-triangles", "scs-strong", "scs-weak", "clarabel-weak", "clarabel-strong")


def best_verified(sla: object, k: int, bound: float) -> float | None:
    """The partitioner's repaired, checker-verified mapping's traffic."""
    opts = AllocationOptions(
        processors=k, objective="traffic", load_bound=bound, solver="none", sdp_bound="off"
    )
    r = allocate_with(sla, opts)  # type: ignore[arg-type]
    return r.objective_value


KINDS = {
    "strong": "with Y >= 0",
    "weak": "without Y >= 0",
    "triangles": "with Y >= 0, then triangle rounds",
}


def _solve(inst: SdpInstance, solver: str, form: str, limit: float) -> tuple[str, float]:
    """``(the solver's own value, the rigorous bound)`` of one variant (NaN: no answer)."""
    if form == "triangles":
        got = solve_sdp(inst, time_limit=limit)
        if got is None:
            return "-", float("nan")
        return ("-" if got.solver_value is None else f"{got.solver_value:.2f}"), got.raw
    cap = limit if solver == "scs" else None
    duals = sdp_duals(inst, time_limit=cap, nonneg=form == "strong", solver=solver)
    if duals is None:
        return "-", float("nan")
    own = "-" if duals.value is None else f"{duals.value:.2f}"
    return own, safe_bound(inst, duals.mu, duals.lam, duals.nonneg)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="*", default=[40, 100, 200])
    ap.add_argument("--variants", nargs="*", default=list(VARIANTS[:3]), choices=VARIANTS)
    ap.add_argument(
        "--time-limit", type=float, default=20.0, help="SCS's limit (default: a third of 60 s)"
    )
    args = ap.parse_args()
    print(
        "| instance | solver | relaxation | solver's value | rigorous bound | rounded | s "
        "| best verified | gap |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for n in args.sizes:
        k = 16 if n >= 1000 else 8
        sla = generated(n, k)
        load = 1.2 * sum(model_load(sla, m) for m in sla.model_names) / k
        best = best_verified(sla, k, load)
        inst = instance(sla, k, load)
        for variant in args.variants:
            solver, form = variant.split("-")
            start = time.perf_counter()
            own, raw = _solve(inst, solver, form, args.time_limit)
            secs = time.perf_counter() - start
            whole = float("nan") if math.isnan(raw) else whole_bound(raw)
            gap = "-" if best is None or math.isnan(whole) else f"{(best - whole) / best:.1%}"
            kind = KINDS[form]
            print(
                f"| gen{n}x{k} | {solver} | {kind} | {own} | {raw:.2f} | {whole:g} | {secs:.1f} "
                f"| {best:g} | {gap} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
