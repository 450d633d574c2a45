"""Draw ``docs/img/chain-figures.png``: the chain figures of a three-task LET chain.

Usage: ``python docs/make_chain_figure.py`` (needs matplotlib). The jobs, the
job chains and the figures are computed by :func:`sla_sea.chain_metrics`, not
drawn by hand: the picture is the computation.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import Rectangle

from sla_sea import chain_metrics, load_sea_text, load_sla_text
from sla_sea.analysis.chains import JobChain
from sla_sea.model import Path as ChainPath

MODEL = """
sla: let3
time_unit: ms
models:
  A: {period: 20, offset: 5, outputs: [o]}
  B: {period: 10, offset: 2, inputs: [i], outputs: [o]}
  C: {period: 5, inputs: [i]}
dataflows: [A.o -> B.i, B.o -> C.i]
"""
MAPPING = """
sea: let3
processors:
  a: {order: [A], timestep: 20, phase: 5}
  b: {order: [B], timestep: 10, phase: 2}
  c: [C]
"""
OUT = Path(__file__).resolve().parent / "img" / "chain-figures.png"
LANES = {"A": 2.0, "B": 1.0, "C": 0.0}
COLORS = {"A": "#DDEBF7", "B": "#E2F0D9", "C": "#FCE4D6"}
END = 80


def draw_jobs(ax: plt.Axes, periods: dict[str, tuple[int, int]]) -> None:
    for name, (period, offset) in periods.items():
        y = LANES[name]
        for t in range(offset, END, period):
            # A LET job: reads at its release t, its output is visible at t + period.
            ax.add_patch(
                Rectangle(
                    (t, y - 0.28),
                    period,
                    0.56,
                    facecolor=COLORS[name],
                    edgecolor="#7F7F7F",
                    lw=0.6,
                )
            )
            ax.text(t + 0.4, y + 0.18, f"{name}@{t}", fontsize=6, va="center", color="#404040")


def draw_chain(ax: plt.Axes, chain: JobChain, color: str) -> None:
    periods = {"A": 20, "B": 10, "C": 5}
    for job in chain.jobs:
        y = LANES[job.model]
        ax.add_patch(
            Rectangle(
                (job.time, y - 0.28), periods[job.model], 0.56, fill=False, edgecolor=color, lw=2
            )
        )
    for a, b in zip(chain.jobs, chain.jobs[1:], strict=False):
        # From the producer's write (end of its LET interval) to the consumer's read.
        x0 = a.time + periods[a.model]
        ax.annotate(
            "",
            xy=(b.time, LANES[b.model] + 0.28),
            xytext=(x0, LANES[a.model] - 0.28),
            arrowprops={"arrowstyle": "->", "color": color, "lw": 1.6},
        )


def bracket(ax: plt.Axes, span: tuple[int, int], y: float, label: str, color: str) -> None:
    """A double arrow over ``span`` at height ``y``, labelled just above it."""
    start, end = span
    ax.annotate(
        "",
        xy=(end, y),
        xytext=(start, y),
        arrowprops={"arrowstyle": "<->", "color": color, "lw": 1.3},
    )
    ax.text((start + end) / 2, y + 0.1, label, ha="center", fontsize=8, color=color)


def main() -> None:
    sla = load_sla_text(MODEL, "model.yaml")
    sea = load_sea_text(MAPPING, sla, "mapping.yaml")
    m = chain_metrics(sla, sea, ChainPath(sla.dataflows))
    periods = {n: (sla.model(n).period, sla.model(n).offset) for n in LANES}
    fig, axes = plt.subplots(2, 1, figsize=(11, 6.2), sharex=True)
    back, fwd = axes
    for ax in axes:
        draw_jobs(ax, periods)
        ax.set_ylim(-1.3, 2.75)
        ax.set_yticks(list(LANES.values()), [f"{n} (T={p})" for n, (p, _) in periods.items()])
        for side in ("top", "right", "left"):
            ax.spines[side].set_visible(False)
        ax.tick_params(axis="y", length=0)
    w = m.witness_max_data_age
    draw_chain(back, w, "#C00000")
    rd = m.witness_max_reduced_data_age
    bracket(
        back,
        (rd.start, rd.end),
        -0.6,
        f"max reduced data age {m.max_reduced_data_age} (first read to last write)",
        "#C00000",
    )
    bracket(
        back,
        (w.start, w.end),
        -1.05,
        f"max data age {m.max_data_age} (until C@{w.jobs[-1].time}'s result is overwritten)",
        "#7F0000",
    )
    back.set_title(
        "backward job chain (follows the read rule from C@"
        f"{w.jobs[-1].time}): {' -> '.join(str(j) for j in w.jobs)}",
        fontsize=10,
        loc="left",
    )
    r = m.witness_max_reaction_time
    draw_chain(fwd, r, "#2F5597")
    fwd.axvline(r.start, color="#2F5597", ls=":", lw=1)
    fwd.text(
        r.start + 0.4, 2.5, f"event just after A@{r.start}'s read", fontsize=7, color="#2F5597"
    )
    bracket(
        fwd,
        (r.start, r.end),
        -1.05,
        f"max reaction time {m.max_reaction_time} (event to the first write that reflects it)",
        "#1F3864",
    )
    rr = m.witness_max_reduced_reaction_time
    bracket(
        fwd,
        (rr.start, rr.end),
        -0.6,
        f"max reduced reaction time {m.max_reduced_reaction_time} (first read to last write)",
        "#2F5597",
    )
    fwd.set_title(
        f"forward job chain (first job to read the previous one): "
        f"{' -> '.join(str(j) for j in r.jobs)}",
        fontsize=10,
        loc="left",
    )
    fwd.set_xlim(0, END)
    fwd.set_xticks(range(0, END + 1, 5))
    fwd.set_xlabel(
        "logical time (ms); a box is a LET job: it reads at its left edge, writes at its right"
    )
    fig.suptitle(
        "Chain figures of A (20 ms, phase 5) -> B (10 ms, phase 2) -> C (5 ms), "
        "each alone on a processor stepping at its period",
        fontsize=11,
        x=0.01,
        ha="left",
    )
    fig.tight_layout()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(OUT, dpi=110)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
