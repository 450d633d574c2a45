"""The HTML report (``sla-check --format html``): size, build time, and render time in Chromium.

Usage: ``python benchmarks/bench_html.py [--runs 5] [--models 1000]``.

Two pages: the five R-ROSACE mappings in one report, and a generated system
(``generate.py``: ``--models`` models on 8 processors, automotive periods, 100
latency and 50 coincidence constraints). For each: the page's bytes, the time
to build it in Python after the check (median of ``--runs``), and, in one
headless Chromium, the median over ``--runs`` fresh tabs of the navigation's
load event end (parse, style, layout, the script) and of the first contentful
paint, from the page's own Performance API. Prints figures, asserts nothing.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "src"), str(ROOT / "benchmarks")]

from generate import generate  # noqa: E402
from tests.browser import Browser, ensure_chromium  # noqa: E402

from sla_sea.analysis.checker import CheckOptions, check  # noqa: E402
from sla_sea.app import run_check  # noqa: E402
from sla_sea.loader import load_sea_text, load_sla_text  # noqa: E402
from sla_sea.outcome import Outcome  # noqa: E402
from sla_sea.render import html as html_render  # noqa: E402

TIMING = (
    "(() => { const n = performance.getEntriesByType('navigation')[0];"
    " const p = performance.getEntriesByName('first-contentful-paint')[0];"
    " return [n.domContentLoadedEventEnd, n.loadEventEnd, p ? p.startTime : -1,"
    " document.getElementsByTagName('*').length,"
    " document.querySelectorAll('svg.timeline .job').length]; })()"
)
#: Milliseconds to filter, then sort by a numeric column, the page's largest table.
INTERACT = (
    "(() => { const t = Array.from(document.querySelectorAll('table.data'))"
    ".sort((a, b) => b.tBodies[0].rows.length - a.tBodies[0].rows.length)[0];"
    " const rows = t.tBodies[0].rows.length; const i = t.previousElementSibling"
    ".querySelector('input'); let s = performance.now(); i.value = '1';"
    " i.dispatchEvent(new Event('input')); const f = performance.now() - s;"
    " s = performance.now(); t.tHead.rows[0].cells[2].click(); const o = performance.now() - s;"
    " return [rows, f, o]; })()"
)


def rrosace() -> tuple[list[Outcome], dict[str, str]]:
    model = str(ROOT / "examples/rrosace/model.yaml")
    maps = sorted(str(p) for p in (ROOT / "examples/rrosace/mappings").glob("*.yaml"))
    return run_check(model, maps, CheckOptions())


def generated(models: int) -> tuple[list[Outcome], dict[str, str]]:
    model_yaml, mapping_yaml = generate(
        models, 8, 1, periods="automotive", latency_constraints=100, coincidence_constraints=50
    )
    sla = load_sla_text(model_yaml, "model.yaml")
    sea = load_sea_text(mapping_yaml, sla, "mapping.yaml")
    sources = {"model.yaml": model_yaml, "mapping.yaml": mapping_yaml}
    return [Outcome("model.yaml", "mapping.yaml", check(sla, sea))], sources


def measure(
    name: str, outcomes: list[Outcome], sources: dict[str, str], browser: Browser | None, runs: int
) -> dict[str, object]:
    builds = []
    for _ in range(runs):
        t = time.perf_counter()
        text = html_render.render(outcomes, sources)
        builds.append(time.perf_counter() - t)
    row: dict[str, object] = {
        "page": name,
        "bytes": len(text.encode()),
        "build_ms": statistics.median(builds) * 1000,
    }
    if browser is None:
        return row
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "report.html"
        path.write_text(text, encoding="utf-8")
        figures = []
        for _ in range(runs):
            page = browser.open(path.as_uri())
            errors = browser.errors(page)
            figures.append(page.evaluate(TIMING))
            interaction = page.evaluate(INTERACT)
            page.close()
    row.update(
        dom_ms=statistics.median(f[0] for f in figures),
        load_ms=statistics.median(f[1] for f in figures),
        fcp_ms=statistics.median(f[2] for f in figures),
        elements=figures[0][3],
        boxes=figures[0][4],
        console_errors=len(errors),
        table_rows=interaction[0],
        filter_ms=interaction[1],
        sort_ms=interaction[2],
    )
    return row


def print_rows(rows: list[dict[str, object]]) -> None:
    heads = ["page", "size", "build (Python)", "DOMContentLoaded", "load event end"]
    heads += ["first paint", "elements", "timeline boxes", "console errors"]
    heads += ["largest table", "filter it", "sort it"]
    print("| " + " | ".join(heads) + " |")
    print("|" + "---|" * len(heads))
    for r in rows:
        cells = [str(r["page"]), f"{int(str(r['bytes'])) / 1024:.0f} KiB"]
        cells += [f"{r['build_ms']:.0f} ms"]
        for key in ("dom_ms", "load_ms", "fcp_ms"):
            cells.append(f"{r[key]:.0f} ms" if key in r else "-")
        cells += [str(r.get(k, "-")) for k in ("elements", "boxes", "console_errors")]
        cells.append(f"{r.get('table_rows', '-')} rows")
        for key in ("filter_ms", "sort_ms"):
            cells.append(f"{r[key]:.0f} ms" if key in r else "-")
        print("| " + " | ".join(cells) + " |")


def bench(runs: int, models: int) -> list[dict[str, object]]:
    """The figures of both pages (sizes and build times only without a browser)."""
    path, why = ensure_chromium()
    if path is None:
        print(f"(no browser: {why}; sizes and build times only)")
    rows = []
    browser = Browser(path) if path else None
    try:
        rows.append(measure("R-ROSACE, 5 mappings", *rrosace(), browser, runs))
        rows.append(measure(f"generated, {models} models", *generated(models), browser, runs))
    finally:
        if browser is not None:
            browser.close()
    return rows


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--models", type=int, default=1000)
    a = ap.parse_args()
    print_rows(bench(a.runs, a.models))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
