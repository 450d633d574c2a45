"""Tests for sla_sea.loader: the YAML contract of the model and mapping files."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path as FsPath

import pytest
import yaml

from sla_sea.codes import CODES
from sla_sea.diagnostics import Diagnostic, LoadError
from sla_sea.loader import (
    LoadLimits,
    load_sea,
    load_sea_text,
    load_sla,
    load_sla_text,
    parse_path,
)
from sla_sea.model import CoincidenceConstraint, LatencyConstraint, Sla
from sla_sea.source import Span

ROOT = FsPath(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
SCHEMAS = ROOT / "src" / "sla_sea" / "schemas"
MODEL = "m.yaml"
MAPPING = "s.yaml"

FIG9 = """\
sla: fig9
time_unit: ms
models:
  A: {period: 10, outputs: [t]}
  B: {period: 10, outputs: [t]}
  C: {period: 10, inputs: [a, b], outputs: [diff]}
dataflows:
  - A.t -> C.a
  - B.t -> C.b
"""

#: Two dataflows from `com` to `mon`, so hops between them are ambiguous.
TWIN = """\
sla: twin
time_unit: ms
models:
  sensor: {period: 10, outputs: [h]}
  com: {period: 10, inputs: [h], outputs: [delta_e_c, flag]}
  mon: {period: 10, inputs: [h, delta_e_c_monitored, flag_in], outputs: [ok]}
  law: {period: 10, inputs: [ok]}
dataflows:
  - sensor.h -> com.h
  - sensor.h -> mon.h
  - com.delta_e_c -> mon.delta_e_c_monitored
  - com.flag -> mon.flag_in
  - mon.ok -> law.ok
"""


def errors(text: str) -> tuple[Diagnostic, ...]:
    with pytest.raises(LoadError) as info:
        load_sla_text(text, MODEL)
    return info.value.diagnostics


def sea_errors(text: str, model: str = FIG9) -> tuple[Diagnostic, ...]:
    sla = load_sla_text(model, MODEL)
    with pytest.raises(LoadError) as info:
        load_sea_text(text, sla, MAPPING)
    return info.value.diagnostics


def only(diagnostics: tuple[Diagnostic, ...], code: str) -> Diagnostic:
    found = [d for d in diagnostics if d.code == code]
    assert len(found) == 1, "\n".join(str(d) for d in diagnostics)
    return found[0]


def at(text: str, needle: str, nth: int = 1) -> tuple[int, int]:
    """1-based (line, column) of the nth occurrence of needle in text."""
    pos = -1
    for _ in range(nth):
        pos = text.index(needle, pos + 1)
    return text.count("\n", 0, pos) + 1, pos - (text.rfind("\n", 0, pos) + 1) + 1


def where(d: Diagnostic) -> tuple[str, int, int]:
    assert d.span is not None
    return d.span.file, d.span.line, d.span.column


def with_constraints(body: str, model: str = FIG9) -> str:
    return model + "constraints:\n" + body


class TestFig9:
    """The paper's Fig. 9 example loads with the expected structure."""

    def test_model(self) -> None:
        """Three models, two dataflows and the two named constraints."""
        sla = load_sla(EXAMPLES / "fig9" / "model.yaml")
        assert sla.name == "fig9"
        assert sla.time_unit == "ms"
        assert sla.model_names == ("A", "B", "C")
        assert sla.model("C").input_names == ("a", "b")
        assert sla.model("C").output_names == ("diff",)
        assert [d.label for d in sla.dataflows] == ["A.t -> C.a", "B.t -> C.b"]
        coincidence, latency = sla.constraints
        assert isinstance(coincidence, CoincidenceConstraint)
        assert coincidence.name == "c-coincident"
        assert coincidence.consumer == "C"
        assert [p.label for p in coincidence.paths] == ["A -> C", "B -> C"]
        assert isinstance(latency, LatencyConstraint)
        assert (latency.name, latency.min, latency.max) == ("age", None, 10)

    def test_path_hops_are_the_sla_dataflows(self) -> None:
        """Path hops are the very Dataflow objects of `Sla.dataflows`."""
        sla = load_sla(EXAMPLES / "fig9" / "model.yaml")
        coincidence = sla.constraints[0]
        assert isinstance(coincidence, CoincidenceConstraint)
        assert coincidence.paths[0].hops[0] is sla.dataflows[0]
        assert coincidence.paths[1].hops[0] is sla.dataflows[1]

    def test_spans_name_the_file_as_given(self) -> None:
        """Spans carry the path string exactly as the caller wrote it."""
        path = os.path.relpath(EXAMPLES / "fig9" / "model.yaml")
        sla = load_sla(path)
        assert sla.file == path
        assert sla.model("A").span == Span(path, 9, 3, 9, 4)

    @pytest.mark.parametrize(
        ("mapping", "expected"),
        [("partition-1.yaml", (("A", "B"), ("C",))), ("partition-2.yaml", (("A", "C"), ("B",)))],
    )
    def test_partitions(self, mapping: str, expected: tuple[tuple[str, ...], ...]) -> None:
        """Both partitions map every model once, with the gcd timestep 10."""
        sla = load_sla(EXAMPLES / "fig9" / "model.yaml")
        sea = load_sea(EXAMPLES / "fig9" / mapping, sla)
        assert tuple(p.order for p in sea.processors) == expected
        assert [p.name for p in sea.processors] == ["lp1", "lp2"]
        assert all(p.timestep == 10 and not p.timestep_given for p in sea.processors)
        lp1 = sea.processors[0]
        assert lp1.span is not None and lp1.span.line == 6
        assert [s.column for s in lp1.entry_spans if s is not None] == [9, 12]


