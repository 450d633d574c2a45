"""FMUs as model implementations (``sla_sea.fmi.runtime``, ``sla simulate --fmus``).

Laws:
- an FMI 2.0 and an FMI 3.0 FMU run one ``doStep(t, period)`` per instance, see
  the inputs set for that instance, get their start values, and return outputs
  of every type (hand-worked values below);
- R-ROSACE as FMUs (built from the Python models) gives the Python models'
  traces, every output at every 5 ms sample, bit for bit (no tolerance: every
  value crosses FMI as an IEEE double, integer or boolean, and the FMU rounds the
  communication point back to the same integer tick), under every mapping,
  in-process and on mosaik;
- every FMU instance is freed and its extracted files removed, also when the run
  is interrupted (Ctrl-C);
- without fmpy, one line names the extra and the exit code is 2.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("fmpy")

from sla_sea.cli import main as cli_main
from sla_sea.engines.implementation import ImplementationError, build_implementations, load_module
from sla_sea.engines.inprocess import Run, simulate
from sla_sea.fmi.runtime import FmuImplementation, close_all, find_fmus, with_fmus
from sla_sea.loader import load_sea, load_sla
from sla_sea.model import Dataflow, Model, Port, Processor, Sea, Sla, Value

ROOT = Path(__file__).resolve().parents[1]
EX = ROOT / "examples" / "rrosace"
MAPPINGS = sorted((EX / "mappings").glob("*.yaml"))

AFFINE2 = """from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real


