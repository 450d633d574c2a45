"""Step sizes written into the user's own configuration: only those values change.

Each configuration below is written the way people write them (comments, CRLF
line ends, single quotes, attributes over several lines, an ISO-8859-1 file
with accents, exponent notation); the output must equal the input with exactly
the step values replaced, and the input must be left as it was.
"""

from __future__ import annotations

import zipfile
from fractions import Fraction
from pathlib import Path

import pytest

from sla_sea.diagnostics import LoadError
from sla_sea.importers.splice import start_tag, styled
from sla_sea.importers.writeback import write_steps

OSP_HEAD = (
    '<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure"'
    ' version="0.1">'
)


def _osp(
    body: str, newline: str = "\n", decl: str = '<?xml version="1.0" encoding="UTF-8"?>'
) -> str:
    lines = [
        decl,
        "<!-- a simulation of ours -->",
        OSP_HEAD,
        "  <BaseStepSize>0.01</BaseStepSize>",
        "  <Simulators>",
        body,
        "  </Simulators>",
        "  <Connections>",
        "    <VariableConnection>",
        '      <Variable simulator="p" name="t"/>',
        '      <Variable simulator="c" name="u"/>',
        "    </VariableConnection>",
        "  </Connections>",
        "</OspSystemStructure>",
        "",
    ]
    return newline.join(lines)


TWO = (
    '    <Simulator name="p" source="p.fmu" stepSize="0.02"/>\n'
    '    <Simulator name="c" source="c.fmu" stepSize="0.05"/>'
)


class TestStyle:
    @pytest.mark.parametrize(
        ("original", "written"),
        [
            ("0.05", "0.06"),
            ("0.050", "0.060"),
            (".05", ".06"),
            ("5e-2", "6e-2"),
            ("5.0E-02", "6.0E-02"),
            (" 0.05 ", " 0.06 "),
            ("1", "0.06"),
        ],
    )
    def test_a_value_keeps_its_style(self, original: str, written: str) -> None:
        assert styled(Fraction(3, 50), original) == written

    def test_exact_decimals(self) -> None:
        assert styled(Fraction(1, 8), "0.1") == "0.125"
        assert styled(Fraction(3, 2), "5e-1") == "1.5e0"

    def test_a_quote_inside_a_value_does_not_end_the_tag(self) -> None:
        data = b"<Simulator name='a>b' stepSize = \"0.05\"/>"
        tag = start_tag(data, 0)
        assert tag is not None
        found = tag.find("stepSize")
        assert found is not None and data[found.start : found.end] == b"0.05"


