"""The input boundary: ``model.yaml`` -> :class:`Sla`, ``mapping.yaml`` -> :class:`Sea`.

This is the only module that interprets the YAML tree (``docs/format.md``
describes the contract). It validates everything once, so that downstream code
can trust the model's invariants (``sla_sea.model``), and it reports every
problem it can find in a file in one :class:`~sla_sea.diagnostics.LoadError`
rather than stopping at the first: a broken model is skipped but the others
are still checked, and references to it are not reported again.
"""

from __future__ import annotations

import gc
import math
import os
import re
import stat
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path as FsPath
from types import MappingProxyType
from typing import BinaryIO, Final

from sla_sea.diagnostics import Diagnostic, Label, LoadError
from sla_sea.model import (
    TIME_UNITS,
    CoincidenceConstraint,
    Constraint,
    Dataflow,
    LatencyConstraint,
    Model,
    Path,
    Port,
    Processor,
    Sea,
    Sla,
    Value,
    default_timestep,
)
from sla_sea.source import Span
from sla_sea.suggest import Suggester, closest, did_you_mean
from sla_sea.yamlnodes import YMap, YNode, YScalar, YSeq, kind_name, parse_document

__all__ = [
    "LoadLimits",
    "load_sea",
    "load_sea_text",
    "load_sla",
    "load_sla_text",
    "parse_path",
]


@dataclass(frozen=True, slots=True)
class LoadLimits:
    """Resource limits for reading one file, so hostile input fails fast."""

    #: Largest file accepted, checked before parsing.
    max_bytes: int = 64 * 1024 * 1024
    #: Most YAML nodes walked, aliases counted once per use (refuses alias bombs).
    max_nodes: int = 2_000_000
    #: Deepest nesting of lists and mappings.
    max_depth: int = 100


_NAME: Final = r"[A-Za-z_][A-Za-z0-9_]*"
_NAME_RE: Final = re.compile(rf"{_NAME}\Z")
_ENDPOINT_RE: Final = re.compile(rf"({_NAME})(?:\.({_NAME}))?\Z")
#: The common, well-formed dataflow in one match (a large model has tens of thousands).
_DATAFLOW_RE: Final = re.compile(rf"(\s*)({_NAME})\.({_NAME})\s*->(\s*)({_NAME})\.({_NAME})\s*\Z")
_ARROW: Final = "->"
_NAME_HELP: Final = "names start with a letter or `_` and contain only letters, digits and `_`"
#: YAML 1.1 reads these plain words as booleans or null (PyYAML's resolver).
_YAML11_WORDS: Final = frozenset({"yes", "no", "on", "off", "true", "false", "null", "~", ""})
_UNIT_ALIASES: Final = {
    "sec": "s",
    "second": "s",
    "seconds": "s",
    "msec": "ms",
    "millisecond": "ms",
    "milliseconds": "ms",
    "µs": "us",
    "μs": "us",
    "usec": "us",
    "microsecond": "us",
    "microseconds": "us",
    "nsec": "ns",
    "nanosecond": "ns",
    "nanoseconds": "ns",
}
_KINDS: Final = ("continuous", "discrete")

_SLA_KEYS: Final = ("sla", "time_unit", "description", "models", "dataflows", "constraints")
_SEA_KEYS: Final = ("sea", "description", "processors")
_MODEL_KEYS: Final = (
    "period",
    "offset",
    "inputs",
    "outputs",
    "initial",
    "cost",
    "kind",
    "description",
)
_LATENCY_KEYS: Final = ("name", "latency", "min", "max", "description")
_COINCIDENCE_KEYS: Final = (
    "name",
    "coincidence",
    "paths",
    "from",
    "inputs",
    "tolerance",
    "description",
)
_PROCESSOR_KEYS: Final = ("order", "timestep")

#: How each key is written, for "missing" and "wrong type" hints.
_EXAMPLES: Final = {
    "sla": "sla: my_simulation",
    "sea": "sea: my_mapping",
    "time_unit": "time_unit: ms",
    "models": "models: {A: {period: 10, outputs: [t]}}",
    "processors": "processors: {lp1: [A, B]}",
    "period": "period: 10",
    "offset": "offset: 0",
    "timestep": "timestep: 10",
    "min": "min: 0",
    "max": "max: 10",
    "tolerance": "tolerance: 0",
    "cost": "cost: 1.5",
    "order": "order: [A, B]",
    "inputs": "inputs: [a, b]",
    "outputs": "outputs: [t]",
    "dataflows": "dataflows: [A.t -> C.a]",
    "constraints": "constraints: [{latency: A -> C, max: 10}]",
    "paths": "paths: [A -> C, B -> C]",
    "initial": "initial: {t: 0}",
}
_MINIMAL_SLA: Final = ("sla: example", "time_unit: ms", "models: {A: {period: 10}}")
_MINIMAL_SEA: Final = ("sea: example", "processors: {lp1: [A]}")
#: How many names a message lists before "and N more".
_LIST_LIMIT: Final = 8
#: Largest time value: HLA's 64-bit logical time. Also keeps every figure of a
#: report printable (Python refuses int->str beyond 4300 digits).
_MAX_TIME: Final = 2**63 - 1


def _code(text: str) -> str:
    return f"`{text}`"


def _names(names: Sequence[str], limit: int = _LIST_LIMIT) -> str:
    shown = ", ".join(f"`{n}`" for n in names[:limit])
    rest = len(names) - limit
    return shown + (f" and {rest} more" if rest > 0 else "")


def _point(span: Span) -> Span:
    return Span.point(span.file, span.line, span.column)


class _Reporter:
    """Collects diagnostics for one file."""

    def __init__(self) -> None:
        self.diagnostics: list[Diagnostic] = []

    def error(
        self,
        code: str,
        message: str,
        span: Span,
        label: str = "",
        *,
        help: str | None = None,
        secondary: Iterable[Label] = (),
        notes: Iterable[str] = (),
    ) -> None:
        self.diagnostics.append(
            Diagnostic(
                code=code,
                message=message,
                primary=Label(span, label),
                secondary=tuple(secondary),
                notes=tuple(notes),
                help=help,
            )
        )

    @property
    def count(self) -> int:
        return len(self.diagnostics)


# ---------------------------------------------------------------------------
# Reading files and the YAML tree
# ---------------------------------------------------------------------------


def read_bounded(stream: BinaryIO, max_bytes: int) -> bytes | None:
    """The stream's bytes, or None when it holds more than ``max_bytes``.

    A regular file's size is known before reading, so an oversized file costs
    no memory at all; pipes and devices (``/dev/zero``) are read up to the bound.
    """
    info = os.fstat(stream.fileno())
    if stat.S_ISREG(info.st_mode) and info.st_size > max_bytes:
        return None
    data = stream.read(max_bytes + 1)
    return None if len(data) > max_bytes else data


def _read_file(path: str | os.PathLike[str], limits: LoadLimits) -> tuple[str, str]:
    """The file's name as given and its text; ``LoadError`` (E100, E107) if unreadable."""
    file = os.fspath(path)
    where = Span.point(file)

    def fail(code: str, message: str, help_text: str | None = None) -> LoadError:
        report = _Reporter()
        report.error(code, message, where, help=help_text)
        return LoadError(report.diagnostics)

    try:
        with FsPath(file).open("rb") as stream:
            data = read_bounded(stream, limits.max_bytes)
    except FileNotFoundError:
        raise fail("E100", f"cannot read `{file}`: no such file", "check the path") from None
    except IsADirectoryError:
        raise fail(
            "E100", f"cannot read `{file}`: it is a directory", "give the path of a YAML file"
        ) from None
    except PermissionError:
        raise fail(
            "E100",
            f"cannot read `{file}`: permission denied",
            "check the file's permissions",
        ) from None
    except OSError as error:
        reason = (error.strerror or str(error)).lower()
        raise fail("E100", f"cannot read `{file}`: {reason}") from None
    if data is None:
        raise fail(*_too_large(file, limits.max_bytes))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        bad = data[error.start : error.start + 1].hex()
        help_text = "save the file as UTF-8"
        if data.startswith((b"\xff\xfe", b"\xfe\xff")):
            help_text = "the file looks like UTF-16; save it as UTF-8"
        raise fail(
            "E100",
            f"`{file}` is not UTF-8 text: byte 0x{bad} at offset {error.start} (line {line})",
            help_text,
        ) from None
    return file, text


def _too_large(file: str, max_bytes: int) -> tuple[str, str, str]:
    mib = max_bytes / (1024 * 1024)
    return (
        "E107",
        f"`{file}` is larger than the limit of {max_bytes} bytes ({mib:g} MiB)",
        "split the input, or raise the limit (`LoadLimits.max_bytes`)",
    )


