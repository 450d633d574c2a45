"""Stamp FMUs, OSP-IS configurations and libcosim runs for the prediction tests.

A *stamp* FMU (built here with pythonfmu) has inputs ``in0..in{N-1}`` and outputs
``stamp`` and ``fwd0..fwd{N-1}``: a step that starts at ``t`` outputs
``stamp = t`` and forwards, on ``fwd{k}``, what it read on ``in{k}``. Every
output starts at -1 ("no step yet"), so libcosim's results show, for every read
of every simulator, which producer step it saw, and, through ``fwd``, which
step of the producer's own producer, and so on: the provenance of whole paths.

Times are integers in milliseconds on both sides: the configurations use a 1 ms
base step and write step sizes as exact decimals.
"""

from __future__ import annotations

import os
import random
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: Input counts of the FMU variants (simulators with more inputs use the larger one).
VARIANTS = (4, 12)

STAMP_SOURCE = '''from pythonfmu import Fmi2Causality, Fmi2Slave, Real

N = {n}


class Stamp{n}(Fmi2Slave):
    """Outputs the start time of its step; forwards what it read."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.stamp = -1.0
        for k in range(N):
            setattr(self, f"in{{k}}", -1.0)
            setattr(self, f"fwd{{k}}", -1.0)
            self.register_variable(Real(f"in{{k}}", causality=Fmi2Causality.input))
        self.register_variable(Real("stamp", causality=Fmi2Causality.output))
        for k in range(N):
            self.register_variable(Real(f"fwd{{k}}", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        self.stamp = current_time
        for k in range(N):
            setattr(self, f"fwd{{k}}", getattr(self, f"in{{k}}"))
        return True
'''


def build_stamp_fmus(out: Path) -> dict[int, Path]:
    """Build ``Stamp4.fmu`` and ``Stamp12.fmu`` into ``out``; input count -> file."""
    from pythonfmu.builder import FmuBuilder

    out.mkdir(parents=True, exist_ok=True)
    stage = out / "src"
    stage.mkdir(exist_ok=True)
    built: dict[int, Path] = {}
    for n in VARIANTS:
        script = stage / f"Stamp{n}.py"
        script.write_text(STAMP_SOURCE.format(n=n))
        sys.path.insert(0, str(stage))
        try:
            FmuBuilder.build_FMU(script, dest=out / f"Stamp{n}.fmu")
        finally:
            sys.path.remove(str(stage))
        built[n] = out / f"Stamp{n}.fmu"
    return built


@dataclass(frozen=True)
class Connection:
    """``producer.output -> consumer.in{k}``; ``output`` is ``stamp`` or ``fwd{j}``."""

    producer: str
    output: str
    consumer: str
    k: int


@dataclass(frozen=True)
class StampSystem:
    """Simulators (name -> step size in ms) and their connections."""

    steps: Mapping[str, int]
    connections: tuple[Connection, ...]
    name: str = "stamps"
    inputs: Mapping[str, int] = field(default_factory=dict)
    #: Simulator -> {input: start value}, written as OSP-IS ``InitialValues``.
    initial: Mapping[str, Mapping[str, float]] = field(default_factory=dict)

    def input_count(self, sim: str) -> int:
        used = [c.k + 1 for c in self.connections if c.consumer == sim]
        return max([self.inputs.get(sim, 0), *used], default=0)

    def variant(self, sim: str) -> int:
        need = self.input_count(sim)
        return next(n for n in VARIANTS if n >= need)


def osp_xml(system: StampSystem, folder: Path, fmus: Mapping[int, Path]) -> str:
    """The ``OspSystemStructure.xml`` of ``system``, its sources relative to ``folder``."""
    sims = []
    for name, step in system.steps.items():
        source = os.path.relpath(fmus[system.variant(name)], folder)
        head = f'    <Simulator name="{name}" source="{source}" stepSize="{step / 1000}"'
        starts = system.initial.get(name, {})
        if not starts:
            sims.append(head + "/>")
            continue
        values = "".join(
            f'        <InitialValue variable="{var}"><Real value="{v!r}"/></InitialValue>\n'
            for var, v in starts.items()
        )
        sims.append(
            f"{head}>\n      <InitialValues>\n{values}      </InitialValues>\n    </Simulator>"
        )
    conns = [
        "    <VariableConnection>\n"
        f'      <Variable simulator="{c.producer}" name="{c.output}"/>\n'
        f'      <Variable simulator="{c.consumer}" name="in{c.k}"/>\n'
        "    </VariableConnection>"
        for c in system.connections
    ]
    return (
        '<?xml version="1.0" encoding="utf-8"?>\n'
        '<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure"'
        ' version="0.1">\n'
        "  <StartTime>0.0</StartTime>\n"
        "  <BaseStepSize>0.001</BaseStepSize>\n"
        "  <Algorithm>fixedStep</Algorithm>\n"
        "  <Simulators>\n" + "\n".join(sims) + "\n  </Simulators>\n"
        "  <Connections>\n" + "\n".join(conns) + "\n  </Connections>\n"
        "</OspSystemStructure>\n"
    )


def write_osp(system: StampSystem, folder: Path, fmus: Mapping[int, Path]) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "OspSystemStructure.xml"
    path.write_text(osp_xml(system, folder, fmus))
    return path


