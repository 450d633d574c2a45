"""SSP connections by the standard: direction from the kinds, through systems, both ways.

Each test is one construct seen in public SSDs (OMSimulator's `startElement=""`,
pyssp's end-to-start files, nested pass-through systems, parameter connections...),
in a file of our own. The expected dataflows are worked out by hand from SSP 2.0.1:
"start and end do not denote directionality", the kinds and owners do (the
*Allowed Connections* table), and an absent or empty element names the enclosing
system's own connector.
"""

from __future__ import annotations

from pathlib import Path as FsPath

import pytest

from sla_sea.diagnostics import LoadError
from sla_sea.importers.ssp_connections import ALLOWED
from tests.xmlconfigs import codes, component, connection, connector, flows, read, ssd, system

IN, OUT = connector("u", "input"), connector("y", "output")


def _sub(connections: str, elements: str | None = None) -> str:
    """Nested system `Sub` with an input `u`, an output `v`, and `B` (u -> y) inside."""
    inner = elements if elements is not None else component("B", IN, OUT)
    return system("Sub", inner, connections, connector("u", "input") + connector("v", "output"))


def test_the_allowed_connections_table_has_the_standards_42_rows() -> None:
    """SSP 2.0.1 lists 8 system-to-system, 9 system-to-element, 12 element-to-element and
    13 element-to-system pairs."""
    by_owner: dict[tuple[str, str], int] = {}
    for src_owner, _, dst_owner, _ in ALLOWED:
        by_owner[src_owner, dst_owner] = by_owner.get((src_owner, dst_owner), 0) + 1
    assert by_owner == {
        ("System", "System"): 8,
        ("System", "Element"): 9,
        ("Element", "Element"): 12,
        ("Element", "System"): 13,
    }
    assert ("Element", "output", "Element", "input") in ALLOWED
    assert ("Element", "input", "Element", "output") not in ALLOWED


@pytest.mark.parametrize("element", [None, ""], ids=["absent", "empty"])
def test_the_systems_own_connector_absent_or_empty(tmp_path: FsPath, element: str | None) -> None:
    """Inside `Sub`, `startElement` left out (the standard) or `""` (OMSimulator 2.x) names
    `Sub`'s own connector: `src.y -> Sub.u -> B.u` and `B.y -> Sub.v -> dst.u`."""
    inner = connection(element, "u", "B", "u") + connection("B", "y", element, "v")
    root = system(
        "root",
        component("src", OUT) + _sub(inner) + component("dst", IN),
        connection("src", "y", "Sub", "u") + connection("Sub", "v", "dst", "u"),
    )
    s = read(tmp_path, ssd(root))
    assert flows(s) == ['"Sub.B".y -> dst.u', 'src.y -> "Sub.B".u']
    assert codes(s) == []


def test_root_connectors_are_the_boundary(tmp_path: FsPath) -> None:
    """`startElement=""` at the root: `cmd -> A.u` feeds A from outside (no dataflow; the
    W404 says so), `A.y -> out` leaves the configuration (a located N502, no dataflow)."""
    root = system(
        "root",
        component("A", IN, OUT),
        connection("", "cmd", "A", "u") + connection("A", "y", "", "out"),
        connector("cmd", "input") + connector("out", "output"),
    )
    s = read(tmp_path, ssd(root))
    assert flows(s) == []
    by_code = {d.code: d for d in s.warnings}
    assert sorted(by_code) == ["N502", "W404"]
    assert "fed from the system's own input `cmd`" in by_code["W404"].message
    assert "connector `out`" in by_code["N502"].message
    # Line 8: the connection `A.y -> out` (after the root, `A`, `</ssd:Elements>`, the
    # `<ssd:Connections>` line and the connection from `cmd`).
    assert by_code["N502"].span is not None and by_code["N502"].span.line == 8


def test_a_connection_written_end_to_start(tmp_path: FsPath) -> None:
    """`startElement="B" startConnector="u" endElement="A" endConnector="y"` with B.u an
    input and A.y an output is `A.y -> B.u` (pyssp writes such files); one N503 says so."""
    root = system("root", component("A", OUT) + component("B", IN), connection("B", "u", "A", "y"))
    s = read(tmp_path, ssd(root))
    assert flows(s) == ["A.y -> B.u"]
    assert codes(s) == ["N503"]
    assert "1 connection(s) are written from destination to source" in s.warnings[0].message


