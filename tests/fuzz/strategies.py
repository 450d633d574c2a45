"""Hostile inputs for the loader and the checker: mutated examples and random documents.

Every mutation is a plain function of ``(text, rng)`` so that the Hypothesis
strategies (small CI runs, shrinking) and ``scripts/long_fuzz.py`` (100,000
inputs, a seeded ``random.Random``) generate exactly the same families:

- mutations of the bundled examples: deleted, duplicated and swapped lines,
  swapped keys, renamed references, huge numbers, unicode names, tabs, BOMs,
  CRLF, truncation, binary garbage, random byte flips;
- valid shapes with wrong values (every field of the contract, hostile value);
- wrong shapes (random nested YAML of any type, at the root or under a key);
- empty, blank and binary-only files.
"""

from __future__ import annotations

import json
import random
import re
from collections.abc import Callable, Sequence
from pathlib import Path as FsPath
from typing import Any

from hypothesis import strategies as st

ROOT = FsPath(__file__).resolve().parents[2]

#: (model, mappings) pairs bundled with the project.
EXAMPLE_SETS: tuple[tuple[str, tuple[str, ...]], ...] = (
    (
        "examples/fig9/model.yaml",
        ("examples/fig9/partition-1.yaml", "examples/fig9/partition-2.yaml"),
    ),
    (
        "examples/rrosace/model.yaml",
        tuple(
            sorted(
                str(p.relative_to(ROOT))
                for p in (ROOT / "examples/rrosace/mappings").glob("*.yaml")
            )
        ),
    ),
)


def _read(rel: str) -> str:
    return (ROOT / rel).read_text(encoding="utf-8")


#: Bundled example texts, read once.
TEXTS: dict[str, str] = {rel: _read(rel) for model, maps in EXAMPLE_SETS for rel in (model, *maps)}

HOSTILE_SCALARS: tuple[str, ...] = (
    "0",
    "-1",
    "-0",
    "1.5",
    "1e308",
    "1e309",
    ".inf",
    "-.inf",
    ".nan",
    "99999999999999999999999999999999999999999999",
    "-99999999999999999999999999999999999999999999",
    "0x7fffffffffffffff",
    "0o777",
    "0b1010",
    "1_000",
    "010",
    "1:30",
    "2024-01-01",
    "true",
    "no",
    "on",
    "null",
    "~",
    "''",
    '""',
    "[]",
    "{}",
    "[[[]]]",
    "{a: {b: {c: []}}}",
    "'é'",
    "Ω",
    "模型",
    "a b",
    "A.t",
    "A -> C",
    "A -> A -> A",
    "->",
    "'->->'",
    "A..t",
    ".t",
    "A.",
    '"\\u0000"',
    '"\\t"',
    "&x 1",
    "*x",
    "!!python/object/apply:os.system ['true']",
    "!!binary aGVsbG8=",
    "!custom 1",
    "!!set {a, b}",
    "!!omap [a: 1]",
    "<<: {}",
    "? complex",
    "|\n  block",
    "'/etc/passwd'",
    "../../etc/shadow",
)

UNICODE_NAMES: tuple[str, ...] = (
    "Ωmega",
    "模型",
    "é",
    "a\u200bb",
    "A\u0301",
    "ﬁ",
    "𝔸",
    "_",
    "__init__",
    "A" * 300,
    "1abc",
    "a-b",
    "a.b",
    "\u202eA",
)

GARBAGE: tuple[bytes, ...] = (
    b"\x00\x01\x02\xff\xfe",
    b"\xff\xfe\x00s\x00l\x00a",
    b"\xef\xbb\xbf\xef\xbb\xbf",
    b"\x1b[31m",
    b"\r\r\r",
    b"\t\t",
    b"\xc3\x28",
    b"\xed\xa0\x80",
    b"%YAML 1.2\n---\n",
    b"--- \n...\n---\n",
    b"{{{{{{{{",
    b"]]]]",
    b"&a [*a]",
    b"\xc2\x85\\u2028",
)

_REFERENCE = re.compile(r"\b[A-Za-z_][A-Za-z0-9_]*\b")


class Rng:
    """The two choices a mutation needs, from a ``random.Random`` or a Hypothesis draw."""

    def __init__(self, r: random.Random) -> None:
        self._r = r

    def randint(self, a: int, b: int) -> int:
        return self._r.randint(a, b)

    def choice(self, seq: Sequence[Any]) -> Any:
        return seq[self._r.randint(0, len(seq) - 1)]

    def text(self, seq: Sequence[str]) -> str:
        return str(self.choice(seq))


Mutation = Callable[[str, Rng], str]


