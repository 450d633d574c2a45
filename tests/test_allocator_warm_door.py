"""HiGHS gets the incumbent as its start through cvxpy's solver cache.

cvxpy restarts HiGHS from the solution it keeps in ``Problem._solver_cache``, a
private door (``allocator/adapter.py``): if a cvxpy release stops honouring it,
the allocator stays correct but loses its warm start silently. This test spies
on ``highspy.Highs.setSolution`` so that such a release fails here instead.
"""

from __future__ import annotations

from typing import Any
from unittest import mock

import pytest

from sla_sea.allocator.adapter import solve_milp
from sla_sea.allocator.milp import Milp

highspy = pytest.importorskip("highspy")
pytest.importorskip("cvxpy")


def _milp() -> Milp:
    """Pick at least two of x0..x3 (costs 1, 2, 3, 4); y >= 3 x0 costs 0.5 a unit.

    By hand: {x0, x1} costs 1 + 2 + 0.5 * 3 = 4.5, {x1, x2} 5, {x0, x2} 5.5, so
    the optimum is 4.5 with y = 3.
    """
    m = Milp()
    x = [m.var(f"x{i}") for i in range(4)]
    y = m.var("y", binary=False, lower=0.0, upper=10.0)
    m.add(dict.fromkeys(x, 1.0), 2, None, "at least two")
    m.add({y: 1.0, x[0]: -3.0}, 0, None, "y covers x0")
    m.cost({x[0]: 1, x[1]: 2, x[2]: 3, x[3]: 4, y: 0.5})
    return m


def _solve(start: tuple[float, ...] | None) -> tuple[Any, list[list[float]]]:
    given: list[list[float]] = []
    original = highspy.Highs.setSolution

    def spy(self: Any, *args: Any, **kwargs: Any) -> Any:
        given.append(list(args[0].col_value))
        return original(self, *args, **kwargs)

    with mock.patch.object(highspy.Highs, "setSolution", spy):
        out = solve_milp(_milp(), deadline=None, mip_gap=1e-6, start=start)
    return out, given


def test_the_start_reaches_highs() -> None:
    """The feasible start {x1, x2} (cost 5) is handed to HiGHS, which still finds 4.5."""
    start = (0.0, 1.0, 1.0, 0.0, 0.0)
    out, given = _solve(start)
    assert out.status == "optimal"
    assert out.objective == pytest.approx(4.5)
    # cvxpy may order the columns its own way: the same values, once.
    assert len(given) == 1
    assert sorted(given[0]) == sorted(start)


def test_no_start_no_call() -> None:
    out, given = _solve(None)
    assert out.objective == pytest.approx(4.5)
    assert given == []
