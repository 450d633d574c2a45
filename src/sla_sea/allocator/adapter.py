"""The solver adapter: one :class:`~sla_sea.allocator.milp.Milp` to cvxpy, and back.

cvxpy is the modelling layer; HiGHS (the default) or SCIP solves. Each solver's
status is mapped once, here, to :class:`SolveStatus`; the loop never compares
solver strings. A warm start (a complete MILP solution, e.g. the completed
partitioner incumbent) reaches HiGHS through cvxpy's solver cache, the door
cvxpy itself uses to restart HiGHS from its previous solution.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import time
import warnings
from collections.abc import Sequence
from typing import Any

from sla_sea.allocator.milp import Milp
from sla_sea.allocator.outcome import RESERVE, SEED, MilpOutcome, SolveStatus
from sla_sea.optional import require

#: Solvers reachable through cvxpy, by the name the options use.
SOLVERS = {"highs": "HIGHS", "scip": "SCIP"}
#: HiGHS checks its time limit between root cut rounds and overshoots it by up
#: to a quarter (measured: 4.6 s over 16.9 s on a 100-model system), so it gets
#: this share of the time left.
HIGHS_SHARE = 0.8


class _Banner:
    done = False


def _swallow_highs_banner() -> None:
    # HiGHS prints its banner to the C-level stdout the first time a solver
    # object is built in a process, before any option can turn output off
    # (cvxpy builds one to read `inf`); build that first one with fd 1 muted.
    if _Banner.done:
        return
    _Banner.done = True
    highspy = require("highspy", purpose="the allocator")
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            highspy.Highs()
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def _problem(milp: Milp, cp: Any, np: Any, sp: Any) -> tuple[Any, list[Any]]:
    """The cvxpy problem of ``milp`` and its ``(matrix, variable, indices)`` parts."""
    n = len(milp.names)
    rows_i: list[int] = []
    cols: list[int] = []
    vals: list[float] = []
    lo: list[float] = []
    hi: list[float] = []
    for r, (coeffs, a, b, _name) in enumerate(milp.rows):
        for k, v in coeffs.items():
            rows_i.append(r)
            cols.append(k)
            vals.append(v)
        lo.append(-np.inf if a is None else a)
        hi.append(np.inf if b is None else b)
    a_mat = sp.csr_matrix((vals, (rows_i, cols)), shape=(len(milp.rows), n))
    lo_a, hi_a = np.array(lo), np.array(hi)
    bidx = np.array([i for i in range(n) if milp.binary[i]], dtype=int)
    cidx = np.array([i for i in range(n) if not milp.binary[i]], dtype=int)
    lower, upper = np.array(milp.lower), np.array(milp.upper)
    parts: list[Any] = []
    cons: list[Any] = []
    if len(bidx):
        xb = cp.Variable(len(bidx), boolean=True)
        parts.append((a_mat[:, bidx], xb, bidx))
        fixed0, fixed1 = upper[bidx] < 0.5, lower[bidx] > 0.5
        if fixed0.any():
            cons.append(xb[np.flatnonzero(fixed0)] == 0)
        if fixed1.any():
            cons.append(xb[np.flatnonzero(fixed1)] == 1)
    if len(cidx):
        xc = cp.Variable(len(cidx))
        parts.append((a_mat[:, cidx], xc, cidx))
        cons.extend([xc >= lower[cidx], xc <= upper[cidx]])

    def lhs(mask: Any) -> Any:
        return sum(a[mask] @ v for a, v, _ in parts)

    eq = np.isfinite(lo_a) & np.isfinite(hi_a) & (lo_a == hi_a)
    up = np.isfinite(hi_a) & ~eq
    down = np.isfinite(lo_a) & ~eq
    if eq.any():
        cons.append(lhs(eq) == hi_a[eq])
    if up.any():
        cons.append(lhs(up) <= hi_a[up])
    if down.any():
        cons.append(lhs(down) >= lo_a[down])
    c = np.zeros(n)
    for k, v in milp.objective.items():
        c[k] = v
    return cp.Problem(cp.Minimize(sum(c[ix] @ v for _, v, ix in parts)), cons), parts


def _warm_cache(data: Any, parts: list[Any], start: Sequence[float], np: Any) -> dict[str, Any]:
    """cvxpy's HiGHS solver cache holding ``start`` as the previous solution."""
    highspy = require("highspy", purpose="the allocator")
    col_of = data["param_prob"].var_id_to_col
    col = np.zeros(sum(len(ix) for _, _, ix in parts))
    for _, v, ix in parts:
        off = col_of[v.id]
        col[off : off + len(ix)] = np.asarray(start)[ix]
    sol = highspy.HighsSolution()
    sol.col_value = list(col)
    sol.value_valid = True
    return {"HIGHS": (None, None, {"model_status": "kOptimal", "solution": sol})}


