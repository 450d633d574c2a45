"""The HTML report (``sla-check --format html``): content, contract, escaping, size.

Known answers come from the paper's Fig. 9 (``examples/fig9``): under
partition 2, A runs before C on ``lp1`` and B runs alone on ``lp2``, all with
timestep 10. So C@10 reads A@10 (same step, A first: no delay) and B@0 (another
processor: one timestep late): the origins differ by 10 and ``c-coincident``
fails at its first steady instance C@10. The drawn window is the steps that
trace spans, [0, 20): A, C and B at 0 and at 10, six boxes.
"""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import pytest

from sla_sea import cli
from sla_sea.analysis.chains import JobChain
from sla_sea.analysis.checker import check
from sla_sea.loader import load_sea, load_sea_text, load_sla, load_sla_text
from sla_sea.model import (
    CoincidenceConstraint,
    Dataflow,
    LatencyConstraint,
    Model,
    Port,
    Processor,
    Sea,
    Sla,
)
from sla_sea.model import Path as FlowPath
from sla_sea.outcome import Outcome
from sla_sea.pictures.fonts import text_px
from sla_sea.pictures.highlights import VIOLATION, Entry, Highlight, violation_highlight
from sla_sea.pictures.timeline import Timeline
from sla_sea.render import html as html_render
from sla_sea.render.chains import job_chain
from sla_sea.render.html_diag import snippet
from sla_sea.render.html_sections import chain
from sla_sea.render.svg_timeline import WIDTH_PX, timeline_svg
from sla_sea.semantics.chain import Instance

ROOT = Path(__file__).resolve().parent.parent
FIG9 = "examples/fig9/model.yaml"
P2 = "examples/fig9/partition-2.yaml"
RROSACE = "examples/rrosace/model.yaml"
MAPPINGS = sorted(
    str(p.relative_to(ROOT)) for p in (ROOT / "examples/rrosace/mappings").glob("*.yaml")
)
XSS = "<script>alert(1)</script>"


@pytest.fixture(autouse=True)
def _repo(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)


def page(capsys: pytest.CaptureFixture[str], tmp_path: Path, *argv: str) -> tuple[int, str]:
    out = tmp_path / "report.html"
    code = cli.check_main([*argv, "--format", "html", "-o", str(out)])
    capsys.readouterr()
    return code, out.read_text(encoding="utf-8")


class _Tags(HTMLParser):
    """Every start tag with its attributes, and the page's text."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.text: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append((tag, dict(attrs)))

    def handle_data(self, data: str) -> None:
        self.text.append(data)


def parse(text: str) -> _Tags:
    p = _Tags()
    p.feed(text)
    return p


def job_titles(svg: str) -> list[str]:
    return re.findall(r'<g class="job[^"]*"><title>([^<]*)</title>', svg)


def box_x(svg: str) -> dict[str, tuple[float, float]]:
    """Left x and width of every instance's box, by instance (``A@10``)."""
    found = re.findall(
        r'<g class="job[^"]*"><title>(\S+) [^<]*</title><rect x="([\d.]+)" y="[\d.]+" '
        r'width="([\d.]+)"',
        svg,
    )
    return {name: (float(x), float(w)) for name, x, w in found}


def tick_x(svg: str) -> dict[str, float]:
    return {t: float(x) for x, t in re.findall(r'<text class="tick" x="([\d.]+)"[^>]*>(\d+)<', svg)}