def _parse(
    text: str, file: str, limits: LoadLimits, minimal: tuple[str, ...]
) -> tuple[YMap, _Reporter]:
    """The document's root mapping, or ``LoadError`` if there is no usable document."""
    report = _Reporter()
    if len(text) > limits.max_bytes or (
        len(text) * 4 > limits.max_bytes and len(text.encode("utf-8")) > limits.max_bytes
    ):
        code, message, help_text = _too_large(file, limits.max_bytes)
        report.error(code, message, Span.point(file), help=help_text)
        raise LoadError(report.diagnostics)
    # A UTF-8 byte order mark is legal but invisible; editors on Windows add it.
    text = text.removeprefix("\ufeff")
    doc = parse_document(text, file, max_nodes=limits.max_nodes, max_depth=limits.max_depth)
    report.diagnostics.extend(doc.diagnostics)
    root = doc.root
    nothing = root is None and not report.diagnostics
    blank = isinstance(root, YScalar) and root.tag == "null" and root.text == ""
    start_from = "start from a minimal document: " + ", ".join(f"`{line}`" for line in minimal)
    if nothing or blank:
        report.error("E111", "file is empty", Span.point(file), "no document", help=start_from)
        raise LoadError(report.diagnostics)
    if root is None:
        raise LoadError(report.diagnostics)
    if not isinstance(root, YMap):
        first = minimal[0].split(":")[0]
        report.error(
            "E104",
            f"the document must be a mapping of keys such as `{first}`, not {kind_name(root)}",
            root.span,
            "expected a mapping",
            help=start_from,
        )
        raise LoadError(report.diagnostics)
    return root, report


# ---------------------------------------------------------------------------
# Typed field access shared by both files
# ---------------------------------------------------------------------------


class _Fields:
    """The known keys of one mapping, after unknown and missing keys are reported."""

    __slots__ = ("keys", "values")

    def __init__(self) -> None:
        self.keys: dict[str, YScalar] = {}
        self.values: dict[str, YNode] = {}

    def get(self, key: str) -> YNode | None:
        return self.values.get(key)

    def __contains__(self, key: str) -> bool:
        return key in self.values


class _Reader:
    """Field readers that report wrong types and ranges in the contract's words."""

    def __init__(self, report: _Reporter, time_unit: str | None) -> None:
        self.report = report
        self.unit = time_unit

    # -- mappings -----------------------------------------------------------

    def fields(
        self,
        node: YMap,
        allowed: Sequence[str],
        where: str,
        anchor: Span,
        *,
        required: Sequence[str] = (),
        unknown_help: Mapping[str, str] | None = None,
    ) -> _Fields:
        out = _Fields()
        for key, value in node.entries:
            if not isinstance(key, YScalar):
                self.report.error(
                    "E103",
                    f"{where} has a complex key",
                    key.span,
                    "not a plain key",
                    help=f"keys of {where} are: {_names(allowed, 20)}",
                )
                continue
            if key.text in allowed and key.tag == "str":
                out.keys[key.text] = key
                out.values[key.text] = value
                continue
            special = (unknown_help or {}).get(key.text)
            hint = special or did_you_mean(key.text, allowed)
            self.report.error(
                "E103",
                f"unknown key `{key.text}` in {where}",
                key.span,
                "unknown key",
                help=hint or f"{where} accepts: {_names(allowed, 20)}",
            )
        for name in required:
            if name not in out.values:
                example = _EXAMPLES.get(name)
                self.report.error(
                    "E105",
                    f"{where} is missing `{name}`",
                    anchor,
                    f"`{name}` is required",
                    help=f"add {_code(example)}" if example else f"add `{name}`",
                )
        return out

    def mapping(self, node: YNode, what: str, example: str | None = None) -> YMap | None:
        if isinstance(node, YMap):
            return node
        self.report.error(
            "E104",
            f"{what} must be a mapping, not {kind_name(node)}",
            node.span,
            "expected a mapping",
            help=f"write it as {_code(example)}" if example else None,
        )
        return None

    def sequence(self, node: YNode, what: str, example: str | None = None) -> YSeq | None:
        if isinstance(node, YSeq):
            return node
        self.report.error(
            "E104",
            f"{what} must be a list, not {kind_name(node)}",
            node.span,
            "expected a list",
            help=f"write it as {_code(example)}" if example else None,
        )
        return None

    # -- strings and names --------------------------------------------------

    def string(self, node: YNode, what: str) -> str | None:
        if isinstance(node, YScalar) and node.tag == "str":
            if node.text.strip():
                return node.text
            self.report.error(
                "E106", f"{what} is empty", node.span, "empty", help=f"give {what} a value"
            )
            return None
        help_text = None
        if isinstance(node, YScalar) and node.tag != "null":
            help_text = f"quote it to make it a string: `'{node.text}'`"
        self.report.error(
            "E104",
            f"{what} must be a string, not {kind_name(node)}",
            node.span,
            "expected a string",
            help=help_text,
        )
        return None

    def name(self, node: YNode, what: str) -> str | None:
        """A model or port name: a string matching ``[A-Za-z_][A-Za-z0-9_]*``."""
        if (
            isinstance(node, YScalar)
            and node.tag in ("bool", "null")
            and node.plain
            and node.text.lower() in _YAML11_WORDS
            and _NAME_RE.match(node.text)
        ):
            self.report.error(
                "E104",
                f"{what} `{node.text}` is read as {kind_name(node)} by YAML",
                node.span,
                "not a string",
                help=f"quote the name: `'{node.text}'`",
            )
            return None
        if not isinstance(node, YScalar) or node.tag not in ("str", "int", "float", "null"):
            self.report.error(
                "E104",
                f"{what} must be a name, not {kind_name(node)}",
                node.span,
                "expected a name",
                help=_NAME_HELP,
            )
            return None
        if node.tag == "str" and _NAME_RE.match(node.text):
            return node.text
        shown = node.text if node.text else ""
        self.report.error(
            "E113",
            f"{what} `{shown}` is not a valid name" if shown else f"{what} is empty",
            node.span,
            "invalid name",
            help=_NAME_HELP,
        )
        return None

    def choice(self, node: YNode, what: str, choices: Sequence[str]) -> str | None:
        text = self.string(node, what)
        if text is None:
            return None
        if text in choices:
            return text
        hint = did_you_mean(text, choices)
        self.report.error(
            "E106",
            f"{what} must be one of {_names(choices)}, not `{text}`",
            node.span,
            "unknown value",
            help=hint or f"use one of {_names(choices)}",
        )
        return None

    # -- numbers ------------------------------------------------------------

    def integer(self, node: YNode, what: str, key: str, *, minimum: int, time: bool) -> int | None:
        """An integer ``>= minimum``; ``time`` values get hints about the time unit."""
        unit = f"`{self.unit}`" if self.unit else "the time unit"
        example = _code(_EXAMPLES.get(key, f"{key}: 10"))
        kind = f"an integer number of {unit}" if time else "an integer"
        if isinstance(node, YScalar) and node.tag == "int":
            value = node.value
            assert isinstance(value, int)  # the int tag always constructs an int; for mypy
            oddity = _yaml11_int_oddity(node.text, value)
            if oddity is not None:
                message, help_text = oddity
                self.report.error("E104", message, node.span, "ambiguous number", help=help_text)
                return None
            if value < minimum:
                bound = "positive" if minimum == 1 else f"at least {minimum}"
                self.report.error(
                    "E106",
                    f"{what} must be {bound}, got {value}",
                    node.span,
                    "out of range",
                    help=f"write {example} with a value {'> 0' if minimum == 1 else '>= 0'}",
                )
                return None
            if time and value > _MAX_TIME:
                self.report.error(
                    "E106",
                    f"{what} must be at most 2**63 - 1 ticks (64-bit logical time),"
                    f" got a {len(node.text)}-digit number",
                    node.span,
                    "out of range",
                    help="use a coarser time_unit, or check the value",
                )
                return None
            return value
        label = "expected an integer"
        if isinstance(node, YScalar) and node.tag == "float":
            value_f = node.value
            assert isinstance(value_f, float)  # the float tag always constructs a float
            help_text = self._float_help(value_f, key) if time else "write a whole number"
            self.report.error(
                "E104",
                f"{what} must be {kind}, got `{node.text}`",
                node.span,
                label,
                help=help_text,
            )
            return None
        help_text = f"write {example}"
        if isinstance(node, YScalar) and node.tag == "str":
            as_number = _number_in_text(node.text)
            if as_number is not None and not node.plain:
                help_text = f"remove the quotes: `{key}: {node.text}`"
            elif as_number is not None and float(as_number).is_integer():
                help_text = (
                    f"`{node.text}` is a string in YAML 1.1, which reads exponents only after a"
                    f" dot; write {int(as_number)}"
                )
        self.report.error(
            "E104",
            f"{what} must be {kind}, not {kind_name(node)}",
            node.span,
            label,
            help=help_text,
        )
        return None

    def _float_help(self, value: float, key: str) -> str:
        unit = self.unit
        if unit is None:
            return "times are integers in the model's time unit; write a whole number"
        if math.isfinite(value) and value.is_integer():
            return f"times are integers in the time unit `{unit}`; write {key}: {int(value)}"
        if unit in TIME_UNITS and math.isfinite(value):
            finer = TIME_UNITS[TIME_UNITS.index(unit) + 1 :]
            for i, name in enumerate(finer, start=1):
                scaled = value * 1000**i
                if abs(scaled - round(scaled)) < 1e-6 * max(1.0, abs(scaled)):
                    return (
                        f"times are integers in the time unit `{unit}`; use a finer time_unit:"
                        f" {value:g} {unit} is {round(scaled)} {name}"
                    )
        return f"times are integers in the time unit `{unit}`; round it or use a finer time_unit"

    def number(self, node: YNode, what: str, key: str) -> float | None:
        """A finite number ``>= 0`` (int or float, never a boolean)."""
        if isinstance(node, YScalar) and node.tag in ("int", "float"):
            value = node.value
            assert isinstance(value, int | float)  # for mypy: the tag fixes the type
            try:
                value = float(value)
            except OverflowError:  # an integer beyond the float range, e.g. 400 digits
                value = math.inf
            if not math.isfinite(value) or value < 0:
                self.report.error(
                    "E106",
                    f"{what} must be a finite number >= 0, got `{node.text}`",
                    node.span,
                    "out of range",
                    help=f"write {_code(_EXAMPLES.get(key, key + ': 1'))}",
                )
                return None
            return value
        self.report.error(
            "E104",
            f"{what} must be a number, not {kind_name(node)}",
            node.span,
            "expected a number",
            help=f"write {_code(_EXAMPLES.get(key, key + ': 1'))}",
        )
        return None