def _options(solver: str, mip_gap: float, left: float | None) -> dict[str, Any]:
    if solver == "SCIP":
        params: dict[str, Any] = {"limits/gap": mip_gap, "randomization/randomseedshift": SEED}
        if left is not None:
            params["limits/time"] = max(left, 0.01)
        return {"scip_params": params}
    # output_flag: HiGHS prints a banner even when cvxpy asks for no log.
    opts: dict[str, Any] = {"mip_rel_gap": mip_gap, "output_flag": False, "random_seed": SEED}
    if left is not None:
        opts["time_limit"] = left * HIGHS_SHARE
    return opts


def _bound(solver: str, raw: Any, info: Any) -> float | None:
    b: float | None
    if solver == "SCIP" and isinstance(raw, dict) and "model" in raw:
        b = float(raw["model"].getDualbound())
    else:
        b = getattr(info, "mip_dual_bound", None)
    return b if b is not None and math.isfinite(b) and abs(b) < 1e19 else None


def _scip_limit_without_solution(raw: Any) -> bool:
    return (
        isinstance(raw, dict)
        and raw.get("scip_status") in ("timelimit", "userinterrupt", "gaplimit")
        and "primal" not in raw
    )


def _shift(bound: float | None, milp: Milp) -> float | None:
    return None if bound is None else bound + milp.constant


def _status(cp: Any, status: str) -> SolveStatus:
    if status == cp.OPTIMAL:
        return SolveStatus.OPTIMAL
    if status in (cp.OPTIMAL_INACCURATE, cp.USER_LIMIT):
        return SolveStatus.LIMIT
    if status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        return SolveStatus.INFEASIBLE
    return SolveStatus.ERROR