def _lines(text: str) -> list[str]:
    return text.split("\n")


def delete_line(text: str, rng: Rng) -> str:
    lines = _lines(text)
    del lines[rng.randint(0, len(lines) - 1)]
    return "\n".join(lines)


def duplicate_line(text: str, rng: Rng) -> str:
    lines = _lines(text)
    i = rng.randint(0, len(lines) - 1)
    lines.insert(i, lines[i])
    return "\n".join(lines)


def swap_lines(text: str, rng: Rng) -> str:
    lines = _lines(text)
    i, j = rng.randint(0, len(lines) - 1), rng.randint(0, len(lines) - 1)
    lines[i], lines[j] = lines[j], lines[i]
    return "\n".join(lines)


def swap_keys(text: str, rng: Rng) -> str:
    """Exchange the keys of two ``key:`` lines, keeping their values."""
    lines = _lines(text)
    keyed = [i for i, line in enumerate(lines) if re.match(r"\s*[^#\s][^:]*:", line)]
    if len(keyed) < 2:
        return text
    i, j = rng.choice(keyed), rng.choice(keyed)
    ki, _, vi = lines[i].partition(":")
    kj, _, vj = lines[j].partition(":")
    lines[i], lines[j] = f"{kj}:{vi}", f"{ki}:{vj}"
    return "\n".join(lines)


def rename_reference(text: str, rng: Rng) -> str:
    """Rename one occurrence of a word (a model, a port, a key) to another word or a typo."""
    words = list(_REFERENCE.finditer(text))
    if not words:
        return text
    m = rng.choice(words)
    others = sorted({w.group() for w in words})
    new = rng.text(
        (m.group() + "x", m.group()[:-1], rng.choice(others), rng.choice(UNICODE_NAMES), "")
    )
    return text[: m.start()] + new + text[m.end() :]


def replace_scalar(text: str, rng: Rng) -> str:
    """Replace the value after a ``key:`` or the inside of ``[...]`` by a hostile scalar."""
    lines = _lines(text)
    i = rng.randint(0, len(lines) - 1)
    line = lines[i]
    value = rng.choice(HOSTILE_SCALARS)
    if ":" in line:
        key, _, _ = line.partition(":")
        lines[i] = f"{key}: {value}"
    else:
        lines[i] = re.sub(r"\[[^\]]*\]", f"[{value}]", line) if "[" in line else f"{line} {value}"
    return "\n".join(lines)


def huge_number(text: str, rng: Rng) -> str:
    numbers = list(re.finditer(r"\b\d+\b", text))
    if not numbers:
        return text
    m = rng.choice(numbers)
    new = rng.text(
        (
            "9" * rng.randint(19, 400),
            "9" * rng.randint(4290, 4400),
            "1" + "0" * rng.randint(10, 30),
            "-" + m.group(),
            "0",
            "1e400",
        )
    )
    return text[: m.start()] + new + text[m.end() :]


def unicode_name(text: str, rng: Rng) -> str:
    words = list(_REFERENCE.finditer(text))
    if not words:
        return text
    target = rng.choice(words).group()
    # Rename every occurrence, so references stay consistent but the name is odd.
    return re.sub(rf"\b{re.escape(target)}\b", rng.choice(UNICODE_NAMES), text)


def insert_tab(text: str, rng: Rng) -> str:
    lines = _lines(text)
    i = rng.randint(0, len(lines) - 1)
    lines[i] = "\t" + lines[i].lstrip(" ") if rng.randint(0, 1) else lines[i].replace("  ", "\t", 1)
    return "\n".join(lines)


def add_bom(text: str, rng: Rng) -> str:
    return rng.text(("\ufeff", "\ufeff\ufeff", "\ufffe")) + text


def to_crlf(text: str, rng: Rng) -> str:
    return text.replace("\n", rng.choice(("\r\n", "\r", "\n\r", "\u2028", "\x85")))


def truncate(text: str, rng: Rng) -> str:
    return text[: rng.randint(0, len(text))]


def insert_garbage(text: str, rng: Rng) -> str:
    junk = bytes(rng.choice(GARBAGE)).decode("utf-8", errors="surrogateescape")
    i = rng.randint(0, len(text))
    return text[:i] + junk + text[i:]


def flip_char(text: str, rng: Rng) -> str:
    if not text:
        return text
    i = rng.randint(0, len(text) - 1)
    c = chr(
        rng.choice((0, 9, 10, 13, 32, 34, 35, 38, 39, 42, 44, 45, 58, 62, 91, 93, 123, 125, 0xFEFF))
    )
    return text[:i] + c + text[i + 1 :]


