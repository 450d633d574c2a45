"""Both routes give one report, under the configuration's own names.

Law: for a random configuration (OSP-IS with or without FMUs, SSP with nested systems,
a lone FMU) whose names are dotted, bracketed, spaced, quoted, in any script,
YAML-special, blank or longer than YAML's key limit:

1. ``sla import CONFIG -o model.yaml --mapping-out mapping.yaml`` succeeds, and its
   model file holds every model, port and dataflow under the configuration's spelling
   (checked against the generator's own flattening of nested systems, ``Sub.C``);
2. ``sla-check --format json`` of that model file, and of a model file that names the
   configuration with ``structure:``, both with the imported mapping and the same
   constraints (written with every name in quotes, a second writer of the path
   syntax), load without error and give the same report byte for byte: the same text
   once each diagnostic's position (file, line, column), which points into the file
   each route read, is set aside (and with it the order of the diagnostics, which follows
   the positions), and the configuration's own warnings (W402, W404, W405, W406, a
   master's W409 and W411: the ``structure:`` route reports them, ``sla import`` prints them on
   stderr, every one) are left out. Everything else (dataflows, paths, verdicts, traces, every
   message) is compared as text.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path as FsPath
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st

from sla_sea.cli import main
from sla_sea.loader import load_sla
from tests.property import configs
from tests.property.budget import examples

_POSITION = ("file", "line", "column", "end_line", "end_column")


@contextlib.contextmanager
def _cwd(folder: FsPath) -> Iterator[None]:
    before = os.getcwd()
    os.chdir(folder)
    try:
        yield
    finally:
        os.chdir(before)


def _run(argv: Sequence[str], folder: FsPath) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with _cwd(folder), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


def _quoted(model: str, port: str) -> str:
    """``"model"."port"``: every name in quotes, whatever it is (the grammar allows it)."""
    return '"' + model.replace('"', '""') + '"."' + port.replace('"', '""') + '"'


def _constraints(system: configs.System, bounds: list[int]) -> str:
    items = [
        f"  - {{name: c{k}, latency: {json.dumps(text, ensure_ascii=False)}, max: {bound}}}"
        for k, ((p, o, c, i), bound) in enumerate(zip(system.flows, bounds, strict=False))
        if p != c
        for text in [f"{_quoted(system.flat(p), o)} -> {_quoted(system.flat(c), i)}"]
    ]
    return "constraints:\n" + "\n".join(items) + "\n" if items else "constraints: []\n"


def _unplaced(value: Any) -> Any:
    """``value`` without the positions (file, line, column) of its diagnostics and constraints."""
    if isinstance(value, dict):
        return {k: _unplaced(v) for k, v in value.items() if k not in _POSITION}
    if isinstance(value, list):
        return [_unplaced(v) for v in value]
    return value


def _canon(report: str, leave_out: set[tuple[str, str]]) -> str:
    d = json.loads(report)
    del d["model"]
    # Diagnostics are listed by position, which differs between the routes: compare in order
    # of their text.
    found = _unplaced(d.pop("diagnostics"))
    kept = [g for g in found if (g["code"], g["message"]) not in leave_out]
    d["diagnostics"] = sorted(kept, key=lambda g: json.dumps(g, ensure_ascii=False))
    return json.dumps(_unplaced(d), indent=2, ensure_ascii=False)


def _two_routes(folder: FsPath, config: FsPath, structure: str, constraints: str) -> None:
    imported, keyed = folder / "imported", folder / "structure"
    imported.mkdir()
    keyed.mkdir()
    argv = ["import", str(config), "-o", "model.yaml", "--mapping-out", "mapping.yaml"]
    code, _, printed = _run(argv, imported)
    assert code == 0, printed
    model = (imported / "model.yaml").read_text(encoding="utf-8")
    assert model.endswith("constraints: []\n")
    (imported / "model.yaml").write_text(model.removesuffix("constraints: []\n") + constraints)
    sla = load_sla(imported / "model.yaml").name
    (keyed / "model.yaml").write_text(
        f"sla: {json.dumps(sla, ensure_ascii=False)}\nstructure: {structure}\n{constraints}",
        encoding="utf-8",
    )
    (keyed / "mapping.yaml").write_bytes((imported / "mapping.yaml").read_bytes())
    check = ["check", "model.yaml", "mapping.yaml", "--format", "json"]
    code_a, json_a, err_a = _run(check, imported)
    code_b, json_b, err_b = _run(check, keyed)
    assert code_a in (0, 1), json_a + err_a
    assert code_b == code_a, json_b + err_b
    # The configuration's own warnings: what `structure:` attaches to the SLA, and `sla
    # import` prints instead (every one of them).
    own = {(w.code, w.message) for w in load_sla(keyed / "model.yaml").warnings}
    assert all(f"[{c}]: {m}\n" in printed for c, m in own), printed
    assert _canon(json_a, set()) == _canon(json_b, own)


def _expect_names(folder: FsPath, system: configs.System, osp: bool) -> None:
    """The imported model file names what the generator wrote, verbatim."""
    sla = load_sla(folder / "imported" / "model.yaml")
    assert sorted(sla.model_names) == sorted(system.flat(i) for i in range(len(system.comps)))
    wired_out = {(p, o) for p, o, _, _ in system.flows}
    wired_in = {(c, i) for _, _, c, i in system.flows}
    for i, comp in enumerate(system.comps):
        model = sla.model(system.flat(i))
        declared = not osp or comp.fmu
        outputs = [o for o in comp.outputs if declared or (i, o) in wired_out]
        inputs = [k for k in comp.inputs if declared or (i, k) in wired_in]
        assert (sorted(model.input_names), sorted(model.output_names)) == (
            sorted(inputs),
            sorted(outputs),
        )
    got = sorted((d.producer, d.output, d.consumer, d.input) for d in sla.dataflows)
    assert got == sorted((system.flat(p), o, system.flat(c), i) for p, o, c, i in system.flows)


@settings(max_examples=examples(30), deadline=None)
@given(configs.systems(nested=False), st.lists(st.integers(0, 40), max_size=8))
def test_osp_is_routes_agree(system: configs.System, bounds: list[int]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = FsPath(tmp)
        text, fmus = configs.osp(system)
        config = folder / "OspSystemStructure.xml"
        config.write_text(text, encoding="utf-8")
        for name, data in fmus.items():
            (folder / name).write_bytes(data)
        _two_routes(folder, config, "../OspSystemStructure.xml", _constraints(system, bounds))
        _expect_names(folder, system, osp=True)


@settings(max_examples=examples(30), deadline=None)
@given(configs.systems(nested=True), st.lists(st.integers(0, 40), max_size=8))
def test_ssp_routes_agree(system: configs.System, bounds: list[int]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = FsPath(tmp)
        config = folder / "SystemStructure.ssd"
        config.write_text(configs.ssd(system), encoding="utf-8")
        constraints = _constraints(system, bounds)
        _two_routes(folder, config, "../SystemStructure.ssd", constraints)
        _expect_names(folder, system, osp=False)


#: File names hold anything but `/` and NUL, up to 255 bytes.
_STEMS = configs.NAMES.filter(
    lambda s: "/" not in s and s not in (".", "..") and len(s.encode()) <= 200
)


@settings(max_examples=examples(15), deadline=None)
@given(_STEMS, configs.systems(nested=False))
def test_fmu_routes_agree(stem: str, system: configs.System) -> None:
    comp = system.comps[0]
    with tempfile.TemporaryDirectory() as tmp:
        folder = FsPath(tmp)
        config = folder / f"{stem}.fmu"
        config.write_bytes(configs.fmu(stem, comp.inputs, comp.outputs, comp.step_ms))
        structure = json.dumps(f"../{stem}.fmu", ensure_ascii=False)
        _two_routes(folder, config, structure, "constraints: []\n")
        sla = load_sla(folder / "imported" / "model.yaml")
        assert [(m.name, m.input_names, m.output_names) for m in sla.models] == [
            (stem, comp.inputs, comp.outputs)
        ]
