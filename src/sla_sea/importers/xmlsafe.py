"""Hardened, located XML parsing: bytes -> a small element tree with spans.

Configuration files come from outside the gate, so the parser refuses every
XML feature that can reach beyond the document or blow up its size: a DOCTYPE
(and with it every DTD, entity declaration and external entity) is refused
outright, the text is bounded by ``LoadLimits.max_bytes`` before parsing, and
the element count and depth by ``max_elements`` and ``max_depth``. Every element
keeps the 1-based line and column of its start tag, so that the importers'
diagnostics read ``file:line:column`` like the YAML loader's.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field, replace
from xml.parsers import expat

from sla_sea.diagnostics import Diagnostic, Label, LoadError, Severity
from sla_sea.loading.files import LoadLimits
from sla_sea.loading.reporter import Reporter
from sla_sea.source import Span


@dataclass(frozen=True, slots=True)
class Element:
    """An XML element: local tag name, namespace, attributes (local names), children."""

    tag: str
    namespace: str
    attrs: Mapping[str, str]
    children: tuple[Element, ...]
    span: Span
    text: str = ""
    #: Warnings about the document as a whole (set on the root only).
    notes: tuple[Diagnostic, ...] = ()
    #: Byte offset of the start tag's ``<`` in the document (for edits in place).
    offset: int = -1
    #: Children by tag, for ``find``: built on the first lookup, since most elements
    #: (leaves, the thousands of variables of a model description) are never searched.
    _index: dict[str, list[Element]] | None = field(
        init=False, repr=False, compare=False, default=None
    )

    def _by_tag(self) -> dict[str, list[Element]]:
        index = self._index
        if index is None:
            index = {}
            for child in self.children:
                index.setdefault(child.tag, []).append(child)
            object.__setattr__(self, "_index", index)
        return index

    def get(self, name: str, default: str | None = None) -> str | None:
        return self.attrs.get(name, default)

    def find(self, tag: str) -> Element | None:
        """The first child called ``tag`` (any namespace), if any."""
        found = self._by_tag().get(tag)
        return found[0] if found else None

    def findall(self, tag: str) -> list[Element]:
        return list(self._by_tag().get(tag, ()))


class _RefusedError(Exception):
    def __init__(self, code: str, message: str, help_text: str) -> None:
        self.code = code
        self.message = message
        self.help_text = help_text
        super().__init__(message)


@dataclass(slots=True)
class _Open:
    tag: str
    namespace: str
    attrs: dict[str, str]
    span: Span
    children: list[Element] = field(default_factory=list)
    text: list[str] = field(default_factory=list)
    offset: int = -1


def _split(name: str) -> tuple[str, str]:
    uri, _, local = name.rpartition(" ")
    return uri, local


class _Tree:
    """Expat callbacks building the element tree, within the limits."""

    def __init__(self, data: bytes, file: str, limits: LoadLimits, *, namespaces: bool) -> None:
        self.data = data
        self.file = file
        self.limits = limits
        self.namespaces = namespaces
        self.parser = expat.ParserCreate(namespace_separator=" " if namespaces else None)
        self.stack: list[_Open] = []
        self.result: list[Element] = []
        self.count = 0
        p = self.parser
        p.StartDoctypeDeclHandler = self.refuse
        p.EntityDeclHandler = self.refuse
        p.UnparsedEntityDeclHandler = self.refuse
        p.ExternalEntityRefHandler = self.refuse
        p.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
        p.StartElementHandler = self.start
        p.EndElementHandler = self.end
        p.CharacterDataHandler = self.chars
        # One text callback per run of characters, not one per line.
        p.buffer_text = True

    def here(self) -> Span:
        line, col = self.parser.CurrentLineNumber, self.parser.CurrentColumnNumber + 1
        return Span(self.file, line, col, line, col + 1)

    def tag_span(self) -> Span:
        """The start tag being parsed, `<` to `>` when it fits on its line."""
        p = self.parser
        line, col = p.CurrentLineNumber, p.CurrentColumnNumber + 1
        start = p.CurrentByteIndex
        end = self.data.find(b">", start)
        if start >= 0 and end > start and self.data.find(b"\n", start, end) < 0:
            tag = self.data[start : end + 1]
            # Columns count characters (as expat's do), not bytes.
            width = len(tag) if tag.isascii() else len(tag.decode("utf-8", "replace"))
            return Span(self.file, line, col, line, col + width)
        return Span(self.file, line, col, line, col + 1)

    def refuse(self, *_: object) -> int:
        raise _RefusedError(
            "E121",
            "the document has a DOCTYPE: DTDs and entities are refused",
            "remove the `<!DOCTYPE ...>` declaration; configuration files need none",
        )

    def split(self, name: str) -> tuple[str, str]:
        if self.namespaces:
            return _split(name)
        # Without namespace processing (an undeclared prefix): `osp:Algorithm` -> `Algorithm`.
        return "", name.rpartition(":")[2]

    def start(self, name: str, attrs: dict[str, str]) -> None:
        self.count += 1
        if self.count > self.limits.max_elements:
            raise _RefusedError(
                "E108",
                f"the document has more than {self.limits.max_elements} elements",
                "raise the limit (`--max-elements N` on the command line,"
                " `LoadLimits.max_elements` in Python)",
            )
        if len(self.stack) >= self.limits.max_depth:
            raise _RefusedError(
                "E109",
                f"elements are nested deeper than {self.limits.max_depth}",
                "raise the limit (`LoadLimits.max_depth`, `--max-depth`)",
            )
        uri, local = self.split(name)
        if any(" " in k or ":" in k for k in attrs):
            attrs = {self.split(k)[1]: v for k, v in attrs.items()}
        offset = self.parser.CurrentByteIndex
        self.stack.append(_Open(local, uri, attrs, self.tag_span(), offset=offset))

    def end(self, _name: str) -> None:
        node = self.stack.pop()
        element = Element(
            node.tag,
            node.namespace,
            node.attrs,
            tuple(node.children),
            node.span,
            "".join(node.text).strip(),
            offset=node.offset,
        )
        if self.stack:
            self.stack[-1].children.append(element)
        else:
            self.result.append(element)

    def chars(self, text: str) -> None:
        if self.stack:
            self.stack[-1].text.append(text)


#: The texts of the documents parsed while :func:`collecting` is active, by file label.
#: A context variable, so that every reader (configuration, FMUs, OSP model
#: descriptions) records what it parsed without threading a parameter through all.
_SOURCES: ContextVar[dict[str, str] | None] = ContextVar("_SOURCES", default=None)


@contextmanager
def collecting() -> Iterator[dict[str, str]]:
    """Record the text of every document parsed inside the block (for diagnostics' snippets)."""
    texts: dict[str, str] = {}
    token = _SOURCES.set(texts)
    try:
        yield texts
    finally:
        _SOURCES.reset(token)


_UNBOUND_PREFIX = expat.errors.codes[expat.errors.XML_ERROR_UNBOUND_PREFIX]


def parse_xml(data: bytes, file: str, limits: LoadLimits = LoadLimits()) -> Element:
    """The root element of ``data``; ``file`` names it in spans (``a.ssp!b.ssd`` in archives).

    A document that uses a namespace prefix it never declares (``osp:`` in some
    public SSP files, which libcosim's parser accepts) is read again without
    namespaces, and its root carries a W402 note saying so.

    Raises:
        LoadError: E107 too large, E108/E109 too many or too deep elements,
            E120 malformed XML, E121 a DOCTYPE or entity declaration.
    """
    report = Reporter()
    if len(data) > limits.max_bytes:
        report.error(
            "E107",
            f"`{file}` is larger than the limit of {limits.max_bytes} bytes",
            Span.point(file),
            help="raise the limit (`LoadLimits.max_bytes`, `--max-bytes`)",
        )
        raise LoadError(report.diagnostics)
    recorded = _SOURCES.get()
    if recorded is not None:
        recorded[file] = data.decode("utf-8", "replace")
    tree = _Tree(data, file, limits, namespaces=True)
    try:
        tree.parser.Parse(data, True)
        return tree.result[0]
    except LookupError as exc:  # an unknown `encoding=` in the XML declaration
        report.error(
            "E120",
            f"invalid XML: {exc}",
            Span.point(file),
            "cannot decode",
            help='declare `encoding="UTF-8"` (or another encoding Python knows)',
        )
        raise LoadError(report.diagnostics) from None
    except _RefusedError as exc:
        report.error(exc.code, exc.message, tree.here(), "refused here", help=exc.help_text)
        raise LoadError(report.diagnostics) from None
    except expat.ExpatError as exc:
        if exc.code != _UNBOUND_PREFIX:
            raise _syntax(exc, file) from None
        where = Span.point(file, exc.lineno or 1, (exc.offset or 0) + 1)
    plain = _Tree(data, file, limits, namespaces=False)
    try:
        plain.parser.Parse(data, True)
    except _RefusedError as exc:  # pragma: no cover - the first pass refuses the same
        report.error(exc.code, exc.message, plain.here(), "refused here", help=exc.help_text)
        raise LoadError(report.diagnostics) from None
    except expat.ExpatError as exc:
        raise _syntax(exc, file) from None
    root = plain.result[0]
    note = Diagnostic(
        "W402",
        "the document uses a namespace prefix it does not declare; it is read without namespaces",
        Severity.WARNING,
        Label(where, "undeclared prefix"),
        help="declare the prefix (e.g. `xmlns:osp=...`) on the root element",
    )
    return replace(root, notes=(note,))


def _syntax(exc: expat.ExpatError, file: str) -> LoadError:
    col = (exc.offset or 0) + 1
    line = exc.lineno or 1
    reason = expat.ErrorString(exc.code) if exc.code else str(exc)
    report = Reporter()
    report.error(
        "E120",
        f"invalid XML: {reason}",
        Span(file, line, col, line, col + 1),
        "cannot read this",
        help="fix the XML at the position shown",
    )
    return LoadError(report.diagnostics)