class TestFig9Page:
    def test_explanation_snippets_and_timeline(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        """The violation's section quotes both files and draws the six boxes of [0, 20)."""
        code, text = page(capsys, tmp_path, FIG9, P2)
        assert code == 1
        assert "origins differ by 10 (tolerance 0)" in text
        # Both files quoted at the lines the explanation points at, the names marked.
        assert "lp2: [<mark>B</mark>]" in text and "lp1: [<mark>A</mark>, C]" in text
        assert "- name: <mark>c-coincident</mark>" in text
        assert "paths: [A -&gt; C, B -&gt; C]" in text  # the constraint's whole entry
        assert text.count('<svg class="timeline"') == 1
        assert "More figures" not in text  # every key of today's JSON is shown by name
        titles = job_titles(text)
        assert sorted(t.split(" ")[0] for t in titles) == sorted(
            ["A@0", "C@0", "B@0", "A@10", "C@10", "B@10"]
        )
        assert text.count('class="job hot"') == 1
        c10 = next(t for t in titles if t.startswith("C@10"))
        assert "a \u2190 A.t@10" in c10 and "b \u2190 B.t@0" in c10
        c0 = next(t for t in titles if t.startswith("C@0"))
        assert "b \u2190 initial value" in c0

    def test_one_script_and_a_policy_that_forbids_the_network(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        """Self-contained: no external resource, one inline script, allowed by its hash."""
        _, text = page(capsys, tmp_path, FIG9, P2)
        tags = parse(text).tags
        assert [t for t, a in tags if t == "script"] == ["script"]
        assert not [a for _, a in tags if a.get("src") or (a.get("href") or "#").find("//") >= 0]
        csp = next(
            a["content"] for t, a in tags if a.get("http-equiv") == "Content-Security-Policy"
        )
        assert (
            csp is not None
            and "default-src 'none'" in csp
            and "'unsafe-inline'" not in csp.split("script-src")[1]
        )
        assert "@media print" in text


class TestFiveMappings:
    def test_matrix_and_sections(self, capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
        """16 constraints x 5 mappings; 10 + 5 + 10 violations, each with its section and SVG.

        Distributed, FCC partial order and FCC reverse order break 10, 5 and 10
        coincidence constraints (the text report's summary lines).
        """
        code, text = page(capsys, tmp_path, RROSACE, *MAPPINGS)
        assert code == 1
        matrix = text[
            text.index('<table class="matrix') : text.index("</table>", text.index("matrix"))
        ]
        assert matrix.count("<tr") == 17  # header + 16 constraints
        assert matrix.count('class="cell fail"') == 25 and matrix.count('class="cell pass"') == 55
        assert text.count('<article class="v"') == 25
        assert text.count('<svg class="timeline"') == 25
        assert len(text.encode()) < 1 << 20
        # Every failing cell links to an existing section.
        for anchor in re.findall(r'class="cell fail"[^>]*><a href="#([^"]+)"', matrix):
            assert f'id="{anchor}"' in text


class TestContract:
    def test_chain_block_from_a_synthetic_dict(self) -> None:
        """The chain figures of a latency constraint are shown with their witnesses."""
        c = {
            "name": "age",
            "chain": {
                "max_data_age": 30,
                "max_reduced_data_age": 20,
                "min_reduced_data_age": 10,
                "max_reaction_time": 30,
                "max_reduced_reaction_time": 20,
                "witnesses": {
                    "max_data_age": {
                        "instances": [{"model": "A", "time": 0}, {"model": "C", "time": 20}]
                    }
                },
            },
        }
        out = chain(c, "ms")
        assert "max data age</td><td class='n'>30</td><td>A@0 \u2192 C@20</td>" in out
        assert out.count("<tr>") == 1 + 5 and "max reduced reaction time" in out
        assert chain({"name": "x"}, "ms") == ""

    def test_witness_job_chains_read_as_in_the_text_report(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        """``B -> C`` under partition 2 (B one timestep late): the max data age 30 is
        the chain B@0 -> C@10 from B@0's read at 0 to C@10's output overwritten at 30.
        The page writes it as the text report does, not as JSON."""
        model = tmp_path / "late.yaml"
        model.write_text(
            "sla: late\ntime_unit: ms\nmodels:\n  A: {period: 10, outputs: [t]}\n"
            "  B: {period: 10, outputs: [t]}\n  C: {period: 10, inputs: [a, b]}\n"
            "dataflows: [A.t -> C.a, B.t -> C.b]\n"
            "constraints:\n  - {name: b-fresh, latency: B -> C, max: 5}\n",
            encoding="utf-8",
        )
        code, text = page(capsys, tmp_path, str(model), P2)
        assert code == 1
        table = text[text.index("<h3>Chain figures") :]
        table = table[: table.index("</table>")]
        assert "<td>max data age</td><td class='n'>30</td><td>B@0 -&gt; C@10 [0, 30]</td>" in table
        assert "<td>B@10 -&gt; C@20 [0, 30]</td>" in table  # max reaction time
        assert "direction" not in table and "{" not in table
        cli.check_main([str(model), P2])
        assert "max data age 30: B@0 -> C@10 [0, 30]" in capsys.readouterr().out

    def test_job_chain_json_round_trip(self) -> None:
        chain_ = JobChain("backward", (Instance("B", 0), Instance("C", 10)), 0, 30)
        assert JobChain.from_dict(chain_.to_dict()) == chain_
        assert job_chain(chain_) == "B@0 -> C@10 [0, 30]"
        for bad in ({}, {"direction": "sideways", "jobs": [], "start": 0, "end": 1}, [1]):
            with pytest.raises(ValueError, match="not a job chain"):
                JobChain.from_dict(bad)  # type: ignore[arg-type]

    def test_fields_added_to_the_json_appear(
        self, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        """A key added to the JSON report (e.g. ``chain``) shows without HTML changes."""
        real = html_render.outcome_to_dict

        def extended(o: Outcome) -> dict[str, Any]:
            d = real(o)
            for c in d["constraints"]:
                c["brand_new_figure"] = 42
                if c["kind"] == "latency":
                    c["chain"] = {"max_data_age": 17, "witnesses": {}}
            return d

        monkeypatch.setattr(html_render, "outcome_to_dict", extended)
        _, text = page(capsys, tmp_path, FIG9, P2)
        assert "<code>brand_new_figure</code>: 42" in text  # in the violated constraint's section
        assert "Chain figures (ms)" in text and ">17</td>" in text

    def test_notebook_fragment_and_to_html(self) -> None:
        """The notebook fragment comes from the same renderer; the page reads the files back."""
        from sla_sea.render.html import report_html

        sla = load_sla(FIG9)
        report = check(sla, load_sea(P2, sla))
        frag = report_html(report, fragment=True)
        assert frag.startswith('<div class="slar">') and "<html" not in frag
        assert "fig9 on fig9-partition-2" in frag and 'class="timeline"' in frag
        full = report_html(report)
        assert full.startswith("<!DOCTYPE html>") and "lp2: [<mark>B</mark>]" in full


def hostile() -> tuple[Sla, Sea]:
    """Fig. 9 again, with every name an HTML injection (the API does not check names)."""
    a, b, c = XSS, '"><img src=x onerror=alert(2)>', "C&amp;<b>"
    models = (
        Model(a, 10, outputs=(Port("t"),)),
        Model(b, 10, outputs=(Port("t"),)),
        Model(c, 10, inputs=(Port("a"), Port("b")), outputs=(Port("d"),)),
    )
    flows = (Dataflow(a, "t", c, "a"), Dataflow(b, "t", c, "b"))
    cons = (
        CoincidenceConstraint(XSS, c, paths=(FlowPath((flows[0],)), FlowPath((flows[1],)))),
        LatencyConstraint("<i>age</i>", FlowPath((flows[1],)), max=5),
    )
    sla = Sla("<h1>sla</h1>", "<u>ms</u>", models, flows, cons)
    sea = Sea("<svg onload=alert(3)>", (Processor("<p>1", (a, c), 10), Processor("lp'2", (b,), 10)))
    return sla, sea


class TestEscaping:
    def test_hostile_names_are_text(self) -> None:
        """No input string becomes markup: the names read back as text, no tag is injected."""
        sla, sea = hostile()
        text = html_render.render([Outcome("m.yaml", XSS + ".yaml", check(sla, sea))], {})
        parsed = parse(text)
        assert [t for t, _ in parsed.tags if t == "script"] == ["script"]
        tags = [t for t, _ in parsed.tags]
        # The page itself has no img, i or u tag, one h1, and one svg per timeline.
        assert (tags.count("img"), tags.count("i"), tags.count("u"), tags.count("h1")) == (
            0,
            0,
            0,
            1,
        )
        assert tags.count("svg") == 2
        assert not any(k.startswith("on") for _, a in parsed.tags for k in a)
        body = "".join(parsed.text)
        assert XSS in body and "<svg onload=alert(3)>" in body and "C&amp;<b>" in body
        assert text.count('<svg class="timeline"') == 2
        assert "More figures" not in text  # a latency violation's keys too


def arrows_of(c: dict[str, Any]) -> tuple[list[Highlight], list[Instance]]:
    got = violation_highlight(c)
    return ([got[0]], [got[1]]) if got else ([], [])


class TestTimelineSvg:
    def test_large_windows_draw_only_the_traced_instances(self) -> None:
        """Above ``max_boxes``, the picture keeps exactly the instances on the traces."""
        sla = load_sla(FIG9)
        tl = Timeline(sla, load_sea(P2, sla))
        edges = ((Instance("B", 0), Instance("C", 10)), (Instance("A", 10), Instance("C", 10)))
        pic = timeline_svg(tl, [Highlight("x", "#000", edges)], [Instance("C", 10)], max_boxes=3)
        assert pic is not None
        assert sorted(t.split(" ")[0] for t in job_titles(pic.svg)) == ["A@10", "B@0", "C@10"]
        assert (pic.shown, pic.hidden) == (3, 3)
        full = timeline_svg(tl, [Highlight("x", "#000", edges)], [Instance("C", 10)])
        assert full is not None and (full.shown, full.hidden) == (6, 0)
        assert full.svg.count('<path class="read"') == 2


class TestBusyTimeline:
    """R-ROSACE, fcc-reverse-order, `fcc1-mon-h-coincident`: lp1 runs 11 models in 5 ms."""

    def test_fills_the_column_names_across_legend_in_a_table(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        """The SVG is laid out for the report's column (1190 px) and scales with it; the
        traced h_filter boxes are named across, the other lp1 boxes are not (too narrow),
        and the legend is a table: the header, one row per arrow style, the lane order."""
        _, text = page(
            capsys, tmp_path, RROSACE, "examples/rrosace/mappings/fcc-reverse-order.yaml"
        )
        section = text[text.index('id="m0-c0"') : text.index('id="m0-c1"')]
        svg = section[section.index("<svg") : section.index("</svg>")]
        assert f'width="{WIDTH_PX:.0f}"' in svg and "rotate(" not in svg
        names = re.findall(r"<title>(\S+) on [^<]*</title><rect[^>]*/><text[^>]*>([^<]+)<", svg)
        lp1 = sorted(
            i
            for i, _ in names
            if i.split("@")[0] not in {"fcc1_mon", "fcc1_com", "fcc2_mon", "fcc2_com"}
        )
        assert lp1 == ["h_filter@0", "h_filter@20"]
        widths = box_x(svg)
        for inst, name in names:
            assert widths[inst][1] >= text_px(name), inst
        legend = section[section.index('<table class="legend">') :]
        legend = legend[: legend.index("</table>")]
        rows = re.findall(r"<tr>(.*?)</tr>", legend)
        assert rows[0].startswith('<th colspan="2">fcc1-mon-h-coincident: fcc1_mon@40 combines')
        assert 'class="sw"' in rows[1] and "oldest data: h_filter@0 (age 40)" in rows[1]
        assert 'class="sw dash"' in rows[2] and "newest data: h_filter@20 (age 20)" in rows[2]
        assert "order on lp1 (each step runs the models due): elevator, engine," in rows[-1]

    def test_a_long_trace_is_drawn_on_a_compressed_axis(self) -> None:
        """A (lp1, timestep 1, beside 30 models of period 1) -> B (lp2, timestep 500),
        B@500 reading A@0: beyond 120 instances only A@0 and B@500 are drawn, and a
        linear axis would give A's box 1 ms of 501, 2 px: compressed, both are named."""
        fast = [f"F{k}" for k in range(30)]
        models = "".join(f"  {n}: {{period: 1}}\n" for n in fast)
        sla = load_sla_text(
            "sla: s\ntime_unit: ms\nmodels:\n  A: {period: 500, outputs: [t]}\n"
            f"  B: {{period: 500, inputs: [a]}}\n{models}dataflows: [A.t -> B.a]\n"
            "constraints:\n  - {name: fresh, latency: A -> B, max: 0}\n",
            "m.yaml",
        )
        order = ", ".join(["A", *fast])
        sea = load_sea_text(
            f"sea: p\nprocessors:\n  lp1: {{order: [{order}], timestep: 1}}\n"
            "  lp2: {order: [B], timestep: 500}\n",
            sla,
            "p.yaml",
        )
        arrows, focus = arrows_of(check(sla, sea).to_dict()["constraints"][0])
        pic = timeline_svg(Timeline(sla, sea), arrows, focus)
        assert pic is not None and (pic.shown, pic.hidden) == (2, 15032)
        assert "compressed: one column per step instant" in pic.svg and ">//<" in pic.svg
        names = re.findall(r"<title>(\S+) on [^<]*</title><rect[^>]*/><text[^>]*>([^<]+)<", pic.svg)
        assert sorted(names) == [("A@0", "A"), ("B@500", "B")]


class TestLinearAxis:
    """The timeline's time axis is linear, as ``sla plot`` draws it.

    Fig. 9, partition 2: ``lp1`` runs A then C in each step of 10, so each of
    its boxes spans 5: A@0 at t=0, C@0 at t=5, A@10 at t=10, C@10 at t=15;
    B runs alone on ``lp2``: B@0 at t=0, B@10 at t=10, each box filling its
    step of 10 (a lane's boxes share the width of its busiest step's).
    Ticks 0, 10, 20 are equally spaced.
    """

    def picture(self) -> str:
        sla = load_sla(FIG9)
        rep = check(sla, load_sea(P2, sla))
        c = next(d for d in rep.to_dict()["constraints"] if d["name"] == "c-coincident")
        arrows, focus = arrows_of(c)
        pic = timeline_svg(Timeline(sla, load_sea(P2, sla)), arrows, focus)
        assert pic is not None
        return pic.svg

    def test_fig9_boxes_at_their_instants(self) -> None:
        svg = self.picture()
        x, ticks = box_x(svg), tick_x(svg)
        unit = (ticks["10"] - ticks["0"]) / 10  # px per ms
        assert ticks["20"] - ticks["10"] == pytest.approx(10 * unit, abs=0.2)
        at = {"A@0": 0, "C@0": 5, "B@0": 0, "A@10": 10, "C@10": 15, "B@10": 10}
        pad = x["A@0"][0] - ticks["0"]
        assert 0 <= pad < unit  # a box starts at its instant, inset by its border
        for name, t in at.items():
            assert x[name][0] == pytest.approx(ticks["0"] + t * unit + pad, abs=0.2), name
            wide = 10 if name.startswith("B") else 5
            assert x[name][1] == pytest.approx(wide * unit - 2 * pad, abs=0.2), name

    def test_coincidence_oldest_solid_newest_dashed_one_colour(self) -> None:
        """C@10 reads B@0 (oldest: solid) and A@10 (newest: dashed), in one legend entry."""
        svg = self.picture()
        reads = re.findall(
            r'<path class="read" d="[^"]+" stroke="([^"]+)"([^>]*)><title>([^<]*)', svg
        )
        assert len(reads) == 2 and len({r[0] for r in reads}) == 1
        dashed = {r[2].split("\n")[0]: "dasharray" in r[1] for r in reads}
        assert dashed == {"C@10 reads B@0": False, "C@10 reads A@10": True}

    def test_phased_lane_and_latency_worst_chain_in_red(self, tmp_path: Path) -> None:
        """``lp2`` steps at 5 + 10k: B@5 and B@15 sit at t=5 and t=15.

        B (offset 5) on ``lp2`` (phase 5) sends to C on ``lp1`` one timestep
        late: C@20 reads B@5, latency 15 > max 5: that chain is drawn red,
        labelled with the latency and the bound. The traces span [5, 25); C@20,
        after A@20, ends at 30, so the window reaches 30, where lp2's box B@25
        (a whole step of 10) is cut like its step: the axis is [5, 30).
        """
        model = tmp_path / "m.yaml"
        model.write_text(
            "sla: s\ntime_unit: ms\nmodels:\n  A: {period: 10, outputs: [t]}\n"
            "  B: {period: 10, offset: 5, outputs: [t]}\n"
            "  C: {period: 10, inputs: [a, b], outputs: [d]}\n"
            "dataflows: [A.t -> C.a, B.t -> C.b]\n"
            "constraints:\n  - {name: age, latency: B -> C, max: 5}\n",
            encoding="utf-8",
        )
        mapping = tmp_path / "p.yaml"
        mapping.write_text(
            "sea: p\nprocessors:\n  lp1: [A, C]\n  lp2: {order: [B], timestep: 10, phase: 5}\n",
            encoding="utf-8",
        )
        sla = load_sla(str(model))
        sea = load_sea(str(mapping), sla)
        c = check(sla, sea).to_dict()["constraints"][0]
        arrows, focus = arrows_of(c)
        assert focus == [Instance("C", 20)]
        assert [(a.color, a.label, a.entries) for a in arrows] == [
            (
                VIOLATION,
                "age: latency 15 > max 5",
                (Entry("solid", "worst chain B@5 -> C@20, along B -> C"),),
            )
        ]
        pic = timeline_svg(Timeline(sla, sea), arrows, focus)
        assert pic is not None
        x, ticks = box_x(pic.svg), tick_x(pic.svg)
        unit = (ticks["15"] - ticks["5"]) / 10
        pad = x["B@5"][0] - ticks["5"]
        for name, t in {"B@5": 5, "B@15": 15, "A@10": 10, "C@10": 15, "C@20": 25}.items():
            assert x[name][0] == pytest.approx(ticks["5"] + (t - 5) * unit + pad, abs=0.2), name
        assert "ts=10, phase=5" in pic.svg and "predicted execution [5, 30) ms" in pic.svg
        reads = re.findall(
            r'<path class="read" d="[^"]+" stroke="([^"]+)"[^>]*><title>([^<]*)', pic.svg
        )
        assert [(color, tip.split("\n")[0]) for color, tip in reads] == [
            (VIOLATION, "C@20 reads B@5")
        ]


class TestSnippet:
    YAML = "processors:\n  lp1:\n    order: [A, C]\n    timestep: 10\n  lp2: [B]\n"

    def test_nested_lines_are_quoted_siblings_are_not(self) -> None:
        out = snippet({"f": self.YAML}, "f", 2, 3, label="here")
        assert "<mark>lp1</mark>" in out and "order: [A, C]" in out and "timestep: 10" in out
        assert "lp2" not in out and "processors" not in out
        one = snippet({"f": self.YAML}, "f", 5, 9, label="B is late")
        assert "lp2: [<mark>B</mark>]" in one and "^ B is late" in one
        assert snippet({}, "f", 1, 1) == "" and snippet({"f": self.YAML}, "f", 99, 1) == ""


class TestInputErrors:
    def test_a_broken_mapping_beside_good_ones(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        """Exit 2; the broken mapping's errors are quoted; the two others still compared."""
        bad = tmp_path / "bad.yaml"
        bad.write_text("sea: bad\nprocessors:\n  lp1: [A, Q]\n", encoding="utf-8")
        code, text = page(capsys, tmp_path, FIG9, "examples/fig9/partition-1.yaml", str(bad), P2)
        assert code == 2
        assert "1 of 3 mappings fails" in text and "1 of 3 mappings not checked (exit 2)" in text
        assert "unknown model `Q` on processor `lp1`" in text and "lp1: [A, <mark>Q</mark>]" in text
        matrix = text[text.index('<table class="matrix') :]
        assert matrix.index("fig9-partition-1") < matrix.index("fig9-partition-2")
        assert "bad.yaml" not in matrix[: matrix.index("</table>")]

    def test_an_analysis_limit_is_listed_with_the_other_diagnostics(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        code, text = page(capsys, tmp_path, FIG9, P2, "--max-instances", "0")
        assert code == 2
        rest = text[text.index("Other diagnostics") :]
        assert "error[E304]" in rest and "more than the limit of 0" in rest
