"""Model implementations: the code that the executor runs for each model.

An implementation is an object with a ``step`` method: given the logical time
of the instance and the value of every input port, it returns the value of every
output port. Its state lives in the object (the "initial state" is whatever its
constructor sets up). Implementations come from a Python file or module that the
user names explicitly (``sla simulate --models examples/rrosace/models.py``);
checking never imports them.

A models module defines::

    def build(sla: Sla, *, scenario: int | None = None) -> Mapping[str, Implementation]

returning a fresh implementation for every model of the SLA, and optionally::

    SCENARIOS: Mapping[int, sla_sea.engines.metrics.Scenario]

describing what ``--scenario N`` runs and measures.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from collections.abc import Mapping
from pathlib import Path as FsPath
from types import ModuleType
from typing import Protocol, runtime_checkable

from sla_sea.model import Sla, Value


@runtime_checkable
class Implementation(Protocol):
    """One model's behaviour: outputs from inputs at one instance, updating state."""

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        """Run the instance at logical time ``t``; return every output port's value."""
        ...


class ImplementationError(Exception):
    """The models module cannot be loaded or does not fit the SLA."""


def load_module(spec: str) -> ModuleType:
    """Import a models module from a file path (``models.py``) or a dotted name.

    Raises:
        ImplementationError: the file does not exist or fails to import.
    """
    path = FsPath(spec)
    if spec.endswith(".py") or path.exists():
        if not path.is_file():
            msg = f"models file `{spec}` does not exist"
            raise ImplementationError(msg)
        name = f"_sla_sea_models_{abs(hash(str(path.resolve())))}"
        mod_spec = importlib.util.spec_from_file_location(name, path)
        if mod_spec is None or mod_spec.loader is None:
            msg = f"cannot import `{spec}` as a Python module"
            raise ImplementationError(msg)
        module = importlib.util.module_from_spec(mod_spec)
        sys.modules[name] = module
        try:
            mod_spec.loader.exec_module(module)
        except Exception as exc:
            del sys.modules[name]
            msg = f"importing `{spec}` failed: {exc!r}"
            raise ImplementationError(msg) from exc
        return module
    try:
        return importlib.import_module(spec)
    except ImportError as exc:
        msg = f"cannot import models module `{spec}`: {exc}"
        raise ImplementationError(msg) from exc


def build_implementations(
    module: ModuleType,
    sla: Sla,
    *,
    scenario: int | None = None,
    faults: Mapping[str, tuple[int, float]] | None = None,
) -> dict[str, Implementation]:
    """Call the module's ``build`` and check that it covers every model of the SLA.

    ``faults`` (model -> (tick, bias)), when given, is passed on as ``build``'s
    ``faults=`` (the R-ROSACE models take it); without, ``build`` is called
    without it, so modules that do not know it keep working.

    Raises:
        ImplementationError: ``build`` is missing, or a model has no implementation.
    """
    build = getattr(module, "build", None)
    if build is None or not callable(build):
        msg = f"models module `{module.__name__}` has no `build(sla, *, scenario=None)` function"
        raise ImplementationError(msg)
    if faults is None:
        impls = dict(build(sla, scenario=scenario))
    else:
        impls = dict(build(sla, scenario=scenario, faults=faults))
    missing = [m for m in sla.model_names if m not in impls]
    if missing:
        msg = "no implementation for model(s) " + ", ".join(f"`{m}`" for m in missing)
        raise ImplementationError(msg)
    for name, impl in impls.items():
        if not isinstance(impl, Implementation):
            msg = f"implementation of `{name}` has no `step(t, inputs)` method"
            raise ImplementationError(msg)
    return impls
