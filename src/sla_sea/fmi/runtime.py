"""FMU implementations: run an FMI 2.0 or 3.0 co-simulation FMU as a model.

:class:`FmuImplementation` fits :class:`sla_sea.engines.implementation.Implementation`,
so the in-process executor and every mosaik processor run FMUs with the same
code. The step contract (``docs/fmi.md``, Running FMUs): the instance of a model at
logical time ``t`` sets the FMU's inputs, calls ``doStep(t, period)`` and reads
the outputs; those outputs are the instance's values, tagged ``t`` in the SLA's
logical time, whatever the FMU computed them for (the end of its step,
``t + period``, in FMI's own terms). The read rule then decides who sees them.

The FMU is instantiated once, given its start values in initialisation mode,
and freed by :meth:`FmuImplementation.close` (terminate, free, remove the
extracted files), which :func:`close_all` calls on every implementation that
has one; callers put it in a ``finally`` so Ctrl-C frees the FMUs too.

fmpy is optional (extra ``fmi``): imported through :func:`sla_sea.optional.require`.
"""

from __future__ import annotations

import contextlib
import dataclasses
import shutil
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path as FsPath
from types import MappingProxyType
from typing import Any

from sla_sea.engines.implementation import Implementation, ImplementationError
from sla_sea.engines.inprocess import TICKS_PER_SECOND
from sla_sea.model import Model, Sla, Value
from sla_sea.optional import require

PURPOSE = "running FMUs"

#: FMI type name -> the (getter, setter) suffix of fmpy's slave classes.
_ACCESSORS: dict[str, str] = {
    "Real": "Real",  # FMI 2.0
    "Integer": "Integer",
    "Enumeration": "Integer",
    "Boolean": "Boolean",
    "String": "String",
    "Float64": "Float64",  # FMI 3.0
    "Float32": "Float32",
    "Int8": "Int8",
    "UInt8": "UInt8",
    "Int16": "Int16",
    "UInt16": "UInt16",
    "Int32": "Int32",
    "UInt32": "UInt32",
    "Int64": "Int64",
    "UInt64": "UInt64",
}


@dataclass(frozen=True, slots=True)
class _Var:
    name: str
    reference: int
    accessor: str
    causality: str


def _convert(accessor: str, value: Value) -> Any:
    """A port value as the FMU type wants it (booleans and integers travel as floats too)."""
    if accessor.startswith("Float") or accessor == "Real":
        return float(value)  # type: ignore[arg-type]
    if accessor == "Boolean":
        return bool(value)
    if accessor == "String":
        return str(value)
    return int(value)  # type: ignore[arg-type]