class TestOspIs:
    def test_only_the_value_changes(self, tmp_path: Path) -> None:
        body = "\r\n".join(
            [
                "    <Simulator name='p' source='p.fmu' stepSize='0.02'/>",
                "    <!-- c reads p -->",
                "    <Simulator",
                '        name="c"',
                '        source="c.fmu"',
                '        stepSize = "5.0E-02" >',
                "      <InitialValues/>",
                "    </Simulator>",
            ]
        )
        text = _osp(body, "\r\n", '<?xml version="1.0" encoding="ISO-8859-1"?>').replace(
            "a simulation of ours", "une simulation à nous"
        )
        config = tmp_path / "OspSystemStructure.xml"
        original = text.encode("latin-1")
        config.write_bytes(original)
        edits = write_steps(str(config), {"c": Fraction(3, 50)}, str(tmp_path / "fixed.xml"))
        assert (tmp_path / "fixed.xml").read_bytes() == original.replace(b'"5.0E-02"', b'"6.0E-02"')
        assert config.read_bytes() == original
        ((edit,),) = [edits]
        assert (edit.model, edit.attribute, edit.before, edit.after) == (
            "c",
            "stepSize",
            "5.0E-02",
            "6.0E-02",
        )
        assert edit.where.line == 8

    def test_a_simulator_at_the_base_step_gets_a_step_size(self, tmp_path: Path) -> None:
        body = (
            '    <Simulator name="p" source="p.fmu" stepSize="0.02"/>\n'
            '    <Simulator name="c" source="c.fmu" />'
        )
        config = tmp_path / "OspSystemStructure.xml"
        config.write_text(_osp(body))
        write_steps(str(config), {"c": Fraction(1, 20)}, str(tmp_path / "fixed.xml"))
        assert (tmp_path / "fixed.xml").read_text() == _osp(body).replace(
            'source="c.fmu" />', 'source="c.fmu" stepSize="0.05" />'
        )

    def test_the_output_is_never_the_input(self, tmp_path: Path) -> None:
        config = tmp_path / "OspSystemStructure.xml"
        text = _osp(TWO)
        config.write_text(text)
        with pytest.raises(LoadError) as caught:
            write_steps(str(config), {"c": Fraction(3, 50)}, str(config))
        assert caught.value.diagnostics[0].code == "E219"
        assert config.read_text() == text

    def test_a_configuration_changed_since_it_was_read_is_refused(self, tmp_path: Path) -> None:
        config = tmp_path / "OspSystemStructure.xml"
        config.write_text(_osp(TWO))
        with pytest.raises(LoadError, match="changed since it was read"):
            write_steps(
                str(config),
                {"c": Fraction(3, 50)},
                str(tmp_path / "fixed.xml"),
                expected={str(config): "something else"},
            )
        assert not (tmp_path / "fixed.xml").exists()

    def test_utf16_is_refused(self, tmp_path: Path) -> None:
        config = tmp_path / "OspSystemStructure.xml"
        text = _osp(TWO, decl='<?xml version="1.0" encoding="UTF-16"?>')
        config.write_bytes(text.encode("utf-16"))
        with pytest.raises(LoadError) as caught:
            write_steps(str(config), {"c": Fraction(3, 50)}, str(tmp_path / "fixed.xml"))
        assert caught.value.diagnostics[0].code == "E219"


SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription name="s" version="1.0"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations">
  <ssd:System name="top">
    <ssd:Elements>
      <ssd:Component name="p" source="resources/p.fmu">
        <ssd:Connectors>
          <ssd:Connector name="t" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:Annotations>
          <ssc:Annotation type="com.opensimulationplatform">
            <osp:StepSizeHint value="0.02"/>
          </ssc:Annotation>
        </ssd:Annotations>
      </ssd:Component>
      <ssd:Component name="c" source="resources/c.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:Annotations>
          <ssc:Annotation type="com.opensimulationplatform">
            <!-- chosen by hand -->
            <osp:StepSizeHint   value='0.05' />
          </ssc:Annotation>
        </ssd:Annotations>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="p" startConnector="t" endElement="c" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment>
    <ssd:Annotations>
      <ssc:Annotation type="com.opensimulationplatform">
        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="0.01"/></osp:Algorithm>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""


class TestSsp:
    def test_a_step_size_hint_is_edited(self, tmp_path: Path) -> None:
        config = tmp_path / "SystemStructure.ssd"
        config.write_text(SSD)
        (edit,) = write_steps(str(config), {"c": Fraction(3, 50)}, str(tmp_path / "fixed.ssd"))
        assert (tmp_path / "fixed.ssd").read_text() == SSD.replace("value='0.05'", "value='0.06'")
        assert (edit.attribute, edit.before, edit.after) == ("value", "0.05", "0.06")

    def test_an_archive_keeps_its_other_members(self, tmp_path: Path) -> None:
        config = tmp_path / "system.ssp"
        blob = bytes(range(256)) * 40
        with zipfile.ZipFile(config, "w") as zf:
            zf.writestr(zipfile.ZipInfo("SystemStructure.ssd", (2020, 1, 2, 3, 4, 6)), SSD)
            info = zipfile.ZipInfo("resources/data.bin", (2019, 5, 6, 7, 8, 10))
            info.compress_type = zipfile.ZIP_DEFLATED
            zf.writestr(info, blob)
            zf.writestr(zipfile.ZipInfo("documentation/notes.txt", (2021, 1, 1, 0, 0, 0)), "hi")
        before = config.read_bytes()
        write_steps(str(config), {"c": Fraction(3, 50)}, str(tmp_path / "fixed.ssp"))
        assert config.read_bytes() == before
        with zipfile.ZipFile(config) as old, zipfile.ZipFile(tmp_path / "fixed.ssp") as new:
            assert [i.filename for i in new.infolist()] == [i.filename for i in old.infolist()]
            for a, b in zip(old.infolist(), new.infolist(), strict=True):
                assert (a.date_time, a.compress_type, a.external_attr) == (
                    b.date_time,
                    b.compress_type,
                    b.external_attr,
                )
                want = old.read(a.filename)
                if a.filename == "SystemStructure.ssd":
                    want = want.replace(b"value='0.05'", b"value='0.06'")
                assert new.read(b.filename) == want

    def test_a_component_at_the_base_step_is_refused(self, tmp_path: Path) -> None:
        config = tmp_path / "SystemStructure.ssd"
        config.write_text(SSD.replace("<osp:StepSizeHint   value='0.05' />", ""))
        with pytest.raises(LoadError) as caught:
            write_steps(str(config), {"c": Fraction(3, 50)}, str(tmp_path / "fixed.ssd"))
        (d,) = caught.value.diagnostics
        assert d.code == "E219"
        assert "`c`" in d.message
        assert not (tmp_path / "fixed.ssd").exists()


