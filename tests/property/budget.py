"""How many examples a costly property test draws: its base count times ``SLA_PROPERTY_SCALE``.

The default run keeps the base counts small enough for the whole suite to stay
quick; ``.ci/run`` runs every test file that imports this module again with
the scale at 4, so CI draws four times the examples of a developer's default
run (twice the counts these tests had before the default run was shortened).
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

SCALE = float(os.environ.get("SLA_PROPERTY_SCALE", "1"))


def examples(base: int) -> int:
    """``base`` examples, scaled; at least one."""
    return max(1, round(base * SCALE))


def costly(base: int) -> settings:
    """The settings of a property test whose every example runs a solver."""
    return settings(
        max_examples=examples(base), deadline=None, suppress_health_check=[HealthCheck.too_slow]
    )
