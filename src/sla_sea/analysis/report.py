"""The result of a check: every figure, every verdict, every diagnostic.

A :class:`Report` is frozen data. Its JSON form, a stable contract
(``docs/cli.md``), is assembled from the pieces of
:mod:`sla_sea.analysis.contract`; a report knows no renderer. The HTML page is
:func:`sla_sea.render.html.report_html`, the picture
:func:`sla_sea.plot_timeline`: a report never draws.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from sla_sea.analysis.coincidence import CoincidenceResult
from sla_sea.analysis.contract import (
    constraint_to_dict,
    dataflow_to_dict,
    diagnostic_to_dict,
    path_to_dict,
)
from sla_sea.analysis.latency import DataflowLatency, PathLatency
from sla_sea.analysis.verdicts import ConstraintResult
from sla_sea.diagnostics import Diagnostic, Severity
from sla_sea.model import Sea, Sla
from sla_sea.optional import require


@dataclass(frozen=True, slots=True)
class Report:
    """Everything ``sla-check`` found for one SLA under one SEA."""

    sla: Sla
    sea: Sea
    hyperperiod: int
    dataflows: tuple[DataflowLatency, ...]
    paths: tuple[PathLatency, ...]
    constraints: tuple[ConstraintResult, ...]
    diagnostics: tuple[Diagnostic, ...]

    def __repr__(self) -> str:
        # One line in a REPL; the rest is in the attributes.
        n = len(self.constraints)
        bad = len(self.violated)
        d = len(self.diagnostics)
        verdict = "ok" if self.ok else "FAIL"
        return (
            f"<Report {self.sla.name!r} on {self.sea.name!r}: {verdict}, "
            f"{bad} of {n} constraint{'s' * (n != 1)} violated, "
            f"{d} diagnostic{'s' * (d != 1)}>"
        )

    @property
    def ok(self) -> bool:
        """True when every constraint holds and no analysis failed."""
        return all(r.ok for r in self.constraints) and not any(
            d.severity is Severity.ERROR for d in self.diagnostics
        )

    @property
    def violated(self) -> tuple[ConstraintResult, ...]:
        return tuple(r for r in self.constraints if not r.ok)

    def to_dict(self) -> dict[str, Any]:
        """The stable JSON structure of this report (``docs/cli.md``)."""
        return {
            "ok": self.ok,
            "sla": self.sla.name,
            "sea": self.sea.name,
            "time_unit": self.sla.time_unit,
            "hyperperiod": self.hyperperiod,
            "dataflows": [dataflow_to_dict(d) for d in self.dataflows],
            "paths": [path_to_dict(p) for p in self.paths],
            "constraints": [constraint_to_dict(r) for r in self.constraints],
            "diagnostics": [diagnostic_to_dict(d) for d in self.diagnostics],
        }

    def to_json(self, *, indent: int | None = 2) -> str:
        # `json` (and its regexes) is loaded when a report is serialised: the text
        # report of a check does not need it.
        import json  # noqa: PLC0415

        return json.dumps(self.to_dict(), indent=indent)

    def to_records(self, what: str = "dataflows") -> list[dict[str, Any]]:
        """Flat rows (``dataflows``, ``paths``, ``constraints`` or ``chains``) for tables.

        ``chains``: one row per latency constraint with its chain figures.
        """
        if what == "chains":
            return [
                {"name": r.constraint.name, "path": r.constraint.path.label}
                | {k: v for k, v in r.chain.to_dict().items() if not isinstance(v, dict)}
                for r in self.constraints
                if not isinstance(r, CoincidenceResult) and r.chain is not None
            ]
        if what not in ("dataflows", "paths", "constraints"):
            msg = f"unknown table `{what}`: use dataflows, paths, constraints or chains"
            raise ValueError(msg)
        rows: list[dict[str, Any]] = []
        for row in self.to_dict()[what]:
            flat = {k: v for k, v in row.items() if not isinstance(v, dict | list)}
            chain = row.get("chain")
            if isinstance(chain, dict):
                # The chain figures as columns: chain_max_data_age, ...
                flat.update({f"chain_{k}": v for k, v in chain.items() if not isinstance(v, dict)})
            rows.append(flat)
        return rows

    def to_dataframe(self, what: str = "dataflows") -> Any:
        """A pandas DataFrame of :meth:`to_records` (pandas is optional)."""
        # Import first: a missing pandas is said before any work (to_records() needs none).
        pd = require("pandas", purpose="Report.to_dataframe()", extra="dataframe")
        return pd.DataFrame(self.to_records(what))