def test_reversed_through_a_nested_system_both_ways(tmp_path: FsPath) -> None:
    """Every one of the four connections written end to start, in and out of `Sub`."""
    inner = connection("B", "u", None, "u") + connection(None, "v", "B", "y")
    root = system(
        "root",
        component("src", OUT) + _sub(inner) + component("dst", IN),
        connection("Sub", "u", "src", "y") + connection("dst", "u", "Sub", "v"),
    )
    s = read(tmp_path, ssd(root))
    assert sorted(flows(s)) == ['"Sub.B".y -> dst.u', 'src.y -> "Sub.B".u']
    assert codes(s) == ["N503"]
    assert s.warnings[0].message.startswith("4 connection(s)")


def test_a_feed_through_system(tmp_path: FsPath) -> None:
    """`Pass` wires its input straight to its output, no component inside: `src.y -> dst.u`
    (the table's "System input -> System output")."""
    pass_through = system(
        "Pass",
        "",
        connection(None, "i", None, "o"),
        connector("i", "input") + connector("o", "output"),
    )
    root = system(
        "root",
        component("src", OUT) + pass_through + component("dst", IN),
        connection("src", "y", "Pass", "i") + connection("Pass", "o", "dst", "u"),
    )
    assert flows(read(tmp_path, ssd(root))) == ["src.y -> dst.u"]


def test_fan_out_through_a_system_input(tmp_path: FsPath) -> None:
    """`src.y` feeds `Sub.u`, which feeds `B1.u` and `B2.u`, and feeds `dst.u` directly."""
    inner = connection(None, "u", "B1", "u") + connection(None, "u", "B2", "u")
    root = system(
        "root",
        component("src", OUT)
        + _sub(inner, component("B1", IN) + component("B2", IN))
        + component("dst", IN),
        connection("src", "y", "Sub", "u") + connection("src", "y", "dst", "u"),
    )
    s = read(tmp_path, ssd(root))
    assert flows(s) == ['src.y -> "Sub.B1".u', 'src.y -> "Sub.B2".u', "src.y -> dst.u"]


def test_fan_in_is_refused(tmp_path: FsPath) -> None:
    """Two sources into one input, one of them through `Sub`'s output: E206, located."""
    inner = connection("B", "y", None, "v")
    root = system(
        "root",
        component("src", OUT) + _sub(inner) + component("dst", IN),
        connection("src", "y", "dst", "u") + connection("Sub", "v", "dst", "u"),
    )
    with pytest.raises(LoadError) as exc:
        read(tmp_path, ssd(root))
    assert [d.code for d in exc.value.diagnostics] == ["E206"]


def test_a_calculated_parameter_is_a_source(tmp_path: FsPath) -> None:
    """`A.gain` (calculatedParameter) -> `B.u` (input) is a dataflow (the masters transfer
    it); the port is an output of `A`. `A.gain -> C.k` (parameter) acts at
    initialisation only: listed, not a dataflow, not an error."""
    root = system(
        "root",
        component("A", connector("gain", "calculatedParameter"))
        + component("B", IN)
        + component("C", connector("k", "parameter")),
        connection("A", "gain", "B", "u") + connection("A", "gain", "C", "k"),
    )
    s = read(tmp_path, ssd(root))
    assert flows(s) == ["A.gain -> B.u"]
    a = s.component("A")
    assert a is not None and [p.name for p in a.outputs] == ["gain"]
    assert any("parameter connection `A.gain -> C.k`" in item for item in s.ignored)
    assert codes(s) == []


def test_system_parameters_are_listed_and_ignored(tmp_path: FsPath) -> None:
    """The root's parameter `g` sets `A.g` (parameter) and `A.u` (input), the table's
    "System parameter -> Element parameter / input": initialisation only. `A.u` is then
    unconnected to a model, which the W404 says."""
    root = system(
        "root",
        component("A", connector("g", "parameter"), IN),
        connection(None, "g", "A", "g") + connection("", "g", "A", "u"),
        connector("g", "parameter"),
    )
    s = read(tmp_path, ssd(root))
    assert flows(s) == []
    assert sum("parameter connection" in item for item in s.ignored) == 2
    (w,) = s.warnings
    assert w.code == "W404" and "a parameter connection sets it" in w.message


def test_parameter_connectors_of_an_fmu(tmp_path: FsPath) -> None:
    """A component declares no connectors; its FMU has `k` as a parameter: a connection to
    it is a parameter connection (listed), not "no such connector"."""
    from tests.xmlconfigs import fmu

    (tmp_path / "B.fmu").write_bytes(fmu({"k": "parameter", "u": "input"}))
    root = system(
        "root",
        component("A", connector("k", "calculatedParameter"), OUT) + component("B"),
        connection("A", "k", "B", "k") + connection("A", "y", "B", "u"),
    )
    s = read(tmp_path, ssd(root))
    assert flows(s) == ["A.y -> B.u"]
    assert any("parameter connection `A.k -> B.k`" in item for item in s.ignored)


