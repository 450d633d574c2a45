"""Renderers: pure functions from a report (or input diagnostics) to text.

Each format is a module: ``text`` and ``json`` are always loaded by
``sla check``; ``junit``, ``sarif`` and ``github`` each expose
``render(outcomes, sources) -> str`` and are imported only when asked for
(``sla_sea.cli.check.render`` picks the module from the ``--format`` name).
"""

from __future__ import annotations

from sla_sea.render.outcome import Outcome

__all__ = ["Outcome"]
