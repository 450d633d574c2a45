"""Models that fail on purpose, for the fault tests of both engines.

The scenario picks the fault of model ``C``, from its step at ``FAULT_AT`` on:

1. it raises ``ValueError`` (the user's bug);
2. it hangs for ever (a real hang: it sleeps, in a loop);
3. it kills its own process with SIGKILL;
4. no fault, but the processor process takes ``SLOW_EXIT`` s to exit (its
   interpreter is slow to shut down, as on a busy machine);
5. it blocks, so that the test can kill a process from outside;
6. ``build`` itself raises (before any step).

A process that reaches a fault, and model ``B`` at its first step, write their
process id to ``$SLA_SEA_TEST_MARKERS/<model>.pid`` when that variable is set,
so that a test knows whom to signal and when.
"""

from __future__ import annotations

import atexit
import os
import signal
import sys
import time
from collections.abc import Mapping
from pathlib import Path

from sla_sea.engines.implementation import Implementation
from sla_sea.model import Sla, Value

FAULT_AT = 50
SLOW_EXIT = 1.5
RAISES, HANGS, KILLS, SLOW, BLOCKS, BUILD = 1, 2, 3, 4, 5, 6


def mark(name: str) -> None:
    folder = os.environ.get("SLA_SEA_TEST_MARKERS")
    if folder:
        path = Path(folder) / f"{name}.pid"
        path.with_suffix(".tmp").write_text(str(os.getpid()), encoding="utf-8")
        path.with_suffix(".tmp").replace(path)


def hang() -> None:
    while True:
        time.sleep(60)


class Plain:
    def __init__(self, name: str, outputs: tuple[str, ...]) -> None:
        self.name = name
        self.outputs = outputs

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        if self.name == "B" and t == 0:
            mark("B")
        return dict.fromkeys(self.outputs, float(t) + sum(float(v) for v in inputs.values()))  # type: ignore[arg-type]


class Faulty(Plain):
    def __init__(self, name: str, outputs: tuple[str, ...], fault: int) -> None:
        super().__init__(name, outputs)
        self.fault = fault

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        if t >= FAULT_AT:
            if self.fault == RAISES:
                raise ValueError("negative altitude")
            if self.fault in (HANGS, BLOCKS):
                mark(self.name)
                hang()
            if self.fault == KILLS:
                os.kill(os.getpid(), signal.SIGKILL)
        return super().step(t, inputs)


def _in_processor_process() -> bool:
    return sys.argv[0].endswith("mosaik_processor.py")


def build(sla: Sla, *, scenario: int | None = None) -> dict[str, Implementation]:
    if scenario == BUILD:
        raise ValueError(f"no such scenario: {scenario}")
    if scenario == SLOW and _in_processor_process():
        atexit.register(time.sleep, SLOW_EXIT)
    impls: dict[str, Implementation] = {}
    for m in sla.models:
        if m.name == "C" and scenario in (RAISES, HANGS, KILLS, BLOCKS):
            impls[m.name] = Faulty(m.name, m.output_names, scenario)
        else:
            impls[m.name] = Plain(m.name, m.output_names)
    return impls
