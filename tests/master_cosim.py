"""Stamp FMUs in SSP files, run by Ecos, FMPy and libcosim, and the reads each master made.

The stamp FMUs are those of :mod:`tests.stamp_cosim` (a step that starts at
``t`` outputs ``stamp = t`` and forwards on ``fwd{k}`` what it read on
``in{k}``; every output starts at -1). A system here gives each component an
``osp:StepSizeHint`` (or none) and optionally an ``osp:FixedStepAlgorithm``;
:func:`write_ssp` writes it as a folder (``SystemStructure.ssd`` and
``resources/``) and as the same content zipped into an ``.ssp``. Only the
connected inputs are declared as connectors (FMPy mis-wires the others: W411).

Reads are keyed ``(component, input index, step start in ms)``; a value is the
stamp read, in ms, ``None`` for the FMUs' initial -1, or the ``repr`` of any
other value (FMPy's 0.0 at ``t = 0``). The runners:

- :func:`run_ecos`: Ecos's Python API in process (``ecospy``; the route that needs
  neither its ``ecos`` nor its ``proxyfmu`` executables), sampled after every base step;
- :func:`run_fmpy`: ``fmpy.ssp.simulation.simulate_ssp`` from ``t0 = 1 s``, so that its
  0.0 start value differs from every stamp;
- :func:`run_libcosim_ssp`: libcosim's SSP loader through libcosimpy.
"""

from __future__ import annotations

import ctypes
import os
import random
import shutil
import sys
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

from tests.stamp_cosim import VARIANTS, Connection

Value = int | str | None
Reads = dict[tuple[str, int, int], Value]


@dataclass(frozen=True)
class HintSystem:
    """Components (name -> ``osp:StepSizeHint`` in ms, None: no hint) and connections."""

    hints: Mapping[str, int | None]
    connections: tuple[Connection, ...]
    #: ``osp:FixedStepAlgorithm baseStepSize`` in ms (None: no algorithm annotation).
    base: int | None = None
    name: str = "stamps"

    def input_count(self, comp: str) -> int:
        return max([c.k + 1 for c in self.connections if c.consumer == comp], default=0)

    def variant(self, comp: str) -> int:
        return next(n for n in VARIANTS if n >= self.input_count(comp))


def _seconds(ms: int) -> str:
    """``70`` -> ``"0.07"``: the decimal text a tool writes."""
    return repr(ms / 1000)


def ssd_xml(system: HintSystem) -> str:
    """``SystemStructure.ssd`` (SSP 1.0) of ``system``; FMUs under ``resources/``."""
    comps = []
    for comp, hint in system.hints.items():
        n = system.variant(comp)
        fed = sorted(c.k for c in system.connections if c.consumer == comp)
        connectors = [
            f'<ssd:Connector name="in{k}" kind="input"><ssc:Real/></ssd:Connector>' for k in fed
        ]
        connectors += [
            f'<ssd:Connector name="{o}" kind="output"><ssc:Real/></ssd:Connector>'
            for o in ("stamp", *(f"fwd{k}" for k in range(n)))
        ]
        annotation = ""
        if hint is not None:
            annotation = (
                '<ssd:Annotations><ssc:Annotation type="com.opensimulationplatform">'
                f'<osp:StepSizeHint value="{_seconds(hint)}"/></ssc:Annotation></ssd:Annotations>'
            )
        comps.append(
            f'    <ssd:Component name="{comp}" source="resources/Stamp{n}.fmu">'
            f"<ssd:Connectors>{''.join(connectors)}</ssd:Connectors>{annotation}</ssd:Component>"
        )
    conns = [
        f'    <ssd:Connection startElement="{c.producer}" startConnector="{c.output}"'
        f' endElement="{c.consumer}" endConnector="in{c.k}"/>'
        for c in system.connections
    ]
    experiment = ""
    if system.base is not None:
        experiment = (
            "  <ssd:DefaultExperiment><ssd:Annotations><ssc:Annotation"
            ' type="com.opensimulationplatform"><osp:Algorithm><osp:FixedStepAlgorithm'
            f' baseStepSize="{_seconds(system.base)}"/></osp:Algorithm></ssc:Annotation>'
            "</ssd:Annotations></ssd:DefaultExperiment>\n"
        )
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<ssd:SystemStructureDescription version="1.0" name="{system.name}"\n'
        '  xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"\n'
        '  xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"\n'
        '  xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations">\n'
        f'  <ssd:System name="{system.name}">\n'
        "  <ssd:Elements>\n" + "\n".join(comps) + "\n  </ssd:Elements>\n"
        "  <ssd:Connections>\n" + "\n".join(conns) + "\n  </ssd:Connections>\n"
        "  </ssd:System>\n" + experiment + "</ssd:SystemStructureDescription>\n"
    )


