"""Step-size search benchmark: generated systems of N simulators with C step choices each.

Each instance (seeded) is a layered dataflow graph of simulators under libcosim's
rule (one processor per simulator, ``exchange: common-steps``, base step 10 ms):
every simulator reads one to three simulators of the layers above (and some
read themselves). A hidden *reference* assignment, each step a multiple of the
base step, fixes the constraints: latency bounds on dataflows and on paths of
two or three hops, and two-path coincidence groups, each bounded by what the
reference gives (so the reference holds, and the least cost is at most its
cost). Each simulator may take C consecutive multiples of the base step around
its reference step; it starts at another one of them, so the gate fails.

Prints one Markdown table: the MILP's size, the encoding and search times, the
status (``optimal``: least cost proven), the cost found, the proven bound and
the gap, the number of changed steps, and the checker's verdict on the answer.

    python benchmarks/bench_tune.py [--sizes 10 20 50 100] [--choices 5] [--seeds 1 2 3]
        [--time-limit 60]
"""

from __future__ import annotations

import argparse
import random
import time
from collections.abc import Sequence

from sla_sea.allocator.tune import space_of, tune_steps
from sla_sea.allocator.tune.problem import build
from sla_sea.analysis.checker import CheckOptions, check
from sla_sea.analysis.coincidence import CoincidenceResult
from sla_sea.masters.steps import rule
from sla_sea.model import (
    CoincidenceConstraint,
    Constraint,
    Dataflow,
    LatencyConstraint,
    Model,
    Path,
    Port,
    Sla,
)

#: libcosim's rule on a base step of one tick (the SLAs here have no configuration).
LIBCOSIM = rule("libcosim", "ms")

BASE = 10
#: Reference step multipliers (of the base step): mixed rates, harmonic and not.
MULTIPLIERS = (1, 2, 3, 4, 5, 6, 8, 10, 12)


def _graph(rng: random.Random, n: int) -> list[Dataflow]:
    layers = [list(range(i, min(i + 8, n))) for i in range(0, n, 8)]
    flows: list[Dataflow] = []
    for depth, layer in enumerate(layers[1:], start=1):
        above = [m for layer_above in layers[max(0, depth - 2) : depth] for m in layer_above]
        for m in layer:
            for k, p in enumerate(rng.sample(above, rng.randint(1, min(3, len(above))))):
                flows.append(Dataflow(f"s{p}", "y", f"s{m}", f"u{k}"))
            if rng.random() < 0.1:
                flows.append(Dataflow(f"s{m}", "y", f"s{m}", "self"))
    return flows


def instance(n: int, choices: int, seed: int) -> tuple[Sla, dict[str, tuple[int, ...]]]:
    """The SLA (current steps) and the ranges (simulator -> allowed steps) of one instance."""
    rng = random.Random(seed * 1000 + n)
    flows = _graph(rng, n)
    ref = {f"s{i}": BASE * rng.choice(MULTIPLIERS) for i in range(n)}
    ranges: dict[str, tuple[int, ...]] = {}
    now: dict[str, int] = {}
    for name, step in ref.items():
        k = step // BASE
        first = rng.randint(max(1, k - choices + 1), k)
        ranges[name] = tuple(BASE * j for j in range(first, first + choices))
        now[name] = rng.choice([s for s in ranges[name] if s != step] or [step])
    models = tuple(
        Model(
            name,
            now[name],
            inputs=tuple(Port(d.input) for d in flows if d.consumer == name),
            outputs=(Port("y"),),
            cost=float(rng.randint(1, 5)),
        )
        for name in ref
    )
    sla = Sla(f"tune{n}", "ms", models, tuple(flows))
    return _constrained(sla, rng, ref), ranges


def _constrained(sla: Sla, rng: random.Random, ref: dict[str, int]) -> Sla:
    """``sla`` with constraints that the reference steps keep, each at its reference bound."""
    stepped, sea = LIBCOSIM.execution(sla, ref)
    flows = [d for d in sla.dataflows if d.producer != d.consumer]
    into: dict[str, list[Dataflow]] = {}
    for d in flows:
        into.setdefault(d.consumer, []).append(d)
    candidates: list[Constraint] = []
    for i, d in enumerate(rng.sample(flows, len(flows) // 2)):
        candidates.append(LatencyConstraint(f"lat{i}", Path((d,))))
    for i in range(len(flows) // 4):
        hops = [rng.choice(flows)]
        for _ in range(rng.randint(1, 2)):
            nxt = [d for d in flows if d.producer == hops[-1].consumer and d.consumer not in
                   {h.producer for h in hops}]
            if not nxt:
                break
            hops.append(rng.choice(nxt))
        if len(hops) > 1:
            candidates.append(LatencyConstraint(f"path{i}", Path(tuple(hops))))
    for i, (consumer, ins) in enumerate(into.items()):
        if len(ins) >= 2 and rng.random() < 0.3:
            a, b = rng.sample(ins, 2)
            candidates.append(
                CoincidenceConstraint(f"coin{i}", consumer, (Path((a,)), Path((b,))))
            )
    report = check(
        Sla(sla.name, sla.time_unit, stepped.models, sla.dataflows, tuple(candidates)),
        sea,
        options=CheckOptions(verify_help=False),
    )
    bounded: list[Constraint] = []
    for r in report.constraints:
        c = r.constraint
        if isinstance(c, LatencyConstraint):
            bounded.append(LatencyConstraint(c.name, c.path, max=r.latency.max))
        else:
            assert isinstance(r, CoincidenceResult) and isinstance(c, CoincidenceConstraint)
            tolerance = r.max_spread
            bounded.append(CoincidenceConstraint(c.name, c.consumer, c.paths, tolerance=tolerance))
    return Sla(sla.name, sla.time_unit, sla.models, sla.dataflows, tuple(bounded))


def run(sizes: Sequence[int], choices: int, seeds: Sequence[int], time_limit: float) -> None:
    print(
        "| simulators | choices | seed | constraints | variables | rows | encode s | total s"
        " | status | cost | bound | gap | changed | checker |"
    )
    print("|" + " --- |" * 14)
    for n in sizes:
        for seed in seeds:
            sla, ranges = instance(n, choices, seed)
            t0 = time.perf_counter()
            problem = build(space_of(sla, ranges))
            encode = time.perf_counter() - t0
            result = tune_steps(sla, ranges, time_limit=time_limit)
            verified = "-"
            if result.sla is not None and result.sea is not None:
                verified = str(check(result.sla, result.sea).ok)
            cost = "-" if result.cost is None else f"{float(result.cost):.5f}"
            bound = "-" if result.bound is None else f"{result.bound:.5f}"
            gap = "-" if result.gap is None else f"{result.gap:.2%}"
            print(
                f"| {n} | {choices} | {seed} | {len(sla.constraints)} | {len(problem.milp.names)}"
                f" | {len(problem.milp.rows)} | {encode:.1f} | {result.seconds:.1f}"
                f" | {result.status} | {cost} | {bound} | {gap} | {len(result.changes)}"
                f" | {verified} |",
                flush=True,
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10, 20, 50, 100])
    parser.add_argument("--choices", type=int, default=5)
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--time-limit", type=float, default=60.0)
    args = parser.parse_args()
    run(args.sizes, args.choices, args.seeds, args.time_limit)


if __name__ == "__main__":
    main()