def _yaml11_int_oddity(text: str, value: int) -> tuple[str, str] | None:
    """A message and a help for integers YAML 1.1 reads surprisingly (``010``, ``1:30``)."""
    body = text.lstrip("+-").replace("_", "")
    if ":" in body:
        return (
            f"`{text}` is read as the base-60 number {value} by YAML 1.1",
            f"write {value}, or quote the value if it is not a number",
        )
    if len(body) > 1 and body[0] == "0" and body[1] not in "xXbB" and body.strip("0"):
        return (
            f"`{text}` is read as the octal number {value} by YAML 1.1",
            f"write {value}, or {int(body)} without the leading zero",
        )
    return None


def _number_in_text(text: str) -> float | None:
    try:
        value = float(text.replace("_", ""))
    except ValueError:
        return None
    return value if math.isfinite(value) else None


# ---------------------------------------------------------------------------
# Paths and dataflow strings
# ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Endpoint:
    """One ``model`` or ``model.port`` token of a dataflow or path string."""

    model: str
    port: str | None
    start: int
    end: int


def _endpoints(text: str) -> list[_Endpoint] | tuple[int, int, str]:
    """The ``->``-separated tokens of ``text``, or (start, end, problem) for a bad one."""
    result: list[_Endpoint] = []
    pos = 0
    while True:
        arrow = text.find(_ARROW, pos)
        stop = len(text) if arrow < 0 else arrow
        raw = text[pos:stop]
        token = raw.strip()
        start = pos + (len(raw) - len(raw.lstrip()))
        if not token:
            return (pos, max(stop, pos + 1), "a step is empty")
        match = _ENDPOINT_RE.match(token)
        if match is None:
            return (start, start + len(token), f"`{token}` is not `model` or `model.port`")
        result.append(_Endpoint(match[1], match[2], start, start + len(token)))
        if arrow < 0:
            return result
        pos = arrow + len(_ARROW)


@dataclass(slots=True)
class _ModelInfo:
    """What the loader knows of a model, even one whose definition has errors."""

    name: str
    span: Span
    #: Port names, or ``None`` when the ports could not be read (references unchecked).
    inputs: dict[str, Span] | None
    outputs: dict[str, Span] | None


@dataclass(slots=True)
class _Graph:
    """Models and dataflows indexed for path resolution (dicts: O(1) per hop)."""

    models: dict[str, _ModelInfo]
    between: dict[tuple[str, str], list[Dataflow]] = field(default_factory=dict)
    out_of: dict[str, list[Dataflow]] = field(default_factory=dict)
    by_label: dict[str, Dataflow] = field(default_factory=dict)
    #: Producer/consumer pairs of dataflows that failed to load: hops between
    #: them are not reported missing, since the real error is already reported.
    broken_pairs: set[tuple[str, str]] = field(default_factory=set)
    suggester: Suggester | None = None

    def add(self, df: Dataflow) -> None:
        self.between.setdefault((df.producer, df.consumer), []).append(df)
        self.out_of.setdefault(df.producer, []).append(df)
        self.by_label[df.label] = df

    def suggest(self, name: str) -> str | None:
        if self.suggester is None:
            self.suggester = Suggester(self.models)
        return self.suggester.did_you_mean(name)

    @classmethod
    def of_sla(cls, sla: Sla) -> _Graph:
        models = {
            m.name: _ModelInfo(
                m.name,
                m.span or Span.point(sla.file),
                {p.name: p.span or Span.point(sla.file) for p in m.inputs},
                {p.name: p.span or Span.point(sla.file) for p in m.outputs},
            )
            for m in sla.models
        }
        graph = cls(models)
        for df in sla.dataflows:
            graph.add(df)
        return graph


Locate = Callable[[int, int], Span]


