"""What travels between the mosaik orchestrator and its processor processes.

A system is sent to each process as plain JSON (:func:`system_spec`), and
every value crosses as JSON too, and so does the user's failure in a
processor (:class:`ReportedError`: a traceback cannot cross); this module
holds both directions, and the naming of the mosaik attributes, so that the
two sides cannot drift apart.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from sla_sea.diagnostics import LoadError
from sla_sea.engines.faults import ModelError, user_place
from sla_sea.engines.implementation import ImplementationError
from sla_sea.model import Dataflow, Model, Port, Processor, Sea, Sla, Value


class ReportedError(Exception):
    """The user's failure in a processor, as data the orchestrator reads (``str`` is JSON).

    mosaik sends a simulator's exception as its type name and text; a traceback
    cannot cross, so the place in the user's code is taken in the processor.
    """

    def __init__(self, data: Mapping[str, Any]) -> None:
        super().__init__(json.dumps(dict(data)))


class ProcessorInternalError(Exception):
    """A processor process raised an error that is not the user's: a bug of ``sla_sea``."""


def reported(exc: Exception) -> ReportedError | None:
    """Processor side: the failure to report for ``exc``, or None for a bug of ``sla_sea``."""
    if isinstance(exc, ModelError):
        return ReportedError(exc.to_wire())
    if isinstance(exc, ImplementationError | LoadError | OSError):
        return ReportedError({"kind": "input", "message": str(exc)})
    if user_place(exc.__traceback__, libraries=False) is not None:
        # Raised by the models module's code, e.g. its `build`.
        return ReportedError(ModelError.of(exc).to_wire())
    return None


def received(processor: str, error_type: str, text: str) -> Exception:
    """Orchestrator side: what a processor's exception (type name, text) means."""
    if error_type == ReportedError.__name__:
        data = json.loads(text)
        if data.get("kind") == "model":
            return ModelError.from_wire(data)
        return ImplementationError(str(data.get("message", "")))
    return ProcessorInternalError(f"processor `{processor}` raised {error_type}: {text}")


def attr_name(key: str, model: str, port: str) -> str:
    """The mosaik attribute of ``model.port`` in system ``key``."""
    return f"{key}/{model}.{port}"


def decode_value(v: Any) -> Value:
    """JSON turns tuples into lists; give them back their type."""
    if isinstance(v, list):
        return tuple(v)
    return v  # type: ignore[no-any-return]


def system_spec(sla: Sla, sea: Sea) -> dict[str, Any]:
    """The part of an SLA/SEA that execution needs, as JSON-able data."""
    return {
        "name": sla.name,
        "time_unit": sla.time_unit,
        "models": [
            {
                "name": m.name,
                "period": m.period,
                "offset": m.offset,
                "inputs": list(m.input_names),
                "outputs": list(m.output_names),
                "initial": dict(m.initial),
            }
            for m in sla.models
        ],
        "dataflows": [[d.producer, d.output, d.consumer, d.input] for d in sla.dataflows],
        "processors": [
            {"name": p.name, "order": list(p.order), "timestep": p.timestep, "phase": p.phase}
            for p in sea.processors
        ],
        "exchange": sea.exchange,
    }


def system_from_spec(spec: Mapping[str, Any]) -> tuple[Sla, Sea]:
    """Inverse of :func:`system_spec` (constraints are not carried: execution ignores them)."""
    models = tuple(
        Model(
            m["name"],
            int(m["period"]),
            int(m["offset"]),
            inputs=tuple(Port(p) for p in m["inputs"]),
            outputs=tuple(Port(p) for p in m["outputs"]),
            initial=MappingProxyType({k: decode_value(v) for k, v in m["initial"].items()}),
        )
        for m in spec["models"]
    )
    dataflows = tuple(Dataflow(*d) for d in spec["dataflows"])
    sla = Sla(spec["name"], spec["time_unit"], models, dataflows)
    sea = Sea(
        spec["name"],
        tuple(
            Processor(
                p["name"], tuple(p["order"]), int(p["timestep"]), phase=int(p.get("phase", 0))
            )
            for p in spec["processors"]
        ),
        exchange=str(spec.get("exchange", "every-step")),
    )
    return sla, sea
