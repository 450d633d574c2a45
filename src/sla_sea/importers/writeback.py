"""Step sizes written back into the user's own configuration, every other byte kept.

``write_steps(config, {"c": Fraction(3, 50)}, "fixed.xml")`` copies the
configuration with only the step-size values of those simulators edited:

- OSP-IS: the ``stepSize`` attribute of the ``Simulator``; a simulator that runs
  at ``BaseStepSize`` (no ``stepSize``) gets one, after its last attribute;
- SSP (``.ssd``, or ``SystemStructure.ssd`` inside an ``.ssp``, the other members
  copied with their contents, names, order, dates and compression): the
  ``value`` of the component's ``osp:StepSizeHint``, or the ``stepSize`` of the
  OMSimulator ``oms:FixedStepMaster`` when that element is where the step was
  read (``Structure``'s spans say where every step came from).

Each value is written in the style of the one it replaces (``0.05`` ->
``0.06``). The original file is never touched: the output must be another
path. What cannot be written (an SSP component running at the system's base
step, a step shared by simulators that get different values, a UTF-16 file) is
a located error before anything is written.
"""

from __future__ import annotations

import io
import os
import zipfile
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, replace
from fractions import Fraction

from sla_sea.atomic import write_atomic
from sla_sea.diagnostics import LoadError
from sla_sea.importers import read_structure
from sla_sea.importers.archive import open_archive
from sla_sea.importers.splice import start_tag, styled
from sla_sea.importers.structure import Structure
from sla_sea.importers.xmlsafe import Element, parse_xml
from sla_sea.loading.files import LoadLimits, read_bounded
from sla_sea.loading.reporter import Reporter
from sla_sea.source import Span

SSD_MEMBER = "SystemStructure.ssd"
#: The attribute that holds a step, by the element the importer read it from.
_STEP_ATTRIBUTE = {"Simulator": "stepSize", "StepSizeHint": "value", "FixedStepMaster": "stepSize"}


@dataclass(frozen=True, slots=True)
class StepEdit:
    """One value written: which simulator, where, the text before (None: added) and after."""

    model: str
    where: Span
    attribute: str
    before: str | None
    after: str


def _fail(code: str, message: str, span: Span, label: str, help_text: str) -> LoadError:
    report = Reporter()
    report.error(code, message, span, label, help=help_text)
    return LoadError(report.diagnostics)


def _elements(root: Element) -> Iterator[Element]:
    todo = [root]
    while todo:
        e = todo.pop()
        yield e
        todo.extend(e.children)


def _check_encoding(data: bytes, label: str) -> None:
    head = data[:200].lower()
    if data[:2] in (b"\xff\xfe", b"\xfe\xff") or b"utf-16" in head or b"utf-32" in head:
        raise _fail(
            "E219",
            f"`{label}` is encoded in UTF-16 or UTF-32: its step sizes cannot be edited in place",
            Span.point(label),
            "not an ASCII-compatible encoding",
            "save the configuration as UTF-8 (or another ASCII-compatible encoding)",
        )


def plan(
    structure: Structure,
    data: bytes,
    label: str,
    seconds: Mapping[str, Fraction],
    limits: LoadLimits,
) -> tuple[bytes, tuple[StepEdit, ...]]:
    """``data`` (the document ``label``) with the steps of ``seconds`` edited, and the edits.

    Raises:
        LoadError: a step that cannot be written, located.
    """
    _check_encoding(data, label)
    root = parse_xml(data, label, limits)
    at = {(e.span.line, e.span.column): e for e in _elements(root)}
    splices: dict[tuple[int, int], tuple[str, StepEdit]] = {}
    for model, value in seconds.items():
        start, end, text, edit = _one(structure, at, data, model, value)
        _whole(structure, model, seconds)
        first = splices.get((start, end))
        if first is not None and first[0] != text:
            raise _fail(
                "E219",
                f"`{model}` and `{first[1].model}` take their step from one attribute, and"
                f" get different steps ({edit.after.strip()} s and {first[0].strip()} s)",
                edit.where,
                "shared step",
                f"give `{model}` a step of its own in the configuration",
            )
        if first is not None:  # one attribute, the step of several simulators
            edit = replace(first[1], model=f"{first[1].model}, {model}")
        splices[(start, end)] = (text, edit)
    out = data
    for (start, end), (text, _edit) in sorted(splices.items(), reverse=True):
        out = out[:start] + text.encode("ascii") + out[end:]
    return out, tuple(edit for _, edit in sorted(splices.values(), key=lambda x: x[1].model))


def _whole(structure: Structure, model: str, seconds: Mapping[str, Fraction]) -> None:
    """A step written once for several SSP components changes only with all of them."""
    component = structure.component(model)
    timing = component.period if component is not None else None
    if structure.format != "ssp" or timing is None:
        return
    left = [
        c.name
        for c in structure.components
        if c.period is not None and c.period.span == timing.span and c.name not in seconds
    ]
    if left:
        raise _fail(
            "E219",
            f"the step of `{model}` is one attribute with the step of"
            f" {', '.join(f'`{n}`' for n in left)}: changing it changes theirs",
            timing.span,
            "shared step",
            f"give every simulator that shares it the same step, or `{model}` a step of its own",
        )


