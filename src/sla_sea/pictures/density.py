"""How much a timeline picture would draw, known before drawing it.

A window of a hundred thousand time units holds a hundred thousand boxes:
matplotlib takes minutes over them and the picture is two solid bars. So the
picture is estimated first, from the periods, offsets, timesteps and phases
alone (no job is enumerated): the boxes, the step rectangles and the arrows it
would draw, and the pixels per box on its busiest lane. Above
:data:`MAX_ITEMS`, or below :data:`~sla_sea.pictures.layout.MIN_BOX_PX` pixels
per box, it is not drawn; :func:`advice` then says which options would draw a
readable picture, each one tried the same way (``benchmarks/bench_plot.py``
prints what the estimate costs and what drawing costs).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from sla_sea.model import Path, Sea, Sla
from sla_sea.pictures.layout import MIN_BOX_PX, axis_px

#: The most boxes, steps and arrows a picture draws: about 20 s of matplotlib on a busy
#: machine for ten panels (`benchmarks/bench_plot.py`).
MAX_ITEMS = 4000


def arithmetic_count(first: int, every: int, start: int, stop: int) -> int:
    """How many of ``first + k * every`` (``k >= 0``) lie in ``[start, stop)``."""
    lo = max(start, first)
    if lo >= stop:
        return 0
    return (stop - 1 - first) // every + (first - lo) // every + 1  # floor - ceil + 1


@dataclass(frozen=True, slots=True)
class Estimate:
    """What a picture of ``lanes`` over ``[start, stop)`` would draw."""

    start: int
    stop: int
    jobs: int
    steps: int
    arrows: int
    #: The lane with the most jobs, its jobs and its steps.
    busiest: str
    busiest_jobs: int
    busiest_steps: int
    #: Pixels of the time axis at the widest picture.
    axis_px: float
    #: Panels the boxes and steps are drawn in (one per violation drawn).
    panels: int = 1

    @property
    def items(self) -> int:
        return self.jobs + self.steps + self.arrows

    def px_per_job(self, *, compress: bool = False) -> float:
        """Pixels per box on the busiest lane, on average (the narrowest box is no wider).

        Compressed, a lane's steps each take a column per job and half a column
        between instants: at least ``jobs + steps / 2`` columns.
        """
        columns = self.busiest_jobs + (self.busiest_steps / 2 if compress else 0)
        return self.axis_px / max(columns, 1)

    def problem(self, *, compress: bool = False) -> str | None:
        """Why this picture would not be readable, or None."""
        where = f" in {self.panels} panels" if self.panels > 1 else ""
        what = (
            f"{self.jobs} boxes, {self.steps} steps and {self.arrows} arrows{where} "
            f"over [{self.start}, {self.stop})"
        )
        if self.items > MAX_ITEMS:
            return f"{what}: more than the {MAX_ITEMS} a picture draws"
        px = self.px_per_job(compress=compress)
        if px < MIN_BOX_PX:
            return (
                f"{what}: {self.busiest_jobs} boxes on `{self.busiest}` leave {px:.3g} px "
                f"a box (a readable box needs {MIN_BOX_PX:g})"
            )
        return None


def estimate(
    sla: Sla,
    sea: Sea,
    lanes: Sequence[str],
    start: int,
    stop: int,
    *,
    arrows: int = 0,
    width_px: float,
) -> Estimate:
    """The estimate of a picture of ``lanes`` (processor names) over ``[start, stop)``."""
    per_lane: list[tuple[int, int, str]] = []
    for name in lanes:
        proc = sea.processor(name)
        jobs = sum(
            arithmetic_count(m.offset, m.period, start, stop)
            for m in (sla.model(n) for n in proc.order)
        )
        per_lane.append((jobs, arithmetic_count(proc.phase, proc.timestep, start, stop), name))
    jobs, steps, busiest = max(per_lane, default=(0, 0, ""))
    return Estimate(
        start=start,
        stop=stop,
        jobs=sum(j for j, _, _ in per_lane),
        steps=sum(s for _, s, _ in per_lane),
        arrows=arrows,
        busiest=busiest,
        busiest_jobs=jobs,
        busiest_steps=steps,
        axis_px=axis_px(width_px),
    )


def path_arrows(sla: Sla, paths: Sequence[Path], start: int, stop: int) -> int:
    """At most one arrow per hop and consumer instance in the window."""
    return sum(
        arithmetic_count(sla.model(h.consumer).offset, sla.model(h.consumer).period, start, stop)
        for p in paths
        for h in p.hops
    )


#: Tries a picture: (start, stop, compress, involved_only) -> why it is not readable, or None.
Attempt = Callable[[int, int, bool, bool], "str | None"]


@dataclass(frozen=True, slots=True)
class Asked:
    """The picture that was asked for, and what the estimate knows of its density."""

    start: int
    stop: int
    compress: bool
    involved_only: bool
    #: Whether the caller chose the window (else it was fitted to the drawn instances).
    window_given: bool
    #: The window fitted to the drawn violations, if any is drawn.
    fitted: tuple[int, int] | None
    base: int
    estimate: Estimate


def readable_stop(asked: Asked, attempt: Attempt) -> int | None:
    """The furthest ``stop`` from ``asked.start`` whose picture is readable, on the base grid
    (searched from the estimate's guess: shrunk until readable, then bisected)."""
    est, base = asked.estimate, asked.base
    span = asked.stop - asked.start
    # Both limits scale with the window: items, and boxes on the busiest lane.
    by_items = span * MAX_ITEMS / max(est.items, 1)
    by_px = span * est.px_per_job(compress=asked.compress) / MIN_BOX_PX
    bad = span // base  # in base steps: not readable (it was asked and refused)
    good = 0
    guess = min(int(min(by_items, by_px)) // base, bad - 1)

    def readable(steps: int) -> bool:
        stop = asked.start + steps * base
        return attempt(asked.start, stop, asked.compress, asked.involved_only) is None

    while guess >= 1 and not readable(guess):
        bad, guess = guess, int(guess * 0.7)
    if guess < 1:
        return None
    good = guess
    for _ in range(8):
        if bad - good <= 1:
            break
        mid = (good + bad) // 2
        if readable(mid):
            good = mid
        else:
            bad = mid
    return asked.start + good * base


def advice(asked: Asked, attempt: Attempt) -> list[str]:
    """The options that would draw a readable picture, tried one by one, as help lines."""
    out: list[str] = []
    s = asked.start
    stop = readable_stop(asked, attempt)
    if stop is not None:
        out.append(
            f"draw a narrower window: `--from {s} --to {stop}` (start={s}, stop={stop}), "
            "and the next ones from there"
        )
    if not asked.compress and attempt(s, asked.stop, True, asked.involved_only) is None:
        out.append(
            "compress the idle time: `--compress` (compress=True) gives each step instant "
            "one column"
        )
    if not asked.involved_only and attempt(s, asked.stop, asked.compress, True) is None:
        out.append(
            "keep only the processors the arrows touch: `--involved-only` (involved_only=True)"
        )
    if asked.window_given and asked.fitted is not None:
        lo, hi = asked.fitted
        if attempt(lo, hi, asked.compress, asked.involved_only) is None:
            out.append(
                f"leave out `--from`/`--to`: the window then fits the drawn violations "
                f"([{lo}, {hi}))"
            )
    if not out:
        out.append(
            "no window of this system is readable at this density; `--constraint NAME` draws "
            "one violation, and the HTML report (`sla-check --format html`) draws only the "
            "instances on its traces"
        )
    return out