class TestReadingFiles:
    """Unreadable files give one E100 diagnostic at 1:1, never a traceback."""

    def test_missing_file(self, tmp_path: FsPath) -> None:
        """A missing file is named as given."""
        path = str(tmp_path / "nope.yaml")
        with pytest.raises(LoadError) as info:
            load_sla(path)
        d = only(info.value.diagnostics, "E100")
        assert where(d) == (path, 1, 1)
        assert d.message == f"cannot read `{path}`: no such file"

    def test_directory(self, tmp_path: FsPath) -> None:
        """A directory is not a model file."""
        with pytest.raises(LoadError) as info:
            load_sla(tmp_path)
        assert "is a directory" in only(info.value.diagnostics, "E100").message

    @pytest.mark.skipif(
        not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root reads every file"
    )
    def test_permission_denied(self, tmp_path: FsPath) -> None:
        """An unreadable file is reported as such."""
        path = tmp_path / "m.yaml"
        path.write_text(FIG9)
        path.chmod(0)
        with pytest.raises(LoadError) as info:
            load_sla(path)
        assert "permission denied" in only(info.value.diagnostics, "E100").message

    def test_not_utf8(self, tmp_path: FsPath) -> None:
        """Latin-1 bytes are reported with their offset and line."""
        path = tmp_path / "m.yaml"
        path.write_bytes(b"sla: x\ndescription: caf\xe9\n")
        with pytest.raises(LoadError) as info:
            load_sla(path)
        d = only(info.value.diagnostics, "E100")
        assert where(d) == (str(path), 1, 1)
        assert "not UTF-8 text: byte 0xe9 at offset 23 (line 2)" in d.message

    def test_utf16(self, tmp_path: FsPath) -> None:
        """A UTF-16 file gets a hint to save it as UTF-8."""
        path = tmp_path / "m.yaml"
        path.write_bytes(FIG9.encode("utf-16"))
        with pytest.raises(LoadError) as info:
            load_sla(path)
        assert "UTF-16" in (only(info.value.diagnostics, "E100").help or "")

    def test_binary_garbage(self, tmp_path: FsPath) -> None:
        """Random bytes give diagnostics, not a crash."""
        path = tmp_path / "m.yaml"
        path.write_bytes(bytes(range(256)) * 4)
        with pytest.raises(LoadError) as info:
            load_sla(path)
        assert info.value.diagnostics[0].code == "E100"

    def test_binary_but_valid_utf8(self) -> None:
        """Control characters are reported as a likely binary file."""
        d = only(errors("\x00\x01\x02binary"), "E101")
        assert where(d) == (MODEL, 1, 1)
        assert "control character" in d.message

    def test_size_limit_file(self, tmp_path: FsPath) -> None:
        """A file over max_bytes is refused before it is parsed."""
        path = tmp_path / "m.yaml"
        path.write_text(FIG9)
        with pytest.raises(LoadError) as info:
            load_sla(path, limits=LoadLimits(max_bytes=50))
        d = only(info.value.diagnostics, "E107")
        assert "larger than the limit of 50 bytes" in d.message

    def test_size_limit_text(self) -> None:
        """The text API applies the same size limit."""
        with pytest.raises(LoadError) as info:
            load_sla_text(FIG9, MODEL, limits=LoadLimits(max_bytes=50))
        assert only(info.value.diagnostics, "E107").code == "E107"

    def test_bom_and_crlf(self, tmp_path: FsPath) -> None:
        """A UTF-8 byte order mark and CRLF line ends are accepted."""
        path = tmp_path / "m.yaml"
        path.write_bytes(b"\xef\xbb\xbf" + FIG9.replace("\n", "\r\n").encode())
        sla = load_sla(path)
        assert sla.model_names == ("A", "B", "C")
        assert sla.model("B").span == Span(str(path), 5, 3, 5, 4)

    @pytest.mark.parametrize("text", ["", "\n\n", "# only a comment\n", "---\n", "\ufeff"])
    def test_empty_file(self, text: str) -> None:
        """An empty file says so and shows a minimal document."""
        d = only(errors(text), "E111")
        assert where(d) == (MODEL, 1, 1)
        assert d.message == "file is empty"
        assert d.help is not None and "`sla: example`" in d.help

    def test_empty_mapping_file(self) -> None:
        """An empty mapping file shows a minimal mapping."""
        d = only(sea_errors(""), "E111")
        assert d.help is not None and "`sea: example`" in d.help

    def test_tabs(self) -> None:
        """Tab indentation gives a diagnostic with the fix."""
        d = only(errors("sla: x\nmodels:\n\tA: {period: 1}\n"), "E101")
        assert where(d) == (MODEL, 3, 1)
        assert d.help == "YAML forbids tabs for indentation; use spaces"

    def test_syntax_error(self) -> None:
        """A YAML syntax error is reported at its position."""
        d = only(errors("sla: x\nmodels: [a, b\n"), "E101")
        assert where(d) == (MODEL, 3, 1)

    def test_root_not_a_mapping(self) -> None:
        """A list at the top is a type error."""
        d = only(errors("- a\n"), "E104")
        assert "must be a mapping" in d.message

    def test_python_tag_refused(self) -> None:
        """`!!python/object/apply` in a model file is refused."""
        text = "sla: !!python/object/apply:os.system ['true']\ntime_unit: ms\n"
        d = only(errors(text), "E110")
        assert where(d) == (MODEL, 1, 6)
        assert "`!!python/object/apply:os.system` is not allowed" in d.message

    @pytest.mark.timeout(30)
    def test_alias_bomb(self) -> None:
        """A billion-laughs model file is refused, not expanded (a hang fails the timeout)."""
        lines = ["sla: x", "time_unit: ms", "l0: &l0 [a, a, a, a, a, a, a, a, a, a]"]
        lines += [f"l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 10)}]" for i in range(1, 9)]
        d = only(errors("\n".join(lines) + "\n"), "E108")
        assert "alias expansion" in d.message

    def test_deep_nesting(self) -> None:
        """Deep nesting is refused at the configured depth."""
        text = "sla: x\ndescription: " + "[" * 30 + "]" * 30 + "\n"
        with pytest.raises(LoadError) as info:
            load_sla_text(text, MODEL, limits=LoadLimits(max_depth=20))
        d = only(info.value.diagnostics, "E109")
        assert "more than 20 levels" in d.message

    def test_two_documents(self) -> None:
        """A second document is an error."""
        d = only(errors(FIG9 + "---\nsla: y\n"), "E112")
        assert where(d) == (MODEL, 10, 1)


class TestTopLevel:
    """The model file's top-level keys."""

    def test_missing_keys(self) -> None:
        """Each missing required key is reported with an example."""
        diagnostics = errors("description: nothing else\n")
        missing = sorted(d.message for d in diagnostics if d.code == "E105")
        assert missing == [
            "the model file is missing `models`",
            "the model file is missing `sla`",
            "the model file is missing `time_unit`",
        ]
        assert all(where(d) == (MODEL, 1, 1) for d in diagnostics)

    def test_unknown_key_suggests(self) -> None:
        """A misspelt top-level key gets a did-you-mean."""
        text = FIG9 + "dataflow: []\n"
        d = only(errors(text), "E103")
        assert where(d) == (MODEL, *at(text, "dataflow:"))
        assert d.message == "unknown key `dataflow` in the model file"
        assert d.help == "did you mean `dataflows`?"

    def test_mapping_file_given_as_model(self) -> None:
        """A mapping file loaded as a model says what it looks like."""
        diagnostics = errors("sea: x\nprocessors: {lp: [A]}\n")
        unknown = [d for d in diagnostics if d.code == "E103"]
        assert [d.message for d in unknown] == [
            "unknown key `sea` in the model file",
            "unknown key `processors` in the model file",
        ]
        assert all("mapping (SEA) file" in (d.help or "") for d in unknown)

    @pytest.mark.parametrize(
        ("unit", "hint"), [("msec", "did you mean `ms`?"), ("seconds", "did you mean `s`?")]
    )
    def test_invalid_time_unit(self, unit: str, hint: str) -> None:
        """An unknown time unit is reported with a suggestion."""
        text = FIG9.replace("time_unit: ms", f"time_unit: {unit}")
        d = only(errors(text), "E106")
        assert where(d) == (MODEL, 2, 12)
        assert d.message == f"unknown time unit `{unit}`"
        assert d.help is not None and d.help.startswith(hint)

    def test_name_must_be_a_string(self) -> None:
        """`sla: 42` is a type error with a quoting hint."""
        d = only(errors(FIG9.replace("sla: fig9", "sla: 42")), "E104")
        assert where(d) == (MODEL, 1, 6)
        assert d.help == "quote it to make it a string: `'42'`"

    def test_models_must_be_a_mapping(self) -> None:
        """A list of models is a type error."""
        text = "sla: x\ntime_unit: ms\nmodels: [A, B]\n"
        d = only(errors(text), "E104")
        assert where(d) == (MODEL, 3, 9)
        assert d.message == "`models` must be a mapping, not a list"

    def test_no_models(self) -> None:
        """`models: {}` declares nothing, which is an error."""
        d = only(errors("sla: x\ntime_unit: ms\nmodels: {}\n"), "E106")
        assert d.message == "`models` declares no model"


