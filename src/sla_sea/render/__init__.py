"""Renderers: pure functions from a report (or input diagnostics) to text.

Each format is a module; :data:`RENDERERS` maps the ``--format`` name to a
function ``(outcome, sources) -> str`` where ``outcome`` is a :class:`Outcome`.
"""

from __future__ import annotations

from sla_sea.render.outcome import Outcome

__all__ = ["Outcome"]
