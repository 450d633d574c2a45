"""Names stay as their authors spelt them: ``sla import``, ``structure:`` and every report.

Known answers written by hand: an SSP with FMI structured names (``thrust[1]``,
``p.e``), a component with a space, one in German with a Greek port; a root component
``Sub.C`` beside a component ``C`` of the nested system ``Sub`` (the one clash the
flattening cannot tell apart); an empty name. Then a model whose names hold what each
report format must escape (XML, HTML, GitHub's workflow commands), rendered in every
format and read back.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from html import escape
from html.parser import HTMLParser
from pathlib import Path as FsPath

import pytest

from sla_sea.analysis.checker import CheckOptions, check
from sla_sea.app import run_check
from sla_sea.cli import main
from sla_sea.diagnostics import LoadError
from sla_sea.importers import read_structure
from sla_sea.loader import load_sea, load_sea_text, load_sla, load_sla_text
from sla_sea.names import yaml_text
from sla_sea.render import renderer

_HEAD = (
    '<ssd:SystemStructureDescription name="s" version="1.0"'
    ' xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"'
    ' xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"'
    ' xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations">\n'
)
_TAIL = (
    "<ssd:DefaultExperiment><ssd:Annotations><ssc:Annotation type=\"com.opensimulationplatform\">"
    '<osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="0.01"/></osp:Algorithm>'
    "</ssc:Annotation></ssd:Annotations></ssd:DefaultExperiment>\n"
    "</ssd:SystemStructureDescription>\n"
)


def _component(name: str, ports: str) -> str:
    return (
        f'<ssd:Component name="{name}" source="x.fmu"><ssd:Connectors>{ports}'
        "</ssd:Connectors></ssd:Component>\n"
    )


def _port(name: str, kind: str) -> str:
    return f'<ssd:Connector name="{name}" kind="{kind}"><ssc:Real/></ssd:Connector>'


NAMES_SSD = (
    _HEAD
    + '<ssd:System name="root"><ssd:Elements>\n'
    + _component("DP Controller", _port("thrust[1]", "output") + _port("p.e", "output"))
    + _component("Rührwerk", _port("Δp", "input") + _port("e[1]", "input"))
    + "</ssd:Elements><ssd:Connections>\n"
    '<ssd:Connection startElement="DP Controller" startConnector="thrust[1]"'
    ' endElement="Rührwerk" endConnector="Δp"/>\n'
    '<ssd:Connection startElement="DP Controller" startConnector="p.e"'
    ' endElement="Rührwerk" endConnector="e[1]"/>\n'
    "</ssd:Connections></ssd:System>\n" + _TAIL
)


def _import(tmp_path: FsPath, name: str, text: str) -> tuple[int, str]:
    config = tmp_path / name
    config.write_text(text, encoding="utf-8")
    code = main(["import", str(config), "-o", str(tmp_path / "model.yaml"), "--mapping-out",
                 str(tmp_path / "mapping.yaml")])  # fmt: skip
    return code, (tmp_path / "model.yaml").read_text(encoding="utf-8") if code == 0 else ""


def test_sla_import_writes_every_name_verbatim(tmp_path: FsPath) -> None:
    """The model file spells the names as the SSD does, quoted as YAML and paths need; it
    loads to the SLA that `structure:` gives, and the imported mapping serves both."""
    code, text = _import(tmp_path, "SystemStructure.ssd", NAMES_SSD)
    assert code == 0
    assert "  'DP Controller':\n    period: 10\n    fmu: true\n" in text
    assert "    outputs: ['thrust[1]', 'p.e']\n" in text
    assert "  Rührwerk:\n    period: 10\n    fmu: true\n    inputs: [Δp, 'e[1]']\n" in text
    assert "  - '\"DP Controller\".\"thrust[1]\" -> Rührwerk.Δp'\n" in text
    assert "  - '\"DP Controller\".\"p.e\" -> Rührwerk.\"e[1]\"'\n" in text
    imported = load_sla(tmp_path / "model.yaml")
    (tmp_path / "s.yaml").write_text("sla: s\nstructure: SystemStructure.ssd\n")
    keyed = load_sla(tmp_path / "s.yaml")
    for sla in (imported, keyed):
        assert sla.model_names == ("DP Controller", "Rührwerk")
        assert [d.label for d in sla.dataflows] == [
            '"DP Controller"."thrust[1]" -> Rührwerk.Δp',
            '"DP Controller"."p.e" -> Rührwerk."e[1]"',
        ]
        sea = load_sea(tmp_path / "mapping.yaml", sla)
        assert [p.order for p in sea.processors] == [("DP Controller",), ("Rührwerk",)]


CLASH_SSD = (
    _HEAD
    + '<ssd:System name="root"><ssd:Elements>\n'
    + _component("Sub.C", _port("y", "output"))
    + '<ssd:System name="Sub"><ssd:Elements>\n'
    + _component("C", _port("u", "input"))
    + "</ssd:Elements></ssd:System>\n"
    "</ssd:Elements></ssd:System>\n" + _TAIL
)


def test_a_flattening_clash_is_refused_naming_both(
    tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
) -> None:
    """A root component `Sub.C` and the component `C` of system `Sub` are both the model
    `Sub.C`: E114 at the second, with the first as its secondary label, on both routes."""
    code, _ = _import(tmp_path, "SystemStructure.ssd", CLASH_SSD)
    assert code == 2
    message = (
        "the component `C` of system `Sub` and the component `Sub.C` of the root system are"
        " both `Sub.C` once nested systems are flattened"
    )
    assert f"error[E114]: {message}" in capsys.readouterr().err
    (tmp_path / "s.yaml").write_text("sla: s\nstructure: SystemStructure.ssd\n")
    with pytest.raises(LoadError) as exc:
        load_sla(tmp_path / "s.yaml")
    (d,) = exc.value.diagnostics
    assert (d.code, d.message) == ("E114", message)
    assert d.span is not None and d.secondary[0].span is not None
    assert (d.span.line, d.secondary[0].span.line) == (5, 3)


def test_empty_names_are_refused_where_written(tmp_path: FsPath) -> None:
    """An empty component or variable name could name nothing: E113 at its element."""
    text = (
        _HEAD
        + '<ssd:System name="root"><ssd:Elements>\n'
        + _component("A", _port("", "output") + _port("y", "output"))
        + _component("", _port("u", "input"))
        + "</ssd:Elements></ssd:System>\n"
        + _TAIL
    )
    (tmp_path / "SystemStructure.ssd").write_text(text, encoding="utf-8")
    with pytest.raises(LoadError) as exc:
        read_structure(tmp_path / "SystemStructure.ssd")
    assert [(d.code, d.message, d.span.line if d.span else 0) for d in exc.value.diagnostics] == [
        ("E113", "a variable name of `A` is empty", 3),
        ("E113", "the name of a component is empty", 4),
    ]


#: Names each format must escape: XML and HTML markup, a CDATA end, GitHub's command
#: marker and its percent escapes, quotes of every kind, a tab.
_A, _B, _C = '<b>"A"&amp;</b>', "]]>::error::x%0A", "C'\t</script><script>alert(1)</script>"
_CONSTRAINT = 'c<1>&"x"\n::warning::y'


@pytest.fixture
def hostile(tmp_path: FsPath, monkeypatch: pytest.MonkeyPatch) -> tuple[list, dict[str, str]]:
    """Fig. 9's coincidence under hostile names: violated (B is one step late)."""
    monkeypatch.chdir(tmp_path)
    q = yaml_text
    a, b, c = ('"' + n.replace('"', '""') + '"' for n in (_A, _B, _C))
    flows = [f'{a}."t[1]" -> {c}."p.e"', f'{b}."t[1]" -> {c}.b']
    paths = [f"{a} -> {c}", f"{b} -> {c}"]
    lines = [
        f"sla: {q('s' + chr(10) + '::error::injected')}",
        "time_unit: ms",
        "models:",
        f"  {q(_A)}: {{period: 10, outputs: ['t[1]']}}",
        f"  {q(_B)}: {{period: 10, outputs: ['t[1]']}}",
        f"  {q(_C)}: {{period: 10, inputs: ['p.e', b]}}",
        f"dataflows: [{q(flows[0])}, {q(flows[1])}]",
        "constraints:",
        f"  - {{name: {q(_CONSTRAINT)}, coincidence: {q(_C)},"
        f" paths: [{q(paths[0])}, {q(paths[1])}]}}",
        "",
    ]
    (tmp_path / "model.yaml").write_text("\n".join(lines), encoding="utf-8")
    (tmp_path / "mapping.yaml").write_text(
        f"sea: m\nprocessors:\n  'lp&1': [{q(_A)}, {q(_C)}]\n  lp2: [{q(_B)}]\n", encoding="utf-8"
    )
    outcomes, sources = run_check("model.yaml", ["mapping.yaml"], CheckOptions())
    assert [d.code for d in outcomes[0].diagnostics] == ["E303"]
    return outcomes, sources


