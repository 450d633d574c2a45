"""Importers: the FMI ecosystem's configuration files -> a neutral :class:`Structure`.

Public API (stable)::

    from sla_sea.importers import read_structure, Structure
    structure = read_structure("OspSystemStructure.xml")   # or .ssp, .ssd, .fmu
    structure.components   # Component(name, source, connectors, period, fmu_period...)
    structure.connections  # Connection(start, output, end, input, span), `.label`
    structure.exchange     # "common-steps" for OSP-IS (libcosim), else "every-step"

Standard library only (``zipfile``, ``xml.parsers.expat``): the checker path
imports no FMI package. Every problem is a located
:class:`~sla_sea.diagnostics.LoadError`, inside an archive as
``system.ssp!SystemStructure.ssd:12:5``.

Modules by job: ``xmlsafe`` (hardened, located XML), ``archive`` (bounded zip
members in memory), ``units`` (exact seconds, parsed in bounded time),
``structure`` (the result), ``checks`` (references, directions, wiring),
``naming`` (each element's name checked once, nested names flattened once),
``fmu``, ``osp``, ``ospgroups``,
``ssp`` (the readers; ``ssp_connections``: SSP's direction rules and paths
through systems; ``ssp_steps``: the tools' step-size annotations), ``to_sla``
(structure -> SLA pieces), ``yaml_out`` (``sla import``'s files: the model file
and the SEA the tool executes).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path as FsPath

from sla_sea.diagnostics import LoadError
from sla_sea.importers.archive import open_archive
from sla_sea.importers.checks import Builder, note
from sla_sea.importers.fmu import FmuInfo, describe, read_fmu
from sla_sea.importers.osp import read_osp
from sla_sea.importers.ssp import read_ssd
from sla_sea.importers.structure import Component, Connection, Connector, Structure, Timing
from sla_sea.importers.units import show
from sla_sea.importers.xmlsafe import Element, collecting, parse_xml
from sla_sea.loading.files import LoadLimits, read_bounded
from sla_sea.loading.reporter import Reporter
from sla_sea.source import Span

__all__ = [
    "Component",
    "Connection",
    "Connector",
    "Structure",
    "Timing",
    "read_fmus",
    "read_structure",
]

SUFFIXES = (".ssp", ".ssd", ".xml", ".fmu")


def _fail(code: str, message: str, span: Span, help_text: str) -> LoadError:
    report = Reporter()
    report.error(code, message, span, help=help_text)
    return LoadError(report.diagnostics)


def _read_bytes(path: str, limits: LoadLimits) -> bytes:
    try:
        with FsPath(path).open("rb") as stream:
            data = read_bounded(stream, limits.max_bytes)
    except OSError as exc:
        reason = (exc.strerror or str(exc)).lower()
        raise _fail(
            "E100", f"cannot read `{path}`: {reason}", Span.point(path), "check the path"
        ) from None
    if data is None:
        raise _fail(
            "E107",
            f"`{path}` is larger than the limit of {limits.max_bytes} bytes",
            Span.point(path),
            "raise the limit (`--max-bytes`)",
        )
    return data


def read_structure(
    path: str | os.PathLike[str],
    *,
    limits: LoadLimits = LoadLimits(),
    step_size: Timing | None = None,
) -> Structure:
    """Read an SSP (``.ssp``/``.ssd``), OSP-IS (``OspSystemStructure.xml``) or FMU file.

    ``path`` is named in spans as given. FMUs named by the configuration are
    read when present (beside the file, or inside the ``.ssp``); when absent,
    ports come from the configuration's connectors and connections. The texts
    read are in ``Structure.sources`` (``LoadError.sources`` on failure).
    ``step_size`` is the step of the components the file gives none (``sla
    import --step-size``); an OSP-IS file always gives one (its master's base
    step: libcosim's default is 0.1 s), so it is unused there (a note says so).

    Raises:
        LoadError: every problem found, located.
    """
    with collecting() as texts:
        try:
            structure = _read_structure(path, limits, step_size)
        except LoadError as exc:
            exc.sources.update(texts)
            raise
    return replace(structure, sources=texts)


def _read_structure(
    path: str | os.PathLike[str], limits: LoadLimits, step: Timing | None
) -> Structure:
    file = os.fspath(path)
    suffix = os.path.splitext(file)[1].lower()
    folder = os.path.dirname(file)
    if suffix == ".fmu":
        return read_fmus([file], limits=limits, step_size=step)
    if suffix == ".ssp":
        return _read_ssp(file, limits, step)
    if suffix not in SUFFIXES:
        raise _fail(
            "E123",
            f"`{file}` is not a configuration sla_sea reads",
            Span.point(file),
            "name an `.ssp`, `.ssd`, `OspSystemStructure.xml` or `.fmu` file",
        )
    root = parse_xml(_read_bytes(file, limits), file, limits)
    return _dispatch(root, file, folder, limits, step)


def _dispatch(
    root: Element, file: str, folder: str, limits: LoadLimits, step: Timing | None
) -> Structure:
    if root.tag == "OspSystemStructure":
        structure = read_osp(root, file, folder, limits)
        if step is None:
            return structure
        unused = note(
            "N501",
            f"the step size given ({show(step.seconds)}) is not used: an OSP-IS file gives every"
            " simulator its step (`stepSize`, `BaseStepSize`, or libcosim's default 0.1 s)",
            root.span,
            "steps from the file",
        )
        return replace(structure, warnings=(*structure.warnings, unused))
    if root.tag == "SystemStructureDescription":

        def fmus(source: str) -> FmuInfo | None:
            fmu_path = os.path.join(folder, source)
            if "://" in source or not os.path.isfile(fmu_path):
                return None
            return read_fmu(fmu_path, fmu_path, limits)

        return read_ssd(root, file, fmus, default_step=step)
    if root.tag == "fmiModelDescription":
        info = describe(root, file)
        name = os.path.basename(folder) or "model"
        return _fmu_structure([(name, info, root.span)], file, step)
    raise _fail(
        "E123",
        f"`{file}` is neither SSP, OSP-IS nor an FMI model description (root element `{root.tag}`)",
        root.span,
        "expected `SystemStructureDescription`, `OspSystemStructure` or `fmiModelDescription`",
    )


def _read_ssp(file: str, limits: LoadLimits, step: Timing | None) -> Structure:
    archive = open_archive(file, file, limits)
    try:
        member = "SystemStructure.ssd"
        data = archive.read(member)
        label = f"{file}!{member}"
        root = parse_xml(data, label, limits)

        def fmus(source: str) -> FmuInfo | None:
            inner = source.removeprefix("./")
            if "://" in inner or not archive.has(inner):
                return None
            return read_fmu(archive.read(inner), f"{file}!{inner}", limits)

        if root.tag != "SystemStructureDescription":
            raise _fail(
                "E123",
                f"`{label}` is not an SSD (root element `{root.tag}`)",
                root.span,
                "an .ssp holds `SystemStructure.ssd` with `<ssd:SystemStructureDescription>`",
            )
        return read_ssd(root, label, fmus, default_step=step)
    finally:
        archive.zip.close()


def read_fmus(
    paths: Sequence[str], *, limits: LoadLimits = LoadLimits(), step_size: Timing | None = None
) -> Structure:
    """One component per FMU (named after the file), no connections.

    ``step_size``, if given, is every FMU's period (the master's one step, as FMPy
    runs a list of FMUs); else each FMU's periodic clock or ``DefaultExperiment``.
    """
    infos = []
    for p in paths:
        info = read_fmu(p, p, limits)
        infos.append((FsPath(p).stem, info, Span.point(p)))
    return _fmu_structure(infos, paths[0] if paths else "<fmus>", step_size)


def _fmu_structure(
    infos: list[tuple[str, FmuInfo, Span]], file: str, step: Timing | None = None
) -> Structure:
    b = Builder(file, "fmu", Reporter())
    for name, info, span in infos:
        b.add(
            Component(
                name,
                info.label,
                info.connectors,
                span,
                period=step,
                fmu_period=info.period,
                offset=info.offset,
            )
        )
        b.warnings.extend(info.warnings)
        b.ignored.extend(info.ignored)
    structure = b.finish()
    # A bare FMU list has no connections: its unconnected inputs are expected.
    return Structure(
        structure.file,
        "fmu",
        structure.components,
        (),
        tuple(w for w in structure.warnings if w.code != "W404"),
        ignored=structure.ignored,
    )
