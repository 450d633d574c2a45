"""Balanced k-way partitions of an SLA's dataflow graph from a graph-partitioning library.

The traffic objective under a load bound is balanced graph partitioning: the
vertices are the models (weight: load ``cost / period``), the edges the
dataflows between two models (weight: how many dataflows join them). METIS
(``pymetis``) and KaHIP (``kahip``) solve that problem far better than any
hand-written heuristic; their answer ignores the SLA's timing constraints, so
``incumbent.py`` repairs it into a checker-verified mapping.

Both libraries are optional and imported through :func:`sla_sea.optional.require`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from sla_sea.model import Sla
from sla_sea.optional import require

#: Partitioners, by the name the options and the benchmark use.
PARTITIONERS = ("kahip", "metis")
#: Fixed seed: the same inputs give the same partition.
SEED = 1
#: kaffpa's preconfigurations, by name (the ``kahip`` module's constants).
KAHIP_MODES = {"fast": 0, "eco": 1, "strong": 2, "fastsocial": 3, "ecosocial": 4, "strongsocial": 5}
#: Loads become integer vertex weights in units of 1/LOAD_SCALE.
LOAD_SCALE = 10_000


@dataclass(frozen=True, slots=True)
class Graph:
    """The undirected weighted graph of an SLA in CSR form (as both libraries take it)."""

    models: tuple[str, ...]
    xadj: tuple[int, ...]
    adjncy: tuple[int, ...]
    eweights: tuple[int, ...]
    vweights: tuple[int, ...]


def dataflow_graph(sla: Sla, loads: Sequence[float]) -> Graph:
    """Models as vertices (weight: load), dataflow counts between two models as edges."""
    models = sla.model_names
    index = {m: i for i, m in enumerate(models)}
    weight: list[dict[int, int]] = [{} for _ in models]
    for df in sla.dataflows:
        a, b = index[df.producer], index[df.consumer]
        if a == b:
            continue
        weight[a][b] = weight[a].get(b, 0) + 1
        weight[b][a] = weight[b].get(a, 0) + 1
    xadj = [0]
    adjncy: list[int] = []
    ew: list[int] = []
    for row in weight:
        for j in sorted(row):
            adjncy.append(j)
            ew.append(row[j])
        xadj.append(len(adjncy))
    # Zero-load models still weigh one unit: both libraries balance counts then.
    vw = tuple(max(1, round(load * LOAD_SCALE)) for load in loads)
    return Graph(models, tuple(xadj), tuple(adjncy), tuple(ew), vw)


def partition(  # noqa: PLR0917 - the library's own knobs
    graph: Graph,
    parts: int,
    imbalance: float,
    method: str = "kahip",
    seed: int = SEED,
    mode: str = "strong",
) -> list[int]:
    """The block of each vertex: ``parts`` blocks, each of weight <= (1 + imbalance) x mean.

    ``seed`` is the library's random seed; ``mode`` KaHIP's preconfiguration
    (a key of :data:`KAHIP_MODES`; METIS has none).

    Raises:
        MissingDependencyError: the library of ``method`` is not installed.
    """
    n = len(graph.models)
    if parts <= 1 or n == 0:
        return [0] * n
    if parts >= n:
        return list(range(n))
    if method == "metis":
        return _metis(graph, parts, imbalance, seed)
    return _kahip(graph, parts, imbalance, seed, KAHIP_MODES[mode])


def _metis(graph: Graph, parts: int, imbalance: float, seed: int) -> list[int]:
    pymetis = require("pymetis", purpose="partitioning with METIS", extra="allocate")
    # ufactor: allowed imbalance in thousandths of the mean.
    options = pymetis.Options(seed=seed, ufactor=max(1, int(imbalance * 1000)))
    _cut, blocks = pymetis.part_graph(
        parts,
        pymetis.CSRAdjacency(list(graph.xadj), list(graph.adjncy)),
        vweights=list(graph.vweights),
        eweights=list(graph.eweights),
        options=options,
    )
    return [int(b) for b in blocks]


def _kahip(graph: Graph, parts: int, imbalance: float, seed: int, mode: int) -> list[int]:
    kahip = require("kahip", purpose="partitioning with KaHIP", extra="allocate")
    _cut, blocks = kahip.kaffpa(
        list(graph.vweights),
        list(graph.xadj),
        list(graph.eweights),
        list(graph.adjncy),
        parts,
        imbalance,
        True,  # suppress output
        seed,
        mode,
    )
    return [int(b) for b in blocks]


def edge_cut(graph: Graph, blocks: Sequence[int]) -> int:
    """Dataflows between different blocks."""
    cut = 0
    for v in range(len(graph.models)):
        for k in range(graph.xadj[v], graph.xadj[v + 1]):
            if blocks[v] != blocks[graph.adjncy[k]]:
                cut += graph.eweights[k]
    return cut // 2