class TestModels:
    """Model definitions: periods, offsets, ports, metadata."""

    def model(self, body: str, name: str = "A") -> str:
        return f"sla: x\ntime_unit: ms\nmodels:\n  {name}: {body}\n"

    def test_unknown_key_suggests(self) -> None:
        """`peroid` is reported with "did you mean `period`?"; `period` missing is its note."""
        text = self.model("{peroid: 10}")
        diagnostics = errors(text)
        d = only(diagnostics, "E103")
        assert where(d) == (MODEL, *at(text, "peroid"))
        assert d.message == "unknown key `peroid` in model `A`"
        assert d.help == "did you mean `period`?"
        assert d.notes == ("model `A` is missing `period`, which is required",)
        assert [x.code for x in diagnostics] == ["E103"]

    def test_bool_period(self) -> None:
        """`period: true` is an error although bool is an int subclass."""
        text = self.model("{period: true}")
        d = only(errors(text), "E104")
        assert where(d) == (MODEL, *at(text, "true"))
        assert (
            d.message == "`period` of `A` must be an integer number of `ms`, not the boolean `true`"
        )

    def test_integral_float_period(self) -> None:
        """`period: 10.0` is refused with the hint to write 10."""
        d = only(errors(self.model("{period: 10.0}")), "E104")
        assert d.message == "`period` of `A` must be an integer number of `ms`, got `10.0`"
        assert d.help == "times are integers in the time unit `ms`; write period: 10"

    def test_fractional_period(self) -> None:
        """`period: 2.5` suggests a finer time unit with the converted value."""
        d = only(errors(self.model("{period: 2.5}")), "E104")
        assert d.help == (
            "times are integers in the time unit `ms`; use a finer time_unit: 2.5 ms is 2500 us"
        )

    def test_quoted_number(self) -> None:
        """A quoted number is a string, with the hint to remove the quotes."""
        d = only(errors(self.model('{period: "10"}')), "E104")
        assert "not the string `10`" in d.message
        assert d.help == "remove the quotes: `period: 10`"

    def test_word_period(self) -> None:
        """A word where a number is expected is a type error."""
        d = only(errors(self.model("{period: ten}")), "E104")
        assert (
            d.message == "`period` of `A` must be an integer number of `ms`, not the string `ten`"
        )

    def test_exponent_without_dot(self) -> None:
        """`1e3` is a string in YAML 1.1; the hint says to write 1000."""
        d = only(errors(self.model("{period: 1e3}")), "E104")
        assert d.help is not None and d.help.endswith("write 1000")

    def test_octal_looking_period(self) -> None:
        """`010` would silently be 8; it is refused."""
        text = self.model("{period: 010}")
        d = only(errors(text), "E104")
        assert where(d) == (MODEL, *at(text, "010"))
        assert d.message == "`010` is read as the octal number 8 by YAML 1.1"

    def test_sexagesimal_period(self) -> None:
        """`1:30` would silently be 90; it is refused."""
        d = only(errors(self.model("{period: 1:30}")), "E104")
        assert d.message == "`1:30` is read as the base-60 number 90 by YAML 1.1"

    @pytest.mark.parametrize("period", ["0", "-5"])
    def test_non_positive_period(self, period: str) -> None:
        """Zero and negative periods are out of range."""
        text = self.model(f"{{period: {period}}}")
        d = only(errors(text), "E106")
        assert where(d) == (MODEL, *at(text, period + "}"))
        assert d.message == f"`period` of `A` must be positive, got {period}"

    def test_null_period(self) -> None:
        """An empty value is "nothing", not zero."""
        d = only(errors(self.model("{period: }")), "E104")
        assert "not nothing (null)" in d.message

    def test_offset_not_below_period(self) -> None:
        """`offset: 10` with `period: 10` is out of range, pointing at the period too."""
        text = self.model("{period: 10, offset: 10}")
        d = only(errors(text), "E106")
        assert where(d) == (MODEL, *at(text, "10}"))
        assert d.message == "`offset` 10 of `A` is not below its period 10"
        assert d.help == "use an offset from 0 to 9"
        assert d.secondary[0].span.column == at(text, "10,")[1]

    def test_negative_offset(self) -> None:
        """A negative offset is out of range."""
        d = only(errors(self.model("{period: 10, offset: -1}")), "E106")
        assert d.message == "`offset` of `A` must be at least 0, got -1"

    def test_empty_definition(self) -> None:
        """`A:` with no value asks for a period."""
        text = "sla: x\ntime_unit: ms\nmodels:\n  A:\n"
        d = only(errors(text), "E105")
        assert where(d) == (MODEL, 4, 3)
        assert d.message == "model `A` has no definition"

    def test_definition_not_a_mapping(self) -> None:
        """A model given as a list is a type error."""
        d = only(errors(self.model("[10]")), "E104")
        assert d.message == "model `A` must be a mapping, not a list"

    def test_any_text_is_a_model_name(self) -> None:
        """`vz-filter`, `DP Controller` and `Sub.C` are names, as a configuration may spell
        them; a path writes them in double quotes, and unquoted is E203 with the fix."""
        text = (
            "sla: x\ntime_unit: ms\nmodels:\n  vz-filter: {period: 10, outputs: [y]}\n"
            "  'DP Controller': {period: 10, inputs: ['p.e']}\n"
            "dataflows: ['\"vz-filter\".y -> \"DP Controller\".\"p.e\"']\n"
        )
        sla = load_sla_text(text, MODEL)
        assert sla.model_names == ("vz-filter", "DP Controller")
        assert [d.label for d in sla.dataflows] == ['"vz-filter".y -> "DP Controller"."p.e"']
        bad = text.replace('"vz-filter".y', "vz-filter.y")
        d = only(errors(bad), "E203")
        assert d.message == '`vz-filter.y -> "DP Controller"."p.e"` is not a dataflow'
        assert d.help == (
            'a name that is not an identifier is written in double quotes: `"vz-filter".y`'
        )

    def test_empty_model_name(self) -> None:
        """An empty name is refused: nothing could name the model."""
        text = self.model("{period: 10}", name="''")
        d = only(errors(text), "E113")
        assert where(d) == (MODEL, 4, 3)
        assert d.message == "model name is empty"

    def test_yaml11_boolean_name(self) -> None:
        """A model called `on` must be quoted: YAML 1.1 reads it as a boolean."""
        d = only(errors(self.model("{period: 10}", name="on")), "E104")
        assert d.message == "model name `on` is read as the boolean `on` by YAML"
        assert d.help == "quote the name: `'on'`"

    def test_quoted_yaml11_name_is_fine(self) -> None:
        """`'on'` is a valid model name."""
        sla = load_sla_text(self.model("{period: 10}", name="'on'"), MODEL)
        assert sla.model_names == ("on",)

    def test_duplicate_model(self) -> None:
        """A model declared twice is a duplicate key, labelled at the first."""
        text = FIG9.replace("  C:", "  A: {period: 5}\n  C:")
        d = only(errors(text), "E102")
        assert where(d) == (MODEL, 6, 3)
        assert d.message == "duplicate key `A`"
        assert d.secondary[0].span.line == 4

    def test_port_declared_twice(self) -> None:
        """A port listed twice among the inputs is reported at the second."""
        text = self.model("{period: 10, inputs: [a, b, a]}")
        d = only(errors(text), "E205")
        assert where(d) == (MODEL, *at(text, "a]"))
        assert d.message == "port `a` is declared twice in `A`"
        assert d.secondary[0].text == "declared as an input here"

    def test_port_both_input_and_output(self) -> None:
        """A port cannot be both an input and an output."""
        text = self.model("{period: 10, inputs: [x], outputs: [x]}")
        d = only(errors(text), "E205")
        assert where(d) == (MODEL, *at(text, "x]", 2))
        assert d.message == "port `x` of `A` is both an input and an output"

    def test_invalid_port_name(self) -> None:
        """A port name with a line break or a control character is refused: no report shows
        it on a line; a number is a number to YAML until quoted."""
        d = only(errors(self.model('{period: 10, outputs: ["a\\nb"]}')), "E113")
        assert d.message == "port name contains the character U+000A, which no report can show"
        d = only(errors(self.model("{period: 10, outputs: [12]}")), "E104")
        assert d.message == "port name `12` is read as the integer `12` by YAML"
        assert d.help == "quote the name: `'12'`"
        sla = load_sla_text(self.model("{period: 10, outputs: [1st, '12']}"), MODEL)
        assert sla.model("A").output_names == ("1st", "12")

    def test_ports_must_be_a_list(self) -> None:
        """`outputs: t` is a type error with the list form as fix."""
        d = only(errors(self.model("{period: 10, outputs: t}")), "E104")
        assert d.message == "`outputs` of `A` must be a list, not the string `t`"
        assert d.help == "write it as `outputs: [t]`"

    def test_metadata(self) -> None:
        """Cost, kind, description and initial values are kept."""
        text = self.model(
            "{period: 10, offset: 5, outputs: [t, v, w], cost: 2, kind: discrete,"
            " description: hi, initial: {t: 1, v: [0, 1.5], w: false}}"
        )
        model = load_sla_text(text, MODEL).model("A")
        assert (model.offset, model.cost, model.kind, model.description) == (
            5,
            2.0,
            "discrete",
            "hi",
        )
        assert dict(model.initial) == {"t": 1, "v": (0.0, 1.5), "w": False}

    def test_unknown_kind(self) -> None:
        """An unknown kind gets a did-you-mean."""
        d = only(errors(self.model("{period: 10, kind: continous}")), "E106")
        assert d.help == "did you mean `continuous`?"

    def test_negative_cost(self) -> None:
        """A negative cost is out of range."""
        d = only(errors(self.model("{period: 10, cost: -1}")), "E106")
        assert "must be a finite number >= 0" in d.message

    def test_bool_cost(self) -> None:
        """A boolean is not a cost."""
        d = only(errors(self.model("{period: 10, cost: yes}")), "E104")
        assert d.message == "`cost` of `A` must be a number, not the boolean `yes`"

    def test_initial_key_not_an_output(self) -> None:
        """`initial` keys are output ports: an unknown one gets a suggestion."""
        text = self.model("{period: 10, outputs: [speed], initial: {sped: 0}}")
        d = only(errors(text), "E202")
        assert where(d) == (MODEL, *at(text, "sped"))
        assert d.message == "model `A` has no output port `sped`"
        assert d.help == "did you mean `speed`?"

    def test_initial_key_is_an_input(self) -> None:
        """An input port in `initial` is explained."""
        d = only(errors(self.model("{period: 10, inputs: [a], initial: {a: 0}}")), "E202")
        assert d.message == "`a` is an input port of `A`"

    def test_initial_value_type(self) -> None:
        """An initial value must be a number, a boolean or a list of numbers."""
        text = self.model("{period: 10, outputs: [t], initial: {t: hello}}")
        d = only(errors(text), "E216")
        assert where(d) == (MODEL, *at(text, "hello"))
        assert "not the string `hello`" in d.message

    def test_merge_keys_share_defaults(self) -> None:
        """Models can share settings through a YAML merge key."""
        text = (
            "sla: x\ntime_unit: ms\n"
            "models:\n"
            "  A: &base {period: 20, offset: 5, outputs: [t]}\n"
            "  B: {<<: *base, offset: 0}\n"
        )
        sla = load_sla_text(text, MODEL)
        assert (sla.model("B").period, sla.model("B").offset) == (20, 0)
        assert sla.model("B").output_names == ("t",)