class _PathReader:
    """Resolves the string and list forms of a path against a :class:`_Graph`."""

    def __init__(self, report: _Reporter, graph: _Graph) -> None:
        self.report = report
        self.graph = graph

    def node(self, node: YNode, *, simple: bool, what: str = "a path") -> Path | None:
        if isinstance(node, YScalar) and node.tag == "str":
            return self.text(node.text, node.sub_span, node.span, simple=simple)
        if isinstance(node, YSeq):
            return self.hops(node, simple=simple)
        self.report.error(
            "E104",
            f"{what} must be a string like `A -> B -> C` or a list of dataflows,"
            f" not {kind_name(node)}",
            node.span,
            "expected a path",
            help="write `A -> C`, or `[A.t -> B.a, B.x -> C.b]`",
        )
        return None

    def _model(self, name: str, span: Span) -> _ModelInfo | None:
        info = self.graph.models.get(name)
        if info is None:
            hint = self.graph.suggest(name)
            self.report.error(
                "E201",
                f"unknown model `{name}`",
                span,
                "no such model",
                help=hint or "declare it under `models`",
            )
        return info

    def text(self, text: str, locate: Locate, whole: Span, *, simple: bool) -> Path | None:
        parsed = _endpoints(text)
        if isinstance(parsed, tuple):
            start, end, problem = parsed
            self.report.error(
                "E207",
                f"invalid path `{text}`: {problem}",
                locate(start, end),
                "cannot read this step",
                help="write models joined by `->`, e.g. `A -> B -> C`, with `model.port`"
                " where a hop needs its ports",
            )
            return None
        if len(parsed) < 2:
            self.report.error(
                "E207",
                f"path `{text}` names a single model",
                whole,
                "one model",
                help=f"a path joins at least two models with `->`, e.g. `{text} -> C`"
                + (" (items of a list are separated by `,`)" if "," in text else ""),
            )
            return None
        infos: list[_ModelInfo] = []
        for ep in parsed:
            info = self._model(ep.model, locate(ep.start, ep.end))
            if info is None:
                return None
            infos.append(info)
        if any(i.inputs is None or i.outputs is None for i in infos):
            return None  # a model with unreadable ports: its own error says why
        roles = self._roles(parsed, infos, locate)
        if roles is None:
            return None
        hops: list[Dataflow] = []
        for i in range(len(parsed) - 1):
            a, b = parsed[i], parsed[i + 1]
            out_port = a.port if roles[i] == "out" else None
            in_port = b.port if roles[i + 1] == "in" else None
            hop = self._hop(a, b, out_port, in_port, locate(a.start, b.end))
            if hop is None:
                return None
            hops.append(hop)
        if simple and not self._simple(parsed, locate):
            return None
        # Keep the user's spelling (normalised): it is the path's name in reports,
        # and its ports tell apart paths that differ only by a hop's dataflow.
        written = " -> ".join(f"{ep.model}.{ep.port}" if ep.port else ep.model for ep in parsed)
        return Path(tuple(hops), span=whole, text=written)

    def _roles(
        self, parsed: list[_Endpoint], infos: list[_ModelInfo], locate: Locate
    ) -> list[str | None] | None:
        """Which hop each ``model.port`` token selects: ``in``, ``out`` or none."""
        roles: list[str | None] = []
        ok = True
        last = len(parsed) - 1
        for i, (ep, info) in enumerate(zip(parsed, infos, strict=True)):
            if ep.port is None:
                roles.append(None)
                continue
            assert info.inputs is not None and info.outputs is not None  # checked by the caller
            is_in, is_out = ep.port in info.inputs, ep.port in info.outputs
            span = locate(ep.start, ep.end)
            role: str | None = None
            if (i == 0 and is_out) or (i == last and is_in):
                role = "out" if i == 0 else "in"
            elif i == 0 and is_in:
                self.report.error(
                    "E204",
                    f"path starts at `{ep.model}.{ep.port}`, an input port",
                    span,
                    "input port",
                    help=f"name an output port of `{ep.model}`"
                    + _port_list(" (outputs: ", info.outputs, ")"),
                )
            elif i == last and is_out:
                self.report.error(
                    "E204",
                    f"path ends at `{ep.model}.{ep.port}`, an output port",
                    span,
                    "output port",
                    help=f"name an input port of `{ep.model}`"
                    + _port_list(" (inputs: ", info.inputs, ")"),
                )
            elif 0 < i < last and is_in and is_out:
                self.report.error(
                    "E207",
                    f"port `{ep.port}` of `{ep.model}` is both an input and an output",
                    span,
                    "ambiguous port",
                    help="give the path as a list of dataflows: `[A.t -> B.a, B.x -> C.b]`",
                )
            elif 0 < i < last and (is_in or is_out):
                role = "in" if is_in else "out"
            else:
                ports = [*info.inputs, *info.outputs]
                self.report.error(
                    "E202",
                    f"model `{ep.model}` has no port `{ep.port}`",
                    span,
                    "no such port",
                    help=did_you_mean(ep.port, ports)
                    or _port_list(f"ports of `{ep.model}`: ", dict.fromkeys(ports), "")
                    or f"`{ep.model}` declares no ports",
                )
            if role is None:
                ok = False
            roles.append(role)
        return roles if ok else None

    def _hop(
        self, a: _Endpoint, b: _Endpoint, out_port: str | None, in_port: str | None, span: Span
    ) -> Dataflow | None:
        pair = (a.model, b.model)
        candidates = self.graph.between.get(pair, [])
        matching = [
            df
            for df in candidates
            if (out_port is None or df.output == out_port)
            and (in_port is None or df.input == in_port)
        ]
        if len(matching) == 1:
            return matching[0]
        hop_text = f"{_ep(a.model, out_port)} -> {_ep(b.model, in_port)}"
        if matching:
            first = matching[0]
            self.report.error(
                "E208",
                f"ambiguous hop `{hop_text}`: {len(matching)} dataflows",
                span,
                "which dataflow?",
                notes=[f"candidates: {_names([df.label for df in matching])}"],
                help=f"write the hop with ports, e.g. `{first.label}`, or give the path as a"
                " list of dataflows",
            )
            return None
        if pair in self.graph.broken_pairs:
            return None  # the dataflow between them failed to load and is reported
        if candidates:
            help_text = f"dataflows from `{a.model}` to `{b.model}`: " + _names(
                [df.label for df in candidates]
            )
        else:
            feeds = list(dict.fromkeys(df.consumer for df in self.graph.out_of.get(a.model, [])))
            if feeds:
                near = closest(b.model, feeds)
                help_text = (
                    f"did you mean `{a.model} -> {near}`? " if near is not None else ""
                ) + f"`{a.model}` feeds {_names(feeds)}"
            else:
                help_text = f"`{a.model}` feeds no model; declare the dataflow under `dataflows`"
        self.report.error(
            "E209",
            f"no dataflow from `{_ep(a.model, out_port)}` to `{_ep(b.model, in_port)}`",
            span,
            "no such hop",
            help=help_text,
        )
        return None

    def _simple(self, parsed: list[_Endpoint], locate: Locate) -> bool:
        seen: set[str] = set()
        for ep in parsed:
            if ep.model in seen:
                self.report.error(
                    "E207",
                    f"path visits `{ep.model}` twice",
                    locate(ep.start, ep.end),
                    "visited again here",
                    help="a constraint's path visits each model at most once",
                )
                return False
            seen.add(ep.model)
        return True

    def hops(self, node: YSeq, *, simple: bool) -> Path | None:
        if not node.items:
            self.report.error(
                "E207",
                "path lists no dataflow",
                node.span,
                "empty path",
                help="list the dataflows in order, e.g. `[A.t -> B.a, B.x -> C.b]`",
            )
            return None
        hops: list[Dataflow] = []
        ok = True
        for item in node.items:
            df = self._listed_dataflow(item)
            if df is None:
                ok = False
                continue
            if ok and hops and hops[-1].consumer != df.producer:
                self.report.error(
                    "E207",
                    f"dataflow `{df.label}` does not continue the path, which reaches"
                    f" `{hops[-1].consumer}`",
                    item.span,
                    "broken chain",
                    help="each dataflow must start at the model where the previous one ends",
                )
                ok = False
            hops.append(df)
        if not ok:
            return None
        if simple:
            seen = {hops[0].producer}
            for df, item in zip(hops, node.items, strict=True):
                if df.consumer in seen:
                    self.report.error(
                        "E207",
                        f"path visits `{df.consumer}` twice",
                        item.span,
                        "visited again here",
                        help="a constraint's path visits each model at most once",
                    )
                    return None
                seen.add(df.consumer)
        return Path(tuple(hops), span=node.span)

    def _listed_dataflow(self, item: YNode) -> Dataflow | None:
        if not (isinstance(item, YScalar) and item.tag == "str"):
            self.report.error(
                "E104",
                f"a hop of a path must be a dataflow string, not {kind_name(item)}",
                item.span,
                "expected a dataflow",
                help="write `producer.port -> consumer.port`",
            )
            return None
        parsed = _endpoints(item.text)
        if (
            isinstance(parsed, tuple)
            or len(parsed) != 2
            or None in (parsed[0].port, parsed[1].port)
        ):
            self.report.error(
                "E207",
                f"`{item.text}` is not a dataflow",
                item.span,
                "expected `producer.port -> consumer.port`",
                help="each hop of a path given as a list is a dataflow `producer.port ->"
                " consumer.port`",
            )
            return None
        a, b = parsed
        label = f"{a.model}.{a.port} -> {b.model}.{b.port}"
        found = self.graph.by_label.get(label)
        if found is not None:
            return found
        for ep in (a, b):
            info = self._model(ep.model, item.sub_span(ep.start, ep.end))
            if info is None:
                return None
            if info.inputs is None:
                return None
        if (a.model, b.model) in self.graph.broken_pairs:
            return None
        between = [df.label for df in self.graph.between.get((a.model, b.model), [])]
        hint = closest(label, between or [df.label for df in self.graph.out_of.get(a.model, [])])
        self.report.error(
            "E209",
            f"`{label}` is not a dataflow of the model",
            item.span,
            "no such dataflow",
            help=(f"did you mean `{hint}`?" if hint else "declare it under `dataflows`"),
        )
        return None


def _ep(model: str, port: str | None) -> str:
    return model if port is None else f"{model}.{port}"


def _port_list(prefix: str, ports: Mapping[str, object] | None, suffix: str) -> str:
    if not ports:
        return ""
    return prefix + _names(list(ports)) + suffix


# ---------------------------------------------------------------------------
# The SLA
# ---------------------------------------------------------------------------


