"""The semidefinite traffic bound, solved by SCS through cvxpy and made rigorous by ``sdp.py``.

SCS (a first-order conic solver, the one cvxpy itself depends on) solves the
relaxation with ``Y >= 0`` on every pair to a modest accuracy; its dual
multipliers then go through :func:`sla_sea.allocator.sdp.safe_bound`, so that
the bound holds whatever accuracy SCS reached (even at its time limit).
Clarabel (an interior-point method) is reachable for comparison
(``benchmarks/bench_sdp_bound.py``): it is exact to its tolerance but took
minutes where SCS takes about a second (``docs/allocation.md``).

Deterministic: SCS runs with fixed settings and the triangle rows are chosen
worst first (ties by index), so the same system gives the same bound, unless
the time limit stops SCS at a different point (the bound stays valid).
"""

from __future__ import annotations

import contextlib
import time
import warnings
from dataclasses import dataclass, replace
from typing import Any

from sla_sea.allocator.sdp import SdpInstance, safe_bound, whole_bound
from sla_sea.optional import require

#: SCS's stopping tolerances: 1e-3 gave the same rounded bound as 1e-4 on the
#: generated systems at a third of the time (docs/allocation.md).
SCS_EPS = 1e-3
#: Rounds of triangle rows after the first solve, and the rows added per round:
#: on gen200 x 8 three rounds of 3 000 took the bound from 216 to 244 in 31 s.
TRIANGLE_ROUNDS = 3
TRIANGLES_PER_ROUND = 3000
#: A triangle row counts as broken above this violation.
TRIANGLE_TOL = 1e-2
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
    """The solver's multipliers: ``diag Y = 1``, the load rows, ``Y >= 0``, the triangles."""

    mu: Any
    lam: Any
    #: ``n x n`` (None without ``Y >= 0``).
    nonneg: Any
    #: The triangle rows ``(i, j, k)`` solved with, and their multipliers.
    triangles: Any
    tri: Any
    status: str
    #: The solver's own value of the relaxation (traffic units), if it gave one.
    value: float | None
    #: The solver's ``Y`` (to find the triangle rows it breaks).
    y: Any

    def bound(self, inst: SdpInstance) -> float:
        """The rigorous bound of these multipliers (``sdp.safe_bound``)."""
        return safe_bound(inst, self.mu, self.lam, self.nonneg, self.triangles, self.tri)


def solve_sdp(
    inst: SdpInstance,
    *,
    time_limit: float | None = None,
    nonneg: bool = True,
    solver: str = "scs",
    rounds: int = TRIANGLE_ROUNDS,
) -> SdpBound | None:
    """The best bound of up to ``1 + rounds`` solves, or None when none gave multipliers.

    Each round adds the triangle rows the last solution breaks most (at most
    :data:`TRIANGLES_PER_ROUND`); a round starts only when what is left of
    ``time_limit`` is at least the last round's time (SCS's own limit caps it,
    and the best bound so far is kept, so a round cut short costs nothing).
    """
    start = time.perf_counter()
    if not inst.loads or inst.processors < 1:
        return SdpBound(0.0, 0.0, 0.0, 0.0, "trivial", solver)
    best: SdpBound | None = None
    triangles: Any = None
    for _ in range(rounds + 1):
        began = time.perf_counter()
        left = None if time_limit is None else time_limit - (began - start)
        if left is not None and left <= 0.1:
            break
        duals = sdp_duals(
            inst, time_limit=left, nonneg=nonneg, solver=solver, triangles=triangles
        )
        if duals is None:
            break
        raw = duals.bound(inst)
        if best is None or raw > best.raw:
            secs = time.perf_counter() - start
            best = SdpBound(whole_bound(raw), raw, duals.value, secs, duals.status, solver)
        took = time.perf_counter() - began
        more = violated_triangles(duals.y, TRIANGLES_PER_ROUND)
        if not len(more) or (left is not None and left - took < took):
            break
        triangles = more if triangles is None else _stack(triangles, more)
    if best is not None:
        best = replace(best, seconds=time.perf_counter() - start)
    return best


def _stack(a: Any, b: Any) -> Any:
    np: Any = require("numpy", purpose="the semidefinite bound", extra="allocate")
    return np.vstack([a, b])


def violated_triangles(y: Any, limit: int) -> Any:
    """Up to ``limit`` rows ``(i, j, k)``, ``i < k``, breaking ``Y_ij + Y_jk - Y_ik <= 1``."""
    np: Any = require("numpy", purpose="the semidefinite bound", extra="allocate")
    if y is None:
        return np.zeros((0, 3), dtype=int)
    y = np.asarray(y, dtype=float)
    n = len(y)
    found: list[Any] = []
    scores: list[Any] = []
    upper = np.triu(np.ones((n, n), dtype=bool), 1)
    for j in range(n):
        # Row i, column k: Y_ij + Y_jk - Y_ik - 1, over i < k, both other than j.
        v = y[:, j][:, None] + y[j, :][None, :] - y - 1.0
        mask = upper & (v > TRIANGLE_TOL)
        mask[j, :] = False
        mask[:, j] = False
        i, k = np.nonzero(mask)
        found.append(np.stack([i, np.full(len(i), j), k], axis=1))
        scores.append(v[i, k])
    rows, score = np.vstack(found), np.concatenate(scores)
    # Worst first; ties by index, so that the same Y gives the same rows.
    order = np.lexsort((rows[:, 2], rows[:, 1], rows[:, 0], -score))[:limit]
    return rows[order]


def sdp_duals(
    inst: SdpInstance,
    *,
    time_limit: float | None = None,
    nonneg: bool = True,
    solver: str = "scs",
    triangles: Any = None,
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
    tri = None
    if triangles is not None and len(triangles):
        i, j, m = np.asarray(triangles, dtype=int).T
        tri = y[i, j] + y[j, m] - y[i, m] <= 1
        cons.append(tri)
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
    except (ValueError, ArithmeticError, MemoryError):
        # No bound is no error: the solver's own bound still stands.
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
    t = None if tri is None else tri.dual_value
    return Duals(
        diag.dual_value, rows.dual_value, nn, triangles, t, str(prob.status), value, y.value
    )