class TestDataflows:
    """Dataflow strings and their references."""

    def test_bad_syntax(self) -> None:
        """A string without `->` is not a dataflow."""
        text = FIG9 + "  - A.t to C.a\n"
        d = only(errors(text), "E203")
        assert where(d) == (MODEL, 10, 5)
        assert d.message == "`A.t to C.a` is not a dataflow"
        assert d.help == "write `producer.port -> consumer.port`"

    def test_flexible_whitespace(self) -> None:
        """Whitespace around `->` is optional."""
        text = FIG9.replace("A.t -> C.a", "A.t->C.a").replace("B.t -> C.b", "B.t   ->   C.b")
        assert [d.label for d in load_sla_text(text, MODEL).dataflows] == [
            "A.t -> C.a",
            "B.t -> C.b",
        ]

    def test_missing_port(self) -> None:
        """`A -> C.b` names no port of `A`; the only output is suggested."""
        text = FIG9.replace("B.t -> C.b", "A -> C.b")
        d = only(errors(text), "E203")
        assert where(d) == (MODEL, 9, 5)
        assert d.help == "name the output port: `A.port`; e.g. `A.t`"

    def test_not_a_string(self) -> None:
        """A mapping item (from `- a: b`) is a type error."""
        d = only(errors(FIG9 + "  - A.t: C.a\n"), "E104")
        assert d.message == "a dataflow must be a string, not a mapping"

    def test_unknown_model_suggests(self) -> None:
        """An unknown producer gets a did-you-mean on model names."""
        model = FIG9.replace("  C:", "  vz_filter: {period: 10, outputs: [vz]}\n  C:")
        text = model + "  - vz_filtre.vz -> C.b\n"
        diagnostics = errors(text.replace("  - B.t -> C.b\n", ""))
        d = only(diagnostics, "E201")
        assert where(d) == (MODEL, 10, 5)
        assert d.message == "unknown model `vz_filtre` in dataflow `vz_filtre.vz -> C.b`"
        assert d.help == "did you mean `vz_filter`?"

    def test_unknown_ports(self) -> None:
        """Unknown ports are reported at the port's own column."""
        text = FIG9 + "  - A.q -> C.zz\n"
        diagnostics = errors(text)
        found = sorted((d for d in diagnostics if d.code == "E202"), key=lambda d: d.sort_key)
        assert [where(d) for d in found] == [(MODEL, 10, 5), (MODEL, 10, 12)]
        assert found[0].message == "model `A` has no output port `q`"
        assert found[1].message == "model `C` has no input port `zz`"
        assert found[1].help == "input ports of `C`: `a`, `b`"

    def test_from_input_port(self) -> None:
        """A dataflow cannot start at an input port."""
        text = FIG9 + "  - C.a -> C.b\n"
        diagnostics = errors(text)
        d = only(diagnostics, "E204")
        assert where(d) == (MODEL, 10, 5)
        assert d.message == "dataflow starts at `C.a`, an input port"

    def test_into_output_port(self) -> None:
        """A dataflow cannot end at an output port."""
        text = FIG9 + "  - A.t -> B.t\n"
        d = only(errors(text), "E204")
        assert where(d) == (MODEL, 10, 12)
        assert d.message == "dataflow ends at `B.t`, an output port"

    def test_input_fed_twice(self) -> None:
        """An input port fed by two dataflows is reported at the second, labelled at the first."""
        text = FIG9 + "  - B.t -> C.a\n"
        d = only(errors(text), "E206")
        assert where(d) == (MODEL, 10, 5)
        assert d.message == "input `C.a` is fed by two dataflows"
        assert d.secondary[0].span.line == 8
        assert d.secondary[0].text == "first declared here"

    def test_dataflow_declared_twice(self) -> None:
        """The same dataflow twice is named as such."""
        d = only(errors(FIG9 + "  - A.t -> C.a\n"), "E206")
        assert d.message == "dataflow `A.t -> C.a` is declared twice"

    def test_cycles_are_allowed(self) -> None:
        """Dataflows may form cycles, including a self-loop."""
        text = (
            "sla: x\ntime_unit: ms\nmodels:\n"
            "  A: {period: 10, inputs: [s, b], outputs: [x]}\n"
            "  B: {period: 10, inputs: [a], outputs: [y]}\n"
            "dataflows: [A.x -> B.a, B.y -> A.b, A.x -> A.s]\n"
        )
        assert len(load_sla_text(text, MODEL).dataflows) == 3