def solve_milp(
    milp: Milp,
    *,
    deadline: float | None,
    mip_gap: float,
    solver: str = "highs",
    start: Sequence[float] | None = None,
) -> MilpOutcome:
    """Solve ``milp`` through cvxpy with ``solver`` (``highs`` or ``scip``), or with CP-SAT.

    ``deadline`` (a ``time.perf_counter()`` instant) bounds the whole call: the
    solver gets what is left after cvxpy has compiled the problem. ``start``
    is a complete solution given to HiGHS as its first incumbent.

    Raises:
        MissingDependencyError: cvxpy, numpy, scipy or the solver is not installed.
    """
    if solver == "cpsat":  # OR-Tools directly: cvxpy does not reach CP-SAT's own API
        from sla_sea.allocator.cpsat import solve_cpsat  # noqa: PLC0415 - ortools only for this solver

        out = solve_cpsat(milp, deadline=deadline, mip_gap=mip_gap, start=start)
        if out.status != SolveStatus.INFEASIBLE.value:
            return out
        # The integer model of the continuous variables can exclude solutions the
        # MILP has (the brute-force property test found such a case), so CP-SAT's
        # "infeasible" is no proof: HiGHS settles it.
        solver = "highs"
    cp = require("cvxpy", purpose="the allocator")
    np = require("numpy", purpose="the allocator")
    sp = require("scipy.sparse", purpose="the allocator")
    name = SOLVERS[solver]
    if name == "SCIP":
        require("pyscipopt", purpose="the allocator's SCIP solver")
    if name not in cp.installed_solvers():
        require("highspy", purpose="the allocator")
    with contextlib.suppress(OSError):  # without a stdout descriptor the banner is harmless
        _swallow_highs_banner()
    prob, parts = _problem(milp, cp, np, sp)
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            # cvxpy warns "may be inaccurate" at a time limit; the status says it already.
            warnings.simplefilter("ignore", UserWarning)
            data, chain, inverse = prob.get_problem_data(name)
            left = None if deadline is None else deadline - time.perf_counter() - RESERVE
            if left is not None and left <= 0:
                return MilpOutcome("user_limit", None, None, None, time.perf_counter() - t0)
            warm = bool(start) and name == "HIGHS"
            if warm:
                # cvxpy restarts HiGHS from the solution in this cache.
                prob._solver_cache.update(_warm_cache(data, parts, start or (), np))
            raw = chain.solve_via_data(prob, data, warm, False, _options(name, mip_gap, left))
            if _scip_limit_without_solution(raw):
                # cvxpy would raise "solver failed": it is the time limit.
                bound = _bound(name, raw, None)
                seconds = time.perf_counter() - t0
                native = str(raw.get("scip_status"))
                return MilpOutcome(
                    "user_limit",
                    None,
                    None,
                    None,
                    seconds,
                    bound=_shift(bound, milp),
                    native=native,
                    timed_out=native == "timelimit",
                )
            prob.unpack_results(raw, chain, inverse)
    except KeyboardInterrupt:
        return MilpOutcome("interrupted", None, None, None, time.perf_counter() - t0, True)
    except cp.error.SolverError as exc:
        return MilpOutcome("error", None, None, None, time.perf_counter() - t0, message=str(exc))
    return _outcome(milp, prob, parts, raw, name, time.perf_counter() - t0, cp, np)


def _outcome(  # noqa: PLR0917 - the pieces of one solve, unpacked once
    milp: Milp, prob: Any, parts: list[Any], raw: Any, name: str, seconds: float, cp: Any, np: Any
) -> MilpOutcome:
    info = prob.solver_stats.extra_stats if prob.solver_stats else None
    native = str(raw.get("scip_status", "")) if isinstance(raw, dict) else ""
    status = _status(cp, str(prob.status))
    if native == "gaplimit":
        # SCIP stopped at the relative gap it was given: "optimal" as HiGHS says
        # it at its `mip_rel_gap`, not a time limit (cvxpy calls it inaccurate).
        status = SolveStatus.OPTIMAL
    # The time limit is the only limit HiGHS is given; SCIP says which it hit.
    timed_out = native == "timelimit" if name == "SCIP" else status is SolveStatus.LIMIT
    native = native or str(prob.status)
    bound = _shift(_bound(name, raw, info), milp)
    has_solution = status in (SolveStatus.OPTIMAL, SolveStatus.LIMIT) and all(
        v.value is not None for _, v, _ in parts
    )
    if has_solution and status is SolveStatus.LIMIT and name == "HIGHS" and info is not None:
        # HiGHS stops at the time limit with or without an incumbent.
        has_solution = getattr(info, "primal_solution_status", 2) == 2
    if not has_solution:
        return MilpOutcome(
            status.value, None, None, None, seconds, bound=bound, native=native, timed_out=timed_out
        )
    full = np.zeros(len(milp.names))
    for _, v, ix in parts:
        full[ix] = np.asarray(v.value).ravel()
    values = tuple(float(v) for v in full)
    c = milp.objective
    objective = sum(values[k] * w for k, w in c.items()) + milp.constant
    gap: float | None = None
    if bound is not None:
        gap = max(0.0, objective - bound) / max(abs(objective), 1e-9)
    elif status is SolveStatus.OPTIMAL:
        gap = 0.0
    return MilpOutcome(
        status.value,
        values,
        objective,
        gap,
        seconds,
        bound=bound,
        native=native,
        timed_out=timed_out,
    )
