"""OSP-IS connection direction: libcosim's rule, with and without the FMUs.

libcosim's ``connect_variables`` (``osp_config_parser.cpp``) looks up the first
``Variable``'s causality in its FMU: an output (or calculatedParameter) is the
source, anything else makes the second the source. Element order does not
matter, and a ``causality`` attribute is not read for direction (in a power
bond it is ECCO's role: libcosim's own quarter-truck file marks an FMU output
``causality="input"``). Without the FMUs the element order is the rule, said in
a note (N503), with a warning where the file's own hints contradict it (W421).
"""

from __future__ import annotations

from pathlib import Path as FsPath

import pytest

from sla_sea.diagnostics import LoadError
from tests.xmlconfigs import codes, flows, fmu, osp, read, simulator, variable_connection

OSP_FILE = "OspSystemStructure.xml"


def _fmus(tmp_path: FsPath, **variables: dict[str, str]) -> None:
    for name, causalities in variables.items():
        (tmp_path / f"{name}.fmu").write_bytes(fmu(causalities, name=name))


def test_the_first_variable_is_an_fmu_input(tmp_path: FsPath) -> None:
    """`ctrl.limit` (input) listed before `plant.limit` (output), as the OSP validator's
    crane file does: `plant.limit -> ctrl.limit`, no note."""
    _fmus(tmp_path, ctrl={"limit": "input"}, plant={"limit": "output"})
    text = osp(
        simulator("ctrl") + simulator("plant"),
        variable_connection(("ctrl", "limit"), ("plant", "limit")),
    )
    s = read(tmp_path, text, OSP_FILE)
    assert flows(s) == ["plant.limit -> ctrl.limit"]
    assert codes(s) == []


def test_only_the_first_fmu_decides(tmp_path: FsPath) -> None:
    """Only `ctrl.fmu` is present and says `limit` is an input: the second end is the source
    (its port inferred as an output)."""
    _fmus(tmp_path, ctrl={"limit": "input"})
    text = osp(
        simulator("ctrl") + simulator("plant"),
        variable_connection(("ctrl", "limit"), ("plant", "out")),
    )
    s = read(tmp_path, text, OSP_FILE)
    assert flows(s) == ["plant.out -> ctrl.limit"]
    plant = s.component("plant")
    assert plant is not None and [p.name for p in plant.outputs] == ["out"]


def test_only_the_second_fmu_decides(tmp_path: FsPath) -> None:
    _fmus(tmp_path, plant={"limit": "output"})
    text = osp(
        simulator("ctrl") + simulator("plant"),
        variable_connection(("ctrl", "limit"), ("plant", "limit")),
    )
    assert flows(read(tmp_path, text, OSP_FILE)) == ["plant.limit -> ctrl.limit"]


def test_two_fmu_inputs_are_refused(tmp_path: FsPath) -> None:
    """libcosim then connects second -> first and its system structure refuses an input
    as a source: E204, located."""
    _fmus(tmp_path, a={"u": "input"}, b={"u": "input"})
    text = osp(simulator("a") + simulator("b"), variable_connection(("a", "u"), ("b", "u")))
    with pytest.raises(LoadError) as exc:
        read(tmp_path, text, OSP_FILE)
    assert [d.code for d in exc.value.diagnostics] == ["E204"]


def test_without_fmus_the_element_order_is_the_rule_in_a_note(tmp_path: FsPath) -> None:
    text = osp(
        simulator("a") + simulator("b"),
        variable_connection(("a", "y"), ("b", "u")) + variable_connection(("b", "z"), ("a", "v")),
    )
    s = read(tmp_path, text, OSP_FILE)
    assert flows(s) == ["a.y -> b.u", "b.z -> a.v"]
    (n,) = s.warnings
    assert n.code == "N503" and n.message.startswith("2 connection(s) read in element order")
    assert n.span is not None and n.span.line == 9  # the first connection