class TestPaths:
    """Path strings and lists, in constraints and through parse_path."""

    def test_ambiguous_hop(self) -> None:
        """Two dataflows between two models make the hop ambiguous, listing both."""
        text = with_constraints("  - latency: sensor -> com -> mon\n    max: 10\n", TWIN)
        d = only(errors(text), "E208")
        assert where(d) == (MODEL, *at(text, "com -> mon"))
        assert d.message == "ambiguous hop `com -> mon`: 2 dataflows"
        assert d.notes == (
            "candidates: `com.delta_e_c -> mon.delta_e_c_monitored`, `com.flag -> mon.flag_in`",
        )
        assert d.help == (
            "write the hop with ports, e.g. `com.delta_e_c -> mon.delta_e_c_monitored`,"
            " or give the path as a list of dataflows"
        )

    def test_port_form_resolves_ambiguity(self) -> None:
        """A middle `com.flag` (an output) selects the outgoing hop."""
        text = with_constraints("  - latency: sensor -> com.flag -> mon\n    max: 10\n", TWIN)
        constraint = load_sla_text(text, MODEL).constraints[0]
        assert isinstance(constraint, LatencyConstraint)
        assert constraint.path.full_label == "sensor.h -> com.h, com.flag -> mon.flag_in"

    def test_input_port_selects_incoming_hop(self) -> None:
        """A middle `mon.delta_e_c_monitored` (an input) selects the incoming hop."""
        text = with_constraints(
            "  - latency: com -> mon.delta_e_c_monitored -> law\n    max: 10\n", TWIN
        )
        constraint = load_sla_text(text, MODEL).constraints[0]
        assert isinstance(constraint, LatencyConstraint)
        assert constraint.path.hops[0].output == "delta_e_c"

    def test_last_step_port(self) -> None:
        """The last step's port names the consumer's input."""
        sla = load_sla_text(TWIN, MODEL)
        path = parse_path("com -> mon.flag_in", sla, Span.point("<--path>"))
        assert path.full_label == "com.flag -> mon.flag_in"

    def test_list_form(self) -> None:
        """A list of dataflows is a path, hop objects shared with the SLA."""
        text = with_constraints("  - latency: [A.t -> C.a]\n    max: 10\n")
        sla = load_sla_text(text, MODEL)
        constraint = sla.constraints[0]
        assert isinstance(constraint, LatencyConstraint)
        assert constraint.path.hops[0] is sla.dataflows[0]

    def test_list_form_unknown_dataflow(self) -> None:
        """A listed dataflow that does not exist gets the closest one."""
        text = with_constraints("  - latency: [A.t -> C.b]\n    max: 10\n")
        d = only(errors(text), "E209")
        assert where(d) == (MODEL, *at(text, "A.t -> C.b"))
        assert d.message == "`A.t -> C.b` is not a dataflow of the model"
        assert d.help == "did you mean `A.t -> C.a`?"

    def test_list_form_broken_chain(self) -> None:
        """Consecutive dataflows must chain."""
        text = with_constraints(
            "  - latency: [sensor.h -> com.h, sensor.h -> mon.h]\n    max: 10\n", TWIN
        )
        d = only(errors(text), "E207")
        assert where(d) == (MODEL, *at(text, "sensor.h -> mon.h", 2))
        assert d.message == (
            "dataflow `sensor.h -> mon.h` does not continue the path, which reaches `com`"
        )

    def test_no_dataflow(self) -> None:
        """A hop with no dataflow lists what the producer feeds."""
        text = with_constraints("  - latency: A -> B\n    max: 10\n")
        d = only(errors(text), "E209")
        assert where(d) == (MODEL, *at(text, "A -> B"))
        assert d.message == "no dataflow from `A` to `B`"
        assert d.help == "`A` feeds `C`"

    def test_no_dataflow_with_port(self) -> None:
        """A hop whose ports match no dataflow lists the dataflows between the models."""
        text = with_constraints("  - latency: A -> C.b\n    max: 10\n")
        d = only(errors(text), "E209")
        assert d.message == "no dataflow from `A` to `C.b`"
        assert d.help == "dataflows from `A` to `C`: `A.t -> C.a`"

    def test_unknown_model_in_path(self) -> None:
        """An unknown model in a path is reported at its step."""
        text = with_constraints("  - latency: A -> Cc\n    max: 10\n")
        d = only(errors(text), "E201")
        assert where(d) == (MODEL, *at(text, "Cc"))
        assert d.help == "did you mean `C`?"

    def test_unknown_port_in_path(self) -> None:
        """An unknown port in a middle step is reported."""
        text = with_constraints("  - latency: sensor -> com.nope -> mon\n    max: 10\n", TWIN)
        d = only(errors(text), "E202")
        assert d.message == "model `com` has no port `nope`"

    def test_path_starting_at_input(self) -> None:
        """A first step naming an input port is refused."""
        text = with_constraints("  - latency: C.a -> C\n    max: 10\n")
        d = only(errors(text), "E204")
        assert d.message == "path starts at `C.a`, an input port"

    def test_single_model(self) -> None:
        """A path of one model is refused."""
        text = with_constraints("  - latency: A\n    max: 10\n")
        d = only(errors(text), "E207")
        assert d.message == "path `A` names a single model"

    def test_bad_step(self) -> None:
        """An empty step is reported at its position."""
        text = with_constraints("  - latency: A -> -> C\n    max: 10\n")
        d = only(errors(text), "E207")
        assert d.message == "invalid path `A -> -> C`: a step is empty"

    def test_visits_twice(self) -> None:
        """A constraint's path may not visit a model twice."""
        model = (
            "sla: x\ntime_unit: ms\nmodels:\n"
            "  A: {period: 10, inputs: [b], outputs: [x]}\n"
            "  B: {period: 10, inputs: [a], outputs: [y]}\n"
            "  C: {period: 10, inputs: [a]}\n"
            "dataflows: [A.x -> B.a, B.y -> A.b, A.x -> C.a]\n"
        )
        text = with_constraints("  - latency: A -> B -> A -> C\n    max: 10\n", model)
        d = only(errors(text), "E207")
        assert where(d) == (MODEL, *at(text, "A -> C"))
        assert d.message == "path visits `A` twice"
        sla = load_sla_text(model, MODEL)
        assert parse_path("A -> B -> A -> C", sla, Span.point("x")).models == (
            "A",
            "B",
            "A",
            "C",
        )
        with pytest.raises(LoadError):
            parse_path("A -> B -> A -> C", sla, Span.point("x"), simple=True)

    def test_parse_path_points_into_the_text(self) -> None:
        """parse_path errors point at the bad step, relative to the given span."""
        sla = load_sla_text(FIG9, MODEL)
        with pytest.raises(LoadError) as info:
            parse_path("A -> Cx", sla, Span.point("<--path>", 1, 1))
        d = only(info.value.diagnostics, "E201")
        assert where(d) == ("<--path>", 1, 6)


