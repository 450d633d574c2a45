"""The FMUs and start values that a model file's ``structure:`` names.

``sla simulate`` runs a model as an FMU without ``--fmus`` when the SLA comes
from a configuration whose component names an ``.fmu`` file that exists on disk
(an OSP-IS ``source``, or a ``structure:`` list of FMUs). The configuration's
initial values (OSP-IS ``InitialValues``) become the FMUs' start values, set in
initialisation mode. FMUs inside an ``.ssp`` archive are not extracted: pass
them with ``--fmus``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

from sla_sea.loading.files import LoadLimits, parse, read_file
from sla_sea.loading.yamlnodes import YScalar, YSeq
from sla_sea.model import Value


@dataclass(frozen=True, slots=True)
class StructureFmus:
    """Model -> FMU file, and model -> {variable: start value}."""

    fmus: dict[str, str] = field(default_factory=dict)
    start_values: dict[str, dict[str, Value]] = field(default_factory=dict)


def parse_start(text: str) -> Value:
    """An OSP-IS initial value's text as a port value (``true``, ``3``, ``0.5``)."""
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    try:
        return int(low)
    except ValueError:
        return float(low)


def structure_fmus(model_file: str) -> StructureFmus:
    """The FMUs of ``model_file``'s ``structure:`` key (none without the key).

    The model file has been loaded (and validated) before: problems here mean
    there is nothing to run as an FMU, never an error.

    Raises:
        LoadError: the file cannot be read (the caller treats it as "no FMU").
    """
    limits = LoadLimits()
    file, text = read_file(model_file, limits)
    root, _ = parse(text, file, limits, ("structure: system.ssp",))
    spec = next(
        (v for k, v in root.entries if isinstance(k, YScalar) and k.text == "structure"), None
    )
    items = spec.items if isinstance(spec, YSeq) else () if spec is None else (spec,)
    names = [n.text for n in items if isinstance(n, YScalar)]
    if not names:
        return StructureFmus()
    # Only a model file with `structure:` pays for the readers.
    from sla_sea.importers import read_fmus, read_structure  # noqa: PLC0415
    base = os.path.dirname(model_file)
    files = [os.path.join(base, n) for n in names]
    if all(f.lower().endswith(".fmu") for f in files):
        present = [f for f in files if os.path.isfile(f)]
        structure = read_fmus(present)
        folder = ""
    else:
        structure = read_structure(files[0])
        folder = os.path.dirname(files[0])
    out = StructureFmus()
    for c in structure.components:
        source = c.source or ""
        path = source if structure.format == "fmu" else os.path.join(folder, source)
        if source.lower().endswith(".fmu") and "://" not in source and os.path.isfile(path):
            out.fmus[c.name] = os.path.abspath(path)
            if c.initial:
                out.start_values[c.name] = {var: parse_start(v) for var, v, _ in c.initial}
    return out