class _SlaLoader(_Reader):
    """Reads the model file; collects every problem in ``report``."""

    def __init__(self, report: _Reporter, file: str) -> None:
        super().__init__(report, None)
        self.file = file
        self.infos: dict[str, _ModelInfo] = {}
        self.models: list[Model] = []
        self.graph = _Graph(self.infos)
        self.dataflows: list[Dataflow] = []
        self.fed: dict[tuple[str, str], Dataflow] = {}

    def load(self, root: YMap) -> Sla | None:
        fields = self.fields(
            root,
            _SLA_KEYS,
            "the model file",
            _point(root.span),
            required=("sla", "time_unit", "models"),
            unknown_help=dict.fromkeys(
                ("sea", "processors"),
                "this looks like a mapping (SEA) file; the model (SLA) file starts with `sla:`",
            ),
        )
        name = self._opt(fields, "sla", lambda n: self.string(n, "`sla` (the model's name)"))
        unit_node = fields.get("time_unit")
        if unit_node is not None:
            self.unit = self._time_unit(unit_node)
        description = self._opt(fields, "description", lambda n: self.string(n, "`description`"))
        models_node = fields.get("models")
        if models_node is not None:
            self._models(models_node, fields.keys["models"].span)
        dataflows_node = fields.get("dataflows")
        if dataflows_node is not None:
            self._dataflows(dataflows_node)
        constraints: tuple[Constraint, ...] = ()
        constraints_node = fields.get("constraints")
        if constraints_node is not None:
            constraints = self._constraints(constraints_node)
        if self.report.count or name is None or self.unit is None:
            return None
        return Sla(
            name=name,
            time_unit=self.unit,
            models=tuple(self.models),
            dataflows=tuple(self.dataflows),
            constraints=constraints,
            description=description,
            file=self.file,
            span=fields.values["sla"].span,
        )

    @staticmethod
    def _opt(fields: _Fields, key: str, read: Callable[[YNode], str | None]) -> str | None:
        node = fields.get(key)
        return read(node) if node is not None else None

    def _time_unit(self, node: YNode) -> str | None:
        text = self.string(node, "`time_unit`")
        if text is None:
            return None
        if text in TIME_UNITS:
            return text
        alias = _UNIT_ALIASES.get(text.lower())
        hint = f"did you mean `{alias}`?" if alias else did_you_mean(text, TIME_UNITS)
        self.report.error(
            "E106",
            f"unknown time unit `{text}`",
            node.span,
            "not a time unit",
            help=(hint + " " if hint else "") + f"use one of {_names(TIME_UNITS)}",
        )
        return None

    # -- models -------------------------------------------------------------

    def _models(self, node: YNode, key_span: Span) -> None:
        models = self.mapping(node, "`models`", _EXAMPLES["models"])
        if models is None:
            return
        if not models.entries:
            self.report.error(
                "E106",
                "`models` declares no model",
                key_span,
                "no models",
                help=f"declare at least one: {_code(_EXAMPLES['models'])}",
            )
            return
        for key, value in models.entries:
            name = self.name(key, "model name")
            if name is None:
                if isinstance(key, YScalar) and key.text:
                    # Known by its text, so that references to it are not reported again.
                    self.infos.setdefault(key.text, _ModelInfo(key.text, key.span, None, None))
                continue
            before = self.report.count
            info = _ModelInfo(name, key.span, None, None)
            self.infos[name] = info
            model = self._model(name, key, value, info)
            if model is not None and self.report.count == before:
                self.models.append(model)

    def _model(self, name: str, key: YNode, value: YNode, info: _ModelInfo) -> Model | None:
        where = f"model `{name}`"
        if isinstance(value, YScalar) and value.tag == "null":
            self.report.error(
                "E105",
                f"{where} has no definition",
                key.span,
                "empty model",
                help=f"give at least a period: `{name}: {{period: 10}}`",
            )
            return None
        body = self.mapping(value, where, f"{name}: {{period: 10, outputs: [t]}}")
        if body is None:
            return None
        f = self.fields(body, _MODEL_KEYS, where, key.span, required=("period",))
        period = offset = None
        if "period" in f:
            period = self.integer(
                f.values["period"], f"`period` of `{name}`", "period", minimum=1, time=True
            )
        if "offset" in f:
            offset = self.integer(
                f.values["offset"], f"`offset` of `{name}`", "offset", minimum=0, time=True
            )
            if offset is not None and period is not None and offset >= period:
                self.report.error(
                    "E106",
                    f"`offset` {offset} of `{name}` is not below its period {period}",
                    f.values["offset"].span,
                    "offset >= period",
                    help=f"use an offset from 0 to {period - 1}",
                    secondary=[Label(f.values["period"].span, "period declared here")],
                )
                offset = None
        inputs, outputs = self._ports(name, f)
        info.inputs = {p.name: p.span or key.span for p in inputs} if inputs is not None else None
        info.outputs = (
            {p.name: p.span or key.span for p in outputs} if outputs is not None else None
        )
        cost = self.number(f.values["cost"], f"`cost` of `{name}`", "cost") if "cost" in f else None
        kind = self.choice(f.values["kind"], f"`kind` of `{name}`", _KINDS) if "kind" in f else None
        description = (
            self.string(f.values["description"], f"`description` of `{name}`")
            if "description" in f
            else None
        )
        initial: dict[str, Value] = {}
        if "initial" in f and outputs is not None and inputs is not None:
            initial = self._initial(name, f.values["initial"], inputs, outputs)
        if period is None or inputs is None or outputs is None:
            return None
        return Model(
            name=name,
            period=period,
            offset=offset or 0,
            inputs=inputs,
            outputs=outputs,
            initial=MappingProxyType(initial),
            cost=cost,
            kind=kind,
            description=description,
            span=key.span,
        )

    def _ports(
        self, model: str, f: _Fields
    ) -> tuple[tuple[Port, ...] | None, tuple[Port, ...] | None]:
        seen: dict[str, tuple[str, Span]] = {}
        result: list[tuple[Port, ...] | None] = []
        for key in ("inputs", "outputs"):
            node = f.get(key)
            if node is None:
                result.append(())
                continue
            seq = self.sequence(node, f"`{key}` of `{model}`", _EXAMPLES[key])
            if seq is None:
                result.append(None)
                continue
            ports: list[Port] = []
            for item in seq.items:
                port = self.name(item, "port name")
                if port is None:
                    continue
                first = seen.get(port)
                if first is not None:
                    direction = "an input" if first[0] == "inputs" else "an output"
                    both = first[0] != key
                    self.report.error(
                        "E205",
                        f"port `{port}` of `{model}` is both an input and an output"
                        if both
                        else f"port `{port}` is declared twice in `{model}`",
                        item.span,
                        "declared again here",
                        secondary=[Label(first[1], f"declared as {direction} here")],
                        help="give every port of a model its own name"
                        if both
                        else "remove the second entry",
                    )
                    continue
                seen[port] = (key, item.span)
                ports.append(Port(port, item.span))
            result.append(tuple(ports))
        return result[0], result[1]

    def _initial(
        self, model: str, node: YNode, inputs: tuple[Port, ...], outputs: tuple[Port, ...]
    ) -> dict[str, Value]:
        body = self.mapping(node, f"`initial` of `{model}`", _EXAMPLES["initial"])
        if body is None:
            return {}
        out_names = [p.name for p in outputs]
        in_names = {p.name for p in inputs}
        values: dict[str, Value] = {}
        for key, value in body.entries:
            port = self.name(key, "port name")
            if port is None:
                continue
            if port not in out_names:
                if port in in_names:
                    message = f"`{port}` is an input port of `{model}`"
                    help_text = "`initial` gives the values of output ports, read before the"
                    help_text += " model first runs"
                else:
                    message = f"model `{model}` has no output port `{port}`"
                    help_text = did_you_mean(port, out_names) or (
                        f"output ports of `{model}`: {_names(out_names)}"
                        if out_names
                        else f"`{model}` declares no output ports"
                    )
                self.report.error("E202", message, key.span, "not an output port", help=help_text)
                continue
            parsed = _initial_value(value)
            if parsed is None:
                self.report.error(
                    "E216",
                    f"initial value of `{model}.{port}` must be a number, a boolean or a list of"
                    f" numbers, not {kind_name(value)}",
                    value.span,
                    "invalid initial value",
                    help=f"write e.g. `{port}: 0` or `{port}: [0.0, 0.0]`",
                )
                continue
            values[port] = parsed
        return values

    # -- dataflows ----------------------------------------------------------

    def _dataflows(self, node: YNode) -> None:
        seq = self.sequence(node, "`dataflows`", _EXAMPLES["dataflows"])
        if seq is None:
            return
        for item in seq.items:
            self._dataflow(item)

    def _dataflow(self, item: YNode) -> None:
        form = "write `producer.port -> consumer.port`"
        if not (isinstance(item, YScalar) and item.tag == "str"):
            self.report.error(
                "E104",
                f"a dataflow must be a string, not {kind_name(item)}",
                item.span,
                "expected a dataflow",
                help=form
                + (" (a `: ` inside an item makes it a mapping)" if isinstance(item, YMap) else ""),
            )
            return
        fast = _DATAFLOW_RE.match(item.text)
        if fast is not None and self._fast_dataflow(fast, item):
            return
        parsed = _endpoints(item.text)
        if isinstance(parsed, tuple) or len(parsed) != 2:
            span = item.sub_span(parsed[0], parsed[1]) if isinstance(parsed, tuple) else item.span
            self.report.error(
                "E203",
                f"`{item.text}` is not a dataflow",
                span,
                "expected `producer.port -> consumer.port`",
                help=form,
            )
            return
        producer, consumer = parsed
        for ep in (producer, consumer):
            if ep.port is None:
                info = self.infos.get(ep.model)
                ports = (
                    (info.outputs if ep is producer else info.inputs) if info is not None else None
                )
                direction = "output" if ep is producer else "input"
                suggestion = (
                    f"; e.g. `{ep.model}.{next(iter(ports))}`" if ports and len(ports) == 1 else ""
                )
                self.report.error(
                    "E203",
                    f"`{ep.model}` in dataflow `{item.text}` names no port",
                    item.sub_span(ep.start, ep.end),
                    "port missing",
                    help=f"name the {direction} port: `{ep.model}.port`{suggestion}",
                )
                self.graph.broken_pairs.add((producer.model, consumer.model))
                return
        ok = self._endpoint(producer, item, produce=True)
        ok = self._endpoint(consumer, item, produce=False) and ok
        if not ok:
            self.graph.broken_pairs.add((producer.model, consumer.model))
            return
        assert producer.port is not None and consumer.port is not None  # checked above
        df = Dataflow(producer.model, producer.port, consumer.model, consumer.port, item.span)
        self._add_dataflow(df, item)

    def _fast_dataflow(self, match: re.Match[str], item: YScalar) -> bool:
        """Adds a well-formed dataflow whose names all resolve; ``False`` to diagnose it."""
        producer, output, consumer, input_ = match[2], match[3], match[5], match[6]
        p, c = self.infos.get(producer), self.infos.get(consumer)
        if (
            p is None
            or c is None
            or p.outputs is None
            or c.inputs is None
            or output not in p.outputs
            or input_ not in c.inputs
        ):
            return False
        self._add_dataflow(Dataflow(producer, output, consumer, input_, item.span), item)
        return True

    def _add_dataflow(self, df: Dataflow, item: YScalar) -> None:
        first = self.fed.get((df.consumer, df.input))
        if first is not None:
            same = first.label == df.label
            self.report.error(
                "E206",
                f"dataflow `{df.label}` is declared twice"
                if same
                else f"input `{df.consumer}.{df.input}` is fed by two dataflows",
                item.span,
                "declared again here" if same else "second dataflow",
                secondary=[Label(first.span or item.span, "first declared here")],
                help="remove one of them"
                if same
                else "an input port is fed by at most one dataflow; give the consumer another"
                " input port",
            )
            return
        self.fed[(df.consumer, df.input)] = df
        self.dataflows.append(df)
        self.graph.add(df)

    def _endpoint(self, ep: _Endpoint, item: YScalar, *, produce: bool) -> bool:
        span = item.sub_span(ep.start, ep.end)
        info = self.infos.get(ep.model)
        if info is None:
            hint = self.graph.suggest(ep.model)
            self.report.error(
                "E201",
                f"unknown model `{ep.model}` in dataflow `{item.text}`",
                span,
                "no such model",
                help=hint or "declare it under `models`",
            )
            return False
        if info.inputs is None or info.outputs is None:
            return False  # its ports could not be read; that error is reported
        assert ep.port is not None  # the caller checked
        wanted, other = (info.outputs, info.inputs) if produce else (info.inputs, info.outputs)
        if ep.port in wanted:
            return True
        if ep.port in other:
            self.report.error(
                "E204",
                f"dataflow {'starts at' if produce else 'ends at'} `{ep.model}.{ep.port}`,"
                f" an {'input' if produce else 'output'} port",
                span,
                f"{'input' if produce else 'output'} port",
                secondary=[Label(other[ep.port], "declared here")],
                help="a dataflow goes from an output port to an input port:"
                " `producer.output -> consumer.input`",
            )
            return False
        direction = "output" if produce else "input"
        self.report.error(
            "E202",
            f"model `{ep.model}` has no {direction} port `{ep.port}`",
            span,
            "no such port",
            help=did_you_mean(ep.port, list(wanted))
            or (
                f"{direction} ports of `{ep.model}`: {_names(list(wanted))}"
                if wanted
                else f"declare it: `{direction}s: [{ep.port}]` in `{ep.model}`"
            ),
        )
        return False

    # -- constraints --------------------------------------------------------

    def _constraints(self, node: YNode) -> tuple[Constraint, ...]:
        seq = self.sequence(node, "`constraints`", _EXAMPLES["constraints"])
        if seq is None:
            return ()
        paths = _PathReader(self.report, self.graph)
        named: dict[str, Span] = {}
        drafts: list[tuple[int, Constraint]] = []
        for index, item in enumerate(seq.items, start=1):
            body = self.mapping(item, f"constraint {index}", "{latency: A -> C, max: 10}")
            if body is None:
                continue
            constraint = self._constraint(body, index, paths, named)
            if constraint is not None:
                drafts.append((index, constraint))
        result: list[Constraint] = []
        for index, constraint in drafts:
            if constraint.name:
                result.append(constraint)
                continue
            base = _derived_name(constraint, index)
            derived, n = base, 1
            while derived in named:
                n += 1
                derived = f"{base}-{n}"
            named[derived] = constraint.span or Span.point(self.file)
            result.append(_renamed(constraint, derived))
        return tuple(result)

    def _constraint(
        self, body: YMap, index: int, paths: _PathReader, named: dict[str, Span]
    ) -> Constraint | None:
        keys = {k.text: k for k, _ in body.entries if isinstance(k, YScalar)}
        where = f"constraint {index}"
        given = next(
            (v for k, v in body.entries if isinstance(k, YScalar) and k.text == "name"), None
        )
        if isinstance(given, YScalar) and given.tag == "str" and given.text.strip():
            where = f"constraint `{given.text}`"
        if "latency" in keys and "coincidence" in keys:
            self.report.error(
                "E217",
                f"{where} is both a `latency` and a `coincidence` constraint",
                keys["coincidence"].span,
                "second kind",
                secondary=[Label(keys["latency"].span, "first kind")],
                help="write two constraints, one of each kind",
            )
            return None
        if "latency" in keys:
            allowed: Sequence[str] = _LATENCY_KEYS
        elif "coincidence" in keys:
            allowed = _COINCIDENCE_KEYS
        else:
            allowed = tuple(dict.fromkeys((*_LATENCY_KEYS, *_COINCIDENCE_KEYS)))
        f = self.fields(body, allowed, where, _point(body.span))
        if "latency" not in f and "coincidence" not in f:
            self.report.error(
                "E105",
                f"{where} has neither `latency` nor `coincidence`",
                _point(body.span),
                "unknown kind of constraint",
                help="start it with `latency: A -> C` (then `min`/`max`) or `coincidence: C`"
                " (then `paths` or `from`)",
            )
            return None
        name = ""
        name_node = f.get("name")
        if name_node is not None:
            name = self.string(name_node, f"`name` of {where}") or ""
            first = named.get(name) if name else None
            if first is not None:
                self.report.error(
                    "E114",
                    f"two constraints are named `{name}`",
                    name_node.span,
                    "named again here",
                    secondary=[Label(first, "first named here")],
                    help="give every constraint its own name",
                )
            elif name:
                named[name] = name_node.span
        if name:
            where = f"constraint `{name}`"
        description = (
            self.string(f.values["description"], f"`description` of {where}")
            if "description" in f
            else None
        )
        kind_key = f.keys["latency"] if "latency" in f else f.keys["coincidence"]
        span = name_node.span if name_node is not None else kind_key.span
        before = self.report.count
        constraint: Constraint | None
        if "latency" in f:
            constraint = self._latency(
                f, where=where, name=name, description=description, span=span, paths=paths
            )
        else:
            constraint = self._coincidence(
                f, where=where, name=name, description=description, span=span, paths=paths
            )
        return constraint if self.report.count == before else None

    def _latency(
        self,
        f: _Fields,
        *,
        where: str,
        name: str,
        description: str | None,
        span: Span,
        paths: _PathReader,
    ) -> LatencyConstraint | None:
        path = paths.node(f.values["latency"], simple=True, what=f"`latency` of {where}")
        bounds: dict[str, int | None] = {}
        for key in ("min", "max"):
            node = f.get(key)
            bounds[key] = (
                self.integer(node, f"`{key}` of {where}", key, minimum=0, time=True)
                if node is not None
                else None
            )
        if "min" not in f and "max" not in f:
            self.report.error(
                "E210",
                f"latency {where} has neither `min` nor `max`",
                f.keys["latency"].span,
                "no bound",
                help="add `max: 10` (and/or `min: 0`), in the time unit"
                + (f" `{self.unit}`" if self.unit else ""),
            )
            return None
        lo, hi = bounds["min"], bounds["max"]
        if lo is not None and hi is not None and lo > hi:
            self.report.error(
                "E210",
                f"`min` of {where} is greater than its `max`: {lo} > {hi}",
                f.values["min"].span,
                "min > max",
                secondary=[Label(f.values["max"].span, "max declared here")],
                help="swap the values, or make `min` at most `max`",
            )
            return None
        if path is None:
            return None
        return LatencyConstraint(
            name=name, path=path, min=lo, max=hi, description=description, span=span
        )

    def _coincidence(
        self,
        f: _Fields,
        *,
        where: str,
        name: str,
        description: str | None,
        span: Span,
        paths: _PathReader,
    ) -> CoincidenceConstraint | None:
        consumer_node = f.values["coincidence"]
        consumer = self.name(consumer_node, f"`coincidence` of {where} (the consumer)")
        info: _ModelInfo | None = None
        if consumer is not None:
            info = self.infos.get(consumer)
            if info is None:
                self.report.error(
                    "E201",
                    f"unknown model `{consumer}`",
                    consumer_node.span,
                    "no such model",
                    help=self.graph.suggest(consumer) or "declare it under `models`",
                )
        tolerance = 0
        if "tolerance" in f:
            tolerance = (
                self.integer(
                    f.values["tolerance"],
                    f"`tolerance` of {where}",
                    "tolerance",
                    minimum=0,
                    time=True,
                )
                or 0
            )
        has_paths, has_from = "paths" in f, "from" in f
        if has_paths and has_from:
            self.report.error(
                "E211",
                f"{where} gives both `paths` and `from`",
                f.keys["from"].span,
                "second way to give the paths",
                secondary=[Label(f.keys["paths"].span, "`paths` given here")],
                help="keep `paths` (explicit) or `from` (every simple path from a model)",
            )
            return None
        if not has_paths and not has_from:
            self.report.error(
                "E211",
                f"coincidence {where} gives neither `paths` nor `from`",
                f.keys["coincidence"].span,
                "which paths?",
                help="add `paths: [A -> C, B -> C]`, or `from: S` for every path from `S`",
            )
            return None
        if "inputs" in f and not has_from:
            self.report.error(
                "E211",
                f"`inputs` of {where} needs `from`",
                f.keys["inputs"].span,
                "only with `from`",
                help="`inputs` limits the paths found with `from`; with `paths`, list only the"
                " paths you mean",
            )
            return None
        if consumer is None or info is None:
            return None
        if has_paths:
            found = self._group(f.values["paths"], where, consumer, paths)
            if found is None:
                return None
            return CoincidenceConstraint(
                name=name,
                consumer=consumer,
                paths=found,
                tolerance=tolerance,
                description=description,
                span=span,
            )
        source = self._source(f.values["from"], where, consumer)
        inputs = self._group_inputs(f.get("inputs"), where, consumer, info)
        if source is None or inputs is False or inputs is True:
            return None
        return CoincidenceConstraint(
            name=name,
            consumer=consumer,
            source=source,
            inputs=inputs,
            tolerance=tolerance,
            description=description,
            span=span,
        )

    def _group(
        self, node: YNode, where: str, consumer: str, paths: _PathReader
    ) -> tuple[Path, ...] | None:
        seq = self.sequence(node, f"`paths` of {where}", _EXAMPLES["paths"])
        if seq is None:
            return None
        if len(seq.items) < 2:
            self.report.error(
                "E211",
                f"{where} needs at least 2 paths, got {len(seq.items)}",
                seq.span,
                "too few paths",
                help="list two or more paths ending at"
                f" `{consumer}`, e.g. `paths: [X -> {consumer}, Y -> {consumer}]`",
            )
            return None
        found: list[Path] = []
        seen: dict[tuple[Dataflow, ...], Span] = {}
        ok = True
        for item in seq.items:
            path = paths.node(item, simple=True)
            if path is None:
                ok = False
                continue
            if path.consumer != consumer:
                self.report.error(
                    "E211",
                    f"path `{path.label}` ends at `{path.consumer}`, not at the consumer"
                    f" `{consumer}` of {where}",
                    item.span,
                    f"does not end at `{consumer}`",
                    help=f"every path of a coincidence group ends at `{consumer}`",
                )
                ok = False
                continue
            first = seen.get(path.hops)
            if first is not None:
                self.report.error(
                    "E211",
                    f"path `{path.label}` is listed twice in {where}",
                    item.span,
                    "listed again here",
                    secondary=[Label(first, "first listed here")],
                    help="remove the second one",
                )
                ok = False
                continue
            seen[path.hops] = item.span
            found.append(path)
        return tuple(found) if ok else None

    def _source(self, node: YNode, where: str, consumer: str) -> str | None:
        source = self.name(node, f"`from` of {where}")
        if source is None:
            return None
        if source not in self.infos:
            self.report.error(
                "E201",
                f"unknown model `{source}`",
                node.span,
                "no such model",
                help=self.graph.suggest(source) or "declare it under `models`",
            )
            return None
        if source == consumer:
            self.report.error(
                "E211",
                f"`from` of {where} is its consumer `{consumer}`",
                node.span,
                "source is the consumer",
                help="name the model where the paths start; they end at the consumer",
            )
            return None
        return source

    def _group_inputs(
        self, node: YNode | None, where: str, consumer: str, info: _ModelInfo
    ) -> tuple[str, ...] | bool | None:
        """The ``inputs`` filter: a tuple, ``None`` (absent) or ``False`` (invalid)."""
        if node is None:
            return None
        seq = self.sequence(node, f"`inputs` of {where}", "inputs: [a, b]")
        if seq is None:
            return False
        if not seq.items:
            self.report.error(
                "E211",
                f"`inputs` of {where} lists no input port",
                seq.span,
                "empty filter",
                help="list input ports of the consumer, or remove `inputs` to keep every path",
            )
            return False
        ok = True
        names: list[str] = []
        for item in seq.items:
            port = self.name(item, "port name")
            if port is None:
                ok = False
                continue
            if info.inputs is None or info.outputs is None:
                ok = False
                continue
            if port not in info.inputs:
                is_output = port in info.outputs
                self.report.error(
                    "E202",
                    f"`{port}` is an output port of `{consumer}`, not an input"
                    if is_output
                    else f"model `{consumer}` has no input port `{port}`",
                    item.span,
                    "not an input port",
                    help=did_you_mean(port, list(info.inputs))
                    or _port_list(f"input ports of `{consumer}`: ", info.inputs, "")
                    or f"`{consumer}` declares no input ports",
                )
                ok = False
                continue
            names.append(port)
        return tuple(names) if ok else False


