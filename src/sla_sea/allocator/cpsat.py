"""OR-Tools CP-SAT as the exact search: the same :class:`Milp`, over integers.

CP-SAT takes integer rows only, so each row of the MILP is scaled to integers
exactly: every coefficient is a small rational (loads are cost / period) and
the row is multiplied by the lcm of their denominators. The MILP's continuous
variables are integral at every vertex that matters (prefix counts and
positions are counts; the maximum load is a sum of loads) once measured in
``1 / s`` units, ``s`` the lcm of the denominators of the rows they sit in, so
each becomes an integer variable holding ``s`` times its value. That grid is
not exact in general: the model is a restriction of the MILP, so CP-SAT is a
search for good verified mappings, never a proof (no optimality, no bound, and
its "infeasible" is settled by HiGHS in the adapter). A complete MILP start
becomes the solver's hint.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import replace
from fractions import Fraction
from math import lcm
from typing import Any

from sla_sea.allocator.milp import Milp
from sla_sea.allocator.outcome import RESERVE, SEED, MilpOutcome
from sla_sea.optional import require

#: Worker threads (the target machine has two cores); with ``interleave_search``
#: a fixed number of workers gives a deterministic search for a given seed.
WORKERS = 2
#: Largest denominator accepted for a coefficient (loads are cost / period).
MAX_DENOMINATOR = 10**6


class ScalingError(ValueError):
    """A coefficient is not a small rational, so the row cannot be scaled exactly."""


def _frac(v: float) -> Fraction:
    f = Fraction(v).limit_denominator(MAX_DENOMINATOR)
    if abs(float(f) - v) > 1e-12 * max(1.0, abs(v)):
        raise ScalingError(f"coefficient {v!r} is not a rational with a small denominator")
    return f


def _scales(milp: Milp) -> list[int]:
    """Per variable, the integer unit it is measured in (1 for binaries)."""
    scale = [1] * len(milp.names)
    for coeffs, _lo, _hi, _name in milp.rows:
        den = 1
        for k, v in coeffs.items():
            if milp.binary[k]:
                den = lcm(den, _frac(v).denominator)
        for k, v in coeffs.items():
            if not milp.binary[k]:
                # value = X / s: the row term c * X / s is integral when s divides den / c.
                scale[k] = lcm(scale[k], (den * _frac(v)).numerator or 1)
    return scale


def _bound_lo(x: Fraction) -> int:
    return math.ceil(x)


def _bound_hi(x: Fraction) -> int:
    return math.floor(x)


def build_model(milp: Milp, cp_model: Any) -> tuple[Any, list[Any], list[int]]:
    """The CP-SAT model of ``milp``, its variables and each variable's scale."""
    model = cp_model.CpModel()
    scale = _scales(milp)
    xs: list[Any] = []
    for k, name in enumerate(milp.names):
        s = scale[k]
        low = _bound_lo(Fraction(milp.lower[k]) * s)
        high = _bound_hi(Fraction(milp.upper[k]) * s)
        xs.append(model.NewIntVar(low, high, name))
    for coeffs, lo, hi, name in milp.rows:
        terms = {k: _frac(v) / scale[k] for k, v in coeffs.items() if v}
        den = 1
        for f in terms.values():
            den = lcm(den, f.denominator)
        expr = sum(int(f * den) * xs[k] for k, f in terms.items())
        if lo is not None:
            model.Add(expr >= _bound_lo(Fraction(lo) * den)).WithName(name + ":lo")
        if hi is not None:
            model.Add(expr <= _bound_hi(Fraction(hi) * den)).WithName(name + ":hi")
    model.Minimize(sum(w / scale[k] * xs[k] for k, w in milp.objective.items() if w))
    return model, xs, scale


def _parameters(solver: Any, mip_gap: float, left: float | None) -> None:
    p = solver.parameters
    p.num_workers = WORKERS
    p.interleave_search = True
    p.random_seed = SEED
    p.relative_gap_limit = mip_gap
    p.log_search_progress = False
    if left is not None:
        p.max_time_in_seconds = max(left, 0.01)


def solve_cpsat(
    milp: Milp,
    *,
    deadline: float | None,
    mip_gap: float,
    start: Sequence[float] | None = None,
) -> MilpOutcome:
    """Solve ``milp`` with CP-SAT (``start``: a complete MILP solution, given as a hint).

    Raises:
        MissingDependencyError: ortools is not installed.
    """
    cp_model = require("ortools.sat.python.cp_model", purpose="the CP-SAT solver", extra="allocate")
    t0 = time.perf_counter()
    try:
        model, xs, scale = build_model(milp, cp_model)
    except ScalingError as exc:
        return MilpOutcome("error", None, None, None, time.perf_counter() - t0, message=str(exc))
    if start:
        for k, v in enumerate(start):
            model.AddHint(xs[k], round(v * scale[k]))
    left = None if deadline is None else deadline - time.perf_counter() - RESERVE
    if left is not None and left <= 0:
        return MilpOutcome("user_limit", None, None, None, time.perf_counter() - t0)
    solver = cp_model.CpSolver()
    _parameters(solver, mip_gap, left)
    try:
        code = solver.Solve(model)
    except KeyboardInterrupt:
        return MilpOutcome("interrupted", None, None, None, time.perf_counter() - t0, True)
    out = _outcome(milp, solver, code, xs, scale, cp_model, time.perf_counter() - t0)
    # Without a proof (FEASIBLE, UNKNOWN) CP-SAT stopped at the time it was given.
    limited = left is not None and code not in (cp_model.OPTIMAL, cp_model.INFEASIBLE)
    return replace(out, native=str(solver.StatusName(code)), timed_out=limited)


def _outcome(  # noqa: PLR0917 - the pieces of one solve, unpacked once
    milp: Milp, solver: Any, code: Any, xs: list[Any], scale: list[int], cp_model: Any, secs: float
) -> MilpOutcome:
    if code == cp_model.INFEASIBLE:
        return MilpOutcome("infeasible", None, None, None, secs)
    if code == cp_model.MODEL_INVALID:
        msg = "CP-SAT rejected the model"
        return MilpOutcome("error", None, None, None, secs, message=msg)
    if code not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        return MilpOutcome("user_limit", None, None, None, secs)
    values = tuple(solver.Value(x) / s for x, s in zip(xs, scale, strict=True))
    objective = sum(values[k] * w for k, w in milp.objective.items()) + milp.constant
    # The integer grid of the continuous variables makes this model a restriction
    # of the MILP (the brute-force property test found optima it cuts off): its
    # "optimal" and its bound prove nothing about the MILP. What it gives is a
    # feasible point, which the loop verifies like any other ("user_limit": no
    # proof; `native` keeps CP-SAT's own word, `timed_out` whether time ran out).
    return MilpOutcome("user_limit", values, objective, None, secs)