def write_ssp(system: HintSystem, folder: Path, fmus: Mapping[int, Path]) -> tuple[Path, Path]:
    """``folder/system/`` (the SSD and ``resources/``) and ``folder/system.ssp`` (zipped)."""
    tree = folder / "system"
    if tree.exists():
        shutil.rmtree(tree)
    (tree / "resources").mkdir(parents=True)
    xml = ssd_xml(system)
    (tree / "SystemStructure.ssd").write_text(xml)
    used = sorted({system.variant(c) for c in system.hints})
    for n in used:
        shutil.copy(fmus[n], tree / "resources" / f"Stamp{n}.fmu")
    archive = folder / "system.ssp"
    with zipfile.ZipFile(archive, "w") as z:
        z.writestr("SystemStructure.ssd", xml)
        for n in used:
            z.write(fmus[n], f"resources/Stamp{n}.fmu")
    return tree, archive


def random_hint_system(
    rng: random.Random, hints: tuple[int | None, ...], *, base: int | None, max_comps: int = 5
) -> HintSystem:
    """2..``max_comps`` components with hints drawn from ``hints``; 0-4 inputs each, fed by
    ``stamp`` or a forwarded read of any component (itself included), cycles allowed."""
    names = [f"s{i}" for i in range(rng.randint(2, max_comps))]
    conns: list[Connection] = []
    for consumer in names:
        for k in range(rng.randint(0, 4)):
            producer = rng.choice(names)
            output = "stamp" if rng.random() < 0.6 else f"fwd{rng.randint(0, 3)}"
            conns.append(Connection(producer, output, consumer, k))
    if not conns:
        conns.append(Connection(names[0], "stamp", names[1], 0))
    # A forwarded output must exist: fwd{j} of a component with fewer inputs forwards -1.
    return HintSystem({n: rng.choice(hints) for n in names}, tuple(conns), base=base)


def _value(v: float, start: float) -> Value:
    if v == -1.0:
        return None
    if v < start:
        return repr(v)
    return round((v - start) * 1000)


# --- the prediction: the imported SLA and SEA, read by sla_sea's read rule ------------


def predict(system: HintSystem, sla: Any, sea: Any, duration: int) -> Reads:
    """Every read the master must make, from ``read_rule`` under ``sea`` and the SLA's
    initial values, multi-hop through ``fwd`` (steps ending after ``duration`` left out)."""
    from sla_sea.semantics.readrule import read_rule

    feeding = {(c.consumer, c.k): c for c in system.connections}
    rules = {(df.consumer, df.input): (df, read_rule(sla, sea, df)) for df in sla.dataflows}
    memo: dict[tuple[str, int, int], Value] = {}

    def read(comp: str, k: int, t: int) -> Value:
        key = (comp, k, t)
        if key not in memo:
            conn = feeding.get((comp, k))
            if conn is None:
                memo[key] = None  # not connected: the FMU's own -1
            else:
                df, rule = rules[(comp, f"in{k}")]
                src = rule.read(t)
                if src is None:
                    initial = sla.initial_value(df)
                    memo[key] = None if initial is None else repr(float(initial))
                elif conn.output == "stamp":
                    memo[key] = src
                else:
                    memo[key] = read(conn.producer, int(conn.output[3:]), src)
        return memo[key]

    out: Reads = {}
    for comp in system.hints:
        period = sla.model(comp).period
        for t in range(0, duration - period + 1, period):
            for k in range(system.input_count(comp)):
                out[(comp, k, t)] = read(comp, k, t)
    return out


def seen_within(seen: Reads, sla: Any, duration: int) -> Reads:
    """The reads of steps that end by ``duration`` (a master may run one step more)."""
    return {k: v for k, v in seen.items() if k[2] + sla.model(k[0]).period <= duration}


def differences(expected: Reads, seen: Reads, master: str) -> list[str]:
    """Up to five disagreements, worded."""
    lines = []
    for key in sorted(set(expected) | set(seen), key=str):
        e, s = expected.get(key, "absent"), seen.get(key, "absent")
        if e != s:
            lines.append(f"{key[0]}.in{key[1]} at {key[2]} ms: predicted {e}, {master} {s}")
            if len(lines) == 5:
                break
    return lines


# --- Ecos ---------------------------------------------------------------------------