def _render(fmt: str, hostile: tuple[list, dict[str, str]]) -> str:
    return renderer(fmt)(hostile[0], hostile[1])


def test_text_and_json_show_the_names(hostile: tuple[list, dict[str, str]]) -> None:
    text = _render("text", hostile)
    (d,) = json.loads(_render("json", hostile))["diagnostics"]
    for name in (_A, _B, _C):
        assert name in text
        assert name in d["message"] + "".join(d["notes"]) + d["help"]


def test_junit_and_sarif_carry_the_names_verbatim(hostile: tuple[list, dict[str, str]]) -> None:
    case = ET.fromstring(_render("junit", hostile)).find("testsuite/testcase")
    assert case is not None and case.get("name") == _CONSTRAINT
    failure = case.find("failure")
    assert failure is not None and _C in (failure.get("message") or "")
    assert all(name in (failure.text or "") for name in (_A, _B, _C))
    (result,) = json.loads(_render("sarif", hostile))["runs"][0]["results"]
    assert all(name in result["message"]["text"] for name in (_A, _B, _C, _CONSTRAINT))


def test_github_commands_cannot_be_injected(hostile: tuple[list, dict[str, str]]) -> None:
    """One command per diagnostic, its message decoded back to the names; no other line
    (the summary holds an SLA name with a line break) starts a command."""
    lines = _render("github", hostile).splitlines()
    commands = [line for line in lines if line.lstrip().startswith("::")]
    assert len(commands) == 1 and commands[0].startswith("::error file=model.yaml,")
    body = commands[0].split("::", 2)[2]
    decoded = body.replace("%0A", "\n").replace("%0D", "\r").replace("%25", "%")
    assert all(name in decoded for name in (_A, _B, _C, _CONSTRAINT))
    assert lines[-2:] == [
        "mapping.yaml: FAIL: s",
        "sla-check: ::error::injected on m: 1 of 1 constraints violated",
    ]


