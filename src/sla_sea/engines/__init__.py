"""Execution engines: the in-process executor (the oracle) and the distributed mosaik engine.

Both run the same step of a logical processor (:mod:`.lpstep`); they differ in
how they schedule processors and carry values between them. No module here
imports :mod:`sla_sea.semantics`: the engines are the independent operational
oracle that the property tests compare with it.

``ENGINES`` names each engine's entry point; the mosaik one is imported only
when asked for, because mosaik is an optional dependency.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from sla_sea.engines.inprocess import Run, simulate


def _mosaik(*args: Any, **kwargs: Any) -> Run:
    # Imported on use: the registry must not pull mosaik into the checker path.
    from sla_sea.engines.mosaik_engine import simulate_mosaik  # noqa: PLC0415

    return simulate_mosaik(*args, **kwargs)


#: Engine name -> entry point. ``inprocess`` takes objects (``inprocess.simulate``);
#: ``mosaik`` takes files (``mosaik_engine.simulate_mosaik``).
ENGINES: dict[str, Callable[..., Run]] = {"inprocess": simulate, "mosaik": _mosaik}

__all__ = ["ENGINES"]
