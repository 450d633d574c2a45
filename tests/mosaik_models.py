"""Test implementations for the mosaik engine: outputs that reveal what was read.

Every model outputs, on every declared port, its own instant plus a bounded
digest of its inputs, so a trace differs as soon as one read differs.
"""

from __future__ import annotations

from collections.abc import Mapping

from sla_sea.engines.implementation import Implementation
from sla_sea.model import Sla, Value


class Digest:
    """Outputs ``t + (sum of inputs mod 997) / 1000`` on each of its ports."""

    def __init__(self, outputs: tuple[str, ...]) -> None:
        self.outputs = outputs

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        s = 0.0
        for v in inputs.values():
            s += float(v) if not isinstance(v, tuple) else float(sum(v))
        out = float(t) + (s % 997.0) / 1000.0
        return dict.fromkeys(self.outputs, out)


def build(sla: Sla, *, scenario: int | None = None) -> dict[str, Implementation]:
    return {m.name: Digest(m.output_names) for m in sla.models}
