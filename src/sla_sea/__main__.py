"""``python -m sla_sea``: the same as ``sla``."""

from __future__ import annotations

from sla_sea.cli import entry_sla

entry_sla()