#: (consumer, input index, consumer step start in ms) -> the value read, in ms (None: -1).
Reads = dict[tuple[str, int, int], int | None]


def _ms(v: float) -> int | None:
    return None if v < 0 else round(v * 1000)


def run_libcosim(folder: Path, system: StampSystem, duration: int, base: int = 1) -> Reads:
    """Run ``folder``'s configuration in libcosim for ``duration`` ms; every read it made.

    ``base``: the configuration's ``BaseStepSize`` in ms (one libcosim step each).
    """
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_osp_config_file(str(folder))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    index = {i.name.decode(): i.index for i in ex.slave_infos()}
    refs: dict[str, list[int]] = {}
    for sim, i in index.items():
        by_name = {v.name.decode(): v.reference for v in ex.slave_variables(i)}
        n = system.input_count(sim)
        refs[sim] = [by_name["stamp"], *(by_name[f"fwd{k}"] for k in range(n))]
    reads: Reads = {}
    for _ in range(duration // base):
        ex.step(1)
        for sim, r in refs.items():
            values = obs.last_real_values(index[sim], r)
            t = _ms(values[0])
            if t is None:
                continue
            for k, v in enumerate(values[1:]):
                reads[(sim, k, t)] = _ms(v)
    # A step is seen once it has ended: drop steps that end after `duration`.
    return {key: v for key, v in reads.items() if key[2] + system.steps[key[0]] <= duration}


def predict(system: StampSystem, sla: Any, sea: Any, duration: int) -> Reads:
    """What libcosim's stamps must show, from ``sla_sea.semantics.readrule`` for ``sea``.

    ``fwd{j}`` of a producer step carries what that step read: the prediction
    follows paths recursively, so multi-hop provenance is predicted too.
    """
    from sla_sea.semantics.readrule import read_rule

    feeding = {(c.consumer, c.k): c for c in system.connections}
    rules = {(df.consumer, df.input): read_rule(sla, sea, df) for df in sla.dataflows}
    memo: dict[tuple[str, int, int], int | None] = {}

    def read(sim: str, k: int, t: int) -> int | None:
        key = (sim, k, t)
        if key not in memo:
            conn = feeding.get((sim, k))
            if conn is None:
                memo[key] = None
            else:
                src = rules[(sim, f"in{k}")].read(t)
                if src is None:
                    memo[key] = None
                elif conn.output == "stamp":
                    memo[key] = src
                else:
                    memo[key] = read(conn.producer, int(conn.output[3:]), src)
        return memo[key]

    out: Reads = {}
    for sim, step in system.steps.items():
        for t in range(0, duration - step + 1, step):
            for k in range(system.input_count(sim)):
                out[(sim, k, t)] = read(sim, k, t)
    return out


def random_system(rng: random.Random, *, max_sims: int = 6, max_multiple: int = 6) -> StampSystem:
    """Random multi-rate system: step sizes random multiples of 1 ms, cycles, fan-in/out."""
    n = rng.randint(2, max_sims)
    names = [f"s{i}" for i in range(n)]
    steps = {s: rng.randint(1, max_multiple) for s in names}
    conns: list[Connection] = []
    for consumer in names:
        for k in range(rng.randint(0, 4)):
            producer = rng.choice(names)  # itself included: a self-loop
            output = "stamp" if rng.random() < 0.6 else f"fwd{rng.randint(0, 3)}"
            conns.append(Connection(producer, output, consumer, k))
    if not conns:
        conns.append(Connection(names[0], "stamp", names[1], 0))
    # Forwarded inputs that nobody feeds forward -1: keep them, they test initial values.
    inputs = dict.fromkeys(names, 4)
    return StampSystem(steps, tuple(conns), inputs=inputs)


def duration_for(system: StampSystem) -> int:
    """Long enough for every periodic pattern to show twice after the warm-up."""
    from math import lcm

    h = 1
    for s in system.steps.values():
        h = lcm(h, s)
    return 3 * h + 2 * max(system.steps.values()) * (len(system.steps) + 1)


def first_difference(expected: Reads, seen: Reads) -> Sequence[str]:
    """Up to five disagreements, worded, for an assertion message."""
    lines: list[str] = []
    for key in sorted(set(expected) | set(seen)):
        e, s = expected.get(key, "absent"), seen.get(key, "absent")
        if e != s:
            lines.append(f"{key[0]}.in{key[1]} at {key[2]} ms: predicted {e}, libcosim {s}")
            if len(lines) == 5:
                break
    return lines


def one_processor_each(system: StampSystem) -> tuple[Any, Any]:
    """The SLA and the SEA "one logical processor per simulator, timestep = step size"."""
    from sla_sea.model import Dataflow, Model, Port, Processor, Sea, Sla

    models = tuple(
        Model(
            sim,
            step,
            0,
            inputs=tuple(Port(f"in{k}") for k in range(system.input_count(sim))),
            outputs=tuple(Port(p) for p in ("stamp", *(f"fwd{k}" for k in range(4)))),
        )
        for sim, step in system.steps.items()
    )
    flows = tuple(
        Dataflow(c.producer, c.output, c.consumer, f"in{c.k}") for c in system.connections
    )
    sla = Sla(system.name, "ms", models, flows)
    sea = Sea(system.name, tuple(Processor(f"lp_{s}", (s,), st) for s, st in system.steps.items()))
    return sla, sea
