"""Bounds known before the exact search: the least conceivable load, the traffic bounds.

Each is a lower bound on the objective of every mapping the allocator may
return, so the reported gap is taken against the larger of it and the
solver's own bound. For ``traffic``, the semidefinite bound (``sdp.py``,
``sdp_solve.py``) runs when ``sdp_bound`` allows it and the system is small
enough for SCS to finish within its share of the budget; where it does not
run, the pair LP of triangles and capacity stars (``pairs_bound.py``) does.
The semidefinite bound is the stronger on every system measured (133 against
123 on gen100, 242 against 219 on gen200, ``docs/allocation.md``), so the two
never both take a share of the budget.
"""

from __future__ import annotations

import time
from typing import Any

from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.encoding import model_load
from sla_sea.allocator.pairs_bound import pair_bound
from sla_sea.allocator.progress import Progress
from sla_sea.allocator.sdp import instance
from sla_sea.allocator.sdp_solve import SdpBound, solve_sdp
from sla_sea.model import Sla

#: ``auto`` runs the semidefinite bound up to this many models: SCS took 0.5 s
#: at 100 models and 1.3-2.5 s at 200, but 130 s at 400 (shared 2-core machine).
AUTO_MAX_MODELS = 300
#: Share of the time limit the semidefinite bound may take (SCS's own limit):
#: on ``traffic`` the MILP's own bound barely moves in the rest (docs/allocation.md).
SDP_SHARE = 1 / 3


def balance_bound(sla: Sla, n_proc: int) -> float:
    """A bound no solve is needed for: the mean load, or the heaviest model."""
    each = [model_load(sla, m) for m in sla.model_names]
    return max(sum(each) / n_proc, max(each, default=0.0))


def first_bound(  # noqa: PLR0917 - the run's pieces, handed over once
    sla: Sla,
    opts: AllocationOptions,
    n_proc: int,
    deadline: float | None,
    details: dict[str, Any],
    progress: Progress | None,
    fresh: bool,
) -> float | None:
    """The bound before any solve (``fresh``: not a repair, not ``balance``'s second stage).

    The traffic bounds' figures go into ``details`` (``sdp_bound``,
    ``sdp_seconds``, ``sdp_status``; or ``pair_bound``, ``pair_seconds``);
    Ctrl-C during either sets ``interrupted``; after one (``interrupted``
    already set) no bound is computed.
    """
    if not fresh or details.get("interrupted"):
        return None
    if opts.objective == "balance":
        return balance_bound(sla, n_proc)
    if opts.objective != "traffic":
        return None
    try:
        got = _semidefinite(sla, opts, n_proc, deadline, details, progress)
        if got is None:
            got = _pairs(sla, opts, deadline, details, progress)
    except KeyboardInterrupt:
        details["interrupted"] = True
        return None
    return got


def _semidefinite(  # noqa: PLR0917 - first_bound's pieces
    sla: Sla,
    opts: AllocationOptions,
    n_proc: int,
    deadline: float | None,
    details: dict[str, Any],
    progress: Progress | None,
) -> float | None:
    if opts.sdp_bound == "off":
        return None
    if progress is not None:
        progress.update("semidefinite bound")
    got = traffic_bound(sla, opts, n_proc, deadline)
    if got is None:
        return None
    details.update(sdp_bound=got.value, sdp_seconds=got.seconds, sdp_status=got.status)
    if progress is not None:
        progress.set_sdp(got.value)
    return got.value


def _pairs(
    sla: Sla,
    opts: AllocationOptions,
    deadline: float | None,
    details: dict[str, Any],
    progress: Progress | None,
) -> float | None:
    if progress is not None:
        progress.update("pair bound")
    began = time.perf_counter()
    got = pair_bound(sla, opts, deadline)
    if got is not None:
        details.update(pair_bound=got, pair_seconds=time.perf_counter() - began)
    return got


def traffic_bound(
    sla: Sla, opts: AllocationOptions, processors: int, deadline: float | None
) -> SdpBound | None:
    """The semidefinite bound for a ``traffic`` allocation, when ``opts.sdp_bound`` asks for it.

    ``auto``: only under a load bound (without one, all models on one processor
    cut nothing and the relaxation says little), up to :data:`AUTO_MAX_MODELS`
    models, and with at least half a second of its share; ``on``: always for
    ``traffic`` (the load bound defaults to the total load).
    """
    mode = opts.sdp_bound
    if opts.objective != "traffic" or mode == "off":
        return None
    auto = mode == "auto"
    if auto and (opts.load_bound is None or len(sla.models) > AUTO_MAX_MODELS):
        return None
    limit = None
    if deadline is not None:
        left = deadline - time.perf_counter()
        limit = min(left / 2, SDP_SHARE * (opts.time_limit or left))
        if limit < 0.5 and auto:
            return None
    total = sum(model_load(sla, m) for m in sla.model_names)
    bound = opts.load_bound if opts.load_bound is not None else total
    return solve_sdp(instance(sla, processors, bound), time_limit=limit)
