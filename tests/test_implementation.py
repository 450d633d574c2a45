"""``build_implementations``: one protocol check, with or without ``faults``.

The mosaik processor process builds its models with faults through the same
function as ``sla simulate``, so a module that breaks the protocol is refused
alike on both paths: no ``build``, a model left out, an object without ``step``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

from sla_sea.engines.implementation import ImplementationError, build_implementations
from sla_sea.model import Dataflow, Model, Port, Processor, Sea, Sla, Value

FAULTS = {"A": (20, 0.5)}


def two_models() -> Sla:
    return Sla(
        "two",
        "ms",
        (
            Model("A", 10, outputs=(Port("o"),)),
            Model("B", 10, inputs=(Port("i"),), outputs=(Port("o"),)),
        ),
        (Dataflow("A", "o", "B", "i"),),
    )


class Echo:
    def __init__(self, name: str) -> None:
        self.name = name

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        return {"o": float(t)}


def module_with(build: Any) -> ModuleType:
    mod = ModuleType("fake_models")
    if build is not None:
        mod.build = build  # type: ignore[attr-defined]
    return mod


class TestFaults:
    def test_passed_on_only_when_given(self) -> None:
        """With ``faults``, ``build`` gets them; without, it is called as before (no keyword)."""
        calls: list[dict[str, Any]] = []

        def build(sla: Sla, **kwargs: Any) -> dict[str, Echo]:
            calls.append(kwargs)
            return {m: Echo(m) for m in sla.model_names}

        mod = module_with(build)
        build_implementations(mod, two_models(), scenario=2)
        build_implementations(mod, two_models(), scenario=2, faults=FAULTS)
        assert calls == [{"scenario": 2}, {"scenario": 2, "faults": FAULTS}]

    @pytest.mark.parametrize("faults", [None, FAULTS], ids=["plain", "faults"])
    def test_an_object_without_step_is_refused(self, faults: Any) -> None:
        """B's implementation has no ``step``: refused with or without faults."""

        def build(sla: Sla, **kwargs: Any) -> dict[str, object]:
            return {"A": Echo("A"), "B": object()}

        with pytest.raises(ImplementationError, match="implementation of `B` has no `step"):
            build_implementations(module_with(build), two_models(), faults=faults)

    @pytest.mark.parametrize("faults", [None, FAULTS], ids=["plain", "faults"])
    def test_a_missing_model_is_refused(self, faults: Any) -> None:
        def build(sla: Sla, **kwargs: Any) -> dict[str, Echo]:
            return {"A": Echo("A")}

        with pytest.raises(ImplementationError, match=r"no implementation for model\(s\) `B`"):
            build_implementations(module_with(build), two_models(), faults=faults)

    @pytest.mark.parametrize("faults", [None, FAULTS], ids=["plain", "faults"])
    def test_a_module_without_build_is_refused(self, faults: Any) -> None:
        with pytest.raises(ImplementationError, match="has no `build"):
            build_implementations(module_with(None), two_models(), faults=faults)


def test_the_mosaik_processor_checks_the_protocol_with_faults(tmp_path: Path) -> None:
    """A processor process given faults refuses a model without ``step`` (it once did not)."""
    pytest.importorskip("mosaik_api_v3")
    from sla_sea.engines.mosaik_processor import build_lp
    from sla_sea.engines.mosaik_wire import system_spec

    models = tmp_path / "no_step_models.py"
    models.write_text(
        "def build(sla, *, scenario=None, faults=None):\n"
        "    return {m: object() for m in sla.model_names}\n",
        encoding="utf-8",
    )
    sla = two_models()
    sea = Sea("one", (Processor("lp", ("A", "B"), 10),))
    entry = {
        "spec": system_spec(sla, sea),
        "key": "0",
        "processor": "lp",
        "models": str(models),
        "faults": {"A": [20, 0.5]},
        "duration": 30,
    }
    with pytest.raises(ImplementationError, match="has no `step"):
        build_lp(entry)
