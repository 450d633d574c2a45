"""Reproducible synthetic SLAs and SEAs for the benchmarks (``docs/performance.md``).

Usage::

    python benchmarks/generate.py --models 1000 --processors 8 --seed 1 --out /tmp/sys \\
        --periods automotive --latency-constraints 100 --coincidence-constraints 50

writes ``/tmp/sys/model.yaml`` and ``/tmp/sys/mapping.yaml`` in the contract's
format. The same arguments always give the same files. From Python::

    model_yaml, mapping_yaml = generate(1000, 8, seed=1)

The dataflow graph is a layered mesh: each model reads several models of the
one or two layers above it (fan-in; fan-out follows), so paths reconverge;
a fraction of models read their own previous output (self-loops) or one of
their readers (two-model feedback loops). Each processor runs a vertical slice
of the mesh, mostly in dataflow order, with a few models swapped so that some
constraints fail. ``mesh_from=True`` builds instead one source, ``depth``
layers of ``mesh_width`` models, each reading ``fan_in`` models of the layer
above, and a sink reading the last layer, with a ``from:`` coincidence at the
sink: about ``fan_in ** depth`` simple paths.
"""

from __future__ import annotations

import argparse
import itertools
import random
from math import gcd
from pathlib import Path

from sla_sea.analysis.checker import check
from sla_sea.model import (
    CoincidenceConstraint,
    Constraint,
    Dataflow,
    LatencyConstraint,
    Model,
    Port,
    Processor,
    Sea,
    Sla,
)
from sla_sea.model import Path as FlowPath

PERIOD_SETS: dict[str, tuple[int, ...]] = {
    # Avionics (IMA partitions): harmonic rates.
    "harmonic": (5, 10, 20, 40, 80, 160),
    # Automotive (AUTOSAR runnables): 1 ms .. 1 s, not harmonic (2 and 5).
    "automotive": (1, 2, 5, 10, 20, 50, 100, 200, 1000),
}


class _System:
    """The graph being built: models in layers, their inputs, the constraints."""

    def __init__(self, rng: random.Random, periods: tuple[int, ...]) -> None:
        self.rng = rng
        self.periods = periods
        self.names: list[str] = []
        self.layer: list[int] = []
        self.period: list[int] = []
        #: Producers of each model, one per input port, in port order.
        self.inputs: list[list[int]] = []
        self.in_loop: set[int] = set()

    def add(self, layer: int, period: int | None = None) -> int:
        i = len(self.names)
        self.names.append(f"m{i}")
        self.layer.append(layer)
        self.period.append(period or self.rng.choice(self.periods))
        self.inputs.append([])
        return i

    def connect(self, producer: int, consumer: int) -> None:
        self.inputs[consumer].append(producer)

    def add_loops(self, feedback: float) -> None:
        """Self-loops and two-model loops on a ``feedback`` fraction of the models."""
        readers: dict[int, list[int]] = {}
        for c, ps in enumerate(self.inputs):
            for p in ps:
                if p != c:
                    readers.setdefault(p, []).append(c)
        for m in range(len(self.names)):
            if self.rng.random() >= feedback:
                continue
            if self.rng.random() < 0.5:
                self.connect(m, m)  # an integrator reading its own state
                continue
            # A reader of `m` feeding back into `m`; each model joins at most one
            # such loop, which keeps strongly connected components small.
            cands = [
                c for c in readers.get(m, []) if c not in self.in_loop and m not in self.in_loop
            ]
            if cands:
                c = self.rng.choice(cands)
                self.connect(c, m)
                self.in_loop.update((c, m))

    def path_back(self, end: int, hops: int) -> list[int]:
        """A random simple path of up to ``hops`` forward dataflows ending at ``end``."""
        path = [end]
        while len(path) <= hops:
            ps = [p for p in self.inputs[path[0]] if self.layer[p] < self.layer[path[0]]]
            ps = [p for p in ps if p not in path]
            if not ps:
                break
            path.insert(0, self.rng.choice(ps))
        return path