def test_inout_is_read_by_the_table_with_a_warning(tmp_path: FsPath) -> None:
    """`A.io` (inout) -> `B.u` (input): the table's "Element inout -> Element input"; inout
    is meant for signal dictionaries, so a W402 says how it is read."""
    root = system(
        "root",
        component("A", connector("io", "inout")) + component("B", IN),
        connection("B", "u", "A", "io"),
    )
    s = read(tmp_path, ssd(root))
    assert flows(s) == ["A.io -> B.u"]
    assert sorted(codes(s)) == ["N503", "W402"]


def test_an_unconnected_nested_output_is_a_note(tmp_path: FsPath) -> None:
    """Inside `Sub`, `B.y -> Sub.v`, which nothing outside reads: a located N502, no
    dataflow (and `dst.u` is unconnected: W404)."""
    root = system("root", _sub(connection("B", "y", None, "v")) + component("dst", IN))
    s = read(tmp_path, ssd(root))
    assert flows(s) == []
    note = next(d for d in s.warnings if d.code == "N502")
    assert "connector `v` of system `Sub`" in note.message
    assert note.span is not None and note.span.line == 8  # `B.y -> v`, inside `Sub`
    assert sorted(codes(s)) == ["N502", "W404", "W404"]  # Sub.B.u and dst.u


def test_a_reversed_connection_starting_at_a_system_connector_is_not_dropped(
    tmp_path: FsPath,
) -> None:
    """`startConnector="out" endElement="A" endConnector="y"` (the root's output written as
    the start): read as `A.y -> out`, reported (N502, N503), never silently dropped."""
    root = system(
        "root", component("A", OUT), connection(None, "out", "A", "y"), connector("out", "output")
    )
    s = read(tmp_path, ssd(root))
    assert flows(s) == []
    assert sorted(codes(s)) == ["N502", "N503"]


def test_two_outputs_are_not_an_allowed_connection(tmp_path: FsPath) -> None:
    root = system("root", component("A", OUT) + component("B", OUT), connection("A", "y", "B", "y"))
    with pytest.raises(LoadError) as exc:
        read(tmp_path, ssd(root))
    (d,) = exc.value.diagnostics
    assert d.code == "E204" and d.span is not None and d.span.line == 8
    assert "joins the output `A.y` and the output `B.y`" in d.message


def test_unknown_element_and_connector_are_located(tmp_path: FsPath) -> None:
    root = system(
        "root",
        component("A", OUT) + _sub(""),
        connection("A", "y", "Nowhere", "u") + connection("A", "y", "Sub", "w"),
    )
    with pytest.raises(LoadError) as exc:
        read(tmp_path, ssd(root))
    got = [(d.code, d.span.line if d.span else 0) for d in exc.value.diagnostics]
    assert got == [("E201", 11), ("E202", 12)]  # the two connections
    assert "system `Sub` has no connector `w`" in exc.value.diagnostics[1].message


def test_undeclared_kinds_follow_the_written_order(tmp_path: FsPath) -> None:
    """Neither component declares connectors and no FMU is present: the connection is read
    as written, start to end, and a note says so."""
    root = system("root", component("A") + component("B"), connection("A", "y", "B", "u"))
    s = read(tmp_path, ssd(root))
    assert flows(s) == ["A.y -> B.u"]
    assert codes(s) == ["N503"]
    assert "read as written" in s.warnings[0].message


def test_one_known_end_decides(tmp_path: FsPath) -> None:
    """`B` declares `u` an input, `A` declares nothing: `B.u` written as the start is still
    the destination, and `A.y` is inferred as an output."""
    root = system("root", component("A") + component("B", IN), connection("B", "u", "A", "y"))
    s = read(tmp_path, ssd(root))
    assert flows(s) == ["A.y -> B.u"]
    assert codes(s) == ["N503"]  # written end to start


def test_ssp_2_reads_alike(tmp_path: FsPath) -> None:
    """SSP 2.0 keeps the SSP 1 namespaces; only `version` differs."""
    root = system("root", component("A", OUT) + component("B", IN), connection("A", "y", "B", "u"))
    assert flows(read(tmp_path, ssd(root, version="2.0"))) == ["A.y -> B.u"]