class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.tags: list[str] = []
        self.text: list[str] = []

    def handle_starttag(self, tag: str, attrs: object) -> None:
        self.tags.append(tag)

    def handle_data(self, data: str) -> None:
        self.text.append(data)


def test_html_shows_the_names_as_text(hostile: tuple[list, dict[str, str]]) -> None:
    """Names are text, never markup; a snippet marks a quoted name whole (it holds `]`)."""
    html = _render("html", hostile)
    assert f"<mark>{escape(repr(_B))}</mark>" in html
    page = _Page()
    page.feed(html)
    assert page.tags.count("script") == 1  # the page's own, none from a name
    shown = "".join(page.text)
    assert all(name in shown for name in (_A, _B, _C, _CONSTRAINT))


def test_fmu_key_gives_the_value_time_structure_gives() -> None:
    """`fmu: true`, which `sla import` writes, makes a model's reads carry a value age, as
    `structure:` does for the models it imports; anything but a boolean is E104."""
    text = (
        "sla: x\ntime_unit: ms\nmodels:\n  'p.e': {period: 10, fmu: true, outputs: [y]}\n"
        "  b: {period: 10, inputs: [u], outputs: [z]}\n  c: {period: 10, inputs: [v]}\n"
        "dataflows: ['\"p.e\".y -> b.u', b.z -> c.v]\n"
    )
    sla = load_sla_text(text, "model.yaml")
    assert sla.fmus == {"p.e"}
    sea = load_sea_text("sea: s\nprocessors: {p: ['p.e'], q: [b], r: [c]}\n", sla)
    ages = [d.value_age for d in check(sla, sea).dataflows]
    assert ages[0] is not None and ages[1] is None
    with pytest.raises(LoadError) as exc:
        load_sla_text(text.replace("fmu: true", "fmu: yes please"), "model.yaml")
    assert [d.message for d in exc.value.diagnostics] == [
        "`fmu` of `p.e` must be `true` or `false`, not the string `yes please`"
    ]
