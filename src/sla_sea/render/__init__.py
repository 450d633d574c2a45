"""Renderers: every report format by its ``--format`` name, each imported when asked for.

A format is a module of :mod:`sla_sea.render` with one function
``render(outcomes, sources, options) -> str`` (:data:`~sla_sea.render.protocol.Renderer`).
The loaders import inside a function so that ``sla-check`` pays only for the
format it writes (the HTML one pulls in the timeline, for example). A new
format: a module with ``render``, one loader here, a line in ``docs/cli.md``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from sla_sea.render.protocol import Renderer

# ruff: noqa: PLC0415 - each format loads on demand


def _text() -> Renderer:
    from sla_sea.render.text import render

    return render


def _json() -> Renderer:
    from sla_sea.render.json import render

    return render


def _junit() -> Renderer:
    from sla_sea.render.junit import render

    return render


def _sarif() -> Renderer:
    from sla_sea.render.sarif import render

    return render


def _github() -> Renderer:
    from sla_sea.render.github import render

    return render


def _html() -> Renderer:
    from sla_sea.render.html import render

    return render


FORMATS: Mapping[str, Callable[[], Renderer]] = {
    "text": _text,
    "json": _json,
    "junit": _junit,
    "sarif": _sarif,
    "github": _github,
    "html": _html,
}


__all__ = ["DEFAULT", "FORMATS", "Outcome", "RenderOptions", "Renderer", "renderer"]


def renderer(fmt: str) -> Renderer:
    """The renderer of format ``fmt`` (one of :data:`FORMATS`)."""
    return FORMATS[fmt]()