def indent_shift(text: str, rng: Rng) -> str:
    lines = _lines(text)
    i = rng.randint(0, len(lines) - 1)
    lines[i] = (" " * rng.randint(1, 3) + lines[i]) if rng.randint(0, 1) else lines[i].lstrip()
    return "\n".join(lines)


def alias_bomb(text: str, rng: Rng) -> str:
    """Prepend an anchor chain; ``n`` levels of fan-out 9 expand to ``9**n`` nodes."""
    n = rng.randint(2, 12)
    lines = ["bomb0: &a0 [x, x, x, x, x, x, x, x, x]"]
    for k in range(1, n):
        refs = ", ".join([f"*a{k - 1}"] * 9)
        lines.append(f"bomb{k}: &a{k} [{refs}]")
    return "\n".join(lines) + "\n" + text


def deep_nesting(text: str, rng: Rng) -> str:
    depth = rng.randint(50, 5000)
    opener, closer = rng.choice((("[", "]"), ("{a: ", "}")))
    return text + f"\ndeep: {opener * depth}1{closer * depth}\n"


MUTATIONS: tuple[Mutation, ...] = (
    delete_line,
    duplicate_line,
    swap_lines,
    swap_keys,
    rename_reference,
    replace_scalar,
    huge_number,
    unicode_name,
    insert_tab,
    add_bom,
    to_crlf,
    truncate,
    insert_garbage,
    flip_char,
    indent_shift,
    alias_bomb,
    deep_nesting,
)


def mutate(text: str, rng: Rng, count: int) -> str:
    for _ in range(count):
        text = rng.choice(MUTATIONS)(text, rng)
    return text


# ---------------------------------------------------------------------------
# Generated documents: right shape with wrong values, and wrong shapes
# ---------------------------------------------------------------------------


def _value(rng: Rng, depth: int = 0) -> Any:
    kind = rng.randint(0, 9 if depth < 3 else 6)
    if kind == 0:
        return rng.choice((0, -1, 1, 7, 10**30, -(10**30), 2**63, 10**400))
    if kind == 1:
        return rng.choice((0.0, -0.5, 1.5, 1e308, float("inf"), float("nan")))
    if kind == 2:
        return rng.choice((True, False, None))
    if kind in (3, 4):
        return rng.choice(
            (*UNICODE_NAMES, "A", "C", "A.t", "A -> C", "lp1", "", "->", "A.t -> C.a")
        )
    if kind == 5:
        return rng.choice(("period", "models", "sla", "processors", "ms", "order", "timestep"))
    if kind == 6:
        return []
    if kind in (7, 8):
        return [_value(rng, depth + 1) for _ in range(rng.randint(0, 4))]
    return {str(_value(rng, depth + 1)): _value(rng, depth + 1) for _ in range(rng.randint(0, 4))}


def _maybe(rng: Rng, good: Any) -> Any:
    """``good`` most of the time, otherwise a hostile value of any type."""
    return good if rng.randint(0, 3) else _value(rng)


def shaped_model(rng: Rng) -> str:
    """A model file with the contract's keys, each value possibly wrong."""
    names = [rng.choice(("A", "B", "C", "D", *UNICODE_NAMES[:3])) for _ in range(rng.randint(1, 4))]
    models: dict[str, Any] = {}
    for n in names:
        spec: dict[str, Any] = {
            "period": _maybe(rng, rng.choice((1, 5, 10, 20))),
            "inputs": _maybe(rng, ["a", "b"][: rng.randint(0, 2)]),
            "outputs": _maybe(rng, ["t"]),
        }
        if rng.randint(0, 1):
            spec["offset"] = _maybe(rng, rng.randint(0, 9))
        if rng.randint(0, 1):
            spec["cost"] = _maybe(rng, 1.0)
        if rng.randint(0, 1):
            spec["initial"] = _maybe(rng, {"t": 0.0})
        if rng.randint(0, 3) == 0:
            spec["kind"] = _maybe(rng, "discrete")
        models[n] = _maybe(rng, spec)
    dataflows = [
        _maybe(rng, f"{rng.choice(names)}.t -> {rng.choice(names)}.{rng.choice(('a', 'b'))}")
        for _ in range(rng.randint(0, 4))
    ]
    constraints: list[Any] = []
    for _ in range(rng.randint(0, 3)):
        a, b = rng.choice(names), rng.choice(names)
        kind = rng.randint(0, 2)
        c: dict[str, Any]
        if kind == 0:
            c = {"name": _maybe(rng, "lat"), "latency": _maybe(rng, f"{a} -> {b}")}
            c[rng.choice(("min", "max"))] = _maybe(rng, rng.randint(-5, 50))
        elif kind == 1:
            c = {
                "name": _maybe(rng, "co"),
                "coincidence": _maybe(rng, b),
                "paths": _maybe(rng, [f"{a} -> {b}", f"{rng.choice(names)} -> {b}"]),
            }
            if rng.randint(0, 1):
                c["tolerance"] = _maybe(rng, 0)
        else:
            c = {"name": _maybe(rng, "from"), "coincidence": _maybe(rng, b), "from": _maybe(rng, a)}
            if rng.randint(0, 1):
                c["inputs"] = _maybe(rng, ["a", "b"])
        constraints.append(_maybe(rng, c))
    doc: dict[str, Any] = {
        "sla": _maybe(rng, "fuzz"),
        "time_unit": _maybe(rng, rng.choice(("ms", "us", "s", "ns", "parsec"))),
        "models": _maybe(rng, models),
        "dataflows": _maybe(rng, dataflows),
        "constraints": _maybe(rng, constraints),
    }
    if rng.randint(0, 4) == 0:
        doc[rng.choice(("extra", "Models", "model", "dataflow"))] = _value(rng)
    for k in list(doc):
        if rng.randint(0, 9) == 0:
            del doc[k]
    return dump(doc, rng)


