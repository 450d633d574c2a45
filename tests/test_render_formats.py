"""The CI formats (JUnit, SARIF, GitHub commands) parse back to what was checked.

Known answers come from the paper's Fig. 9 (``examples/fig9``): under the
second partition ``c-coincident`` is violated (``E303``, declared at
``model.yaml:19:11``, name 12 characters long) because ``B`` on ``lp2`` sends
one step late (``partition-2.yaml:7:9``) while ``A`` runs before ``C`` on
``lp1`` (``partition-2.yaml:6:9``); the first partition keeps both constraints.
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path as FsPath
from typing import Any

import jsonschema
import pytest

from sla_sea.analysis.checker import CheckOptions
from sla_sea.app import run_check
from sla_sea.outcome import Outcome
from sla_sea.render import github, junit, sarif

ROOT = FsPath(__file__).resolve().parent.parent
FIG9 = ROOT / "examples" / "fig9"
SCHEMA = json.loads((FsPath(__file__).parent / "data" / "sarif-schema-2.1.0.json").read_text())


@pytest.fixture
def fig9(monkeypatch: pytest.MonkeyPatch) -> tuple[list[Outcome], dict[str, str]]:
    """Both Fig. 9 partitions, with paths relative to the repository (as CI passes them)."""
    monkeypatch.chdir(ROOT)
    return run_check(
        "examples/fig9/model.yaml",
        ["examples/fig9/partition-2.yaml", "examples/fig9/partition-1.yaml"],
        CheckOptions(),
    )


@pytest.fixture
def broken(
    tmp_path: FsPath, monkeypatch: pytest.MonkeyPatch
) -> tuple[list[Outcome], dict[str, str]]:
    """A mapping that names a model the SLA does not have (an input error)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "model.yaml").write_text((FIG9 / "model.yaml").read_text())
    (tmp_path / "bad.yaml").write_text("sea: bad\nprocessors:\n  lp1: [A, B, C, D]\n")
    return run_check("model.yaml", ["bad.yaml"], CheckOptions())


def parse_github(text: str) -> list[tuple[str, dict[str, str], str]]:
    """Parse workflow commands back: (command, properties, message); other lines ignored."""

    def unescape(s: str) -> str:
        return (
            s.replace("%3A", ":").replace("%2C", ",").replace("%0D", "\r").replace("%0A", "\n")
        ).replace("%25", "%")

    out = []
    for line in text.splitlines():
        m = re.fullmatch(r"::(\w+)(?: ([^:]*))?::(.*)", line)
        if not m:
            continue
        props = {}
        for item in (m.group(2) or "").split(","):
            if item:
                k, _, v = item.partition("=")
                props[k] = unescape(v)
        out.append((m.group(1), props, unescape(m.group(3))))
    return out


class TestJunit:
    def test_one_suite_per_mapping_one_case_per_constraint(self, fig9: Any) -> None:
        """Each mapping is a testsuite whose testcases are the SLA's two constraints."""
        root = ET.fromstring(junit.render(*fig9))
        assert root.tag == "testsuites"
        suites = root.findall("testsuite")
        assert [s.get("name") for s in suites] == [
            "examples/fig9/partition-2.yaml",
            "examples/fig9/partition-1.yaml",
        ]
        assert [[c.get("name") for c in s.findall("testcase")] for s in suites] == [
            ["c-coincident", "age"],
            ["c-coincident", "age"],
        ]
        assert (root.get("tests"), root.get("failures"), root.get("errors")) == ("4", "1", "0")

    def test_violation_is_a_failure_with_the_explanation(self, fig9: Any) -> None:
        """The violated coincidence carries a failure typed E303 whose text names the late hop."""
        root = ET.fromstring(junit.render(*fig9))
        case = root.find("testsuite/testcase[@name='c-coincident']")
        assert case is not None
        failure = case.find("failure")
        assert failure is not None
        assert failure.get("type") == "E303"
        assert "origins differ by 10" in (failure.get("message") or "")
        assert "`B` on `lp2` sends to `C` on `lp1` one timestep (10) late" in (failure.text or "")
        assert (case.get("file"), case.get("line")) == ("examples/fig9/model.yaml", "19")
        kept = root.findall("testsuite")[1].findall("testcase")
        assert kept and all(not list(c) for c in kept)

    def test_input_error_is_an_error_testcase(self, broken: Any) -> None:
        """An unloadable mapping becomes one testcase with an error element and no failures."""
        root = ET.fromstring(junit.render(*broken))
        (suite,) = root.findall("testsuite")
        (case,) = suite.findall("testcase")
        error = case.find("error")
        assert error is not None
        assert error.get("type") == "E201"
        assert "`D`" in (error.text or "")
        assert (suite.get("tests"), suite.get("failures"), suite.get("errors")) == ("1", "0", "1")


