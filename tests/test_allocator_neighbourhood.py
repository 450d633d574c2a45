"""Better ``traffic`` mappings: the pool of repaired partitions and the neighbourhood search.

Known answers: both start from the single repaired KaHIP partition the
allocator used before (``find_incumbent``), so neither may return more traffic
than it; every mapping they return must pass the
checker; two runs give the same mapping (fixed seeds, sub-solves run to
optimality). The default run uses a shortened pool and small neighbourhoods
(the same code, fewer and smaller steps); the slow test runs the defaults.
"""

from __future__ import annotations

import time

import pytest

from sla_sea.allocator import neighbourhood, pool
from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.encoding import model_load
from sla_sea.allocator.incumbent import Incumbent, find_incumbent
from sla_sea.allocator.loop import SearchLoop
from sla_sea.allocator.problem import build_problem
from sla_sea.allocator.verify import traffic
from sla_sea.allocator.warm import warm_start
from sla_sea.analysis.checker import check
from sla_sea.model import Sea, Sla
from tests.test_allocator import _generated

pytest.importorskip("kahip")
pytest.importorskip("cvxpy")

PROCS = ("lp1", "lp2", "lp3", "lp4")


def _options(sla: Sla) -> AllocationOptions:
    mean = sum(model_load(sla, m) for m in sla.model_names) / len(PROCS)
    return AllocationOptions(processors=len(PROCS), objective="traffic", load_bound=1.2 * mean)


def _searched(sla: Sla, opts: AllocationOptions, inc: Sea) -> Sea:
    problem = build_problem(sla, opts, PROCS)
    loop = SearchLoop(problem, None, opts.mip_gap)
    loop.best, loop.start, _ = warm_start(sla, problem, Incumbent(inc, 0, 0, 0.0), None, "highs")
    details = neighbourhood.improve(loop, opts, fresh=True)
    assert details["neighbourhood_solves"] > 0
    assert loop.best is not None
    return loop.best.sea


def _check_both(sla: Sla) -> None:
    opts = _options(sla)
    far = time.perf_counter() + 600
    single = find_incumbent(sla, opts, PROCS, far, ("kahip",))
    assert single is not None
    pooled = [pool.pool_incumbent(sla, opts, PROCS, far)[0] for _ in range(2)]
    assert pooled[0] is not None
    assert pooled[1] is not None
    assert pooled[0].sea == pooled[1].sea
    assert check(sla, pooled[0].sea).ok
    assert traffic(sla, pooled[0].sea) <= traffic(sla, single.sea)
    searched = [_searched(sla, opts, single.sea) for _ in range(2)]
    assert searched[0] == searched[1]
    assert check(sla, searched[0]).ok
    assert traffic(sla, searched[0]) <= traffic(sla, single.sea)


def test_pool_and_search_never_worse_than_the_partition_and_deterministic(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(pool, "POOL", pool.POOL[:3])
    monkeypatch.setattr(neighbourhood, "STAGES", ((2, 8),))
    monkeypatch.setattr(neighbourhood, "MIN_CELLS", 0)  # gen40 x 4 is 160 pairs
    _check_both(_generated(40))


@pytest.mark.slow
def test_pool_and_search_with_the_defaults(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(neighbourhood, "MIN_CELLS", 0)
    _check_both(_generated(40))


def test_search_does_not_run_on_small_problems() -> None:
    """R-ROSACE-sized problems (below ``MIN_CELLS``) keep the exact search alone."""
    sla = _generated(40)
    opts = _options(sla)
    loop = SearchLoop(build_problem(sla, opts, PROCS), None, opts.mip_gap)
    assert neighbourhood.improve(loop, opts, fresh=True) == {}


def test_ctrl_c_in_the_search_keeps_the_verified_mapping(monkeypatch: pytest.MonkeyPatch) -> None:
    """Ctrl-C during a sub-solve: the loop is marked interrupted and keeps its mapping."""
    sla = _generated(40)
    opts = _options(sla)
    single = find_incumbent(sla, opts, PROCS, time.perf_counter() + 600, ("kahip",))
    assert single is not None
    problem = build_problem(sla, opts, PROCS)
    loop = SearchLoop(problem, None, opts.mip_gap)
    loop.best, loop.start, _ = warm_start(sla, problem, single, None, "highs")
    before = loop.best

    def interrupted(*_a: object, **_k: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(neighbourhood, "MIN_CELLS", 0)
    monkeypatch.setattr(neighbourhood, "solve_milp", interrupted)
    neighbourhood.improve(loop, opts, fresh=True)
    assert loop.interrupted
    assert loop.best is before
    assert check(sla, loop.best.sea).ok
