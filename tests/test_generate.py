"""The benchmark generator writes reproducible, loadable systems of the requested shape."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

from sla_sea.analysis.checker import check
from sla_sea.loader import load_sea_text, load_sla_text
from sla_sea.model import CoincidenceConstraint, LatencyConstraint

ROOT = Path(__file__).resolve().parent.parent


def _generator() -> ModuleType:
    spec = importlib.util.spec_from_file_location("generate", ROOT / "benchmarks" / "generate.py")
    assert spec is not None
    assert spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("generate", mod)
    spec.loader.exec_module(mod)
    return mod


GEN = _generator()


class TestGenerate:
    """``generate(models, processors, seed, ...)``."""

    def test_reproducible(self) -> None:
        """The same arguments give byte-identical texts; another seed gives others."""
        a = GEN.generate(60, 3, 7, latency_constraints=5, coincidence_constraints=4)
        b = GEN.generate(60, 3, 7, latency_constraints=5, coincidence_constraints=4)
        c = GEN.generate(60, 3, 8, latency_constraints=5, coincidence_constraints=4)
        assert a == b
        assert a != c

    def test_loads_with_requested_shape(self) -> None:
        """The loader accepts the texts, with the requested models, processors and constraints."""
        model, mapping = GEN.generate(
            120, 4, 1, periods="automotive", latency_constraints=10, coincidence_constraints=6
        )
        sla = load_sla_text(model, "model.yaml")
        sea = load_sea_text(mapping, sla, "mapping.yaml")
        assert len(sla.models) == 120
        assert len(sea.processors) == 4
        kinds = [type(c) for c in sla.constraints]
        assert kinds.count(LatencyConstraint) == 10
        assert kinds.count(CoincidenceConstraint) == 6
        assert {m.period for m in sla.models} <= set(GEN.PERIOD_SETS["automotive"])
        assert check(sla, sea).hyperperiod in (100, 200, 1000)

    def test_mesh_from_multiplies_paths(self) -> None:
        """`mesh_from` puts a `from:` group first, whose paths number fan_in ** depth."""
        model, mapping = GEN.generate(
            2 + 4 * 5, 2, 3, mesh_from=True, mesh_width=4, fan_in=3, feedback=0.0
        )
        sla = load_sla_text(model, "model.yaml")
        sea = load_sea_text(mapping, sla, "mapping.yaml")
        group = sla.constraints[0]
        assert isinstance(group, CoincidenceConstraint)
        assert group.source is not None
        res = check(sla, sea).constraints[0]
        # Layer 1 reads only the source (1 path each); layers 2..5 read 3 of
        # the 4 models above (x3 each); the sink reads all 4 of layer 5.
        assert getattr(res, "path_count", None) == 4 * 3**4

    def test_cli_writes_both_files(self, tmp_path: Path) -> None:
        """The command line writes `model.yaml` and `mapping.yaml` equal to `generate`'s texts."""
        assert (
            GEN.main(["--models", "30", "--processors", "2", "--seed", "5", "--out", str(tmp_path)])
            == 0
        )
        model, mapping = GEN.generate(30, 2, 5)
        assert (tmp_path / "model.yaml").read_text() == model
        assert (tmp_path / "mapping.yaml").read_text() == mapping
