"""Dataflow text and the graph names resolve on: ``A.t -> B.a``, models, ports.

Shared by the model file's sections and by :mod:`sla_sea.loading.paths`.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Final

from sla_sea.loading.reporter import names
from sla_sea.loading.suggest import Suggester
from sla_sea.model import Dataflow, Sla
from sla_sea.names import PLAIN, QUOTED, endpoint, unquote
from sla_sea.source import Span

#: A name as a path writes it: plain, or in double quotes (`"Sub.C".y`, `"a""b"`).
_TOKEN: Final = rf"(?:{PLAIN}|{QUOTED})"
_ENDPOINT_RE: Final = re.compile(rf"({_TOKEN})(?:\.({_TOKEN}))?\Z")
#: The common, well-formed dataflow in one match (a large model has tens of thousands).
DATAFLOW_RE: Final = re.compile(rf"(\s*)({PLAIN})\.({PLAIN})\s*->(\s*)({PLAIN})\.({PLAIN})\s*\Z")
_ARROW: Final = "->"


@dataclass(frozen=True, slots=True)
class Endpoint:
    """One ``model`` or ``model.port`` token of a dataflow or path string."""

    model: str
    port: str | None
    start: int
    end: int


def _steps(text: str) -> list[tuple[int, int]] | tuple[int, int, str]:
    """The ``(start, stop)`` of each ``->``-separated step; an arrow in quotes is a name's."""
    steps: list[tuple[int, int]] = []
    start, opened, i = 0, -1, 0
    while i < len(text):
        if text[i] == '"':
            # A doubled quote inside a name closes and reopens: the toggle stays right.
            opened = i if opened < 0 else -1
        elif opened < 0 and text.startswith(_ARROW, i):
            steps.append((start, i))
            start = i + len(_ARROW)
            i = start
            continue
        i += 1
    if opened >= 0:
        return (opened, len(text), "a quoted name is not closed")
    steps.append((start, len(text)))
    return steps


def quoting_hint(token: str, models: Mapping[str, ModelInfo]) -> str | None:
    """How a step that is no token (``DP Controller.y``) is written, if it names a known
    model (and port) once its names are quoted."""
    token = token.strip()
    if '"' in token:
        return None
    splits: list[tuple[str, str | None]] = [(token, None)]
    splits += [(token[:i], token[i + 1 :]) for i, ch in enumerate(token) if ch == "." and i > 0]
    for model, port in splits:
        info = models.get(model)
        if info is None:
            continue
        if port is None or port in (info.inputs or {}) or port in (info.outputs or {}):
            return (
                "a name that is not an identifier is written in double quotes:"
                f" `{endpoint(model, port)}`"
            )
    return None


def endpoints(text: str) -> list[Endpoint] | tuple[int, int, str]:
    """The ``->``-separated tokens of ``text``, or (start, end, problem) for a bad one."""
    steps = _steps(text)
    if isinstance(steps, tuple):
        return steps
    result: list[Endpoint] = []
    for pos, stop in steps:
        raw = text[pos:stop]
        token = raw.strip()
        start = pos + (len(raw) - len(raw.lstrip()))
        if not token:
            return (pos, max(stop, pos + 1), "a step is empty")
        match = _ENDPOINT_RE.match(token)
        if match is None:
            return (start, start + len(token), f"`{token}` is not `model` or `model.port`")
        port = unquote(match[2]) if match[2] else None
        result.append(Endpoint(unquote(match[1]), port, start, start + len(token)))
    return result


@dataclass(slots=True)
class ModelInfo:
    """What the loader knows of a model, even one whose definition has errors."""

    name: str
    span: Span
    #: Port names, or ``None`` when the ports could not be read (references unchecked).
    inputs: dict[str, Span] | None
    outputs: dict[str, Span] | None
    #: The index of the error that left the ports unread (its consequences are notes on it).
    cause: int | None = None


@dataclass(frozen=True, slots=True)
class Broken:
    """A dataflow that failed to load, the models it joins, and the error that says why.

    An end written with an unknown name stands for that name and for the model
    the error suggests (``Aa.t`` for ``Aa`` and ``A``); with no suggestion, for
    any model: a path whose hop finds no dataflow because of it is a
    consequence of that error.
    """

    producers: frozenset[str] | None
    consumers: frozenset[str] | None
    #: The error's index in the file's reporter (None: a model's error that has no index).
    cause: int | None

    def joins(self, producer: str, consumer: str) -> bool:
        return (self.producers is None or producer in self.producers) and (
            self.consumers is None or consumer in self.consumers
        )


@dataclass(slots=True)
class Graph:
    """Models and dataflows indexed for path resolution (dicts: O(1) per hop)."""

    models: dict[str, ModelInfo]
    between: dict[tuple[str, str], list[Dataflow]] = field(default_factory=dict)
    out_of: dict[str, list[Dataflow]] = field(default_factory=dict)
    by_label: dict[str, Dataflow] = field(default_factory=dict)
    #: Dataflows that failed to load: a hop they would have been is not reported
    #: missing, but noted on their error.
    broken: list[Broken] = field(default_factory=list)
    suggester: Suggester | None = None

    def add(self, df: Dataflow) -> None:
        self.between.setdefault((df.producer, df.consumer), []).append(df)
        self.out_of.setdefault(df.producer, []).append(df)
        self.by_label[df.label] = df

    def suggest(self, name: str) -> str | None:
        if self.suggester is None:
            self.suggester = Suggester(self.models)
        return self.suggester.did_you_mean(name)

    def meant(self, name: str) -> frozenset[str] | None:
        """The models ``name`` may stand for: itself, and its suggestion if it is unknown."""
        if name in self.models:
            return frozenset((name,))
        if self.suggester is None:
            self.suggester = Suggester(self.models)
        guess = self.suggester.closest(name)
        return None if guess is None else frozenset((name, guess))

    def break_dataflow(self, producer: str, consumer: str, cause: int | None) -> None:
        """Remember that the dataflow ``producer -> consumer`` failed with error ``cause``."""
        self.broken.append(Broken(self.meant(producer), self.meant(consumer), cause))

    def broken_hop(self, producer: str, consumer: str) -> Broken | None:
        """The failed dataflow that a missing hop ``producer -> consumer`` would have been."""
        return next((b for b in self.broken if b.joins(producer, consumer)), None)

    @classmethod
    def of_sla(cls, sla: Sla) -> Graph:
        models = {
            m.name: ModelInfo(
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


def _ep(model: str, port: str | None) -> str:
    return endpoint(model, port)


def port_list(prefix: str, ports: Mapping[str, object] | None, suffix: str) -> str:
    if not ports:
        return ""
    return prefix + names(list(ports)) + suffix