def _one(
    structure: Structure,
    at: Mapping[tuple[int, int], Element],
    data: bytes,
    model: str,
    value: Fraction,
) -> tuple[int, int, str, StepEdit]:
    """``(start, end, text, edit)``: the bytes ``start:end`` become ``text``."""
    component = structure.component(model)
    if component is None:
        raise _fail(
            "E201",
            f"`{model}` is not a simulator of `{structure.file}`",
            Span.point(structure.file),
            "no such simulator",
            "name a simulator of the configuration",
        )
    timing = component.period
    own = structure.format == "osp" and (timing is None or timing.span != component.span)
    span = component.span if own or timing is None else timing.span
    element = at.get((span.line, span.column))
    attribute = "stepSize" if own else _STEP_ATTRIBUTE.get(element.tag if element else "", "")
    tag = start_tag(data, element.offset) if element is not None and attribute else None
    if element is None or tag is None or (not own and tag.find(attribute) is None):
        raise _fail(
            "E219",
            f"the step of `{model}` is not an attribute sla_sea can edit"
            + (f" (it comes from `{element.tag}`)" if element is not None else ""),
            span,
            "step read here",
            f"give `{model}` an `osp:StepSizeHint` (SSP) or a `stepSize` (OSP-IS)",
        )
    found = tag.find(attribute)
    if found is None:  # OSP-IS, running at BaseStepSize: add the attribute
        base = structure.base_step
        text = f' {attribute}="{styled(value, _text_at(data, base.span) if base else None)}"'
        edit = StepEdit(model, component.span, attribute, None, text.split('"')[1])
        return tag.insert_at, tag.insert_at, text, edit
    before = data[found.start : found.end].decode("ascii", "replace")
    after = styled(value, before)
    return found.start, found.end, after, StepEdit(model, element.span, attribute, before, after)


def _text_at(data: bytes, span: Span) -> str | None:
    """The text of the element at ``span`` (``<BaseStepSize>0.01</...>``), for its style."""
    lines = data.split(b"\n")
    if span.line > len(lines):
        return None
    line = lines[span.line - 1].decode("utf-8", "replace")
    inner = line[span.column - 1 :].partition(">")[2].partition("<")[0]
    return inner or None


def write_steps(
    config: str,
    seconds: Mapping[str, Fraction],
    out: str,
    *,
    limits: LoadLimits = LoadLimits(),
    expected: Mapping[str, str] | None = None,
) -> tuple[StepEdit, ...]:
    """Write ``config`` to ``out`` with the steps of ``seconds`` edited; the edits made.

    ``expected``: the texts the configuration was read from (``Sla.sources``); a
    configuration that changed since is refused.

    Raises:
        LoadError: ``out`` is the configuration itself, the configuration changed or
            cannot be read, or a step cannot be written (located).
        AtomicWriteError: ``out`` cannot be written.
    """
    if _same(config, out):
        raise _fail(
            "E219",
            f"the output `{out}` is the configuration itself, which is never overwritten",
            Span.point(out),
            "same file",
            "write the fixed configuration to another file, review it, then replace the original",
        )
    structure = read_structure(config, limits=limits)
    for label, text in (expected or {}).items():
        now = structure.sources.get(label)
        if now is not None and now != text:
            raise _fail(
                "E219",
                f"`{label}` changed since it was read: the steps were chosen for another text",
                Span.point(label),
                "changed",
                "run the search again",
            )
    if config.lower().endswith(".ssp"):
        return _write_archive(config, structure, seconds, out, limits)
    with open(config, "rb") as stream:
        data = read_bounded(stream, limits.max_bytes) or b""
    edited, edits = plan(structure, data, config, seconds, limits)
    write_atomic(out, edited)
    return edits


def _write_archive(
    config: str,
    structure: Structure,
    seconds: Mapping[str, Fraction],
    out: str,
    limits: LoadLimits,
) -> tuple[StepEdit, ...]:
    archive = open_archive(config, config, limits)
    try:
        label = f"{config}!{SSD_MEMBER}"
        edited, edits = plan(structure, archive.read(SSD_MEMBER), label, seconds, limits)
        members = [(info, archive.read(info.filename)) for info in archive.zip.infolist()]
        comment = archive.zip.comment
    finally:
        archive.zip.close()
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as zf:
        zf.comment = comment
        for info, content in members:
            copy = replace_info(info)
            zf.writestr(copy, edited if info.filename == SSD_MEMBER else content)
    write_atomic(out, buffer.getvalue())
    return edits


def replace_info(info: zipfile.ZipInfo) -> zipfile.ZipInfo:
    """A fresh entry with ``info``'s name, date, compression, attributes, comment and extra."""
    copy = zipfile.ZipInfo(info.filename, date_time=info.date_time)
    for name in (
        "compress_type",
        "comment",
        "extra",
        "create_system",
        "external_attr",
        "internal_attr",
    ):
        setattr(copy, name, getattr(info, name))
    return copy


def _same(a: str, b: str) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.realpath(a) == os.path.realpath(b)


def describe(edit: StepEdit) -> str:
    """``stepSize="0.05" -> "0.06" at OspSystemStructure.xml:12:5``."""
    before = "(added)" if edit.before is None else f'"{edit.before}"'
    return f'{edit.attribute} {before} -> "{edit.after}" at {edit.where}'
