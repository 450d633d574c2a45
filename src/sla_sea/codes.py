"""Stable diagnostic codes, one registry for every part of sla_sea.

A code never changes meaning once released; the kebab-case name says what is
wrong, so that a reader of ``concise`` output or a CI log knows the fault
without looking it up. Ranges: ``E1xx`` the YAML text and its structure,
``E2xx`` references and semantics of the inputs (both from the loader),
``E3xx`` constraint violations (from the checker), ``W4xx`` warnings, ``N5xx``
notes (how a configuration was read where it leaves a choice open).
"""

from __future__ import annotations

CODES: dict[str, str] = {
    # E1xx: reading the file, YAML, and the shape of the document.
    "E100": "unreadable-file",
    "E101": "yaml-syntax",
    "E102": "duplicate-key",
    "E103": "unknown-key",
    "E104": "wrong-type",
    "E105": "missing-key",
    "E106": "value-out-of-range",
    "E107": "document-too-large",
    "E108": "too-many-nodes",
    "E109": "nesting-too-deep",
    "E110": "disallowed-tag",
    "E111": "empty-file",
    "E112": "multiple-documents",
    "E113": "invalid-name",
    "E114": "duplicate-name",
    "E115": "recursive-alias",
    # E12x: configuration files (SSP, OSP-IS, FMU), read by the importers.
    "E120": "xml-syntax",
    "E121": "xml-doctype-refused",
    "E122": "bad-archive",
    "E123": "unknown-configuration",
    "E124": "invalid-configuration",
    "E125": "missing-period",
    "E126": "time-not-representable",
    "E127": "structure-clash",
    "E128": "master-cannot-run",
    # E2xx: what the document says, checked against itself and the SLA.
    "E201": "unknown-model",
    "E202": "unknown-port",
    "E203": "invalid-dataflow",
    "E204": "wrong-port-direction",
    "E205": "duplicate-port",
    "E206": "input-fed-twice",
    "E207": "invalid-path",
    "E208": "ambiguous-hop",
    "E209": "no-such-hop",
    "E210": "invalid-latency-bounds",
    "E211": "invalid-coincidence",
    "E212": "model-mapped-twice",
    "E213": "model-not-mapped",
    "E214": "timestep-mismatch",
    "E215": "empty-processor",
    "E216": "invalid-initial-value",
    "E217": "ambiguous-constraint-kind",
    "E218": "empty-step-range",
    "E219": "untunable-step",
    # E3xx: constraint violations, reported by the checker.
    "E301": "max-latency-exceeded",
    "E302": "min-latency-not-reached",
    "E303": "coincidence-violated",
    "E304": "analysis-limit",
    # W4xx: warnings.
    "W401": "empty-coincidence-group",
    "W402": "unsupported-construct",
    "W403": "non-harmonic-exchange",
    "W404": "unconnected-connector",
    "W405": "type-mismatch",
    "W406": "effective-step-size",
    "W407": "unconnected-input",
    "W408": "unread-output",
    "W409": "start-value-overridden",
    "W410": "value-from-future",
    "W411": "master-miswires",
    "W420": "variable-step",
    "W421": "contradicted-direction",
    "W422": "conflicting-step-sizes",
    # N5xx: notes: how the reader read what the file leaves open (never fail a run).
    "N501": "step-size-reading",
    "N502": "system-boundary",
    "N503": "assumed-direction",
}
