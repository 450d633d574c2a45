"""The semidefinite traffic bound, solved by SCS through cvxpy and made rigorous by ``sdp.py``.

SCS (a first-order conic solver, the one cvxpy itself depends on) solves the
relaxation with ``Y >= 0`` on every pair to a modest accuracy; its dual
multipliers then go through :func:`sla_sea.allocator.sdp.safe_bound`, so that
the bound holds whatever accuracy SCS reached (even at its time limit).
Clarabel (an interior-point method) is reachable for comparison
(``benchmarks/bench_sdp_bound.py``): it is exact to its tolerance but took
minutes where SCS takes about a second (``docs/allocation.md``).

Deterministic: SCS runs single-threaded with fixed settings, so the same
system gives the same bound.
"""

from __future__ import annotations

import contextlib
import time
import warnings
from dataclasses import dataclass
from typing import Any

from sla_sea.allocator.sdp import SdpInstance, safe_bound, whole_bound
from sla_sea.optional import require

#: SCS's stopping tolerances: 1e-3 gave the same rounded bound as 1e-4 on the
#: generated systems at a third of the time (docs/allocation.md).
SCS_EPS = 1e-3
#: cvxpy's names of the solvers that may run the relaxation.
SOLVERS = {"scs": "SCS", "clarabel": "CLARABEL"}


@dataclass(frozen=True, slots=True)
class SdpBound:
    """A rigorous lower bound on the traffic, and how it was obtained."""

    #: The bound, rounded up to a whole number of dataflows.
    value: float
    #: The bound before rounding, and the solver's own (unverified) value.
    raw: float
    solver_value: float | None
    seconds: float
    status: str
    solver: str = "scs"


@dataclass(frozen=True, slots=True)
class Duals:
    """The solver's multipliers: ``diag Y = 1``, the load rows, ``Y >= 0`` (``n x n``, or None)."""

    mu: Any
    lam: Any
    nonneg: Any
    status: str
    #: The solver's own value of the relaxation (traffic units), if it gave one.
    value: float | None


def solve_sdp(
    inst: SdpInstance,
    *,
    time_limit: float | None = None,
    nonneg: bool = True,
    solver: str = "scs",
) -> SdpBound | None:
    """The bound, or None when the solver gave no multipliers (failure, no time).

    ``time_limit`` caps SCS's own iterations (not cvxpy's compilation).
    """
    start = time.perf_counter()
    if not inst.loads or inst.processors < 1:
        return SdpBound(0.0, 0.0, 0.0, 0.0, "trivial", solver)
    duals = sdp_duals(inst, time_limit=time_limit, nonneg=nonneg, solver=solver)
    if duals is None:
        return None
    raw = safe_bound(inst, duals.mu, duals.lam, duals.nonneg)
    secs = time.perf_counter() - start
    return SdpBound(whole_bound(raw), raw, duals.value, secs, duals.status, solver)


def sdp_duals(
    inst: SdpInstance,
    *,
    time_limit: float | None = None,
    nonneg: bool = True,
    solver: str = "scs",
) -> Duals | None:
    """Solve the relaxation (``Y >= 0`` on every pair when ``nonneg``); its multipliers."""
    cp: Any = require("cvxpy", purpose="the semidefinite bound", extra="allocate")
    np: Any = require("numpy", purpose="the semidefinite bound", extra="allocate")
    n, k = len(inst.loads), inst.processors
    w = np.array(inst.weights, dtype=float)
    loads = np.array(inst.loads, dtype=float)
    y = cp.Variable((n, n), symmetric=True)
    diag = cp.diag(y) == 1
    rows = y @ loads <= inst.load_bound
    upper = cp.upper_tri(y) >= 0
    cons = [k * y - np.ones((n, n)) >> 0, diag, rows, *([upper] if nonneg else [])]
    prob = cp.Problem(cp.Minimize(cp.sum(cp.multiply(-w / 2, y))), cons)
    kw: dict[str, Any] = {"verbose": False}
    if solver == "scs":
        kw.update(eps_abs=SCS_EPS, eps_rel=SCS_EPS)
        if time_limit is not None:
            kw["time_limit_secs"] = max(0.1, time_limit)
    try:
        with warnings.catch_warnings(), contextlib.suppress(cp.error.SolverError):
            warnings.simplefilter("ignore")
            prob.solve(solver=SOLVERS[solver], **kw)
    except (ValueError, ArithmeticError):
        return None
    if diag.dual_value is None or rows.dual_value is None:
        return None
    nn = None
    if nonneg and upper.dual_value is not None:
        nn = np.zeros((n, n))
        # One multiplier per pair i < j: half on each of the two symmetric entries.
        nn[np.triu_indices(n, 1)] = np.asarray(upper.dual_value, dtype=float).ravel() / 2
        nn = nn + nn.T
    value = None if prob.value is None else inst.total + float(prob.value)
    return Duals(diag.dual_value, rows.dual_value, nn, str(prob.status), value)
