"""Per-step cost of a model run as an FMU against the same model in Python.

Builds R-ROSACE's FMUs (``examples/rrosace-fmi/build_fmus.py``, pythonfmu) into
a temporary folder, then prints, over ``--seconds`` of scenario 1 (default 100 s)
under the centralized mapping, the median wall time over ``--repeat`` runs of the
in-process executor with the Python models and with every model as an FMU, and
the time per model instance of each. Also prints the cost of one
``FmuImplementation.step`` of the plant (set 2 inputs, doStep, get 5 outputs)
against the Python model's ``step``. Run from the repository root:
``python benchmarks/bench_fmu.py [--repeat N] [--seconds S]``.
"""

from __future__ import annotations

import argparse
import importlib.util
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

from sla_sea import load_sea, load_sla
from sla_sea.engines.implementation import build_implementations, load_module
from sla_sea.engines.inprocess import simulate
from sla_sea.fmi.runtime import close_all, with_fmus

ROOT = Path(__file__).resolve().parent.parent
EX = ROOT / "examples" / "rrosace"


def _builder() -> object:
    spec = importlib.util.spec_from_file_location(
        "_bench_build_fmus", ROOT / "examples" / "rrosace-fmi" / "build_fmus.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _median_run(sla: object, sea: object, make: object, duration: int, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        impls = make()  # type: ignore[operator]
        try:
            t0 = time.perf_counter()
            simulate(sla, sea, impls, duration=duration, record=["flight_dynamics.vz"])  # type: ignore[arg-type]
            times.append(time.perf_counter() - t0)
        finally:
            close_all(impls.values())
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=100.0)
    args = parser.parse_args()
    module = load_module(str(EX / "models.py"))
    sla = load_sla(EX / "model.yaml")
    sea = load_sea(EX / "mappings" / "centralized.yaml", sla)
    duration = round(args.seconds * 1000)
    instances = sum(duration // m.period for m in sla.models)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        fmus = {m: str(p) for m, p in _builder().build(Path(tmp)).items()}  # type: ignore[attr-defined]
        build = time.perf_counter() - t0
        print(
            f"python {platform.python_version()} on {platform.machine()}, {args.repeat} runs each"
        )
        print(f"built {len(fmus)} FMUs (pythonfmu) in {build:.2f} s")
        print(
            f"R-ROSACE scenario 1, {args.seconds:g} s logical, {instances} model instances per run"
        )
        py = _median_run(
            sla, sea, lambda: build_implementations(module, sla, scenario=1), duration, args.repeat
        )
        fmu = _median_run(sla, sea, lambda: with_fmus(sla, {}, fmus), duration, args.repeat)
        print(f"  python models  median {py:6.3f} s  {py / instances * 1e6:6.2f} us/instance")
        print(f"  FMUs (fmpy)    median {fmu:6.3f} s  {fmu / instances * 1e6:6.2f} us/instance")
        print(f"  FMU / python   {fmu / py:.1f}x")
        plant = sla.model("flight_dynamics")
        n = 20_000
        inputs = {"delta_e": 0.012009615652468, "T": 41813.92119463}
        for label, make in (
            ("python", lambda: build_implementations(module, sla, scenario=1)),
            (
                "FMU",
                lambda: with_fmus(
                    sla, {}, {"flight_dynamics": fmus["flight_dynamics"]}, only=["flight_dynamics"]
                ),
            ),
        ):
            impl = make()["flight_dynamics"]
            t0 = time.perf_counter()
            for k in range(n):
                impl.step(k * plant.period, inputs)
            dt = time.perf_counter() - t0
            close_all([impl])
            print(f"  flight_dynamics.step, {label:6} {dt / n * 1e6:6.2f} us/step (2 in, 5 out)")


if __name__ == "__main__":
    main()