class TestConstraints:
    """Latency and coincidence constraints."""

    def test_latency_without_bounds(self) -> None:
        """A latency constraint needs `min` or `max`."""
        text = with_constraints("  - name: age\n    latency: A -> C\n")
        d = only(errors(text), "E210")
        assert where(d) == (MODEL, *at(text, "latency: A"))
        assert d.message == "latency constraint `age` has neither `min` nor `max`"

    def test_min_greater_than_max(self) -> None:
        """`min` > `max` is reported at `min`, labelled at `max`."""
        text = with_constraints("  - latency: A -> C\n    min: 12\n    max: 10\n")
        d = only(errors(text), "E210")
        assert where(d) == (MODEL, *at(text, "12"))
        assert d.message == "`min` of constraint 1 is greater than its `max`: 12 > 10"
        assert d.secondary[0].span.line == at(text, "max: 10")[0]

    def test_float_bound(self) -> None:
        """Latency bounds are integer times too."""
        d = only(errors(with_constraints("  - latency: A -> C\n    max: 2.5\n")), "E104")
        assert d.help is not None and "2500 us" in d.help

    def test_derived_names(self) -> None:
        """Unnamed constraints get readable, unique names."""
        text = with_constraints(
            "  - latency: A -> C\n    max: 10\n"
            "  - coincidence: C\n    paths: [A -> C, B -> C]\n"
            "  - name: latency-A-C-3\n    latency: B -> C\n    max: 5\n"
            "  - latency: A -> C\n    min: 0\n"
        )
        names = [c.name for c in load_sla_text(text, MODEL).constraints]
        assert names == ["latency-A-C-1", "coincidence-C-2", "latency-A-C-3", "latency-A-C-4"]

    def test_duplicate_names(self) -> None:
        """Two constraints with one name are an error, labelled at the first."""
        text = with_constraints(
            "  - name: age\n    latency: A -> C\n    max: 10\n"
            "  - name: age\n    latency: B -> C\n    max: 10\n"
        )
        d = only(errors(text), "E114")
        assert where(d) == (MODEL, *at(text, "age", 2))
        assert d.message == "two constraints are named `age`"
        assert d.secondary[0].span.line == at(text, "age")[0]

    def test_neither_kind(self) -> None:
        """A constraint with neither kind key is reported, and its unknown key too."""
        text = with_constraints("  - name: x\n    latncy: A -> C\n")
        diagnostics = errors(text)
        d = only(diagnostics, "E105")
        assert where(d) == (MODEL, *at(text, "name: x"))
        assert d.message == "constraint `x` has neither `latency` nor `coincidence`"
        assert only(diagnostics, "E103").help == "did you mean `latency`?"

    def test_both_kinds(self) -> None:
        """A constraint cannot be both kinds."""
        text = with_constraints("  - latency: A -> C\n    coincidence: C\n    max: 1\n")
        d = only(errors(text), "E217")
        assert where(d) == (MODEL, *at(text, "coincidence: C"))

    def test_unknown_key_for_kind(self) -> None:
        """Keys of the other kind are unknown, with the kind's own keys suggested."""
        text = with_constraints("  - latency: A -> C\n    max: 1\n    tolerance: 2\n")
        d = only(errors(text), "E103")
        assert d.message == "unknown key `tolerance` in constraint 1"

    def test_coincidence_too_few_paths(self) -> None:
        """A coincidence group needs at least two paths."""
        text = with_constraints("  - coincidence: C\n    paths: [A -> C]\n")
        d = only(errors(text), "E211")
        assert where(d) == (MODEL, *at(text, "[A -> C]"))
        assert d.message == "constraint 1 needs at least 2 paths, got 1"

    def test_coincidence_path_not_ending_at_consumer(self) -> None:
        """Every path of the group ends at the consumer."""
        model = FIG9.replace("outputs: [diff]}", "outputs: [diff]}\n  D: {period: 10, inputs: [x]}")
        text = with_constraints(
            "  - coincidence: C\n    paths: [A -> C, C -> D]\n",
            model + "  - C.diff -> D.x\n",
        )
        d = only(errors(text), "E211")
        assert where(d) == (MODEL, *at(text, "C -> D"))
        assert d.message == ("path `C -> D` ends at `D`, not at the consumer `C` of constraint 1")

    def test_coincidence_path_twice(self) -> None:
        """A path listed twice in a group is reported."""
        text = with_constraints("  - coincidence: C\n    paths: [A -> C, A -> C]\n")
        d = only(errors(text), "E211")
        assert d.message == "path `A -> C` is listed twice in constraint 1"

    def test_paths_and_from(self) -> None:
        """`paths` and `from` are exclusive."""
        text = with_constraints("  - coincidence: C\n    paths: [A -> C, B -> C]\n    from: A\n")
        d = only(errors(text), "E211")
        assert where(d) == (MODEL, *at(text, "from"))
        assert d.message == "constraint 1 gives both `paths` and `from`"

    def test_neither_paths_nor_from(self) -> None:
        """A coincidence group needs `paths` or `from`."""
        text = with_constraints("  - coincidence: C\n")
        d = only(errors(text), "E211")
        assert d.message == "coincidence constraint 1 gives neither `paths` nor `from`"

    def test_inputs_without_from(self) -> None:
        """`inputs` only filters `from`."""
        text = with_constraints(
            "  - coincidence: C\n    paths: [A -> C, B -> C]\n    inputs: [a]\n"
        )
        d = only(errors(text), "E211")
        assert where(d) == (MODEL, *at(text, "inputs: [a]"))

    def test_from_with_inputs(self) -> None:
        """`from` and `inputs` are kept for the analysis to enumerate."""
        text = with_constraints(
            "  - coincidence: C\n    from: A\n    inputs: [a]\n    tolerance: 2\n"
        )
        constraint = load_sla_text(text, MODEL).constraints[0]
        assert isinstance(constraint, CoincidenceConstraint)
        assert (constraint.source, constraint.inputs, constraint.paths) == ("A", ("a",), ())
        assert constraint.tolerance == 2

    def test_inputs_not_an_input_port(self) -> None:
        """`inputs` names input ports of the consumer."""
        text = with_constraints("  - coincidence: C\n    from: A\n    inputs: [diff, zz]\n")
        diagnostics = [d for d in errors(text) if d.code == "E202"]
        assert [d.message for d in diagnostics] == [
            "`diff` is an output port of `C`, not an input",
            "model `C` has no input port `zz`",
        ]
        assert where(diagnostics[0]) == (MODEL, *at(text, "diff, zz"))

    def test_empty_inputs(self) -> None:
        """An empty `inputs` filter would keep no path, so it is refused."""
        text = with_constraints("  - coincidence: C\n    from: A\n    inputs: []\n")
        assert only(errors(text), "E211").message == "`inputs` of constraint 1 lists no input port"

    def test_paths_as_lists_of_dataflows(self) -> None:
        """Each path of a group may be given as a list of dataflows."""
        text = with_constraints("  - coincidence: C\n    paths: [[A.t -> C.a], [B.t -> C.b]]\n")
        constraint = load_sla_text(text, MODEL).constraints[0]
        assert isinstance(constraint, CoincidenceConstraint)
        assert [p.full_label for p in constraint.paths] == ["A.t -> C.a", "B.t -> C.b"]

    def test_from_is_consumer(self) -> None:
        """The source of a `from` group is not the consumer."""
        text = with_constraints("  - coincidence: C\n    from: C\n")
        d = only(errors(text), "E211")
        assert d.message == "`from` of constraint 1 is its consumer `C`"

    def test_from_unknown(self) -> None:
        """An unknown source is reported with a suggestion."""
        d = only(errors(with_constraints("  - coincidence: C\n    from: AA\n")), "E201")
        assert d.help == "did you mean `A`?"

    def test_unknown_consumer(self) -> None:
        """An unknown consumer is reported once, not once per path."""
        text = with_constraints("  - coincidence: Cx\n    paths: [A -> C, B -> C]\n")
        d = only(errors(text), "E201")
        assert where(d) == (MODEL, *at(text, "Cx"))

    def test_negative_tolerance(self) -> None:
        """A negative tolerance is out of range."""
        text = with_constraints("  - coincidence: C\n    from: A\n    tolerance: -1\n")
        assert "must be at least 0" in only(errors(text), "E106").message