#: OMSimulator's own form: the root system's `oms:FixedStepMaster` sets the step of every
#: component below it (no OSP annotation anywhere), written in exponent notation.
OMS_SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
  xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
  xmlns:oms="https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"
  name="loop" version="1.0">
  <ssd:System name="root">
    <ssd:Elements>
      <ssd:Component name="A" source="resources/a.fmu">
        <ssd:Connectors><ssd:Connector name="y" kind="output"/></ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="B" source="resources/b.fmu">
        <ssd:Connectors><ssd:Connector name="u" kind="input"/></ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="A" startConnector="y" endElement="B" endConnector="u"/>
    </ssd:Connections>
    <ssd:Annotations>
      <ssc:Annotation type="org.openmodelica">
        <oms:Annotations>
          <oms:SimulationInformation>
            <!-- oms-ma: every component at one communication step -->
            <oms:FixedStepMaster description="oms-ma"
                                 stepSize="2e-2" relativeTolerance="1e-4" />
          </oms:SimulationInformation>
        </oms:Annotations>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="1"/>
</ssd:SystemStructureDescription>
"""


class TestOmSimulator:
    def test_the_root_step_is_edited_once_for_every_component(self, tmp_path: Path) -> None:
        config = tmp_path / "SystemStructure.ssd"
        config.write_text(OMS_SSD)
        step = Fraction(3, 100)
        (edit,) = write_steps(str(config), {"A": step, "B": step}, str(tmp_path / "fixed.ssd"))
        fixed = (tmp_path / "fixed.ssd").read_text()
        assert fixed == OMS_SSD.replace('stepSize="2e-2"', 'stepSize="3e-2"')
        assert (edit.model, edit.attribute, edit.before, edit.after) == (
            "A, B",
            "stepSize",
            "2e-2",
            "3e-2",
        )
        assert edit.where.line == 23  # the `oms:FixedStepMaster` element
        assert config.read_text() == OMS_SSD

    def test_changing_it_for_one_component_only_is_refused(self, tmp_path: Path) -> None:
        config = tmp_path / "SystemStructure.ssd"
        config.write_text(OMS_SSD)
        with pytest.raises(LoadError) as caught:
            write_steps(str(config), {"A": Fraction(3, 100)}, str(tmp_path / "fixed.ssd"))
        (d,) = caught.value.diagnostics
        assert d.code == "E219"
        assert "the step of `A` is one attribute with the step of `B`" in d.message
        assert not (tmp_path / "fixed.ssd").exists()

    def test_two_steps_for_one_attribute_are_refused(self, tmp_path: Path) -> None:
        config = tmp_path / "SystemStructure.ssd"
        config.write_text(OMS_SSD)
        with pytest.raises(LoadError) as caught:
            write_steps(
                str(config),
                {"A": Fraction(3, 100), "B": Fraction(4, 100)},
                str(tmp_path / "fixed.ssd"),
            )
        assert "take their step from one attribute" in caught.value.diagnostics[0].message
