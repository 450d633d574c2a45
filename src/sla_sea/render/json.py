"""The JSON report: a stable contract for pipelines (``docs/cli.md``).

One object per run: the report's own JSON form
(:meth:`sla_sea.analysis.report.Report.to_dict`, assembled from
:mod:`sla_sea.analysis.contract`), with the files and the exit code the run
earns; several runs are ``{"ok", "results": [...]}``.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

from sla_sea.analysis.contract import diagnostic_to_dict
from sla_sea.outcome import Outcome, outcome_code
from sla_sea.render.protocol import DEFAULT, RenderOptions


def outcome_to_dict(outcome: Outcome) -> dict[str, Any]:
    """The JSON object of one run; input errors keep the same top-level keys."""
    if outcome.report is not None:
        d = outcome.report.to_dict()
        d["model"] = outcome.model_file
        d["mapping"] = outcome.mapping_file
        d["exit_code"] = outcome_code(outcome)
        if outcome.chains:
            d["chains"] = [{"path": name, **m.to_dict()} for name, m in outcome.chains]
        return d
    return {
        "ok": False,
        "model": outcome.model_file,
        "mapping": outcome.mapping_file,
        "exit_code": 2,
        "dataflows": [],
        "paths": [],
        "constraints": [],
        "diagnostics": [diagnostic_to_dict(d) for d in outcome.errors],
    }


def render(
    outcomes: Sequence[Outcome], sources: Mapping[str, str], options: RenderOptions = DEFAULT
) -> str:
    """One object for one mapping; ``{"ok", "results": [...]}`` for several."""
    del sources, options  # positions are already in the diagnostics
    if len(outcomes) == 1:
        return json.dumps(outcome_to_dict(outcomes[0]), indent=2) + "\n"
    return (
        json.dumps(
            {
                "ok": all(outcome_code(o) == 0 for o in outcomes),
                "results": [outcome_to_dict(o) for o in outcomes],
            },
            indent=2,
        )
        + "\n"
    )
