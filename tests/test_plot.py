"""Timeline pictures: what is drawn where (Fig. 9 and R-ROSACE known answers).

Fig. 9, partition 2, window [0, 20): ``A`` and ``C`` run on ``lp1`` and ``B`` on
``lp2`` at 0 and 10, so six boxes; the violation at ``C@10`` is drawn as two
arrows, ``B@0 -> C@10`` (age 10) and ``A@10 -> C@10`` (age 0). R-ROSACE with
MON before COM on ``lp2`` (timestep 20): each MON at 40 reads its COM's output
of 20 (the previous FCC cycle) and ``h_filter``'s of 20 (the current cycle).
"""

from __future__ import annotations

from pathlib import Path as FsPath

import pytest

pytest.importorskip("matplotlib")

from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

import sla_sea
import sla_sea.loader
from sla_sea import cli
from sla_sea.pictures.plot import PlotError, default_constraints, plot_timeline, render_timeline
from sla_sea.semantics.chain import Instance
from sla_sea.source import Span

ROOT = FsPath(__file__).resolve().parent.parent
FIG9 = ROOT / "examples" / "fig9"
RROSACE = ROOT / "examples" / "rrosace"


def timeline_of(report: sla_sea.Report) -> sla_sea.Timeline:
    """The predicted execution that highlights ``report``'s violations."""
    return sla_sea.Timeline(report.sla, report.sea, report=report)


@pytest.fixture(scope="module")
def fig9_report() -> sla_sea.Report:
    sla = sla_sea.load_sla(FIG9 / "model.yaml")
    return sla_sea.check(sla, sla_sea.load_sea(FIG9 / "partition-2.yaml", sla))


@pytest.fixture(scope="module")
def reverse_report() -> sla_sea.Report:
    sla = sla_sea.load_sla(RROSACE / "model.yaml")
    return sla_sea.check(
        sla, sla_sea.load_sea(RROSACE / "mappings" / "fcc-reverse-order.yaml", sla)
    )


def _arrows(fig: object) -> list[FancyArrowPatch]:
    return [p for ax in fig.axes for p in ax.patches if isinstance(p, FancyArrowPatch)]  # type: ignore[attr-defined]


def legend_texts(fig: object) -> list[str]:
    """Every legend line of the picture: each panel's, then the shared one."""
    legends = [ax.get_legend() for ax in fig.axes] + list(fig.legends)  # type: ignore[attr-defined]
    return [t.get_text() for lg in legends if lg is not None for t in lg.get_texts()]


def title_of(fig: object) -> str:
    return next(t.get_text() for t in fig.texts if t.get_gid() == "title")  # type: ignore[attr-defined]


class TestFig9Picture:
    def test_boxes_and_violation_arrows(self, fig9_report: sla_sea.Report) -> None:
        """The default picture has one box per job in [0, 20) and the two diverging reads."""
        fig = sla_sea.plot_timeline(timeline_of(fig9_report))
        boxes = [p for p in fig.axes[0].patches if isinstance(p, FancyBboxPatch)]
        assert (len(boxes), len(_arrows(fig))) == (6, 2)
        assert legend_texts(fig)[:3] == [
            "c-coincident: C@10 combines data whose origins spread 10 > tolerance 0",
            "oldest data: B@0 (age 10) via B -> C",
            "newest data: A@10 (age 0) via A -> C",
        ]

    def test_a_violation_outside_the_window_says_so(self, fig9_report: sla_sea.Report) -> None:
        """[100, 140) holds no instance of the violation drawn (C@10): its legend says it is
        not drawn (it described arrows the picture did not have); [0, 20) is unchanged."""
        fig = plot_timeline(timeline_of(fig9_report), start=100, stop=140)
        header = " ".join(legend_texts(fig)[0].split())
        assert header.startswith("c-coincident: C@10 combines data whose origins spread 10")
        assert header.endswith("(not drawn: outside [100, 140); leave out --from/--to)")
        assert _arrows(fig) == []
        fig = plot_timeline(timeline_of(fig9_report), start=0, stop=20)
        assert "not drawn" not in " ".join(legend_texts(fig))

    def test_path_draws_every_read_in_the_window(self, fig9_report: sla_sea.Report) -> None:
        """The path `A -> C` over [0, 30) gives one arrow per C instance (C@0, C@10, C@20)."""
        path = fig9_report.sla.constraints[0].paths[0]  # type: ignore[union-attr]
        timeline = timeline_of(fig9_report)
        fig = plot_timeline(timeline, start=0, stop=30, paths=[path], constraints=[])
        assert len(_arrows(fig)) == 3

    def test_svg_is_reproducible_and_has_labels(self, fig9_report: sla_sea.Report) -> None:
        """Two renderings give the same SVG bytes, with the processor names as text."""
        a = render_timeline(timeline_of(fig9_report), "svg")
        assert a == render_timeline(timeline_of(fig9_report), "svg")
        assert b"lp1" in a and b"first violating instance" in a

    def test_unknown_constraint_is_refused(self, fig9_report: sla_sea.Report) -> None:
        """Naming a constraint that was not checked raises PlotError listing the known ones."""
        with pytest.raises(PlotError, match="known: `c-coincident`, `age`"):
            plot_timeline(timeline_of(fig9_report), constraints=["nope"])