def _layered(sys_: _System, n: int, fan_in: int) -> list[list[int]]:
    width = max(2, round(n**0.5))
    layers: list[list[int]] = []
    while sum(len(lay) for lay in layers) < n:
        k = len(layers)
        count = min(width, n - sum(len(lay) for lay in layers))
        layers.append([sys_.add(k) for _ in range(count)])
    for k in range(1, len(layers)):
        pool = layers[k - 1] + (layers[k - 2] if k >= 2 else [])
        for m in layers[k]:
            # In-degree fan_in - 2 .. fan_in + 2 (at least 1), distinct producers
            # so that `A -> B` names one dataflow.
            d = max(1, min(len(pool), fan_in + sys_.rng.randint(-2, 2)))
            near = layers[k - 1]
            first = sys_.rng.choice(near)
            rest = sys_.rng.sample([p for p in pool if p != first], d - 1)
            for p in [first, *rest]:
                sys_.connect(p, m)
    return layers


def _mesh(sys_: _System, n: int, fan_in: int, width: int) -> tuple[int, int]:
    src = sys_.add(0)
    depth = max(1, (n - 2) // width)
    prev = [src]
    for k in range(depth):
        cur = [sys_.add(k + 1) for _ in range(width)]
        for m in cur:
            for p in sys_.rng.sample(prev, min(fan_in, len(prev))):
                sys_.connect(p, m)
        prev = cur
    sink = sys_.add(depth + 1)
    for p in prev:
        sys_.connect(p, sink)
    while len(sys_.names) < n:  # the remainder: extra readers of the sink's layer
        sys_.connect(sys_.rng.choice(prev), sys_.add(depth + 1))
    return src, sink


def _bound(sys_: _System, path: list[int]) -> int:
    # Around the worst case of a one-step-late read per hop: tight enough that
    # some constraints fail, loose enough that most hold.
    worst = sum(sys_.period[p] + sys_.period[c] for p, c in itertools.pairwise(path))
    return max(1, int(worst * sys_.rng.uniform(0.5, 1.3)))


def _label(sys_: _System, path: list[int]) -> str:
    return " -> ".join(sys_.names[m] for m in path)


def _constraints(sys_: _System, latency: int, coincidence: int, first_layer: int) -> list[str]:
    """Constraint lines; each is drawn again until the reference mapping keeps it.

    The reference mapping runs every model on one processor in dataflow order
    (layer, then index) at the gcd of all periods, so every emitted constraint
    is satisfiable by construction and the whole set holds together: an
    allocator asked for them can always succeed without a load bound.
    """
    rng = sys_.rng
    out: list[str] = []
    deep = [m for m in range(len(sys_.names)) if sys_.layer[m] >= first_layer]
    if not deep:
        return out
    ref = _Reference(sys_)
    for k in range(latency):
        for _ in range(50):
            path = sys_.path_back(rng.choice(deep), rng.randint(1, 4))
            if len(path) < 2:
                continue
            bound = _bound(sys_, path)
            if ref.latency_holds(path, bound):
                out.append(f"  - {{name: lat{k}, latency: {_label(sys_, path)}, max: {bound}}}")
                break
    k = 0
    tries = 0
    while k < coincidence and tries < 50 * (coincidence + 1):
        tries += 1
        c = rng.choice(deep)
        if k % 2 == 0:
            group = _reconvergent(sys_, c)
            if group is None or not ref.paths_coincide(group):
                continue
            paths = ", ".join(_label(sys_, p) for p in group)
            out.append(f"  - {{name: coin{k}, coincidence: {sys_.names[c]}, paths: [{paths}]}}")
        else:
            src = sys_.path_back(c, rng.randint(2, 3))[0]
            if src == c or not ref.group_coincides(src, c):
                continue
            out.append(
                f"  - {{name: coin{k}, coincidence: {sys_.names[c]}, from: {sys_.names[src]}}}"
            )
        k += 1
    return out


class _Reference:
    """The checker's verdict on one constraint under the all-on-one-processor mapping.

    Only the models a constraint can involve are built (the sub-system between
    its source and its consumer), with the full system's timestep given
    explicitly, so that each hop has the delay it has in the full mapping and
    the verdict is the full system's at a fraction of the cost.
    """

    def __init__(self, sys_: _System) -> None:
        self.sys_ = sys_
        self.timestep = 0
        for p in sys_.period:
            self.timestep = gcd(self.timestep, p)
        self.rank = {m: (sys_.layer[m], m) for m in range(len(sys_.names))}
        self.readers: dict[int, list[int]] = {}
        for c, ps in enumerate(sys_.inputs):
            for p in ps:
                self.readers.setdefault(p, []).append(c)

    def _flow(self, p: int, c: int) -> Dataflow:
        s = self.sys_
        return Dataflow(s.names[p], "y", s.names[c], f"u{s.inputs[c].index(p)}")

    def _holds(self, members: set[int], constraint: Constraint) -> bool:
        s = self.sys_
        order = sorted(members, key=self.rank.__getitem__)
        models = tuple(
            Model(
                s.names[m],
                s.period[m],
                inputs=tuple(Port(f"u{j}") for j in range(len(s.inputs[m]))),
                outputs=(Port("y"),),
                initial={"y": 0.0},
            )
            for m in order
        )
        flows = tuple(self._flow(p, c) for c in order for p in s.inputs[c] if p in members)
        sla = Sla("ref", "ms", models, flows, (constraint,))
        proc = Processor("lp0", tuple(s.names[m] for m in order), self.timestep, True)
        return check(sla, Sea("ref", (proc,))).ok

    def _path(self, path: list[int]) -> FlowPath:

        return FlowPath(tuple(self._flow(p, c) for p, c in itertools.pairwise(path)))

    def latency_holds(self, path: list[int], bound: int) -> bool:

        con = LatencyConstraint("ref", self._path(path), max=bound)
        return self._holds(set(path), con)

    def paths_coincide(self, paths: tuple[list[int], list[int]]) -> bool:

        c = paths[0][-1]
        con = CoincidenceConstraint(
            "ref",
            self.sys_.names[c],
            paths=tuple(self._path(p) for p in paths),
        )
        return self._holds({m for p in paths for m in p}, con)

    def group_coincides(self, src: int, c: int) -> bool:

        # Every model of a simple path src -> c is reachable from src and reaches c.
        down = self._reach(src, self.readers)
        up = self._reach(c, {m: list(ps) for m, ps in enumerate(self.sys_.inputs)})
        members = down & up
        con = CoincidenceConstraint("ref", self.sys_.names[c], source=self.sys_.names[src])
        return self._holds(members, con)

    @staticmethod
    def _reach(start: int, succ: dict[int, list[int]]) -> set[int]:
        seen = {start}
        todo = [start]
        while todo:
            for n in succ.get(todo.pop(), []):
                if n not in seen:
                    seen.add(n)
                    todo.append(n)
        return seen


def _reconvergent(sys_: _System, c: int) -> tuple[list[int], list[int]] | None:
    """Two paths ``g -> a -> c`` and ``g -> b -> c`` through distinct inputs of ``c``.

    Pairs ``a, b`` of equal period come first: paths through different
    periods sample ``g`` at different instants and rarely coincide.
    """
    ps = [p for p in sys_.inputs[c] if p != c]
    sys_.rng.shuffle(ps)
    pairs = [(a, b) for i, a in enumerate(ps) for b in ps[i + 1 :]]
    pairs.sort(key=lambda ab: sys_.period[ab[0]] != sys_.period[ab[1]])
    for a, b in pairs:
        common = sorted(set(sys_.inputs[a]) & set(sys_.inputs[b]) - {a, b, c})
        if common:
            g = sys_.rng.choice(common)
            return [g, a, c], [g, b, c]
    return None


def _model_yaml(sys_: _System, name: str, periods: str, constraints: list[str]) -> str:
    lines = [
        f"# Generated by benchmarks/generate.py ({name}); do not edit.",
        f"sla: {name}",
        "time_unit: ms",
        f"description: synthetic layered mesh, {periods} periods",
        "models:",
    ]
    for i, m in enumerate(sys_.names):
        ins = ", ".join(f"u{j}" for j in range(len(sys_.inputs[i])))
        lines.append(
            f"  {m}: {{period: {sys_.period[i]}, inputs: [{ins}], outputs: [y], "
            f"initial: {{y: 0.0}}, cost: 1.0}}"
        )
    flows = [
        f"  - {sys_.names[p]}.y -> {m}.u{j}"
        for m, ps in zip(sys_.names, sys_.inputs, strict=True)
        for j, p in enumerate(ps)
    ]
    lines.append("dataflows:" if flows else "dataflows: []")
    lines.extend(flows)
    lines.append("constraints:" if constraints else "constraints: []")
    lines.extend(constraints)
    return "\n".join(lines) + "\n"


def _mapping_yaml(sys_: _System, name: str, processors: int, swap: float) -> str:
    n = len(sys_.names)
    slot = [0] * n
    per_layer: dict[int, int] = {}
    counts: dict[int, int] = {}
    for m in range(n):
        per_layer[sys_.layer[m]] = per_layer.get(sys_.layer[m], 0) + 1
    for m in range(n):
        k = counts.get(sys_.layer[m], 0)
        counts[sys_.layer[m]] = k + 1
        slot[m] = k * processors // per_layer[sys_.layer[m]]
    orders: list[list[int]] = [[] for _ in range(processors)]
    for m in sorted(range(n), key=lambda m: (sys_.layer[m], m)):
        orders[slot[m]].append(m)
    for order in orders:
        for i in range(len(order) - 1):
            if sys_.rng.random() < swap:
                order[i], order[i + 1] = order[i + 1], order[i]
    lines = [f"# Generated by benchmarks/generate.py ({name}); do not edit.", f"sea: {name}"]
    lines.append("processors:")
    for p, order in enumerate(orders):
        if order:
            lines.append(f"  lp{p}: [{', '.join(sys_.names[m] for m in order)}]")
    return "\n".join(lines) + "\n"


def generate(
    models: int,
    processors: int,
    seed: int,
    *,
    periods: str = "harmonic",
    latency_constraints: int = 0,
    coincidence_constraints: int = 0,
    mesh_from: bool = False,
    mesh_width: int = 10,
    fan_in: int = 4,
    feedback: float = 0.05,
    swap: float = 0.05,
) -> tuple[str, str]:
    """``(model.yaml, mapping.yaml)`` texts of a reproducible synthetic system.

    ``fan_in`` is the mean number of inputs per model (about ``fan_in * models``
    dataflows); ``feedback`` the fraction of models in a loop; ``swap`` the
    probability of swapping two neighbours in a processor's order.

    Raises:
        ValueError: fewer than 2 models, no processor, or an unknown period set.
    """
    if models < 2 or processors < 1:
        msg = "need at least 2 models and 1 processor"
        raise ValueError(msg)
    if periods not in PERIOD_SETS:
        msg = f"unknown period set `{periods}`: use {' or '.join(PERIOD_SETS)}"
        raise ValueError(msg)
    rng = random.Random(seed)
    sys_ = _System(rng, PERIOD_SETS[periods])
    name = f"gen-{models}m-{processors}p-{periods}-s{seed}" + ("-mesh" if mesh_from else "")
    extra: list[str] = []
    if mesh_from:
        src, sink = _mesh(sys_, models, fan_in, mesh_width)
        sys_.add_loops(feedback)
        extra.append(
            f"  - {{name: mesh, coincidence: {sys_.names[sink]}, from: {sys_.names[src]}}}"
        )
        first_layer = 2
    else:
        _layered(sys_, models, fan_in)
        sys_.add_loops(feedback)
        first_layer = 1
    cons = extra + _constraints(sys_, latency_constraints, coincidence_constraints, first_layer)
    return (
        _model_yaml(sys_, name, periods, cons),
        _mapping_yaml(sys_, name, min(processors, models), swap),
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--models", type=int, required=True)
    ap.add_argument("--processors", type=int, required=True)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", required=True, help="directory for model.yaml and mapping.yaml")
    ap.add_argument("--periods", choices=sorted(PERIOD_SETS), default="harmonic")
    ap.add_argument("--latency-constraints", type=int, default=0)
    ap.add_argument("--coincidence-constraints", type=int, default=0)
    ap.add_argument("--mesh-from", action="store_true", help="a layered mesh with a `from:` group")
    ap.add_argument("--mesh-width", type=int, default=10)
    ap.add_argument("--fan-in", type=int, default=4, help="mean inputs per model")
    ap.add_argument("--feedback", type=float, default=0.05, help="fraction of models in a loop")
    ap.add_argument("--swap", type=float, default=0.05, help="order perturbation per processor")
    a = ap.parse_args(argv)
    model, mapping = generate(
        a.models,
        a.processors,
        a.seed,
        periods=a.periods,
        latency_constraints=a.latency_constraints,
        coincidence_constraints=a.coincidence_constraints,
        mesh_from=a.mesh_from,
        mesh_width=a.mesh_width,
        fan_in=a.fan_in,
        feedback=a.feedback,
        swap=a.swap,
    )
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "model.yaml").write_text(model)
    (out / "mapping.yaml").write_text(mapping)
    print(f"wrote {out / 'model.yaml'} and {out / 'mapping.yaml'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