class FmuImplementation:
    """One model's FMU instance: ``step(t, inputs)`` is one FMI ``doStep``."""

    def __init__(
        self,
        fmu: str | FsPath,
        model: Model,
        *,
        ticks_per_second: int,
        start_values: Mapping[str, Value] | None = None,
        instance_name: str | None = None,
    ) -> None:
        fmpy = require("fmpy", purpose=PURPOSE, extra="fmi")
        self._path = FsPath(fmu)
        self._per_s = ticks_per_second
        self._h = model.period / ticks_per_second
        self._slave: Any = None
        self._dir: str | None = None
        #: "error" or "fatal" once the FMU reported one (what close may still call).
        self._broken: str | None = None
        try:
            md = fmpy.read_model_description(str(self._path))
        except Exception as exc:  # fmpy raises bare Exceptions on bad archives
            msg = f"cannot read FMU `{fmu}`: {exc}"
            raise ImplementationError(msg) from exc
        if md.coSimulation is None:
            msg = f"FMU `{fmu}` has no co-simulation interface (only model exchange)"
            raise ImplementationError(msg)
        self.fmi_version: str = md.fmiVersion
        variables = {
            v.name: _Var(v.name, v.valueReference, _ACCESSORS.get(v.type, ""), v.causality)
            for v in md.modelVariables
        }
        self._inputs = self._ports(fmu, model.name, variables, model.input_names, "input")
        self._outputs = self._ports(fmu, model.name, variables, model.output_names, "output")
        starts = [(self._start_var(fmu, variables, k), v) for k, v in (start_values or {}).items()]
        self._dir = fmpy.extract(str(self._path))
        try:
            self._slave = self._instantiate(fmpy, md, instance_name or model.name)
            for var, value in starts:
                self._set(var, value)
            self._slave.exitInitializationMode()
            #: The outputs as initialised: what a master hands consumers until the
            #: FMU's first step is visible to them.
            self.initial_outputs: dict[str, Value] = {
                var.name: getattr(self._slave, "get" + var.accessor)([var.reference])[0]
                for var in self._outputs
            }
        except Exception as exc:
            self.close()
            if isinstance(exc, ImplementationError):
                raise
            msg = f"FMU `{fmu}` failed to initialise: {exc}"
            raise ImplementationError(msg) from exc

    @staticmethod
    def _ports(
        fmu: str | FsPath,
        model: str,
        variables: Mapping[str, _Var],
        names: Iterable[str],
        causality: str,
    ) -> list[_Var]:
        found: list[_Var] = []
        for name in names:
            var = variables.get(name)
            if var is None or var.causality != causality:
                msg = f"FMU `{fmu}` has no {causality} `{name}` for model `{model}`"
                raise ImplementationError(msg)
            if not var.accessor:
                msg = f"FMU `{fmu}`: variable `{name}` has a type this runtime cannot exchange"
                raise ImplementationError(msg)
            found.append(var)
        return found

    @staticmethod
    def _start_var(fmu: str | FsPath, variables: Mapping[str, _Var], name: str) -> _Var:
        var = variables.get(name)
        if var is None or var.causality not in ("input", "parameter"):
            msg = f"FMU `{fmu}` has no input or parameter `{name}` to give a start value"
            raise ImplementationError(msg)
        return var

    def _instantiate(self, fmpy: Any, md: Any, name: str) -> Any:
        identifier = md.coSimulation.modelIdentifier
        kwargs = {
            "guid": md.guid,
            "unzipDirectory": self._dir,
            "modelIdentifier": identifier,
            "instanceName": name,
        }
        if self.fmi_version.startswith("3"):
            fmi3 = require("fmpy.fmi3", purpose=PURPOSE, extra="fmi")
            slave = fmi3.FMU3Slave(**kwargs)
            slave.instantiate()
            self._slave = slave
            slave.enterInitializationMode(startTime=0.0)
        else:
            fmi2 = require("fmpy.fmi2", purpose=PURPOSE, extra="fmi")
            slave = fmi2.FMU2Slave(**kwargs)
            slave.instantiate()
            self._slave = slave
            slave.setupExperiment(startTime=0.0)
            slave.enterInitializationMode()
        return slave

    def _set(self, var: _Var, value: Value) -> None:
        getattr(self._slave, "set" + var.accessor)([var.reference], [_convert(var.accessor, value)])

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        slave = self._slave
        if slave is None:
            msg = f"FMU `{self._path}` is closed"
            raise ImplementationError(msg)
        try:
            for var in self._inputs:
                # An input no dataflow feeds keeps its start value, as in any master.
                if var.name in inputs:
                    self._set(var, inputs[var.name])
            slave.doStep(t / self._per_s, self._h)
            return {
                var.name: getattr(slave, "get" + var.accessor)([var.reference])[0]
                for var in self._outputs
            }
        except Exception as exc:
            # FMI forbids terminate after an error, and every call after fatal.
            status = getattr(exc, "status", 4)
            self._broken = "fatal" if status >= 4 else "error"
            msg = f"FMU `{self._path}` failed at t={t}: {exc}"
            raise ImplementationError(msg) from exc

    def close(self) -> None:
        """Terminate and free the instance, remove its extracted files; idempotent."""
        slave = getattr(self, "_slave", None)
        self._slave = None
        broken = getattr(self, "_broken", None)
        if slave is not None and broken != "fatal":
            # A failed terminate must not skip freeing, nor mask the error
            # that brought us here.
            if broken is None:
                with contextlib.suppress(Exception):
                    slave.terminate()
            with contextlib.suppress(Exception):
                slave.freeInstance()  # fmpy also unloads the binary here
        directory = getattr(self, "_dir", None)
        self._dir = None
        if directory is not None:
            shutil.rmtree(directory, ignore_errors=True)

    def __del__(self) -> None:
        self.close()