class TestCollectAll:
    """Every problem of a file is reported in one LoadError, without cascades."""

    def test_several_errors(self) -> None:
        """Errors in models, dataflows and constraints are all reported, sorted by position."""
        text = (
            "sla: x\ntime_unit: ms\nmodels:\n"
            "  A: {period: 0, outputs: [t]}\n"
            "  B: {peroid: 10, outputs: [t]}\n"
            "  C: {period: 10, inputs: [a, b]}\n"
            "dataflows:\n  - A.t -> C.a\n  - X.t -> C.b\n"
            "constraints:\n  - latency: A -> C\n"
        )
        diagnostics = errors(text)
        # `peroid` explains the missing `period` of B: one E103, no E105.
        assert [d.code for d in diagnostics] == ["E106", "E103", "E201", "E210"]
        lines = [d.span.line for d in diagnostics if d.span is not None]
        assert lines == sorted(lines)

    def test_no_cascade_from_broken_model(self) -> None:
        """References to a model whose definition failed are not reported again."""
        text = (
            "sla: x\ntime_unit: ms\nmodels:\n"
            "  A: {period: 10, outputs: [t]}\n"
            "  B: [oops]\n"
            "  C: {period: 10, inputs: [a, b]}\n"
            "dataflows:\n  - A.t -> C.a\n  - B.t -> C.b\n"
            "constraints:\n  - coincidence: C\n    paths: [A -> C, B -> C]\n"
            "  - latency: B -> C\n    max: 5\n"
        )
        assert [d.code for d in errors(text)] == ["E104"]

    def test_no_cascade_from_broken_dataflow(self) -> None:
        """A path over a dataflow that failed to load is not reported as missing."""
        text = FIG9.replace("B.t -> C.b", "B.x -> C.b") + (
            "constraints:\n  - latency: B -> C\n    max: 5\n"
        )
        assert [d.code for d in errors(text)] == ["E202"]

    def test_no_cascade_from_quoted_name(self) -> None:
        """A model whose name needs quoting is still known to its references."""
        text = FIG9.replace("  B:", "  on:").replace("B.t", "on.t")
        assert [d.code for d in errors(text)] == ["E104"]


