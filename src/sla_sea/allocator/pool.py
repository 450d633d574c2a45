"""Several partitions repaired, the best verified kept (``traffic`` under a load bound).

One KaHIP partition's repair is a matter of milliseconds, but which partition
repairs best is not predictable from its cut: the checker-guided repair loses
0 to 40 dataflows, and fails on some partitions altogether (gen100: cuts 153
to 172, repaired traffic 158 to 197, ``docs/allocation.md``). So for
``traffic`` a fixed list of partitions (KaHIP's preconfigurations, seeds and
shares of the load bound's room) is repaired in turn and the verified mapping
of least traffic is kept. The list is fixed and starts with the single
partition used before, so the answer is deterministic and never worse than it.
"""

from __future__ import annotations

import time

from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.encoding import model_load
from sla_sea.allocator.incumbent import Incumbent, _attempt, _blocks
from sla_sea.allocator.verify import traffic
from sla_sea.model import Sla

#: Below this many model-processor pairs one partition is enough (R-ROSACE, 90
#: pairs, is repaired to its optimum; the pool would add 0.3 s to its 0.1-0.3 s).
MIN_CELLS = 300
#: (KaHIP preconfiguration, seed, share of the load bound's room), in the order tried.
POOL = tuple(
    (mode, seed, room)
    for room in (0.7, 0.85)
    for mode in ("strong", "strongsocial", "ecosocial")
    for seed in (1, 2, 3, 4)
)


def pool_incumbent(
    sla: Sla,
    opts: AllocationOptions,
    processors: tuple[str, ...],
    deadline: float,
) -> tuple[Incumbent | None, bool]:
    """``(the verified repaired partition of least traffic or None, interrupted)``.

    Ctrl-C keeps the best mapping repaired so far (and says it was interrupted).

    Raises:
        MissingDependencyError: KaHIP is not installed.
    """
    start = time.perf_counter()
    loads = [model_load(sla, m) for m in sla.model_names]
    best: tuple[int, Incumbent] | None = None
    stopped = False
    try:
        for mode, seed, room in POOL:
            if time.perf_counter() > deadline:
                break
            blocks = _blocks(
                sla, opts, processors, loads, "kahip", seed=seed, mode=mode, room=room
            )
            found = _attempt(sla, opts, processors, deadline=deadline, blocks=blocks, slack=None)
            if found is None:
                continue
            sea, cut, moves = found
            value = traffic(sla, sea)
            if best is None or value < best[0]:
                best = (value, Incumbent(sea, cut, moves, 0.0))
    except KeyboardInterrupt:
        stopped = True
    if best is None:
        return None, stopped
    inc = best[1]
    return Incumbent(inc.sea, inc.partition_cut, inc.moves, time.perf_counter() - start), stopped