def seed_initial(sla: Sla, implementations: Mapping[str, Implementation]) -> Sla:
    """``sla`` with every FMU's initialised outputs as the initial values it does not declare.

    FMI masters transfer the outputs computed in initialisation mode before the
    first step; the SLA's ``initial:`` (declared values win) says the same.
    """
    models = []
    for m in sla.models:
        impl = implementations.get(m.name)
        if isinstance(impl, FmuImplementation):
            initial = {**impl.initial_outputs, **m.initial}
            models.append(dataclasses.replace(m, initial=MappingProxyType(initial)))
        else:
            models.append(m)
    return dataclasses.replace(sla, models=tuple(models))


def close_all(implementations: Iterable[Implementation]) -> None:
    """Call ``close()`` on every implementation that has one (FMUs, sockets...)."""
    for impl in implementations:
        close = getattr(impl, "close", None)
        if callable(close):
            close()


def find_fmus(spec: str | Iterable[str]) -> dict[str, FsPath]:
    """Model name -> FMU file, from a folder of ``MODEL.fmu`` or a list of files.

    A string is a folder, or a comma-separated list of ``.fmu`` files; each file
    implements the model named by its stem.

    Raises:
        ImplementationError: a missing folder or file, or two FMUs for one model.
    """
    items = [s for s in spec.split(",") if s] if isinstance(spec, str) else list(spec)
    files: list[FsPath] = []
    for item in items:
        path = FsPath(item)
        if path.is_dir():
            inside = sorted(path.glob("*.fmu"))
            if not inside:
                # Asked for FMUs: running the Python models instead would hide the mistake.
                msg = f"no `.fmu` file in the folder `{item}`"
                raise ImplementationError(msg)
            files.extend(inside)
        elif path.is_file():
            files.append(path)
        else:
            msg = f"no FMU file or folder `{item}`"
            raise ImplementationError(msg)
    found: dict[str, FsPath] = {}
    for f in files:
        if f.stem in found:
            msg = f"two FMUs for model `{f.stem}`: `{found[f.stem]}` and `{f}`"
            raise ImplementationError(msg)
        found[f.stem] = f.resolve()
    return found


def build_fmu_implementations(
    sla: Sla,
    fmus: Mapping[str, FsPath],
    *,
    only: Iterable[str] | None = None,
    start_values: Mapping[str, Mapping[str, Value]] | None = None,
) -> dict[str, Implementation]:
    """One :class:`FmuImplementation` per model of ``sla`` (or of ``only``) that has an FMU.

    ``start_values`` maps a model to its FMU's start values (inputs and
    parameters, by variable name). If one FMU fails, those already instantiated
    are freed before the error propagates.

    Raises:
        ImplementationError: an FMU names no model of the SLA, or fails to load.
    """
    strangers = sorted(m for m in fmus if not sla.has_model(m))
    if strangers:
        msg = "FMU(s) for no model of the SLA: " + ", ".join(f"`{m}.fmu`" for m in strangers)
        raise ImplementationError(msg)
    per_s = TICKS_PER_SECOND[sla.time_unit]
    wanted = list(sla.model_names if only is None else only)
    built: dict[str, Implementation] = {}
    try:
        for name in wanted:
            if name in fmus:
                built[name] = FmuImplementation(
                    fmus[name],
                    sla.model(name),
                    ticks_per_second=per_s,
                    start_values=(start_values or {}).get(name),
                )
    except BaseException:
        close_all(built.values())
        raise
    return built


def with_fmus(
    sla: Sla,
    python: Mapping[str, Implementation],
    fmus: Mapping[str, str | FsPath],
    *,
    only: Iterable[str] | None = None,
    start_values: Mapping[str, Mapping[str, Value]] | None = None,
) -> dict[str, Implementation]:
    """The implementations of ``only`` (default: every model): its FMU if it has one, else Python.

    Raises:
        ImplementationError: a model has neither, or an FMU fails to load.
    """
    wanted = list(sla.model_names if only is None else only)
    missing = [m for m in wanted if m not in fmus and m not in python]
    if missing:
        msg = (
            "no implementation for model(s) "
            + ", ".join(f"`{m}`" for m in missing)
            + ": give each an FMU (MODEL.fmu) or a models module (--models)"
        )
        raise ImplementationError(msg)
    impls = {m: python[m] for m in wanted if m not in fmus}
    paths = {m: FsPath(f) for m, f in fmus.items()}
    impls.update(build_fmu_implementations(sla, paths, only=wanted, start_values=start_values))
    return impls