class Affine2(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u, self.k, self.y, self.n, self.pos = 0.0, 2.0, 0.0, 0, False
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(
            Real("k", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable)
        )
        self.register_variable(Real("y", causality=Fmi2Causality.output))
        self.register_variable(
            Integer("n", causality=Fmi2Causality.output, variability=Fmi2Variability.discrete)
        )
        self.register_variable(
            Boolean("pos", causality=Fmi2Causality.output, variability=Fmi2Variability.discrete)
        )

    def do_step(self, current_time, step_size):
        self.y = self.k * self.u + round(current_time * 1000)
        self.n += 1
        self.pos = self.u > 0
        return True
"""

AFFINE3 = """from pythonfmu3 import (
    Boolean, Float64, Fmi3Causality, Fmi3Slave, Fmi3Variability, Int32,
)


class Affine3(Fmi3Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.time, self.u, self.k, self.y, self.n, self.pos = 0.0, 0.0, 2.0, 0.0, 0, False
        self.register_variable(
            Float64("time", causality=Fmi3Causality.independent,
                    variability=Fmi3Variability.continuous)
        )
        self.register_variable(Float64("u", causality=Fmi3Causality.input))
        self.register_variable(
            Float64("k", causality=Fmi3Causality.parameter, variability=Fmi3Variability.tunable)
        )
        self.register_variable(Float64("y", causality=Fmi3Causality.output))
        self.register_variable(
            Int32("n", causality=Fmi3Causality.output, variability=Fmi3Variability.discrete)
        )
        self.register_variable(
            Boolean("pos", causality=Fmi3Causality.output, variability=Fmi3Variability.discrete)
        )

    def do_step(self, current_time, step_size):
        self.y = self.k * self.u + round(current_time * 1000)
        self.n += 1
        self.pos = self.u > 0
        return True
"""


FAILING2 = """from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class Failing2(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u, self.y = 0.0, 0.0
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        if current_time >= 0.01:
            raise RuntimeError("broken at 10 ms")
        self.y = self.u
        return True
"""


@pytest.fixture(scope="module")
def affine_fmus(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """``Affine2.fmu`` (FMI 2.0, pythonfmu) and ``Affine3.fmu`` (FMI 3.0, pythonfmu3)."""
    out = tmp_path_factory.mktemp("affine")
    built: dict[str, Path] = {}
    for version, source in (("2", AFFINE2), ("3", AFFINE3), ("failing", FAILING2)):
        package = "pythonfmu3" if version == "3" else "pythonfmu"
        builder = pytest.importorskip(f"{package}.builder")
        stem = "Failing2" if version == "failing" else f"Affine{version}"
        script = out / f"{stem}.py"
        script.write_text(source)
        sys.path.insert(0, str(out))
        try:
            # pythonfmu3 takes dest as a folder only: name the FMU after its class.
            builder.FmuBuilder.build_FMU(script, dest=out)
        finally:
            sys.path.remove(str(out))
        built[version] = out / f"{stem}.fmu"
    return built


class Ramp:
    """Python source: ``u = t / 10`` at each instance."""

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        return {"u": t / 10}


def _affine_system(fmu_model: str) -> tuple[Sla, Sea]:
    models = (
        Model("src", 10, 0, outputs=(Port("u"),)),
        Model(fmu_model, 10, 0, inputs=(Port("u"),), outputs=(Port("y"), Port("n"), Port("pos"))),
    )
    sla = Sla("affine", "ms", models, (Dataflow("src", "u", fmu_model, "u"),))
    return sla, Sea("one", (Processor("lp", ("src", fmu_model), 10),))


class TestAdapter:
    """One doStep per instance, inputs of that instance, start values, every type."""

    @pytest.mark.parametrize("version", ["2", "3"])
    def test_hand_worked_steps(self, affine_fmus: dict[str, Path], version: str) -> None:
        """k = 3 (start value over the FMU's 2); src before the FMU: same-step reads.

        At t = 0, 10, 20 ms: u = 0, 1, 2, so y = 3u + t = 0, 13, 26; n counts the
        doSteps (1, 2, 3: one per instance); pos = u > 0.
        """
        name = f"Affine{version}"
        sla, sea = _affine_system(name)
        impl = FmuImplementation(
            affine_fmus[version], sla.model(name), ticks_per_second=1000, start_values={"k": 3}
        )
        assert impl.fmi_version.startswith(version)
        try:
            run = simulate(
                sla,
                sea,
                {"src": Ramp(), name: impl},
                duration=30,
                record=[f"{name}.y", f"{name}.n", f"{name}.pos"],
            )
        finally:
            impl.close()
        assert run.traces == {
            f"{name}.y": [0.0, 13.0, 26.0],
            f"{name}.n": [1, 2, 3],
            f"{name}.pos": [False, True, True],
        }

    def test_close_is_idempotent_and_removes_files(self, affine_fmus: dict[str, Path]) -> None:
        sla, _ = _affine_system("Affine2")
        impl = FmuImplementation(affine_fmus["2"], sla.model("Affine2"), ticks_per_second=1000)
        extracted = Path(impl._dir or "")
        assert extracted.is_dir()
        impl.close()
        impl.close()
        assert not extracted.exists()
        with pytest.raises(ImplementationError, match="closed"):
            impl.step(0, {"u": 1.0})

    def test_failing_fmu_is_reported_and_freed(self, affine_fmus: dict[str, Path]) -> None:
        """A step that raises inside the FMU: one error naming the instant, no crash on close."""
        model = Model("Failing2", 10, 0, inputs=(Port("u"),), outputs=(Port("y"),))
        impl = FmuImplementation(affine_fmus["failing"], model, ticks_per_second=1000)
        extracted = Path(impl._dir or "")
        assert impl.step(0, {"u": 2.0}) == {"y": 2.0}
        with pytest.raises(ImplementationError, match=r"Failing2.fmu` failed at t=10"):
            impl.step(10, {"u": 3.0})
        impl.close()
        assert not extracted.exists()

    def test_port_missing_in_fmu(self, affine_fmus: dict[str, Path]) -> None:
        model = Model("Affine2", 10, 0, inputs=(Port("v"),), outputs=(Port("y"),))
        with pytest.raises(ImplementationError, match="no input `v`"):
            FmuImplementation(affine_fmus["2"], model, ticks_per_second=1000)

    def test_unknown_start_value(self, affine_fmus: dict[str, Path]) -> None:
        sla, _ = _affine_system("Affine2")
        with pytest.raises(ImplementationError, match="no input or parameter `q`"):
            FmuImplementation(
                affine_fmus["2"], sla.model("Affine2"), ticks_per_second=1000, start_values={"q": 1}
            )

    def test_find_fmus(self, affine_fmus: dict[str, Path], tmp_path: Path) -> None:
        folder = affine_fmus["2"].parent
        assert set(find_fmus(str(folder))) == {"Affine2", "Affine3", "Failing2"}
        assert set(find_fmus(str(affine_fmus["3"]))) == {"Affine3"}
        with pytest.raises(ImplementationError, match="no FMU file or folder"):
            find_fmus(str(tmp_path / "nope"))
        # A folder without FMUs is a mistake, not a request for the Python models.
        empty = tmp_path / "empty"
        empty.mkdir()
        with pytest.raises(ImplementationError, match=r"no `\.fmu` file in the folder"):
            find_fmus(str(empty))


def _python_run(sla: Sla, sea: Sea, duration: int) -> Run:
    impls = build_implementations(load_module(str(EX / "models.py")), sla, scenario=1)
    record = [f"{m.name}.{p.name}" for m in sla.models for p in m.outputs]
    return simulate(sla, sea, impls, duration=duration, record=record, provenance=True)


def _fmu_run(sla: Sla, sea: Sea, fmus: Mapping[str, Path], duration: int) -> Run:
    impls = with_fmus(sla, {}, {m: str(f) for m, f in fmus.items()})
    record = [f"{m.name}.{p.name}" for m in sla.models for p in m.outputs]
    try:
        return simulate(sla, sea, impls, duration=duration, record=record, provenance=True)
    finally:
        close_all(impls.values())


class TestRrosaceFmus:
    """R-ROSACE FMUs give the Python models' traces exactly."""

    @pytest.mark.parametrize("mapping", MAPPINGS, ids=lambda p: p.stem)
    def test_in_process_prefix(self, rrosace_fmus: dict[str, Path], mapping: Path) -> None:
        """First 2 s of scenario 1: every output equal at every 5 ms sample, every read too."""
        sla = load_sla(str(EX / "model.yaml"))
        sea = load_sea(str(mapping), sla)
        py, fmu = _python_run(sla, sea, 2000), _fmu_run(sla, sea, rrosace_fmus, 2000)
        assert fmu.times == py.times
        assert fmu.traces == py.traces
        assert fmu.reads == py.reads

    @pytest.mark.slow
    @pytest.mark.parametrize("mapping", MAPPINGS, ids=lambda p: p.stem)
    def test_in_process_full(self, rrosace_fmus: dict[str, Path], mapping: Path) -> None:
        sla = load_sla(str(EX / "model.yaml"))
        sea = load_sea(str(mapping), sla)
        py, fmu = _python_run(sla, sea, 100_000), _fmu_run(sla, sea, rrosace_fmus, 100_000)
        assert fmu.traces == py.traces

    @pytest.mark.slow
    def test_cli_checks_requirements_with_fmus(
        self, rrosace_fmus: dict[str, Path], capsys: pytest.CaptureFixture[str]
    ) -> None:
        """The full 100 s under FMUs: P1-P4 figures equal the Python run's, all met.

        Slow: the default run checks P1-P4 with FMUs through the configuration
        (``TestOspConfiguration``) and the traces' identity on every mapping.
        """
        args = [str(EX / "model.yaml"), str(EX / "mappings" / "fcc-in-order.yaml")]
        models = ["--models", str(EX / "models.py")]
        fmus = ["--fmus", str(next(iter(rrosace_fmus.values())).parent)]
        assert cli_main(["simulate", *args, *models]) == 0
        python_out = capsys.readouterr().out
        assert cli_main(["simulate", *args, *models, *fmus]) == 0
        fmu_out = capsys.readouterr().out
        # The header says that FMUs ran; the figures are the same, line for line.
        assert "; 15 of 15 models as FMUs from `--fmus " in fmu_out.splitlines()[0]
        assert fmu_out.splitlines()[1:] == python_out.splitlines()[1:]
        assert fmu_out.count(" met (") == 4


#: In the default run (the others, 15 processes for `distributed`, are slow).
DEFAULT_MOSAIK = ("centralized", "fcc-in-order")

mosaik_cases = pytest.mark.parametrize(
    "mapping",
    [
        pytest.param(m, marks=[] if m.stem in DEFAULT_MOSAIK else [pytest.mark.slow])
        for m in MAPPINGS
    ],
    ids=lambda p: p.stem,
)


class TestRrosaceFmusOnMosaik:
    """One mosaik process per processor, each loading the FMUs of its own models."""

    @mosaik_cases
    def test_prefix(self, rrosace_fmus: dict[str, Path], mapping: Path) -> None:
        pytest.importorskip("mosaik")
        from sla_sea.engines.mosaik_engine import simulate_mosaik

        sla = load_sla(str(EX / "model.yaml"))
        sea = load_sea(str(mapping), sla)
        record = [f"{m.name}.{p.name}" for m in sla.models for p in m.outputs]
        run = simulate_mosaik(
            str(EX / "model.yaml"),
            str(mapping),
            "",
            scenario=1,
            duration=1000,
            record=record,
            provenance=True,
            fmus={m: str(f) for m, f in rrosace_fmus.items()},
        )
        py = _python_run(sla, sea, 1000)
        assert run.traces == py.traces
        assert run.reads == py.reads


class TestExitPaths:
    """FMUs are freed on every exit; a missing fmpy is one line and exit 2."""

    def test_ctrl_c_frees_every_fmu(
        self, rrosace_fmus: dict[str, Path], monkeypatch: pytest.MonkeyPatch
    ) -> None:
        extracted: list[Path] = []

        def interrupted(sla: Sla, sea: Sea, impls: Mapping[str, Any], **_: Any) -> Run:
            extracted.extend(Path(i._dir) for i in impls.values())
            assert all(p.is_dir() for p in extracted)
            raise KeyboardInterrupt

        monkeypatch.setattr("sla_sea.cli.simulate.simulate", interrupted)
        folder = next(iter(rrosace_fmus.values())).parent
        with pytest.raises(KeyboardInterrupt):
            cli_main(
                [
                    "simulate",
                    str(EX / "model.yaml"),
                    str(EX / "mappings" / "distributed.yaml"),
                    "--fmus",
                    str(folder),
                ]
            )
        assert len(extracted) == 15
        assert not any(p.exists() for p in extracted)

    def test_missing_fmpy(
        self,
        rrosace_fmus: dict[str, Path],
        monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str],
    ) -> None:
        monkeypatch.setitem(sys.modules, "fmpy", None)
        folder = next(iter(rrosace_fmus.values())).parent
        code = cli_main(
            [
                "simulate",
                str(EX / "model.yaml"),
                str(EX / "mappings" / "centralized.yaml"),
                "--fmus",
                str(folder),
            ]
        )
        err = capsys.readouterr().err
        assert code == 2
        assert err.strip().splitlines() == [
            "error: running FMUs needs the optional package `fmpy`: "
            "install it with `pip install 'sla_sea[fmi]'`"
        ]

    def test_the_run_says_that_fmus_ran(
        self, rrosace_fmus: dict[str, Path], capsys: pytest.CaptureFixture[str]
    ) -> None:
        """`--fmus DIR`: the header names the FMUs, as the `structure:` case does."""
        folder = str(next(iter(rrosace_fmus.values())).parent)
        args = [str(EX / "model.yaml"), str(EX / "mappings" / "centralized.yaml")]
        assert cli_main(["simulate", *args, "--fmus", folder, "--duration", "0.05"]) == 0
        out, err = capsys.readouterr()
        assert out == (
            "simulated 0.05 s of `r-rosace` on `centralized` (1 processor, engine inprocess; "
            f"15 of 15 models as FMUs from `--fmus {folder}`)\n"
        )
        assert err == ""

    def test_a_scenario_needs_a_models_module(
        self, rrosace_fmus: dict[str, Path], capsys: pytest.CaptureFixture[str]
    ) -> None:
        """Scenarios come from `--models`: with FMUs alone, `--scenario 1` is refused."""
        folder = str(next(iter(rrosace_fmus.values())).parent)
        args = [str(EX / "model.yaml"), str(EX / "mappings" / "centralized.yaml")]
        assert cli_main(["simulate", *args, "--fmus", folder, "--scenario", "1"]) == 2
        assert capsys.readouterr().err.endswith(
            "error: `--scenario 1`: scenarios come from the models module; give `--models FILE` "
            "(its `SCENARIOS`), or leave `--scenario` out\n"
        )

    def test_model_without_implementation(
        self,
        rrosace_fmus: dict[str, Path],
        capsys: pytest.CaptureFixture[str],
    ) -> None:
        only = rrosace_fmus["engine"]
        code = cli_main(
            [
                "simulate",
                str(EX / "model.yaml"),
                str(EX / "mappings" / "centralized.yaml"),
                "--fmus",
                str(only),
            ]
        )
        assert code == 2
        assert "no implementation for model(s) `elevator`" in capsys.readouterr().err


class TestOspConfiguration:
    """examples/rrosace-osp with the R-ROSACE FMUs at its sources, under libcosim's SEA."""

    @pytest.mark.parametrize(
        "engine", ["inprocess", pytest.param("mosaik", marks=pytest.mark.slow)]
    )
    def test_requirements_checked_on_the_configuration(
        self,
        rrosace_fmus: dict[str, Path],
        tmp_path: Path,
        capsys: pytest.CaptureFixture[str],
        engine: str,
    ) -> None:
        """No --fmus: the configuration's sources run; P1-P4 are the Python models'.

        The Python reference: examples/rrosace under `distributed` (one
        processor per model, timestep = its period), which is libcosim's SEA
        here since R-ROSACE's step sizes are harmonic. In process, both run
        the first 30 s of scenario 1: the response has risen (5.1 s) well
        before, so P3 is measured and met, and P1, P2 and P4, whose windows
        reach the scenario's end at 100 s, are not measured; the two runs agree
        on each line. On mosaik (slow), all 100 s: all four measured and met.
        """
        import shutil

        osp = tmp_path / "rrosace-osp"
        shutil.copytree(ROOT / "examples" / "rrosace-osp", osp)
        (osp / "fmus").mkdir(exist_ok=True)
        for model, fmu in rrosace_fmus.items():
            (osp / "fmus" / f"{model}.fmu").symlink_to(fmu)
        mapping = tmp_path / "libcosim.yaml"
        args = ["import", str(osp / "OspSystemStructure.xml"), "-o", str(tmp_path / "m.yaml")]
        assert cli_main([*args, "--mapping-out", str(mapping)]) == 0
        capsys.readouterr()
        duration = [] if engine == "mosaik" else ["--duration", "30"]
        models = ["--models", str(EX / "models.py"), "--engine", engine, *duration]
        code = cli_main(["simulate", str(osp / "model.yaml"), str(mapping), *models])
        out = capsys.readouterr().out
        assert code == 0
        assert out.splitlines()[0].endswith(
            f"(15 processors, engine {engine}; 15 of 15 models as FMUs named by the model "
            "file's `structure:`)"
        )
        reference = [str(EX / "model.yaml"), str(EX / "mappings" / "distributed.yaml")]
        python = ["--models", str(EX / "models.py"), *duration]
        assert cli_main(["simulate", *reference, *python]) == 0
        python_out = capsys.readouterr().out
        assert out.splitlines()[1:] == python_out.splitlines()[1:]
        assert out.count(" met (") == (4 if engine == "mosaik" else 1)
