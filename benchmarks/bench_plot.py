"""Timeline pictures (``sla plot``): what the estimate costs, what drawing costs.

Usage: ``python benchmarks/bench_plot.py [--runs 3]``.

R-ROSACE under ``fcc-reverse-order`` (27 jobs per 20 ms on lp1, 4 on lp2).
For windows of growing length, with one constraint drawn and with the default
ten: the boxes, steps and arrows the estimate counts (no job enumerated), the
time to estimate them, and then either the time to refuse the picture (the
estimate, the layouts tried for the advice) or the time to build the figure
and to write its PNG. Also the default pictures of the documentation. Median
of ``--runs``; prints figures, asserts nothing.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT / "src")]

import sla_sea  # noqa: E402
from sla_sea.pictures.density import estimate  # noqa: E402
from sla_sea.pictures.plot import PlotError, figure_bytes  # noqa: E402


def median_s(fn: Callable[[], Any], runs: int) -> tuple[float, Any]:
    times: list[float] = []
    out: Any = None
    for _ in range(runs):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def timeline() -> sla_sea.Timeline:
    sla = sla_sea.load_sla(ROOT / "examples/rrosace/model.yaml")
    sea = sla_sea.load_sea(ROOT / "examples/rrosace/mappings/fcc-reverse-order.yaml", sla)
    return sla_sea.Timeline(sla, sea, report=sla_sea.check(sla, sea))


def row(tl: sla_sea.Timeline, stop: int | None, constraints: list[str] | None, runs: int) -> str:
    lanes = [p.name for p in tl.sea.processors]
    panels = 1 if constraints else 10
    est_s, est = median_s(
        lambda: estimate(tl.sla, tl.sea, lanes, 0, stop or 45, width_px=2000), max(runs, 20)
    )

    def draw() -> tuple[str, Any]:
        try:
            return "drawn", sla_sea.plot_timeline(
                tl, start=None if stop is None else 0, stop=stop, constraints=constraints
            )
        except PlotError:
            return "refused", None

    plot_s, (verdict, fig) = median_s(draw, runs)
    png_s = median_s(lambda: figure_bytes(fig, "png"), runs)[0] if fig is not None else 0.0
    window = "default" if stop is None else f"[0, {stop})"
    what = "1 constraint" if constraints else "10 violations"
    return (
        f"| {window} | {what} | {est.jobs * panels} | {est.steps * panels} "
        f"| {est_s * 1e6:.0f} us | {verdict} | {plot_s:.2f} s | {png_s:.2f} s |"
    )


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    a = parser.parse_args(argv)
    tl = timeline()
    sla_sea.plot_timeline(tl)  # matplotlib imported before anything is timed
    one = ["fcc1-mon-h-coincident"]
    print("| window | drawn | boxes | steps | estimate | picture | figure | PNG |")
    print("|---|---|---|---|---|---|---|---|")
    for stop, constraints in (
        (None, one),
        (None, None),
        (100, one),
        (205, one),
        (210, one),
        (1_000, one),
        (100_000, one),
        (100_000, None),
        (10_000_000, None),
    ):
        print(row(tl, stop, constraints, a.runs))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
