"""The semantic kernel: apart from its oracle, and one chain for checker and allocator.

The engines are the operational oracle that the property tests
(``tests/property/test_executor_vs_predictor.py``) compare with
:mod:`sla_sea.semantics`: if one of them imported the kernel, both sides of the
comparison could share one bug. This reads the import statements of every
module of ``engines/`` (the shared LP step, the in-process engine, the mosaik
orchestrator and processor process), so it holds for imports inside functions
too.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from sla_sea import load_sea, load_sla
from sla_sea.analysis.latency import path_latency
from sla_sea.model import LatencyConstraint
from sla_sea.semantics.chain import Chain, scan
from sla_sea.semantics.readrule import read_rule

SRC = Path(__file__).resolve().parents[1] / "src" / "sla_sea"


def _imported_modules(path: Path) -> set[str]:
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


ENGINE_MODULES = sorted((SRC / "engines").glob("*.py"))


@pytest.mark.parametrize("path", ENGINE_MODULES, ids=lambda p: p.name)
def test_the_oracle_imports_nothing_from_the_semantic_kernel(path: Path) -> None:
    """Every module of ``engines/``: the shared step, both engines, their wire format."""
    mods = _imported_modules(path)
    assert mods  # the parse saw real imports
    assert not [m for m in mods if m.startswith("sla_sea.semantics") or m == "sla_sea.timing"]


def test_the_oracle_covers_the_shared_step() -> None:
    """The shared step is among the modules checked above, and both engines run it."""
    assert "lpstep.py" in {p.name for p in ENGINE_MODULES}
    for engine in ("inprocess.py", "mosaik_processor.py"):
        assert "sla_sea.engines.lpstep" in _imported_modules(SRC / "engines" / engine), engine


def test_the_kernel_imports_no_analysis_or_engine() -> None:
    """semantics/ sits under every analysis: it imports only the model and diagnostics."""
    allowed = {"sla_sea.model", "sla_sea.diagnostics"}
    for path in sorted((SRC / "semantics").glob("*.py")):
        ours = {m for m in _imported_modules(path) if m.startswith("sla_sea")}
        assert ours - allowed <= {m for m in ours if m.startswith("sla_sea.semantics")}, path


class TestChainFromDelays:
    """The allocator's entry point (hop delays, no placement) is the checker's chain.

    On R-ROSACE under each published mapping (every-step exchange), building a
    path's chain from the delays that the mapping's read rules give must yield
    the same warm-up end, window and origin at every instant of the window, and
    scanning it must give the checker's path latencies.
    """

    def test_same_chain_as_under_the_mapping(self) -> None:
        ex = SRC.parents[1] / "examples" / "rrosace"
        sla = load_sla(ex / "model.yaml")
        compared = 0
        for mapping in sorted((ex / "mappings").glob("*.yaml")):
            sea = load_sea(mapping, sla)
            for c in sla.constraints:
                if not isinstance(c, LatencyConstraint):
                    continue
                placed = Chain.of(sla, sea, c.path)
                delays = [read_rule(sla, sea, h).delay for h in c.path.hops]
                free = Chain.with_delays(sla, c.path, delays)
                assert (free.steady_from, free.window) == (placed.steady_from, placed.window)
                n = placed.window // placed.consumer_period
                instants = list(placed.instants(placed.steady_from, n))
                assert [free.origin(t) for t in instants] == [placed.origin(t) for t in instants]
                sc = scan(instants, free.latency)
                lat = path_latency(sla, sea, c.path)
                assert (sc.min, sc.max) == (lat.min, lat.max)
                compared += 1
        assert compared >= 6  # R-ROSACE has latency constraints under several mappings
