"""The HTML report in a real browser: headless Chromium, one launch for every page.

Checks what only a browser can: the page runs without a console error (an
exception, a blocked script or resource under the page's security policy),
the timeline SVG is rendered, a violated constraint's section is visible, and
the small script sorts, filters and pages the tables. Chromium is Debian's
``chromium`` package; when absent it is installed as root with apt-get, and
the tests skip, saying why, only where that is impossible.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import pytest

from sla_sea import cli
from sla_sea.analysis.checker import check
from sla_sea.outcome import Outcome
from sla_sea.render import html as html_render
from tests.browser import Browser, Page, ensure_chromium
from tests.test_html_report import MAPPINGS, XSS, hostile

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def pages(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("html")
    files = {
        "fig9": ["examples/fig9/model.yaml", "examples/fig9/partition-2.yaml"],
        "rrosace": ["examples/rrosace/model.yaml", *MAPPINGS],
    }
    paths: dict[str, Path] = {}
    for name, argv in files.items():
        paths[name] = out / f"{name}.html"
        args = [str(ROOT / a) for a in argv]
        assert cli.check_main([*args, "-f", "html", "-o", str(paths[name])]) == 1
    sla, sea = hostile()
    paths["hostile"] = out / "hostile.html"
    outcome = Outcome("m.yaml", "p.yaml", check(sla, sea))
    paths["hostile"].write_text(html_render.render([outcome], {}), encoding="utf-8")
    return paths


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    path, why = ensure_chromium()
    if path is None:
        pytest.skip(why)
    with Browser(path) as b:
        yield b


def visible(page: Page, selector: str) -> bool:
    """Whether the first element matching ``selector`` is laid out and shown."""
    expr = (
        f"(() => {{ const e = document.querySelector({json.dumps(selector)}); if (!e) return false;"
        " const r = e.getBoundingClientRect();"
        " return r.width > 0 && r.height > 0 && e.checkVisibility(); })()"
    )
    return bool(page.evaluate(expr))


class TestInChromium:
    def test_fig9_renders_without_errors(
        self, browser: Browser, pages: dict[str, Path], tmp_path: Path
    ) -> None:
        page = browser.open(pages["fig9"].as_uri())
        assert browser.errors(page) == []
        assert page.evaluate("document.querySelectorAll('svg.timeline .job').length") == 6
        assert visible(page, "article.v svg.timeline") and visible(page, "#m0-c0")
        # The script ran (it adds the filter box of each table): constraints,
        # dataflows, paths, and the chain figures of the latency constraint `age`.
        assert page.evaluate("document.querySelectorAll('table.data[data-ready]').length") == 4
        # Laid out on a linear axis (tests/test_html_report.py, TestLinearAxis):
        # C@10 reads A@10 and B@0; A@0 and B@0 start together, A@10 and B@10 one
        # timestep later, C@0 and C@10 half a step after A's.
        left = page.evaluate(
            "Object.fromEntries(Array.from(document.querySelectorAll('svg.timeline .job'),"
            " g => [g.querySelector('title').textContent.split(' ')[0],"
            " g.querySelector('rect').getBoundingClientRect().left]))"
        )
        step = left["A@10"] - left["A@0"]
        assert step > 50  # a step of 10 ms is wide enough to read its two boxes
        assert left["B@0"] == pytest.approx(left["A@0"], abs=0.5)
        assert left["B@10"] - left["B@0"] == pytest.approx(step, abs=0.5)
        assert left["C@0"] - left["A@0"] == pytest.approx(step / 2, abs=0.5)
        assert left["C@10"] - left["A@10"] == pytest.approx(step / 2, abs=0.5)
        shot = tmp_path / "fig9.png"
        page.screenshot(shot, full_page=False)
        assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        page.close()

    def test_five_mappings_tables_sort_filter_and_page(
        self, browser: Browser, pages: dict[str, Path]
    ) -> None:
        """59 dataflows: pages of 50 then 9; a filter keeps matching rows; sort is numeric."""
        page = browser.open(pages["rrosace"].as_uri())
        assert browser.errors(page) == []
        assert page.evaluate("document.querySelectorAll('svg.timeline').length") == 25
        assert visible(page, "table.matrix td.fail a")
        flows = "document.querySelector('table.flows')"
        rows = f"Array.from({flows}.tBodies[0].rows).filter(r => !r.hidden)"
        assert page.evaluate(f"{rows}.length") == 50
        page.evaluate(f"{flows}.previousElementSibling.querySelectorAll('button')[1].click()")
        assert page.evaluate(f"{rows}.length") == 9
        page.evaluate(
            f"(() => {{ const i = {flows}.previousElementSibling.querySelector('input');"
            " i.value = 'fcc1_com'; i.dispatchEvent(new Event('input')); })()"
        )
        texts = page.evaluate(f"{rows}.map(r => r.cells[0].textContent)")
        assert texts and all("fcc1_com" in t for t in texts)
        head = f"{flows}.tHead.rows[0].cells[2]"  # max
        page.evaluate(f"{head}.click(); {head}.click()")  # descending
        maxima = page.evaluate(f"{rows}.map(r => Number(r.cells[2].textContent))")
        assert maxima == sorted(maxima, reverse=True)
        assert browser.errors(page) == []
        # Printed: no controls, and every row of every page is laid out.
        page.call("Emulation.setEmulatedMedia", {"media": "print"})
        shown = "(r => r.getBoundingClientRect().height > 0)"
        assert page.evaluate(f"Array.from({flows}.tBodies[0].rows).filter({shown}).length") == 59
        assert not visible(page, ".controls") and not visible(page, "nav")
        page.close()

    def test_timelines_fill_the_column_without_scrolling(
        self, browser: Browser, pages: dict[str, Path]
    ) -> None:
        """Every timeline takes its box's whole width (not 60 % of it), at 1400 px as at
        a narrower 900 px window, and never needs a horizontal scroll bar."""
        fit = (
            "Array.from(document.querySelectorAll('.tl-wrap'), w => {"
            " const s = getComputedStyle(w);"
            " const inner = w.clientWidth - parseFloat(s.paddingLeft) - parseFloat(s.paddingRight);"
            " return [w.querySelector('svg').getBoundingClientRect().width / inner,"
            " w.scrollWidth - w.clientWidth]; })"
        )
        for width in (1400, 900):
            page = browser.open(pages["rrosace"].as_uri(), width=width)
            ratios = page.evaluate(fit)
            assert len(ratios) == 25
            assert all(0.99 <= r <= 1.01 and scroll <= 0 for r, scroll in ratios), ratios
            page.close()

    def test_hostile_names_stay_text(self, browser: Browser, pages: dict[str, Path]) -> None:
        page = browser.open(pages["hostile"].as_uri())
        assert browser.errors(page) == []
        assert page.evaluate("document.scripts.length") == 1
        assert page.evaluate("document.images.length") == 0
        assert XSS in page.evaluate("document.body.innerText")
        page.close()
