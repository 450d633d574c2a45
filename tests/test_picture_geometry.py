"""The geometry of the timeline pictures: readable by construction, checked by number.

Known answers from R-ROSACE under ``fcc-reverse-order``: lp1 (timestep 5)
runs 11 models at 0, 4 at 5, 8 at 10 and 4 at 15, every 20 (27 jobs per
20 ms); lp2 (timestep 20) runs its 4 models every 20. A picture's time axis
is 2000 - 1.6 * 110 = 1824 px at most; a box needs 4 px to be read.
"""

from __future__ import annotations

from itertools import pairwise
from pathlib import Path as FsPath
from typing import Any

import pytest

import sla_sea
from sla_sea import cli
from sla_sea.pictures.density import MAX_ITEMS, arithmetic_count, estimate
from sla_sea.pictures.fonts import name_px, text_px
from sla_sea.pictures.highlights import LEGEND_CHARS, wrap
from sla_sea.pictures.layout import MIN_BOX_PX, axis_px, layout
from sla_sea.semantics.chain import Instance

ROOT = FsPath(__file__).resolve().parent.parent
RROSACE = ROOT / "examples" / "rrosace"
MODEL = RROSACE / "model.yaml"
REVERSE = RROSACE / "mappings" / "fcc-reverse-order.yaml"


@pytest.fixture(scope="module")
def reverse() -> sla_sea.Timeline:
    sla = sla_sea.load_sla(MODEL)
    sea = sla_sea.load_sea(REVERSE, sla)
    return sla_sea.Timeline(sla, sea, report=sla_sea.check(sla, sea))


def steps_of(tl: sla_sea.Timeline, start: int, stop: int) -> list[Any]:
    return list(tl.steps(start, stop))


TIMESTEPS = {"lp1": 5, "lp2": 20}


class TestCounts:
    def test_arithmetic_count_is_the_brute_count(self) -> None:
        """``first + k * every`` in ``[start, stop)``, against enumeration."""
        for first in range(13):
            for every in range(1, 7):
                for start in range(25):
                    for stop in range(25):
                        brute = sum(1 for k in range(40) if start <= first + k * every < stop)
                        assert arithmetic_count(first, every, start, stop) == brute

    def test_estimate_of_a_long_window_by_hand(self, reverse: sla_sea.Timeline) -> None:
        """[0, 100000): lp1 27 jobs per 20 ms -> 135000, lp2 4 per 20 -> 20000; steps
        20000 + 5000. 1824 px over 135000 boxes: 0.0135 px a box."""
        est = estimate(
            reverse.sla, reverse.sea, ["lp1", "lp2"], 0, 100_000, arrows=3, width_px=2000
        )
        assert (est.jobs, est.steps, est.arrows) == (155_000, 25_000, 3)
        assert (est.busiest, est.busiest_jobs) == ("lp1", 135_000)
        assert est.px_per_job() == pytest.approx(1824 / 135_000)
        assert est.problem() is not None and str(MAX_ITEMS) in est.problem()  # type: ignore[operator]