def shaped_mapping(rng: Rng, models: Sequence[str]) -> str:
    """A mapping file over ``models`` with the contract's shape, values possibly wrong."""
    pool = list(models) or ["A"]
    procs: dict[str, Any] = {}
    for k in range(rng.randint(0, 4)):
        order = [rng.choice(pool) for _ in range(rng.randint(0, 3))]
        if rng.randint(0, 1):
            entry: Any = {"order": _maybe(rng, order)}
            if rng.randint(0, 1):
                entry["timestep"] = _maybe(rng, rng.choice((1, 5, 10, 3)))
        else:
            entry = order
        procs[str(_maybe(rng, f"lp{k}"))] = _maybe(rng, entry)
    doc: dict[str, Any] = {"sea": _maybe(rng, "fuzz"), "processors": _maybe(rng, procs)}
    for key in list(doc):
        if rng.randint(0, 9) == 0:
            del doc[key]
    return dump(doc, rng)


def wrong_shape(rng: Rng) -> str:
    return dump(_value(rng), rng)


def dump(doc: Any, rng: Rng) -> str:
    """YAML text for ``doc``: JSON (a YAML subset, but ``nan``/``inf`` get spelled out)."""
    text = json.dumps(doc, ensure_ascii=bool(rng.randint(0, 1)), default=str)
    return text.replace("NaN", ".nan").replace("-Infinity", "-.inf").replace("Infinity", ".inf")


# ---------------------------------------------------------------------------
# Cases: a model text and a mapping text
# ---------------------------------------------------------------------------

#: Files exercised whole: no content, whitespace, BOM-only, binary only.
DEGENERATE: tuple[str, ...] = (
    "",
    " ",
    "\n\n",
    "\ufeff",
    "#",
    "---",
    "...",
    "~",
    "null",
    "[]",
    "0",
    "\x00",
    "\t",
    "- a\n- b",
    "a: b: c",
)


def case(rng: Rng) -> tuple[str, str]:
    """One (model text, mapping text) pair; at least one of them is probably broken."""
    model_rel, maps = rng.choice(EXAMPLE_SETS)
    model, mapping = TEXTS[model_rel], TEXTS[rng.choice(maps)]
    family = rng.randint(0, 9)
    if family <= 3:
        return mutate(model, rng, rng.randint(1, 3)), mapping
    if family <= 6:
        return model, mutate(mapping, rng, rng.randint(1, 3))
    if family == 7:
        text = shaped_model(rng)
        names = re.findall(r'"([^"]+)": \{"period"', text) or ["A", "B", "C"]
        return text, shaped_mapping(rng, names)
    if family == 8:
        return rng.choice((wrong_shape(rng), *DEGENERATE)), mapping
    return model, rng.choice((wrong_shape(rng), shaped_mapping(rng, ["A", "B", "C"]), *DEGENERATE))


@st.composite
def cases(draw: st.DrawFn) -> tuple[str, str]:
    """Hypothesis strategy for :func:`case` (a seeded draw, so failures replay)."""
    return case(Rng(draw(st.randoms(use_true_random=False))))


def as_bytes(text: str) -> bytes:
    """The bytes written to disk; lone surrogates from :data:`GARBAGE` become raw bytes."""
    return text.encode("utf-8", errors="surrogateescape")