class TestMapping:
    """The mapping file (SEA) against its SLA."""

    def test_processor_forms(self) -> None:
        """A processor is a list, or a mapping with `order` and `timestep`."""
        sla = load_sla_text(FIG9, MODEL)
        sea = load_sea_text(
            "sea: s\ndescription: d\nprocessors:\n  lp1: [A, B]\n"
            "  lp2: {order: [C], timestep: 5}\n",
            sla,
            MAPPING,
        )
        lp2 = sea.processor("lp2")
        assert (lp2.order, lp2.timestep, lp2.timestep_given) == (("C",), 5, True)
        assert sea.file == MAPPING
        assert sea.description == "d"
        assert sea.processor_of("B").name == "lp1"
        assert lp2.entry_span("C") == Span(MAPPING, 5, 17, 5, 18)

    def test_default_timestep_uses_offsets(self) -> None:
        """The default timestep is the gcd of periods and non-zero offsets."""
        model = (
            "sla: x\ntime_unit: ms\nmodels:\n"
            "  A: {period: 20}\n  B: {period: 30, offset: 5}\n  C: {period: 40}\n"
        )
        sla = load_sla_text(model, MODEL)
        sea = load_sea_text("sea: s\nprocessors:\n  lp1: [A, B]\n  lp2: [C]\n", sla, MAPPING)
        assert [p.timestep for p in sea.processors] == [5, 40]

    def test_unknown_model_suggests(self) -> None:
        """An unknown model in a processor gets a did-you-mean."""
        text = "sea: s\nprocessors:\n  lp1: [A, B, Cc]\n"
        diagnostics = sea_errors(text)
        d = only(diagnostics, "E201")
        assert where(d) == (MAPPING, 3, 15)
        assert d.message == "unknown model `Cc` on processor `lp1`"
        assert d.help == "did you mean `C`?"

    def test_mapped_twice(self) -> None:
        """A model on two processors is reported at the second, labelled at the first."""
        text = "sea: s\nprocessors:\n  lp1: [A, B]\n  lp2: [C, A]\n"
        d = only(sea_errors(text), "E212")
        assert where(d) == (MAPPING, *at(text, "A]"))
        assert d.message == "model `A` is mapped twice: on `lp1` and also on `lp2`"
        assert d.secondary[0].span == Span(MAPPING, 3, 9, 3, 10)
        assert d.secondary[0].text == "first mapped here"

    def test_listed_twice_on_one_processor(self) -> None:
        """A model listed twice on one processor is reported."""
        d = only(sea_errors("sea: s\nprocessors:\n  lp1: [A, B, C, A]\n"), "E212")
        assert d.message == "model `A` is listed twice on `lp1`"

    def test_unmapped(self) -> None:
        """Unmapped models are listed at the `processors` key."""
        d = only(sea_errors("sea: s\nprocessors:\n  lp1: [A]\n"), "E213")
        assert where(d) == (MAPPING, 2, 1)
        assert d.message == "2 models are not mapped to a processor: `B`, `C`"
        assert d.help == "add them to a processor, e.g. `lp1: [..., B]`"

    def test_timestep_not_dividing(self) -> None:
        """A timestep must divide the periods of its models; the gcd is hinted."""
        text = "sea: s\nprocessors:\n  lp1: [A, B]\n  lp2: {order: [C], timestep: 3}\n"
        d = only(sea_errors(text), "E214")
        assert where(d) == (MAPPING, *at(text, "3}"))
        assert d.message == "timestep 3 of `lp2` does not divide the period 10 of `C`"
        assert d.secondary[0].span.line == 4
        assert d.help is not None and d.help.startswith("use a divisor of 10")

    def test_timestep_not_dividing_offset(self) -> None:
        """A timestep must divide the non-zero offsets too."""
        model = "sla: x\ntime_unit: ms\nmodels:\n  A: {period: 10, offset: 5}\n"
        d = only(
            sea_errors("sea: s\nprocessors:\n  lp1: {order: [A], timestep: 10}\n", model),
            "E214",
        )
        assert d.message == "timestep 10 of `lp1` does not divide the offset 5 of `A`"
        assert d.help is not None and "divisor of 5" in d.help

    def test_timestep_type(self) -> None:
        """A timestep is a positive integer."""
        text = "sea: s\nprocessors:\n  lp1: {order: [A, B, C], timestep: 0}\n"
        assert only(sea_errors(text), "E106").message == (
            "`timestep` of processor `lp1` must be positive, got 0"
        )

    @pytest.mark.parametrize("value", ["", " []", " {order: []}"])
    def test_empty_processor(self, value: str) -> None:
        """A processor that runs no model is an error at its key."""
        text = f"sea: s\nprocessors:\n  lp1: [A, B, C]\n  lp3:{value}\n"
        d = only(sea_errors(text), "E215")
        assert where(d) == (MAPPING, 4, 3)
        assert d.message == "processor `lp3` runs no model"

    def test_missing_and_unknown_keys(self) -> None:
        """The mapping file's own keys are checked."""
        diagnostics = sea_errors("sea: s\nprocesors:\n  lp1: [A, B, C]\n")
        unknown = only(diagnostics, "E103")
        assert unknown.help == "did you mean `processors`?"
        assert unknown.notes == ("the mapping file is missing `processors`, which is required",)
        assert [d.code for d in diagnostics] == ["E103"]

    def test_model_file_given_as_mapping(self) -> None:
        """A model file loaded as a mapping says what it looks like."""
        diagnostics = sea_errors(FIG9)
        assert any("model (SLA) file" in (d.help or "") for d in diagnostics)

    def test_processor_key_unknown(self) -> None:
        """Unknown keys of a processor mapping are reported."""
        text = "sea: s\nprocessors:\n  lp1: {order: [A, B, C], timestpe: 10}\n"
        assert only(sea_errors(text), "E103").help == "did you mean `timestep`?"


class TestCodes:
    """The code registry."""

    def test_names_are_kebab_case(self) -> None:
        """Every code is `E`/`W`/`N` + 3 digits and its name is kebab-case."""
        for code, name in CODES.items():
            assert re.fullmatch(r"[EWN]\d{3}", code)
            assert re.fullmatch(r"[a-z]+(-[a-z0-9]+)*", name)
        assert len(set(CODES.values())) == len(CODES)

    def test_reserved_checker_codes(self) -> None:
        """The checker's codes are reserved."""
        assert CODES["E301"] == "max-latency-exceeded"
        assert CODES["E302"] == "min-latency-not-reached"
        assert CODES["E303"] == "coincidence-violated"
        assert CODES["E304"] == "analysis-limit"
        assert CODES["W401"] == "empty-coincidence-group"

    def test_loader_codes_are_registered(self) -> None:
        """Every code the loader emits is in the registry."""
        package = ROOT / "src" / "sla_sea"
        files = [package / "loader.py", *sorted((package / "loading").glob("*.py"))]
        source = "".join(f.read_text() for f in files)
        used = set(re.findall(r'"([EW]\d{3})"', source))
        assert used
        assert used <= set(CODES)


def _example_documents() -> list[tuple[FsPath, str]]:
    found: list[tuple[FsPath, str]] = []
    for path in sorted(EXAMPLES.rglob("*.yaml")):
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
        if isinstance(data, dict) and "sla" in data:
            found.append((path, "sla"))
        elif isinstance(data, dict) and "sea" in data:
            found.append((path, "sea"))
    return found


class TestSchemas:
    """The JSON Schemas describe the examples (documentation, not the loader's judge)."""

    @pytest.mark.parametrize(
        ("path", "kind"),
        _example_documents(),
        ids=lambda v: str(v.relative_to(EXAMPLES)) if isinstance(v, FsPath) else str(v),
    )
    def test_examples_validate(self, path: FsPath, kind: str) -> None:
        """Every example model and mapping file is valid under its schema."""
        jsonschema = pytest.importorskip("jsonschema")
        schema = json.loads((SCHEMAS / f"{kind}.schema.json").read_text())
        validator = jsonschema.Draft202012Validator(schema)
        problems = [e.message for e in validator.iter_errors(yaml.safe_load(path.read_text()))]
        assert problems == []

    def test_examples_exist(self) -> None:
        """The fig9 files are among the validated examples."""
        names = {str(p.relative_to(EXAMPLES)) for p, _ in _example_documents()}
        assert {"fig9/model.yaml", "fig9/partition-1.yaml", "fig9/partition-2.yaml"} <= names

    def test_schemas_are_valid(self) -> None:
        """Both schemas are valid draft 2020-12 schemas."""
        jsonschema = pytest.importorskip("jsonschema")
        for kind in ("sla", "sea"):
            schema = json.loads((SCHEMAS / f"{kind}.schema.json").read_text())
            jsonschema.Draft202012Validator.check_schema(schema)

    def test_schema_rejects_bad_model(self) -> None:
        """The schema rejects a zero period and an unknown key, like the loader."""
        jsonschema = pytest.importorskip("jsonschema")
        schema = json.loads((SCHEMAS / "sla.schema.json").read_text())
        bad = yaml.safe_load(FIG9.replace("A: {period: 10", "A: {period: 0, peroid: 1"))
        assert not jsonschema.Draft202012Validator(schema).is_valid(bad)


class TestPerformance:
    """Large models load fast: lookups are dicts, never scans."""

    @staticmethod
    def big_model(n: int) -> str:
        lines = ["sla: big", "time_unit: ms", "models:"]
        lines += [
            f"  m{i}: {{period: 10, inputs: [i0, i1, i2, i3], outputs: [o]}}" for i in range(n)
        ]
        lines.append("dataflows:")
        lines += [f"  - m{i}.o -> m{(i + k + 1) % n}.i{k}" for i in range(n) for k in range(4)]
        return "\n".join(lines) + "\n"

    def test_large_model(self) -> None:
        """10,000 models and 40,000 dataflows load completely (timing: benchmarks/)."""
        text = self.big_model(10_000)
        sla: Sla = load_sla_text(text, MODEL)
        assert len(sla.dataflows) == 40_000
        assert sla.feeding("m0", "i3") is not None