def _initial_value(node: YNode) -> Value | None:
    if isinstance(node, YScalar):
        if node.tag in ("int", "bool"):
            assert isinstance(node.value, int)  # bool is an int; the tag fixes the type
            return node.value
        if node.tag == "float":
            assert isinstance(node.value, float)
            return node.value
        return None
    if isinstance(node, YSeq):
        numbers: list[float] = []
        for item in node.items:
            if not (isinstance(item, YScalar) and item.tag in ("int", "float")):
                return None
            assert isinstance(item.value, int | float)
            try:
                numbers.append(float(item.value))
            except OverflowError:  # an integer beyond the float range
                return None
        return tuple(numbers)
    return None


def _derived_name(constraint: Constraint, index: int) -> str:
    if isinstance(constraint, LatencyConstraint):
        return f"latency-{constraint.path.source}-{constraint.path.consumer}-{index}"
    return f"coincidence-{constraint.consumer}-{index}"


def _renamed(constraint: Constraint, name: str) -> Constraint:
    if isinstance(constraint, LatencyConstraint):
        return LatencyConstraint(
            name=name,
            path=constraint.path,
            min=constraint.min,
            max=constraint.max,
            description=constraint.description,
            span=constraint.span,
        )
    return CoincidenceConstraint(
        name=name,
        consumer=constraint.consumer,
        paths=constraint.paths,
        source=constraint.source,
        inputs=constraint.inputs,
        tolerance=constraint.tolerance,
        description=constraint.description,
        span=constraint.span,
    )


