"""How model and port names are written: verbatim, quoted where the path syntax needs it.

A model or port keeps the name its author gave it: an FMI variable ``p.e`` or
``thrust[1]``, a component ``DP Controller``, the component ``C`` of a nested
SSP system ``Sub`` (``Sub.C``). This module is the one grammar of those names;
every report, diagnostic and generated file writes a name through
:func:`quote`, and the loaders read paths back through the same tokens, so a
name copied from any of them loads back as the same name:

- a *plain* name (a letter or ``_``, then letters, digits and ``_``; letters of
  any script: ``engine``, ``Rührwerk``, ``Δp``) is written as it is;
- any other name is written in double quotes, a ``"`` inside it doubled:
  ``"Sub.C"``, ``"thrust[1]"``, ``"DP Controller"``, ``"5"" pipe"``.

``model.port`` (:func:`endpoint`) and ``A -> B`` are built of such tokens.
What a name may contain is :func:`problem`'s rule, the same for configurations
and YAML files; how YAML writes it, :func:`yaml_text`.
"""

from __future__ import annotations

import re
from typing import Final

#: A name written without quotes: an identifier, letters of any script.
PLAIN: Final = r"[^\W\d]\w*"
#: A name in double quotes, ``""`` standing for one ``"``.
QUOTED: Final = r'"(?:[^"]|"")+"'
_PLAIN_RE: Final = re.compile(rf"{PLAIN}\Z")
#: Characters no report shows on one line: the control characters (Unicode ``Cc``) but
#: the tab, the line and paragraph separators, surrogates and the non-characters XML refuses.
#: Words YAML 1.1 or 1.2 reads as booleans or null when unquoted.
_YAML_WORDS: Final = frozenset({"y", "n", "yes", "no", "on", "off", "true", "false", "null", "~"})
#: What a single-quoted YAML scalar does not carry as it is: tabs and line breaks (YAML 1.1
#: counts NEL and the Unicode separators), what PyYAML refuses unescaped, a byte order mark.
_NEEDS_ESCAPES: Final = re.compile(
    r"[\x00-\x1f\x7f-\x9f\u2028\u2029\ud800-\udfff\ufeff\ufffe\uffff]"
)
_UNSHOWABLE: Final = re.compile(
    r"[\x00-\x08\x0a-\x1f\x7f-\x9f\u2028\u2029\ud800-\udfff\ufffe\uffff]"
)


def is_plain(name: str) -> bool:
    """Whether ``name`` is written without quotes in a path."""
    return _PLAIN_RE.match(name) is not None


def quote(name: str) -> str:
    """``name`` as a path writes it: as it is if plain, else in double quotes."""
    if _PLAIN_RE.match(name):
        return name
    return '"' + name.replace('"', '""') + '"'


def unquote(token: str) -> str:
    """The name a :data:`PLAIN` or :data:`QUOTED` token stands for."""
    if token.startswith('"'):
        return token[1:-1].replace('""', '"')
    return token


def endpoint(model: str, port: str | None = None) -> str:
    """``model`` or ``model.port``, each name quoted where it needs it."""
    return quote(model) if port is None else f"{quote(model)}.{quote(port)}"


def problem(name: str) -> str | None:
    """Why ``name`` cannot be a model or port name (``is empty``...), or ``None``.

    Any other text is a name: dots, brackets, spaces, quotes, any script. A line
    break or a control character is refused because no report format shows it on
    a line (JUnit and SARIF XML cannot hold most of them at all).
    """
    if not name:
        return "is empty"
    bad = _UNSHOWABLE.search(name)
    if bad is not None:
        return f"contains the character U+{ord(bad[0]):04X}, which no report can show"
    return None


def yaml_text(text: str) -> str:
    """``text`` as a YAML scalar that every YAML reader reads back as that string.

    Plain when it is a plain name YAML cannot take for another type (``engine``,
    ``Rührwerk``; not ``yes``); in single quotes (``'Sub.C'``, ``'"Sub.C".u -> B.x'``)
    when no character needs an escape; else in double quotes with escapes.
    """
    if _PLAIN_RE.match(text) and text.lower() not in _YAML_WORDS:
        return text
    if _NEEDS_ESCAPES.search(text) is None:
        return "'" + text.replace("'", "''") + "'"
    # JSON's escapes are YAML's too; YAML adds its own line breaks and the byte order mark.
    # (Imported here: the checker path loads no json, and only writers need this.)
    import json  # noqa: PLC0415

    body = json.dumps(text, ensure_ascii=False)[1:-1]
    return '"' + _NEEDS_ESCAPES.sub(lambda m: f"\\u{ord(m[0]):04x}", body) + '"'