class TestDensityThresholds:
    """One constraint, window [0, T) on the widest picture:

    * estimate: lp1 holds 1.35 T boxes, so 1824 / (1.35 T) >= 4 needs T <= 337;
    * layout: for T a multiple of 5 every box drawn ends by T (lp2's step at T - 5,
      if any, draws its first box only); lp1's boxes are 5/11 ms, and 4 px needs
      (5/11) * 1824 / T >= 4: T <= 207.
    """

    def plot(self, tl: sla_sea.Timeline, stop: int) -> Any:
        return sla_sea.plot_timeline(tl, start=0, stop=stop, constraints=["fcc1-mon-h-coincident"])

    def test_just_readable(self, reverse: sla_sea.Timeline) -> None:
        fig = self.plot(reverse, 205)
        assert round(fig.get_figwidth() * fig.dpi) <= 2000

    def test_boxes_too_narrow_in_the_layout(self, reverse: sla_sea.Timeline) -> None:
        with pytest.raises(sla_sea.PlotError, match=r"leave 3\.95 px a box") as exc:
            self.plot(reverse, 210)
        assert "--from 0 --to 205`" in str(exc.value)

    def test_boxes_too_narrow_in_the_estimate(self, reverse: sla_sea.Timeline) -> None:
        """340 ms: 459 boxes on lp1, 3.97 px each, refused before any step is enumerated."""
        with pytest.raises(sla_sea.PlotError, match=r"459 boxes on `lp1` leave 3\.97 px") as exc:
            self.plot(reverse, 340)
        assert "--from 0 --to 205`" in str(exc.value)

    def test_the_suggested_window_is_drawn(self, reverse: sla_sea.Timeline) -> None:
        """100000 ms: refused at once, with a window that then draws, and the fitted one."""
        with pytest.raises(sla_sea.PlotError) as exc:
            self.plot(reverse, 100_000)
        text = str(exc.value)
        assert "155000 boxes, 25000 steps and 3 arrows over [0, 100000)" in text
        assert "`--from 0 --to 205` (start=0, stop=205)" in text
        assert (
            "leave out `--from`/`--to`: the window then fits the drawn violations ([0, 45))" in text
        )
        assert "--compress" not in text  # lp1 steps every 5 ms: no idle time to compress

    def test_compress_is_offered_when_it_helps(self) -> None:
        """A burst: F every 1 ms, and S1..S20 every 1000, on one processor of timestep 1.
        Over [0, 200) the burst at 0 sets the lane's boxes to 1/21 ms: 1824 px over 200 ms
        and one box, (1/21) * 1824 / (200 + 1/21) = 0.434 px; compressed, 21 + 199 columns
        and a half-column gap after each of the 200 instants: 1824 / 320 = 5.7 px."""
        names = [f"S{k}" for k in range(1, 21)]
        models = "".join(f"  {n}: {{period: 1000}}\n" for n in names)
        sla = sla_sea.load_sla_text(
            f"sla: s\ntime_unit: ms\nmodels:\n  F: {{period: 1}}\n{models}", "m.yaml"
        )
        order = ", ".join(["F", *names])
        sea = sla_sea.load_sea_text(
            f"sea: p\nprocessors:\n  lp1: {{order: [{order}], timestep: 1}}\n", sla, "p.yaml"
        )
        tl = sla_sea.Timeline(sla, sea, report=sla_sea.check(sla, sea))
        with pytest.raises(sla_sea.PlotError, match=r"leave 0\.434 px a box") as exc:
            sla_sea.plot_timeline(tl, start=0, stop=200, constraints=[])
        assert "compress the idle time: `--compress` (compress=True)" in str(exc.value)
        fig = sla_sea.plot_timeline(tl, start=0, stop=200, constraints=[], compress=True)
        assert "compressed" in fig.axes[0].get_xlabel()

    def test_the_command_refuses_in_seconds_with_exit_2(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """The issue's command: exit 2, the advice on stderr, nothing written."""
        out = tmp_path / "x.png"
        argv = ["plot", str(MODEL), str(REVERSE), "--from", "0", "--to", "100000", "-o", str(out)]
        assert cli.main(argv) == 2
        err = capsys.readouterr().err
        # docs/cli.md shows these lines.
        assert err.splitlines() == [
            "error: cannot draw a readable picture: 1550000 boxes, 250000 steps and 30 arrows "
            "in 10 panels over [0, 100000): more than the 4000 a picture draws",
            "  = help: draw a narrower window: `--from 0 --to 205` (start=0, stop=205), and "
            "the next ones from there",
            "  = help: leave out `--from`/`--to`: the window then fits the drawn violations "
            "([0, 45))",
        ]
        assert not out.exists()
        assert "\n".join(err.splitlines()) in (ROOT / "docs/cli.md").read_text(encoding="utf-8")


class TestLayout:
    def test_name_widths_are_the_fonts(self) -> None:
        """The layout's text widths are DejaVu Sans's (matplotlib's own measure)."""
        mpl = pytest.importorskip("matplotlib.figure")
        agg = pytest.importorskip("matplotlib.backends.backend_agg")
        fig = mpl.Figure(dpi=110)
        agg.FigureCanvasAgg(fig)
        renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
        for name in ("h_filter", "flight_dynamics", "fcc1_mon", "A", "lp_vz_filter", "WiW"):
            measured = fig.text(0, 0, name, fontsize=8).get_window_extent(renderer).width
            assert text_px(name) == pytest.approx(measured, abs=1.5), name

    def test_lane_widths_and_names_where_they_fit(self, reverse: sla_sea.Timeline) -> None:
        """[0, 45) at the widest: lp1's boxes 5/11 ms, lp2's 5 ms; a box is named iff
        its width holds its name across."""
        steps = steps_of(reverse, 0, 45)
        lay = layout(steps, TIMESTEPS, ["lp1", "lp2"], start=0, stop=45)
        widths = {i.model: w for i, (_, _, w) in lay.boxes.items()}
        assert widths["fcc1_mon"] == pytest.approx(5)
        assert widths["h_filter"] == pytest.approx(5 / 11)
        px = lay.px_per_unit
        for inst, (_, _, w) in lay.boxes.items():
            assert (inst in lay.named) == (w * px >= name_px(inst.model) - 0.01), inst
        assert lay.unnamed_lanes == ("lp1",)

    def test_emphasis_widens_the_traced_boxes(self, reverse: sla_sea.Timeline) -> None:
        """h_filter@0 and @20 take their names' width (50 px), the other boxes of lp1
        narrow to 5 px: step 0 needs 50 + 10 * 5 px in 5 ms, 20 px a ms."""
        steps = steps_of(reverse, 0, 45)
        touched = {Instance("h_filter", 0), Instance("h_filter", 20), Instance("fcc1_mon", 40)}
        lay = layout(steps, TIMESTEPS, ["lp1", "lp2"], start=0, stop=45, emphasis=touched)
        assert touched <= lay.named
        px = lay.px_per_unit
        assert lay.boxes[Instance("h_filter", 0)][2] * px == pytest.approx(name_px("h_filter"))
        assert lay.boxes[Instance("engine", 0)][2] * px == pytest.approx(5, abs=0.01)
        assert lay.narrowest_px == pytest.approx(5, abs=0.01)
        # Boxes of one lane never overlap, and each stays within its step.
        by_lane: dict[float, list[tuple[float, float]]] = {}
        for x, y, w in lay.boxes.values():
            by_lane.setdefault(y, []).append((x, x + w))
        for spans in by_lane.values():
            spans.sort()
            assert all(a[1] <= b[0] + 1e-9 for a, b in pairwise(spans))

    def test_narrowest_box_of_a_capped_window(self, reverse: sla_sea.Timeline) -> None:
        """[0, 200) capped to 1824 px: lp1's boxes (5/11) * 1824 / 200 px."""
        steps = steps_of(reverse, 0, 200)
        lay = layout(steps, TIMESTEPS, ["lp1", "lp2"], start=0, stop=200)
        assert lay.narrowest_px == pytest.approx(5 / 11 * axis_px() / 200)
        assert lay.narrowest_px >= MIN_BOX_PX


def _all_text(fig: Any) -> list[Any]:
    out = list(fig.texts)
    for ax in fig.axes:
        out += [*ax.texts, ax.xaxis.label, *ax.get_xticklabels(), *ax.get_yticklabels()]
        if ax.get_legend() is not None:
            out += list(ax.get_legend().get_texts())
    for lg in fig.legends:
        out += list(lg.get_texts())
    return [t for t in out if t.get_text()]


@pytest.fixture(scope="module")
def fig(reverse: sla_sea.Timeline) -> Any:
    """The default picture of the 10 violations, laid out once for the module."""
    pytest.importorskip("matplotlib")
    fig = sla_sea.plot_timeline(reverse)
    from sla_sea.pictures.plot import figure_bytes

    figure_bytes(fig, "png")  # lays the text out
    return fig


class TestDefaultPicture:
    """The default picture of the 10 violations (the issue's busy picture)."""

    def test_one_panel_per_violated_constraint(self, fig: Any) -> None:
        assert len(fig.axes) == 10
        for ax in fig.axes:
            assert [t.get_text().split("\n")[0] for t in ax.get_yticklabels()] == ["lp1", "lp2"]

    def test_no_font_below_8_points(self, fig: Any) -> None:
        assert min(t.get_fontsize() for t in _all_text(fig)) >= 8

    def test_legend_lines_are_short(self, fig: Any) -> None:
        legends = [ax.get_legend() for ax in fig.axes] + list(fig.legends)
        lines = [
            line for lg in legends for t in lg.get_texts() for line in t.get_text().split("\n")
        ]
        assert max(len(line) for line in lines) <= LEGEND_CHARS
        assert max(len(line) for line in wrap("x " * 200)) <= LEGEND_CHARS

    def test_names_are_horizontal_inside_their_boxes_and_apart(self, fig: Any) -> None:
        """Every model name is written across, inside its box; no two overlap."""
        renderer = fig.canvas.get_renderer()
        for ax in fig.axes:
            names = [t for t in ax.texts if t.get_text() != "//"]
            assert names and {t.get_rotation() for t in names} == {0.0}
            boxes = [
                p.get_window_extent(renderer)
                for p in ax.patches
                if type(p).__name__ == "FancyBboxPatch"
            ]
            extents = [t.get_window_extent(renderer) for t in names]
            for e in extents:
                assert any(
                    b.x0 - 0.5 <= e.x0 and e.x1 <= b.x1 + 0.5 and b.y0 <= e.y0 and e.y1 <= b.y1
                    for b in boxes
                ), e
            for k, a in enumerate(extents):
                assert not any(a.overlaps(b) for b in extents[k + 1 :])

    def test_the_traced_instances_are_named(self, fig: Any) -> None:
        """Panel 1 (h): h_filter@0 and @20, and all of lp2; panel 2 (vz): vz_filter@10, @30."""
        first = sorted(t.get_text() for t in fig.axes[0].texts if t.get_position()[1] == 0)
        second = sorted(t.get_text() for t in fig.axes[1].texts if t.get_position()[1] == 0)
        assert (first, second) == (["h_filter"] * 2, ["vz_filter"] * 2)

    def test_size(self, fig: Any) -> None:
        """At most 2000 px wide; 10 panels of two lanes."""
        assert round(fig.get_figwidth() * fig.dpi) <= 2000

    def test_panels_are_capped(
        self, reverse: sla_sea.Timeline, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        """Above MAX_PANELS violations, the first are drawn and the title says so."""
        from sla_sea.pictures import plot

        monkeypatch.setattr(plot, "MAX_PANELS", 3)
        fig = sla_sea.plot_timeline(reverse)
        title = next(t.get_text() for t in fig.texts if t.get_gid() == "title")
        assert len(fig.axes) == 3
        assert (
            "(the first 3 of 10 violated constraints; --constraint NAME draws any other)" in title
        )


@pytest.fixture(scope="module")
def tl() -> sla_sea.Timeline:
    fast = [f"F{k}" for k in range(30)]
    models = "".join(f"  {n}: {{period: 1}}\n" for n in fast)
    sla = sla_sea.load_sla_text(
        "sla: s\ntime_unit: ms\nmodels:\n  A: {period: 500, outputs: [t]}\n"
        f"  B: {{period: 500, inputs: [a]}}\n{models}dataflows: [A.t -> B.a]\n"
        "constraints:\n  - {name: fresh, latency: A -> B, max: 0}\n",
        "m.yaml",
    )
    order = ", ".join(["A", *fast])
    sea = sla_sea.load_sea_text(
        f"sea: p\nprocessors:\n  lp1: {{order: [{order}], timestep: 1}}\n"
        "  lp2: {order: [B], timestep: 500}\n",
        sla,
        "p.yaml",
    )
    return sla_sea.Timeline(sla, sea, report=sla_sea.check(sla, sea))


class TestFallbackOfTheFittedWindow:
    """Thirty models every 1 ms beside A on lp1 (timestep 1); B on lp2 (timestep 500)
    reads A one timestep late: `fresh` (A -> B, max 0) fails at B@500 with A@0. The
    fitted window [0, 501) holds 30 * 501 + 2 + 2 boxes: too many for a picture, whole
    or compressed. The default picture then draws only the two traced instances; a
    window the user chose is refused, with the longest readable one: lp1's 31 boxes a
    ms need 31 * 4 px a ms, so 1824 / 124 = 14.7 ms."""

    def test_default_draws_the_traced_instances_named(self, tl: sla_sea.Timeline) -> None:
        fig = sla_sea.plot_timeline(tl)
        ax = fig.axes[0]
        assert sorted(t.get_text() for t in ax.texts if t.get_text() != "//") == ["A", "B"]
        assert "only the instances on the traces are drawn" in ax.get_xlabel().replace("\n", " ")
        assert "compressed" in ax.get_xlabel()

    def test_a_window_the_user_chose_is_refused_not_changed(self, tl: sla_sea.Timeline) -> None:
        with pytest.raises(sla_sea.PlotError, match="15034 boxes") as exc:
            sla_sea.plot_timeline(tl, start=0, stop=501)
        assert "`--from 0 --to 14`" in str(exc.value)