class TestRrosacePicture:
    def test_every_violated_constraint_is_drawn(self, reverse_report: sla_sea.Report) -> None:
        """By default the 10 violated coincidences (5 sensors x 2 MONs) are drawn, in SLA
        order, one panel each, headed by the constraint's name."""
        names = [f"fcc{k}-mon-{s}-coincident" for k in (1, 2) for s in ("h", "vz", "va", "q", "az")]
        assert default_constraints(reverse_report) == names
        fig = sla_sea.plot_timeline(timeline_of(reverse_report))
        assert len(fig.axes) == 10
        heads = [ax.get_legend().get_texts()[0].get_text().split(":")[0] for ax in fig.axes]
        assert heads == names
        assert title_of(fig).startswith("r-rosace on fcc-reverse-order: 10 of 16")

    def test_mon_reads_previous_com_and_current_sensor(
        self, reverse_report: sla_sea.Report
    ) -> None:
        """Each MON at 40 reads COM@20 (previous FCC cycle) and h_filter@20 directly."""
        for fcc in ("fcc1", "fcc2"):
            r = next(
                c
                for c in reverse_report.constraints
                if c.constraint.name == f"{fcc}-mon-h-coincident"
            )
            first = r.first
            assert first is not None
            assert first.consumer == Instance(f"{fcc}_mon", 40)  # type: ignore[union-attr]
            chains = {tr.instances for tr in first.traces}  # type: ignore[union-attr]
            assert (Instance("h_filter", 20), Instance(f"{fcc}_mon", 40)) in chains
            assert (
                Instance("h_filter", 0),
                Instance(f"{fcc}_com", 20),
                Instance(f"{fcc}_mon", 40),
            ) in chains
        fig = sla_sea.plot_timeline(timeline_of(reverse_report))
        # 10 constraints: direct read (1 arrow) + via COM (2 arrows), same-instance paths merged.
        assert len(_arrows(fig)) == 30