def test_a_causality_attribute_that_contradicts_is_warned(tmp_path: FsPath) -> None:
    """Outside a power bond, `causality="input"` on the first `Variable` contradicts the
    element order (no FMUs): W421 at that `Variable`, the rule kept."""
    conn = (
        '<VariableConnection><Variable simulator="a" name="y" causality="input"/>'
        '<Variable simulator="b" name="u"/></VariableConnection>\n'
    )
    s = read(tmp_path, osp(simulator("a") + simulator("b"), conn), OSP_FILE)
    assert flows(s) == ["a.y -> b.u"]
    (w,) = s.warnings
    assert w.code == "W421" and '`a.y` says `causality="input"`' in w.message


def test_an_earlier_use_wins_over_the_order(tmp_path: FsPath) -> None:
    """`a.y` is a source in the first connection; the second lists `c.u` first and `a.y`
    second: read `a.y -> c.u` (W421), not `c.u -> a.y` (which would be an error)."""
    text = osp(
        simulator("a") + simulator("b") + simulator("c"),
        variable_connection(("a", "y"), ("b", "u")) + variable_connection(("c", "u"), ("a", "y")),
    )
    s = read(tmp_path, text, OSP_FILE)
    assert flows(s) == ["a.y -> b.u", "a.y -> c.u"]
    assert sorted(codes(s)) == ["N503", "W421"]
    assert "1 connection(s)" in next(d for d in s.warnings if d.code == "N503").message


def test_power_bond_roles_are_not_the_data_direction(tmp_path: FsPath) -> None:
    """ECCO power bond, as in libcosim's quarter-truck file: `chassis.velocity` is an FMU
    output marked `causality="input"`, `wheel.in_vel` an FMU input marked `output`. The
    data flows by the FMUs: `chassis.velocity -> wheel.in_vel`, `wheel.force ->
    chassis.in_force`; no W421; the bond is listed."""
    _fmus(
        tmp_path,
        chassis={"velocity": "output", "in_force": "input"},
        wheel={"in_vel": "input", "force": "output"},
    )
    bond = (
        '<VariableConnection powerBond="b1"><Variable simulator="chassis" name="velocity"'
        ' causality="input"/><Variable simulator="wheel" name="in_vel" causality="output"/>'
        '</VariableConnection>\n<VariableConnection powerBond="b1"><Variable'
        ' simulator="wheel" name="force" causality="input"/><Variable simulator="chassis"'
        ' name="in_force" causality="output"/></VariableConnection>\n'
    )
    ecco = (
        "<Algorithm>ecco</Algorithm>\n<EccoConfiguration><StepSize>0.001</StepSize>"
        "<MinimumStepSize>1e-5</MinimumStepSize><MaximumStepSize>0.01</MaximumStepSize>"
        "</EccoConfiguration>\n"
    )
    text = osp(simulator("chassis") + simulator("wheel"), bond, base="0.0001", extra=ecco)
    s = read(tmp_path, text, OSP_FILE)
    assert flows(s) == ["chassis.velocity -> wheel.in_vel", "wheel.force -> chassis.in_force"]
    assert codes(s) == ["W420"]
    assert any("power bonds `b1`" in item and "roles" in item for item in s.ignored)


def test_a_calculated_parameter_is_a_source(tmp_path: FsPath) -> None:
    """libcosim's `connect_variables`: a first `Variable` that is an FMU calculatedParameter
    is the source (and the model gets it as an output port)."""
    _fmus(tmp_path, a={"gain": "calculatedParameter"}, b={"k": "input"})
    text = osp(simulator("a") + simulator("b"), variable_connection(("a", "gain"), ("b", "k")))
    s = read(tmp_path, text, OSP_FILE)
    assert flows(s) == ["a.gain -> b.k"]
    a = s.component("a")
    assert a is not None and [p.name for p in a.outputs] == ["gain"]
