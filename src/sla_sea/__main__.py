"""``python -m sla_sea``: the same as ``sla``."""

from __future__ import annotations

from sla_sea.cli import main

raise SystemExit(main())