class TestPlotCommand:
    def test_png_written(self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]) -> None:
        """`sla plot ... -o x.png` writes a PNG file, says so on stderr, and exits 0."""
        out = tmp_path / "x.png"
        code = cli.main(
            ["plot", str(FIG9 / "model.yaml"), str(FIG9 / "partition-2.yaml"), "-o", str(out)]
        )
        assert (code, out.read_bytes()[:8]) == (0, b"\x89PNG\r\n\x1a\n")
        # The line is for a person: stderr, as every command's summary (stdout stays empty).
        got = capsys.readouterr()
        assert (got.out, got.err.startswith(f"wrote {out}")) == ("", True)

    @pytest.mark.parametrize("start", [10**20, 2**42])
    def test_window_past_exact_coordinates(
        self, start: int, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """A window past 2**42 ticks is refused, exit 2 (it was a ZeroDivisionError, exit 3,
        or, from 2**53 up, boxes collapsed onto one abscissa)."""
        out = tmp_path / "x.png"
        code = cli.main(
            [
                "plot", str(FIG9 / "model.yaml"), str(FIG9 / "partition-2.yaml"), "-o", str(out),
                "--from", str(start), "--to", str(start + 10),
            ]
        )  # fmt: skip
        err = capsys.readouterr().err
        assert (code, out.exists()) == (2, False)
        window = f"[{start}, {start + 10})"
        assert err.startswith(f"error: the window {window} ends past 4398046511104 ms")

    def test_without_a_mapping_the_masters_sea(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """A `structure:` model is drawn under its master's SEA, as `sla-check` checks it
        (the mapping was required: `sla-check model.yaml --master ecos` had no picture)."""
        out = tmp_path / "x.svg"
        model = str(ROOT / "examples" / "masters" / "model.yaml")
        assert cli.main(["plot", model, "--master", "ecos", "-o", str(out)]) == 0
        assert "loop on ecos: the constraint holds" in out.read_text(encoding="utf-8")
        assert cli.main(["plot", model, "-o", str(out)]) == 0  # libcosim, the default
        assert "loop on libcosim: 1 of 1 constraints violated" in out.read_text(encoding="utf-8")
        capsys.readouterr()
        # No structure, no mapping: nothing to draw, exit 2, E128.
        out.unlink()
        assert cli.main(["plot", str(FIG9 / "model.yaml"), "-o", str(out)]) == 2
        assert "error[E128]: no mapping file is given" in capsys.readouterr().err
        assert not out.exists()

    def test_unknown_extension(self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]) -> None:
        """An output name without .svg or .png is a usage error (exit 2), nothing written."""
        out = tmp_path / "x.pdf"
        code = cli.main(
            ["plot", str(FIG9 / "model.yaml"), str(FIG9 / "partition-2.yaml"), "-o", str(out)]
        )
        assert (code, out.exists()) == (2, False)
        assert "cannot tell the picture format" in capsys.readouterr().err

    def test_bad_path_is_an_input_error(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """A --path that is no chain of dataflows exits 2, the diagnostic quoting the option."""
        code = cli.main(
            [
                "plot",
                str(FIG9 / "model.yaml"),
                str(FIG9 / "partition-2.yaml"),
                "-o",
                str(tmp_path / "x.svg"),
                "--path",
                "C -> A",
            ]
        )
        err = capsys.readouterr().err
        assert (code, "--> --path:1:" in err) == (2, True)


class TestInvolvedOnly:
    """`involved_only` keeps the lanes that the drawn arrows touch, and nothing else."""

    def test_distributed_mon_lanes(self) -> None:
        """One LP per model: MON1's Vz violation touches vz_filter, fcc1_com, fcc1_mon only."""
        sla = sla_sea.load_sla(RROSACE / "model.yaml")
        sea = sla_sea.load_sea(RROSACE / "mappings" / "distributed.yaml", sla)
        timeline = timeline_of(sla_sea.check(sla, sea))
        fig = plot_timeline(timeline, constraints=["fcc1-mon-vz-coincident"], involved_only=True)
        labels = [t.get_text().split("\n")[0] for t in fig.axes[0].get_yticklabels()]
        assert labels == ["lp_vz_filter", "lp_fcc1_com", "lp_fcc1_mon"]
        full = plot_timeline(timeline, constraints=["fcc1-mon-vz-coincident"])
        assert len(full.axes[0].get_yticklabels()) == len(sea.processors)


LATE_B = """
sla: fig9
time_unit: ms
models:
  A: {period: 10, outputs: [t]}
  B: {period: 10, outputs: [t]}
  C: {period: 10, inputs: [a, b], outputs: [diff]}
dataflows: [A.t -> C.a, B.t -> C.b]
constraints:
  - name: b-fresh
    latency: B -> C
    max: 5
"""


class TestWhatIsWrong:
    def test_latency_violation_is_its_worst_chain_in_red(self) -> None:
        """``B -> C`` crosses processors: C@10 reads B@0, latency 10 > max 5."""
        sla = sla_sea.load_sla_text(LATE_B, "model.yaml")
        sea = sla_sea.load_sea(FIG9 / "partition-2.yaml", sla)
        fig = sla_sea.plot_timeline(timeline_of(sla_sea.check(sla, sea)))
        texts = legend_texts(fig)
        assert texts[:2] == ["b-fresh: latency 10 > max 5", "worst chain B@0 -> C@10, along B -> C"]
        (arrow,) = _arrows(fig)
        assert arrow.get_edgecolor()[:3] == pytest.approx((0xC0 / 255, 0, 0))
        assert "first violating instance" in texts

    def test_title_says_everything_holds(self) -> None:
        """Partition 1 (A, B on lp1; C on lp2) keeps both constraints."""
        sla = sla_sea.load_sla(FIG9 / "model.yaml")
        report = sla_sea.check(sla, sla_sea.load_sea(FIG9 / "partition-1.yaml", sla))
        fig = sla_sea.plot_timeline(timeline_of(report))
        assert title_of(fig) == (
            "fig9 on fig9-partition-1: all 2 constraints hold; predicted execution [0, 10) ms"
        )
        assert _arrows(fig) == []


class TestTimeAxis:
    def test_linear_by_default(self, reverse_report: sla_sea.Report) -> None:
        """Ticks sit at their own time, and each step starts at its logical time.

        lp2 (ts 20) runs its 4 models at 0, 20, 40: a lane's boxes share one width,
        its timestep over its busiest step's jobs, 20 / 4 = 5, from the step's start.
        """
        fig = sla_sea.plot_timeline(timeline_of(reverse_report))
        ax = fig.axes[0]
        labels = [t.get_text() for t in ax.get_xticklabels()]
        ticks = list(zip(ax.get_xticks(), labels, strict=True))
        assert ticks and all(float(label) == x for x, label in ticks)
        boxes = sorted(
            p.get_x() for p in ax.patches if isinstance(p, FancyBboxPatch) and p.get_y() < -0.5
        )
        assert boxes[0] == pytest.approx(0, abs=0.05)
        assert boxes[4] == pytest.approx(20, abs=0.05)  # fcc1_mon@20, after 4 boxes at 0
        assert boxes[5] - boxes[4] == pytest.approx(5)

    def test_long_window_is_capped_and_names_kept_where_they_fit(self) -> None:
        """[0, 100) (and one box more, 5) on 1824 px of axis: 17.4 px a ms. lp1's boxes,
        5/11 ms, get 7.9 px: no name fits, and widening the 10 traced h_filter boxes
        would need 20 px a ms; lp2's, 5 ms, get 87 px: every name fits, across."""
        sla = sla_sea.load_sla(RROSACE / "model.yaml")
        sea = sla_sea.load_sea(RROSACE / "mappings" / "fcc-reverse-order.yaml", sla)
        path = sla_sea.loader.parse_path("h_filter -> fcc1_mon", sla, Span.point("--path"))
        timeline = timeline_of(sla_sea.check(sla, sea))
        fig = plot_timeline(timeline, start=0, stop=100, paths=[path])
        assert round(fig.get_figwidth() * fig.dpi) <= 2000
        names = [t for t in fig.axes[0].texts if t.get_text() not in ("//",)]
        assert sorted({t.get_text() for t in names}) == [
            "fcc1_com", "fcc1_mon", "fcc2_com", "fcc2_mon"
        ]  # fmt: skip
        assert {(t.get_fontsize(), t.get_rotation()) for t in names} == {(8.0, 0.0)}
        assert any(text.startswith("order on lp1") for text in legend_texts(fig))
        labels = [t.get_text() for t in fig.axes[0].get_xticklabels()]
        assert len(labels) <= 2000 / 48

    def test_compression_is_an_option_drawn_as_a_broken_axis(
        self, fig9_report: sla_sea.Report
    ) -> None:
        """Over [0, 20) fig9 steps at 0 and 10: two columns, one break between them."""
        fig = plot_timeline(timeline_of(fig9_report), compress=True)
        ax = fig.axes[0]
        assert [t.get_text() for t in ax.texts].count("//") == 1
        assert "compressed" in ax.get_xlabel()

    def test_names_are_written_across_boxes_wide_enough(self) -> None:
        """One model per processor: a box is a whole step, room for `vz_filter` written
        across. The shared lp1 of fcc-reverse-order (11 boxes in 5 ms) has room for the
        names of the traced instances only: those boxes widen, the others narrow."""
        sla = sla_sea.load_sla(RROSACE / "model.yaml")
        sea = sla_sea.load_sea(RROSACE / "mappings" / "distributed.yaml", sla)
        timeline = timeline_of(sla_sea.check(sla, sea))
        fig = plot_timeline(timeline, constraints=["fcc1-mon-vz-coincident"], involved_only=True)
        assert {t.get_rotation() for t in fig.axes[0].texts} == {0.0}
        assert sorted({t.get_text() for t in fig.axes[0].texts}) == [
            "fcc1_com", "fcc1_mon", "vz_filter"
        ]  # fmt: skip
        sla2 = sla_sea.load_sla(RROSACE / "model.yaml")
        reverse = sla_sea.load_sea(RROSACE / "mappings" / "fcc-reverse-order.yaml", sla2)
        fig = plot_timeline(
            timeline_of(sla_sea.check(sla2, reverse)), constraints=["fcc1-mon-h-coincident"]
        )
        texts = fig.axes[0].texts
        assert {t.get_rotation() for t in texts} == {0.0}
        lp1 = sorted((t.get_position()[0], t.get_text()) for t in texts if t.get_position()[1] == 0)
        assert [name for _, name in lp1] == ["h_filter", "h_filter"]  # h_filter@0 and @20
