"""Parts of the HTML report built from the JSON form alone: cards, matrix, tables.

Each function reads the dictionaries of :func:`sla_sea.render.json.outcome_to_dict`
and returns escaped HTML; keys it does not know are shown by :func:`more`, so a
figure added to the JSON contract appears without work here.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from html import escape
from pathlib import PurePath
from typing import Any

from sla_sea.analysis.chains import JobChain
from sla_sea.analysis.report import Report
from sla_sea.outcome import Outcome
from sla_sea.render.chains import job_chain

#: Constraint keys shown by name; any other key is listed under "more figures".
KNOWN = frozenset(
    (
        "name", "kind", "ok", "violations", "instances", "file", "line", "path", "min", "max",
        "bound_min", "bound_max", "witness_min", "witness_max", "first_violation", "window",
        "violating_instances", "consumer", "paths", "path_count", "tolerance", "max_spread",
        "steady_from", "chain",
    )
)  # fmt: skip
CHAIN = (
    ("max_data_age", "max data age"),
    ("max_reduced_data_age", "max reduced data age"),
    ("min_reduced_data_age", "min reduced data age"),
    ("max_reaction_time", "max reaction time"),
    ("max_reduced_reaction_time", "max reduced reaction time"),
)


@dataclass(frozen=True, slots=True)
class Entry:
    index: int
    outcome: Outcome
    d: dict[str, Any]

    @property
    def name(self) -> str:
        return str(self.d.get("sea") or self.outcome.mapping_file)

    @property
    def report(self) -> Report | None:
        return self.outcome.report


def esc(x: Any) -> str:
    return escape(str(x))


def compact(value: Any) -> str:
    """A JSON value as short text: instance chains as ``A@0 -> B@5``."""
    if isinstance(value, Mapping) and isinstance(value.get("instances"), list):
        return compact(value["instances"])
    if (
        isinstance(value, list)
        and value
        and all(isinstance(v, Mapping) and "model" in v and "time" in v for v in value)
    ):
        return " \u2192 ".join(f"{v['model']}@{v['time']}" for v in value)
    if isinstance(value, str):
        return value
    return json.dumps(value, separators=(", ", ": "), default=str)


def figure(c: Mapping[str, Any]) -> str:
    if c.get("kind") == "latency":
        bounds = " and ".join(
            b
            for b in (
                f"\u2265 {c['bound_min']}" if c.get("bound_min") is not None else "",
                f"\u2264 {c['bound_max']}" if c.get("bound_max") is not None else "",
            )
            if b
        )
        return f"latency {c.get('min')}..{c.get('max')} (required {bounds})"
    return (
        f"at {c.get('consumer')}: {c.get('violations')}/{c.get('instances')} instances violate, "
        f"max spread {c.get('max_spread')} (tolerance {c.get('tolerance')})"
    )


def excess(c: Mapping[str, Any]) -> tuple[int, str]:
    """How far a violated constraint is from holding, and that said in a few words."""
    name = f"`{c.get('name')}`"
    if c.get("kind") == "latency":
        hi, lo = c.get("bound_max"), c.get("bound_min")
        if hi is not None and int(c["max"]) > int(hi):
            return int(c["max"]) - int(hi), f"{name} latency {c['max']} > {hi}"
        return int(lo or 0) - int(c.get("min") or 0), f"{name} latency {c.get('min')} < {lo}"
    spread, tol = int(c.get("max_spread") or 0), int(c.get("tolerance") or 0)
    return spread - tol, f"{name} spread {spread} > {tol}"


def card(en: Entry) -> str:
    d = en.d
    if en.report is None:
        n = len(d["diagnostics"])
        return (
            f'<div class="card err"><h3><a href="#m{en.index}">{esc(en.name)}</a> '
            f'<span class="badge err">input error</span></h3>'
            f"<ul><li>{n} input error{'s' * (n != 1)}: nothing was checked</li></ul></div>"
        )
    cs = d["constraints"]
    bad = [c for c in cs if not c["ok"]]
    badge = '<span class="badge">pass</span>' if d["ok"] else '<span class="badge bad">fail</span>'
    items = [f"{len(cs) - len(bad)} of {len(cs)} constraints hold"]
    if bad:
        n = sum(int(c["violations"]) for c in bad)
        items.append(
            f"{len(bad)} violated ({n} violating instance{'s' * (n != 1)} per hyperperiod)"
        )
    worst = sorted((excess(c) for c in bad), key=lambda x: -x[0])
    if worst:
        more_ = f" (and {len(worst) - 1} more)" if len(worst) > 1 else ""
        items.append(f"worst: {esc(worst[0][1])}{more_}")
    if d["paths"]:
        p = max(d["paths"], key=lambda p: int(p["max"]))
        items.append(
            f'longest path latency <span title="{esc(p["path"])}">{esc(p["max"])} '
            f"{esc(d['time_unit'])}</span>"
        )
    errors = sum(1 for g in d["diagnostics"] if g["severity"] == "error" and g["code"] == "E304")
    if errors:
        items.append(f'<span class="bad">{errors} analysis limit error(s)</span>')
    cls = "card" if d["ok"] else "card bad"
    return (
        f'<div class="{cls}"><h3><a href="#m{en.index}">{esc(d["sla"])} on {esc(en.name)}</a> '
        f"{badge}</h3><div class='loc' title=\"{esc(en.outcome.mapping_file)}\">"
        f"{esc(PurePath(en.outcome.mapping_file).name)}</div><ul>"
        + "".join(f"<li>{i}</li>" for i in items)
        + "</ul></div>"
    )


def matrix(entries: Sequence[Entry]) -> str:
    names: dict[str, None] = {}
    cells: dict[tuple[str, int], tuple[int, Mapping[str, Any]]] = {}
    for en in entries:
        for j, c in enumerate(en.d["constraints"]):
            names.setdefault(str(c["name"]), None)
            cells[(str(c["name"]), en.index)] = (j, c)
    failing = {n for (n, _), (_, c) in cells.items() if not c["ok"]}
    rows = sorted(names, key=lambda n: n not in failing)
    head = "".join(
        f'<th title="{esc(en.outcome.mapping_file)}"><a href="#m{en.index}">{esc(en.name)}</a></th>'
        for en in entries
    )
    body: list[str] = []
    for n in rows:
        tds: list[str] = []
        for en in entries:
            hit = cells.get((n, en.index))
            if hit is None:
                tds.append('<td class="cell none">\u2014</td>')
                continue
            j, c = hit
            fig = c.get("max") if c["kind"] == "latency" else c.get("max_spread")
            if c["ok"]:
                tds.append(f'<td class="cell pass" title="{esc(figure(c))}">\u2714 {esc(fig)}</td>')
            else:
                tds.append(
                    f'<td class="cell fail" title="{esc(figure(c))}">'
                    f'<a href="#m{en.index}-c{j}">\u2718 {esc(fig)}</a></td>'
                )
        cls = ' class="row-bad"' if n in failing else ""
        body.append(f"<tr{cls}><td><code>{esc(n)}</code></td>" + "".join(tds) + "</tr>")
    return (
        '<h2 id="matrix">Constraints \u00d7 mappings</h2><p class="sub">Each cell: '
        "\u2714 holds / \u2718 violated, with the worst latency (latency constraints) or origin "
        "spread (coincidence). A violated cell links to its explanation.</p>"
        f'<table class="matrix data"><thead><tr><th>constraint</th>{head}</tr></thead>'
        f"<tbody>{''.join(body)}</tbody></table>"
    )


def witness(value: Any) -> str:
    """A witness job chain as the text report writes it (``A@0 -> B@10 [0, 30]``)."""
    try:
        return job_chain(JobChain.from_dict(value))
    except ValueError:
        return compact(value)  # a form this version does not know: shown as it is


def chain(c: Mapping[str, Any], unit: str) -> str:
    ch = c.get("chain")
    if not isinstance(ch, Mapping):
        return ""
    rows = [(k, label) for k, label in CHAIN if k in ch]
    rows += [(k, k.replace("_", " ")) for k in ch if k != "witnesses" and k not in dict(CHAIN)]
    raw = ch.get("witnesses")
    wit: Mapping[str, Any] = raw if isinstance(raw, Mapping) else {}
    body = "".join(
        f"<tr><td>{esc(label)}</td><td class='n'>{esc(compact(ch[k]))}</td>"
        f"<td>{esc(witness(wit[k])) if k in wit else ''}</td></tr>"
        for k, label in rows
    )
    extra = "".join(
        f"<tr><td>{esc(k)}</td><td></td><td>{esc(witness(v))}</td></tr>"
        for k, v in wit.items()
        if k not in ch
    )
    return (
        f"<h3>Chain figures ({esc(unit)})</h3><table class='chain'><thead><tr><th>figure</th>"
        f"<th>value</th><th>witness</th></tr></thead><tbody>{body}{extra}</tbody></table>"
    )


def more(c: Mapping[str, Any]) -> str:
    extra = {k: v for k, v in c.items() if k not in KNOWN}
    if not extra:
        return ""
    items = "".join(f"<li><code>{esc(k)}</code>: {esc(compact(v))}</li>" for k, v in extra.items())
    return f"<h3>More figures</h3><ul class='notes'>{items}</ul>"


def table(cls: str, head: Sequence[str], rows: Sequence[Sequence[tuple[str, bool]]]) -> str:
    th = "".join(f"<th>{esc(h)}</th>" for h in head)
    body = "".join(
        "<tr>" + "".join(f"<td class='n'>{v}</td>" if n else f"<td>{v}</td>" for v, n in r)
        for r in rows
    )
    return f'<table class="data {cls}"><thead><tr>{th}</tr></thead><tbody>{body}</tbody></table>'


def tables(en: Entry) -> str:
    d = en.d
    unit = esc(d.get("time_unit", ""))
    cons = [
        [
            ("\u2714 ok" if c["ok"] else "<b class='bad'>\u2718 FAIL</b>", False),
            (f"<code>{esc(c['name'])}</code>", False),
            (esc(c["kind"]), False),
            (esc(figure(c)), False),
            (esc(c["violations"]), True),
            (esc(c["instances"]), True),
        ]
        for c in sorted(d["constraints"], key=lambda c: bool(c["ok"]))
    ]
    flows = [
        [
            (f"<code>{esc(f['dataflow'])}</code>", False),
            (esc(f["min"]), True),
            (esc(f["max"]), True),
            (esc(f["placement"]), False),
            (esc(f["steady_from"]), True),
            (esc(f["warmup_instances"]), True),
        ]
        for f in d["dataflows"]
    ]
    paths = [
        [
            (f"<code>{esc(p['path'])}</code>", False),
            (esc(len(p["dataflows"])), True),
            (esc(p["min"]), True),
            (esc(p["max"]), True),
            (esc(p["steady_from"]), True),
            (esc(compact(p.get("witness_max"))), False),
        ]
        for p in d["paths"]
    ]
    out = [
        f"<h3>Constraints (times in {unit}, counts per hyperperiod {esc(d['hyperperiod'])})</h3>",
        table("cons", ["", "name", "kind", "figures", "violations", "instances"], cons),
        f"<h3>Dataflow latencies ({unit})</h3>",
        table("flows", ["dataflow", "min", "max", "placement", "steady from", "warm-up"], flows),
    ]
    if paths:
        out.append(f"<h3>Path latencies ({unit})</h3>")
        out.append(
            table("paths", ["path", "hops", "min", "max", "steady from", "worst case"], paths)
        )
    chains = [c for c in d["constraints"] if isinstance(c.get("chain"), Mapping)]
    if chains:
        rows = [
            [(f"<code>{esc(c['name'])}</code>", False)]
            + [(esc(compact(c["chain"].get(k, ""))), True) for k, _ in CHAIN]
            for c in chains
        ]
        out.append(f"<h3>Chain figures ({unit})</h3>")
        out.append(table("chains", ["constraint", *(label for _, label in CHAIN)], rows))
    return "".join(out)
