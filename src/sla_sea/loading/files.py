"""Reading files and the YAML tree: bounded reads, decoding, and text -> root mapping."""

from __future__ import annotations

import gc
import os
import stat
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import BinaryIO

from sla_sea.diagnostics import LoadError
from sla_sea.loading.reporter import Reporter
from sla_sea.loading.yamlnodes import YMap, YNode, YScalar, kind_name
from sla_sea.loading.yamlread import parse_document
from sla_sea.source import Span


@dataclass(frozen=True, slots=True)
class LoadLimits:
    """Resource limits for reading one file, so hostile input fails fast."""

    #: Largest file accepted, checked before parsing.
    max_bytes: int = 64 * 1024 * 1024
    #: Most YAML nodes walked, aliases counted once per use (refuses alias bombs).
    max_nodes: int = 2_000_000
    #: Deepest nesting of lists and mappings.
    max_depth: int = 100
    #: Most elements in one XML document (a configuration, an FMU's model description),
    #: counted while parsing, so that a hostile file stops there: a million `<Simulator>`
    #: elements (42 MB, under `max_bytes`) would otherwise cost a minute and 1.6 GB. The
    #: public SSP and OSP-IS files have at most a few thousand, the largest public model
    #: description 12,000.
    max_elements: int = 200_000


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


def read_file(path: str | os.PathLike[str], limits: LoadLimits) -> tuple[str, str]:
    """The file's name as given and its text; ``LoadError`` (E100, E107) if unreadable."""
    file = os.fspath(path)
    where = Span.point(file)

    def fail(code: str, message: str, help_text: str | None = None) -> LoadError:
        report = Reporter()
        report.error(code, message, where, help=help_text)
        return LoadError(report.diagnostics)

    try:
        # open(), not pathlib: a check would load pathlib (and urllib) for this one call.
        with open(file, "rb") as stream:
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


def byte_size(n: int) -> str:
    """``n`` bytes for a reader: ``10 bytes``, ``1.5 KiB``, ``64 MiB``."""
    size, unit = float(n), "bytes"
    for bigger in ("KiB", "MiB", "GiB", "TiB"):
        if size < 1024:
            break
        size, unit = size / 1024, bigger
    return f"{n} bytes" if unit == "bytes" else f"{size:.3g} {unit}"


def _too_large(file: str, max_bytes: int) -> tuple[str, str, str]:
    shown = f"{max_bytes} bytes" + ("" if max_bytes < 1024 else f" ({byte_size(max_bytes)})")
    return (
        "E107",
        f"`{file}` is larger than the limit of {shown}",
        "split the input, or raise the limit "
        "(`--max-bytes N` on the command line, `LoadLimits.max_bytes` in Python)",
    )


def parse_root(text: str, file: str, limits: LoadLimits) -> tuple[YNode | None, Reporter]:
    """The document's root node within ``limits`` (``None`` if none), and its diagnostics.

    Raises:
        LoadError: the text is larger than ``limits.max_bytes`` (E107).
    """
    report = Reporter()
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
    return doc.root, report


def is_blank(root: YNode | None) -> bool:
    """Whether a document holds nothing but comments (an empty scalar)."""
    return isinstance(root, YScalar) and root.tag == "null" and root.text == ""


def parse(
    text: str, file: str, limits: LoadLimits, minimal: tuple[str, ...]
) -> tuple[YMap, Reporter]:
    """The document's root mapping, or ``LoadError`` if there is no usable document."""
    root, report = parse_root(text, file, limits)
    nothing = root is None and not report.diagnostics
    blank = is_blank(root)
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


@contextmanager
def bulk_allocation() -> Iterator[None]:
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
