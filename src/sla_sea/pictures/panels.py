"""What each panel of a timeline picture holds, and whether the picture is readable.

A picture highlights violations (bold, each at its first violating instance)
and paths (every read along them in the window). One violation, or none, is
one panel with every processor (or those the arrows touch, ``involved_only``);
several are one panel each, with the processors their arrows touch, and the
paths one more panel: the arrows of two constraints never share a box.

Before a step is enumerated, :mod:`sla_sea.pictures.density` estimates the
panels together; then each panel is laid out (:mod:`sla_sea.pictures.layout`),
on one shared time axis, and its narrowest box measured. A picture that fails
either test is not drawn: :meth:`Planner.refusal` says why and which options
would draw one, each tried the same way.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass, replace
from math import ceil
from typing import TYPE_CHECKING

from sla_sea.model import Path
from sla_sea.pictures.density import Asked, Estimate, advice, estimate, path_arrows, readable_stop
from sla_sea.pictures.highlights import Highlight
from sla_sea.pictures.layout import MIN_BOX_PX, Layout, layout
from sla_sea.semantics.chain import Instance
from sla_sea.semantics.clock import base_step

if TYPE_CHECKING:
    from sla_sea.pictures.timeline import Step, Timeline

#: Default window when nothing is drawn at a known instant: at most this many base steps.
MAX_COLUMNS = 64


@dataclass(slots=True)
class Drawn:
    """What a picture highlights."""

    #: Violations: the highlight and the first violating instance.
    bold: list[tuple[Highlight, Instance]]
    #: Paths drawn as every read along them in the window, with their labels and colours.
    lazy: list[tuple[Path, str, str]]
    #: First steady-state consumer instants of the kept constraints drawn.
    steady: list[int]
    #: Violated constraints left out (beyond the panels a picture holds).
    left_out: int = 0


@dataclass(frozen=True, slots=True)
class Window:
    """The window asked for and how to draw it."""

    start: int
    stop: int
    compress: bool
    involved_only: bool
    #: Only the instances on the drawn violations' traces, in the steps that run them
    #: (the picture of a window too dense to draw whole; no path is drawn so).
    traced_only: bool = False


@dataclass(frozen=True, slots=True)
class Panel:
    """One panel: what it highlights, its first violating instances, lanes and layout."""

    highlights: tuple[Highlight, ...]
    focus: tuple[Instance, ...]
    lanes: tuple[str, ...]
    layout: Layout
    steps: list[Step]
    #: Every instance an arrow of the panel touches, and the focus.
    touched: set[Instance]
    #: Whether only the touched instances are drawn.
    traced_only: bool = False


@dataclass(frozen=True, slots=True)
class _Spec:
    """A panel before its layout: its violations (or paths) and its lanes."""

    bold: tuple[tuple[Highlight, Instance], ...]
    lazy: tuple[tuple[Path, str, str], ...]
    lanes: tuple[str, ...]


def traced_steps(steps: Sequence[Step], keep: Collection[Instance]) -> list[Step]:
    """The steps that run a kept instance, holding only those, ranked anew for the layout."""
    out: list[Step] = []
    for s in steps:
        jobs = [j for j in s.jobs if j.instance in keep]
        if jobs:
            out.append(replace(s, jobs=tuple(replace(j, rank=k) for k, j in enumerate(jobs))))
    return out


def path_highlight(steps: Sequence[Step], path: Path, color: str, label: str) -> Highlight:
    """Every read along ``path`` by the jobs of ``steps``."""
    edges: list[tuple[Instance, Instance]] = []
    for st in steps:
        for job in st.jobs:
            for hop in path.hops:
                if hop.consumer != job.model:
                    continue
                for rd in job.reads:
                    if rd.input == hop.input and rd.time is not None:
                        edges.append((Instance(hop.producer, rd.time), job.instance))
    return Highlight(label, color, tuple(edges))


@dataclass(frozen=True, slots=True)
class Planner:
    """Plans the panels of one picture of ``timeline``."""

    timeline: Timeline
    drawn: Drawn
    width_px: float

    def fitted(self) -> tuple[int, int] | None:
        """The base steps from the earliest drawn violation's instance to the last one."""
        instances = [i for h, f in self.drawn.bold for i in (*h.instances, f)]
        if not instances:
            return None
        base = base_step(self.timeline.sea)
        lo = min(i.time for i in instances) // base * base
        return lo, (max(i.time for i in instances) // base + 1) * base

    def default_window(self) -> tuple[int, int]:
        fitted = self.fitted()
        if fitted is not None:
            return fitted
        base = base_step(self.timeline.sea)
        stop = min(self.timeline.hyperperiod, MAX_COLUMNS * base)
        if self.drawn.steady:
            # Reach the first steady instance of each kept constraint: before it
            # some reads are of initial values, and draw no arrow.
            reach = (max(self.drawn.steady) // base + 1) * base
            stop = max(stop, min(reach, 4 * MAX_COLUMNS * base))
        return 0, stop

    def _lanes_of(self, models: set[str]) -> tuple[str, ...]:
        return tuple(p.name for p in self.timeline.sea.processors if models & set(p.order))

    def _specs(self, involved_only: bool) -> list[_Spec]:
        drawn = self.drawn
        every = tuple(p.name for p in self.timeline.sea.processors)

        def models(
            bold: Sequence[tuple[Highlight, Instance]], lazy: Sequence[tuple[Path, str, str]]
        ) -> set[str]:
            out = {i.model for h, f in bold for i in (*h.instances, f)}
            return out | {m for p, _, _ in lazy for m in p.models}

        if len(drawn.bold) < 2:
            lanes = self._lanes_of(models(drawn.bold, drawn.lazy)) if involved_only else every
            return [_Spec(tuple(drawn.bold), tuple(drawn.lazy), lanes or every)]
        specs = [_Spec((b,), (), self._lanes_of(models([b], []))) for b in drawn.bold]
        if drawn.lazy:
            lanes = self._lanes_of(models([], drawn.lazy))
            specs.append(_Spec((), tuple(drawn.lazy), lanes))
        return specs

    def estimate(self, win: Window) -> Estimate:
        """The estimate of every panel together: their boxes, steps and arrows add up."""
        sla, sea = self.timeline.sla, self.timeline.sea
        specs = self._specs(win.involved_only)
        arrows = sum(len(h.edges) for sp in specs for h, _ in sp.bold)
        arrows += path_arrows(sla, [p for sp in specs for p, _, _ in sp.lazy], win.start, win.stop)
        parts = [
            estimate(sla, sea, sp.lanes, win.start, win.stop, width_px=self.width_px)
            for sp in specs
        ]
        worst = max(parts, key=lambda e: e.busiest_jobs)
        return replace(
            worst,
            jobs=sum(e.jobs for e in parts),
            steps=sum(e.steps for e in parts),
            arrows=arrows,
            panels=len(parts),
        )

    def plan(self, win: Window) -> list[Panel] | str:
        """The laid-out panels of the picture, or why it would not be readable."""
        specs = self._specs(win.involved_only)
        lanes = {p for sp in specs for p in sp.lanes}
        if win.traced_only:
            # Bounded by the traces: only the instants that run a traced instance.
            if self.drawn.lazy or not self.drawn.bold:
                return "only violations can be drawn as their traced instances"
            times = sorted({i.time for h, f in self.drawn.bold for i in (*h.instances, f)})
            steps = [s for t in times for s in self.timeline.steps(t, t + 1, processors=lanes)]
        else:
            problem = self.estimate(win).problem(compress=win.compress)
            if problem is not None:
                return problem
            steps = list(self.timeline.steps(win.start, win.stop, processors=lanes))
        panels = [p for sp in specs if (p := self._panel(sp, steps, win)) is not None]
        if not panels:
            return f"no processor steps in [{win.start}, {win.stop})"
        if not win.compress and len(panels) > 1:
            # One time axis for every panel: the scale the most demanding one needs.
            s_px = max(p.layout.px_per_unit for p in panels)
            relaid = [self._panel(p, p.steps, win, scale=s_px) for p in panels]
            panels = [p for p in relaid if p is not None]
        narrow = min(panels, key=lambda p: p.layout.narrowest_px).layout
        if narrow.narrowest_px < MIN_BOX_PX:
            return (
                f"the busiest steps in [{win.start}, {win.stop}) leave "
                f"{narrow.narrowest_px:.3g} px a box (a readable box needs {MIN_BOX_PX:g})"
            )
        return panels

    def _panel(
        self, sp: _Spec | Panel, steps: Sequence[Step], win: Window, *, scale: float | None = None
    ) -> Panel | None:
        own = [s for s in steps if s.processor in sp.lanes]
        if not own:
            return None
        if isinstance(sp, Panel):
            highlights, focus = list(sp.highlights), sp.focus
        else:
            highlights = [h for h, _ in sp.bold] + [
                path_highlight(own, p, color, label) for p, label, color in sp.lazy
            ]
            focus = tuple(f for _, f in sp.bold)
        touched = {i for h in highlights for i in h.instances} | set(focus)
        if win.traced_only:
            own = traced_steps(own, touched)
        timesteps = {p.name: p.timestep for p in self.timeline.sea.processors}
        lay = layout(
            own,
            timesteps,
            sp.lanes,
            start=win.start,
            stop=win.stop,
            compress=win.compress,
            emphasis=touched,
            scale=scale,
            width_px=self.width_px,
        )
        return Panel(tuple(highlights), focus, sp.lanes, lay, own, touched, win.traced_only)

    def _attempt(self, start: int, stop: int, compress: bool, involved_only: bool) -> str | None:
        got = self.plan(Window(start, stop, compress, involved_only))
        return got if isinstance(got, str) else None

    def _asked(self, win: Window, *, given: bool) -> Asked:
        return Asked(
            win.start,
            win.stop,
            win.compress,
            win.involved_only,
            window_given=given,
            fitted=self.fitted(),
            base=base_step(self.timeline.sea),
            estimate=self.estimate(win),
        )

    def refusal(self, win: Window, problem: str, *, given: bool) -> str:
        """Why the picture is not drawn, and the options that would draw one, as help lines."""
        helps = advice(self._asked(win, given=given), self._attempt)
        return f"cannot draw a readable picture: {problem}" + "".join(
            f"\n  = help: {h}" for h in helps
        )

    def shorter(self, win: Window) -> tuple[Window, list[Panel]] | None:
        """The longest readable window from ``win.start``, when the window was ours to choose."""
        stop = readable_stop(self._asked(win, given=False), self._attempt)
        if stop is None:
            return None
        shorter = replace(win, stop=stop)
        got = self.plan(shorter)
        return None if isinstance(got, str) else (shorter, got)

    def fallback(self, win: Window) -> tuple[Window, list[Panel]] | None:
        """For a fitted window too dense to draw whole: compressed, if the traced instances
        keep their names so; else only the traced instances, compressed (named, as they
        are few); else compressed all the same."""
        whole = replace(win, compress=True)
        got = self.plan(whole)
        if not isinstance(got, str) and all(p.touched <= p.layout.named for p in got):
            return whole, got
        traced = replace(whole, traced_only=True)
        few = self.plan(traced)
        if not isinstance(few, str):
            return traced, few
        return None if isinstance(got, str) else (whole, got)

    def reach(self, win: Window, panels: list[Panel]) -> tuple[Window, list[Panel]]:
        """When the drawn boxes reach past a fitted window, the window that reaches as far
        (so that every lane's steps are drawn there too)."""
        reach = max(p.layout.x_max for p in panels)
        if win.compress or win.traced_only or reach <= win.stop:
            return win, panels
        base = base_step(self.timeline.sea)
        wider = replace(win, stop=ceil(reach / base) * base)
        again = self.plan(wider)
        return (win, panels) if isinstance(again, str) else (wider, again)