# ---------------------------------------------------------------------------
# The SEA
# ---------------------------------------------------------------------------


class _SeaLoader(_Reader):
    """Reads the mapping file against a loaded SLA."""

    def __init__(self, report: _Reporter, file: str, sla: Sla) -> None:
        super().__init__(report, sla.time_unit)
        self.file = file
        self.sla = sla
        self.placed: dict[str, tuple[str, Span]] = {}
        self.suggester = Suggester(sla.model_names)

    def load(self, root: YMap) -> Sea | None:
        fields = self.fields(
            root,
            _SEA_KEYS,
            "the mapping file",
            _point(root.span),
            required=("sea", "processors"),
            unknown_help=dict.fromkeys(
                ("sla", "models", "time_unit", "dataflows"),
                "this looks like a model (SLA) file; the mapping (SEA) file starts with `sea:`",
            ),
        )
        name_node = fields.get("sea")
        name = self.string(name_node, "`sea` (the mapping's name)") if name_node else None
        description_node = fields.get("description")
        description = self.string(description_node, "`description`") if description_node else None
        processors: list[Processor] = []
        node = fields.get("processors")
        if node is not None:
            key_span = fields.keys["processors"].span
            processors = self._processors(node, key_span)
        if self.report.count or name is None or name_node is None:
            return None
        return Sea(
            name=name,
            processors=tuple(processors),
            description=description,
            file=self.file,
            span=name_node.span,
        )

    def _processors(self, node: YNode, key_span: Span) -> list[Processor]:
        body = self.mapping(node, "`processors`", _EXAMPLES["processors"])
        if body is None:
            return []
        result: list[Processor] = []
        if not body.entries:
            self.report.error(
                "E106",
                "`processors` declares no processor",
                key_span,
                "no processors",
                help=f"map every model: {_code(_EXAMPLES['processors'])}",
            )
        for key, value in body.entries:
            processor = self._processor(key, value)
            if processor is not None:
                result.append(processor)
        unmapped = [m for m in self.sla.model_names if m not in self.placed]
        if unmapped and body.entries:
            first = result[0].name if result else "lp1"
            message = (
                f"model `{unmapped[0]}` is not mapped to a processor"
                if len(unmapped) == 1
                else f"{len(unmapped)} models are not mapped to a processor: {_names(unmapped)}"
            )
            self.report.error(
                "E213",
                message,
                key_span,
                "every model must be mapped",
                help=f"add {'it' if len(unmapped) == 1 else 'them'} to a processor, e.g."
                f" `{first}: [..., {unmapped[0]}]`",
            )
        return result

    def _processor(self, key: YNode, value: YNode) -> Processor | None:
        name = self.string(key, "processor name")
        if name is None:
            return None
        where = f"processor `{name}`"
        order_node: YNode | None = None
        ts_node: YNode | None = None
        if isinstance(value, YScalar) and value.tag == "null":
            pass
        elif isinstance(value, YMap):
            f = self.fields(value, _PROCESSOR_KEYS, where, key.span, required=("order",))
            order_node, ts_node = f.get("order"), f.get("timestep")
            if order_node is None:
                return None
        elif isinstance(value, YSeq):
            order_node = value
        else:
            self.report.error(
                "E104",
                f"{where} must be a list of models or a mapping with `order`, not"
                f" {kind_name(value)}",
                value.span,
                "expected a list",
                help=f"write `{name}: [A, B]` or `{name}: {{order: [A, B], timestep: 10}}`",
            )
            return None
        before = self.report.count
        order: list[str] = []
        spans: list[Span] = []
        seq = (
            self.sequence(order_node, f"`order` of {where}", "order: [A, B]")
            if order_node is not None
            else None
        )
        if order_node is not None and seq is None:
            return None
        for item in seq.items if seq is not None else ():
            model = self._entry(item, name)
            if model is not None:
                order.append(model)
                spans.append(item.span)
        if (seq is None or not seq.items) and self.report.count == before:
            self.report.error(
                "E215",
                f"{where} runs no model",
                key.span,
                "empty processor",
                help=f"list its models, e.g. `{name}: [A, B]`, or remove the processor",
            )
        timestep: int | None = None
        if ts_node is not None:
            timestep = self.integer(
                ts_node, f"`timestep` of {where}", "timestep", minimum=1, time=True
            )
            if timestep is not None:
                self._check_timestep(name, timestep, ts_node.span, order, spans)
        if self.report.count != before:
            return None
        models = [self.sla.model(m) for m in order]
        times = tuple(v for m in models for v in (m.period, m.offset) if v)
        return Processor(
            name=name,
            order=tuple(order),
            timestep=timestep if timestep is not None else default_timestep(times),
            timestep_given=timestep is not None,
            span=key.span,
            entry_spans=tuple(spans),
        )

    def _entry(self, item: YNode, processor: str) -> str | None:
        model = self.name(item, "model name")
        if model is None:
            return None
        if not self.sla.has_model(model):
            self.report.error(
                "E201",
                f"unknown model `{model}` on processor `{processor}`",
                item.span,
                "no such model",
                help=self.suggester.did_you_mean(model)
                or f"the models of `{self.sla.name}` are {_names(self.sla.model_names)}",
            )
            return None
        first = self.placed.get(model)
        if first is not None:
            where = "again on" if first[0] == processor else "also on"
            self.report.error(
                "E212",
                f"model `{model}` is mapped twice: on `{first[0]}` and {where} `{processor}`"
                if first[0] != processor
                else f"model `{model}` is listed twice on `{processor}`",
                item.span,
                "mapped again here",
                secondary=[Label(first[1], "first mapped here")],
                help="map every model to exactly one processor, once",
            )
            return None
        self.placed[model] = (processor, item.span)
        return model

    def _check_timestep(
        self, processor: str, timestep: int, span: Span, order: list[str], spans: list[Span]
    ) -> None:
        problems: list[tuple[str, str, int, Span]] = []
        for model_name, entry in zip(order, spans, strict=True):
            model = self.sla.model(model_name)
            if model.period % timestep:
                problems.append((model_name, "period", model.period, entry))
            elif model.offset % timestep:
                problems.append((model_name, "offset", model.offset, entry))
        if not problems:
            return
        model_name, what, value, entry = problems[0]
        times = tuple(
            v for m in order for v in (self.sla.model(m).period, self.sla.model(m).offset) if v
        )
        g = default_timestep(times)
        notes = [f"it does not divide the {w} {v} of `{m}` either" for m, w, v, _ in problems[1:6]]
        if len(problems) > 6:
            notes.append(f"and {len(problems) - 6} more models")
        self.report.error(
            "E214",
            f"timestep {timestep} of `{processor}` does not divide the {what} {value} of"
            f" `{model_name}`",
            span,
            f"does not divide {value}",
            secondary=[Label(entry, f"`{model_name}` runs on `{processor}`")],
            notes=notes,
            help=f"use a divisor of {g}, the gcd of the periods and non-zero offsets on"
            f" `{processor}` (e.g. `timestep: {g}`), or leave `timestep` out",
        )