def ecos_unavailable() -> str | None:
    """Why Ecos cannot run here, or None. Loads ``libtbb`` first, as ``ecospy`` needs it."""
    if not (sys.platform.startswith("linux") or sys.platform == "win32"):
        return f"ecospy ships binaries for Linux and Windows only, not {sys.platform}"
    try:
        metadata.version("ecospy")
    except metadata.PackageNotFoundError:
        return "ecospy is not installed (pip install 'sla_sea[cosim-ecos]')"
    if sys.platform.startswith("linux"):
        tbb = _libtbb()
        if tbb is None:
            return "libtbb.so.12 not found: pip install tbb"
        # libecosc.so needs libtbb.so.12 and has no RPATH to the tbb wheel's folder; an
        # already loaded soname satisfies it (LD_LIBRARY_PATH is read only at start-up).
        ctypes.CDLL(str(tbb), mode=ctypes.RTLD_GLOBAL)
    from ecospy import EcosLib

    # Ecos logs every rounded hint (W406 says it in the report); its errors still show.
    EcosLib.set_log_level("err")
    return None


def _libtbb() -> Path | None:
    for f in metadata.files("tbb") or ():
        if f.name == "libtbb.so.12":
            return Path(str(f.locate())).resolve()
    candidate = Path(sys.prefix) / "lib" / "libtbb.so.12"
    return candidate if candidate.exists() else None


def run_ecos(ssp: Path, system: HintSystem, base: int, duration: int, tmp: Path) -> Reads:
    """Run ``ssp`` in Ecos in process at base step ``base`` ms for ``duration`` ms.

    Ecos unzips an ``.ssp`` and its FMUs under ``$TMPDIR`` and leaves the archive's
    folder behind: ``tmp`` is its own ``TMPDIR`` for the run.
    """
    from ecospy import EcosSimulation, SimulationListener

    tmp.mkdir(parents=True, exist_ok=True)
    previous = os.environ.get("TMPDIR")
    os.environ["TMPDIR"] = str(tmp)
    try:
        sim = EcosSimulation(ssp_path=str(ssp), step_size=base / 1000)
        names = {
            c: ["stamp", *(f"fwd{k}" for k in range(system.input_count(c)))] for c in system.hints
        }
        reads: Reads = {}

        def sample() -> None:
            for comp, variables in names.items():
                values = [sim.get_real(f"{comp}::{v}") for v in variables]
                t = _value(values[0], 0.0)
                if isinstance(t, int):
                    for k, v in enumerate(values[1:]):
                        reads[(comp, k, t)] = _value(v, 0.0)

        class Sampler(SimulationListener):  # type: ignore[misc]
            def post(self, info: Any) -> None:
                sample()

        sim.add_listener("reads", Sampler())
        sim.init()
        sample()
        sim.step(duration // base)
        sim.terminate()
        sim.free()
    finally:
        if previous is None:
            del os.environ["TMPDIR"]
        else:
            os.environ["TMPDIR"] = previous
    return reads


# --- FMPy ---------------------------------------------------------------------------

#: FMPy's start time: its 0.0 start value must not look like the stamp of a step at 0.
FMPY_START = 1.0


def run_fmpy(ssp: Path, system: HintSystem, step: int, duration: int) -> Reads:
    """``simulate_ssp(ssp, step_size=step ms)`` for ``duration`` ms from ``FMPY_START``."""
    from fmpy.ssp.simulation import simulate_ssp

    result = simulate_ssp(
        str(ssp),
        start_time=FMPY_START,
        stop_time=FMPY_START + duration / 1000,
        step_size=step / 1000,
    )
    columns = set(result.dtype.names)
    reads: Reads = {}
    for row in result:
        for comp in system.hints:
            t = _value(float(row[f"{comp}.stamp"]), FMPY_START)
            if not isinstance(t, int):
                continue
            for k in range(system.input_count(comp)):
                if f"{comp}.fwd{k}" in columns:
                    reads[(comp, k, t)] = _value(float(row[f"{comp}.fwd{k}"]), FMPY_START)
    return reads


# --- libcosim (its SSP loader) ---------------------------------------------------------


def run_libcosim_ssp(tree: Path, system: HintSystem, base: int, duration: int) -> Reads:
    """libcosim's SSP loader on the folder ``tree``, sampled after every base step."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(str(tree))
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    index = {i.name.decode(): i.index for i in ex.slave_infos()}
    refs: dict[str, list[int]] = {}
    for comp, i in index.items():
        by_name = {v.name.decode(): v.reference for v in ex.slave_variables(i)}
        refs[comp] = [
            by_name["stamp"],
            *(by_name[f"fwd{k}"] for k in range(system.input_count(comp))),
        ]
    reads: Reads = {}
    for _ in range(duration // base):
        ex.step(1)
        for comp, r in refs.items():
            values = observer.last_real_values(index[comp], r)
            t = _value(values[0], 0.0)
            if isinstance(t, int):
                for k, v in enumerate(values[1:]):
                    reads[(comp, k, t)] = _value(v, 0.0)
    return reads