class TestSarif:
    def test_validates_against_the_2_1_0_schema(self, fig9: Any, broken: Any) -> None:
        """Violations and input errors both give logs valid under the SARIF 2.1.0 schema."""
        for case in (fig9, broken):
            log = json.loads(sarif.render(*case))
            jsonschema.Draft4Validator(SCHEMA).validate(log)
            assert log["version"] == "2.1.0"
            for res in log["runs"][0]["results"]:
                for loc in res["locations"] + res.get("relatedLocations", []):
                    uri = loc["physicalLocation"]["artifactLocation"]["uri"]
                    assert " " not in uri and "\\" not in uri

    def test_schema_rejects_what_sarif_forbids(self) -> None:
        """The vendored schema is not vacuous: a zero line and an unknown key are refused."""
        bad_region = {
            "version": "2.1.0",
            "runs": [
                {
                    "tool": {"driver": {"name": "x"}},
                    "results": [
                        {
                            "message": {"text": "m"},
                            "locations": [
                                {
                                    "physicalLocation": {
                                        "artifactLocation": {"uri": "a"},
                                        "region": {"startLine": 0},
                                    }
                                }
                            ],
                        }
                    ],
                }
            ],
        }
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.Draft4Validator(SCHEMA).validate(bad_region)
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.Draft4Validator(SCHEMA).validate({"version": "2.1.0", "runs": [], "x": 1})

    def test_result_region_and_related_locations(self, fig9: Any) -> None:
        """The E303 result points at the constraint name and relates the two mapping entries."""
        log = json.loads(sarif.render(*fig9))
        run = log["runs"][0]
        (res,) = run["results"]
        assert res["ruleId"] == "E303"
        assert run["tool"]["driver"]["rules"][res["ruleIndex"]]["name"] == "coincidence-violated"
        phys = res["locations"][0]["physicalLocation"]
        assert phys["artifactLocation"]["uri"] == "examples/fig9/model.yaml"
        assert phys["region"] == {
            "startLine": 19,
            "startColumn": 11,
            "endLine": 19,
            "endColumn": 23,
        }
        related = {
            (
                r["physicalLocation"]["region"]["startLine"],
                r["physicalLocation"]["region"]["startColumn"],
            )
            for r in res["relatedLocations"]
        }
        assert related == {(7, 9), (6, 9)}
        assert res["properties"]["mapping"] == "examples/fig9/partition-2.yaml"

    def test_input_error_result(self, broken: Any) -> None:
        """An unknown model in the mapping is an error result with the E201 rule."""
        log = json.loads(sarif.render(*broken))
        (res,) = log["runs"][0]["results"]
        assert (res["ruleId"], res["level"]) == ("E201", "error")
        assert res["locations"][0]["physicalLocation"]["artifactLocation"]["uri"] == "bad.yaml"
        assert res["locations"][0]["physicalLocation"]["region"]["startLine"] == 3


class TestGithub:
    def test_violation_round_trips(self, fig9: Any) -> None:
        """The E303 annotation parses back to its file, line, column, title and full message."""
        cmds = parse_github(github.render(*fig9))
        assert len(cmds) == 1
        kind, props, message = cmds[0]
        assert kind == "error"
        assert props == {
            "file": "examples/fig9/model.yaml",
            "line": "19",
            "col": "11",
            "endLine": "19",
            "endColumn": "23",
            "title": "E303 coincidence-violated",
        }
        assert message.splitlines()[0].startswith("coincidence `c-coincident` at `C` is violated")
        assert "help: move `B` to processor `lp1`, before `C`" in message

    def test_escaping_round_trips(self) -> None:
        """Percent signs, newlines, colons and commas survive escaping in data and properties."""
        text = "50% of a:b,c\r\nnext"
        assert "\n" not in github.escape_data(text)
        assert parse_github(
            f"::error title={github.escape_property(text)}::{github.escape_data(text)}"
        ) == [("error", {"title": text}, text)]

    def test_summary_lines_follow_the_commands(self, fig9: Any) -> None:
        """After the annotations come one plain summary line per mapping."""
        lines = github.render(*fig9).splitlines()
        assert lines[-2:] == [
            "examples/fig9/partition-2.yaml: FAIL: fig9 on fig9-partition-2: "
            "1 of 2 constraints violated",
            "examples/fig9/partition-1.yaml: ok: fig9 on fig9-partition-1: 2 constraints hold",
        ]