# ---------------------------------------------------------------------------
# Public API
# ---------------------------------------------------------------------------


@contextmanager
def _bulk_allocation() -> Iterator[None]:
    """Pauses the cyclic garbage collector while a document is turned into objects.

    Loading allocates hundreds of thousands of small objects and no garbage
    cycles; the collector's repeated full scans of them cost about 40% of the
    load time of a large model. Reference counting still frees everything.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def load_sla_text(text: str, file: str = "<model>", *, limits: LoadLimits = LoadLimits()) -> Sla:
    """Read an SLA (a model file) from ``text``; spans name ``file``.

    Raises:
        LoadError: listing every problem found in the text.
    """
    with _bulk_allocation():
        root, report = _parse(text, file, limits, _MINIMAL_SLA)
        sla = _SlaLoader(report, file).load(root)
    if sla is None or report.diagnostics:
        raise LoadError(report.diagnostics)
    return sla


def load_sea_text(
    text: str, sla: Sla, file: str = "<mapping>", *, limits: LoadLimits = LoadLimits()
) -> Sea:
    """Read an SEA (a mapping file) for ``sla`` from ``text``; spans name ``file``.

    Raises:
        LoadError: listing every problem found in the text.
    """
    with _bulk_allocation():
        root, report = _parse(text, file, limits, _MINIMAL_SEA)
        sea = _SeaLoader(report, file, sla).load(root)
    if sea is None or report.diagnostics:
        raise LoadError(report.diagnostics)
    return sea


def load_sla(path: str | os.PathLike[str], *, limits: LoadLimits = LoadLimits()) -> Sla:
    """Read the SLA in the model file at ``path`` (named in spans exactly as given).

    Raises:
        LoadError: the file cannot be read, or lists every problem found in it.
    """
    file, text = _read_file(path, limits)
    return load_sla_text(text, file, limits=limits)


def load_sea(path: str | os.PathLike[str], sla: Sla, *, limits: LoadLimits = LoadLimits()) -> Sea:
    """Read the SEA in the mapping file at ``path``, checked against ``sla``.

    Raises:
        LoadError: the file cannot be read, or lists every problem found in it.
    """
    file, text = _read_file(path, limits)
    return load_sea_text(text, sla, file, limits=limits)


def parse_path(text: str, sla: Sla, span: Span, *, simple: bool = False) -> Path:
    """Resolve a path written as ``A -> B.x -> C`` against ``sla``'s dataflows.

    ``span`` is where the text was written (e.g. a command-line option); when
    it starts the text on one line, diagnostics point at the offending step.
    With ``simple``, a path that visits a model twice is refused, as in a
    constraint.

    Raises:
        LoadError: the path cannot be read or resolved.
    """
    report = _Reporter()
    single_line = "\n" not in text and span.line == span.end_line
    point_or_exact = span.end_column == span.column or span.end_column - span.column == len(text)

    def locate(start: int, end: int) -> Span:
        if single_line and point_or_exact:
            col = span.column + start
            return Span(span.file, span.line, col, span.line, span.column + max(end, start + 1))
        return span

    path = _PathReader(report, _Graph.of_sla(sla)).text(text, locate, span, simple=simple)
    if path is None:
        if not report.diagnostics:  # pragma: no cover - every failure reports
            report.error("E207", f"invalid path `{text}`", span)
        raise LoadError(report.diagnostics)
    return path
