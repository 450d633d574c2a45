"""Causes before consequences: a misspelling is reported, not what it leaves missing.

Each input below has one mistake that the loader used to report twice: the
cause (E201, E102, E103, with its fix) and a consequence the fix removes
(E213, E105), sorted before it. Now the cause alone is an error and the
consequence is a note on it. Unconnected ports are warnings (W407, W408)
that ``--strict`` turns into a failure.
"""

from __future__ import annotations

from pathlib import Path as FsPath

import pytest

from sla_sea import check, load_sea, load_sea_text, load_sla, load_sla_text
from sla_sea.cli import check_main
from sla_sea.diagnostics import Diagnostic, LoadError

FIG9 = """
sla: fig9
time_unit: ms
models:
  A: {period: 10, outputs: [t]}
  B: {period: 10, outputs: [t]}
  controller: {period: 10, inputs: [a, b]}
dataflows: [A.t -> controller.a, B.t -> controller.b]
"""


def mapping_errors(mapping: str) -> tuple[Diagnostic, ...]:
    sla = load_sla_text(FIG9, "model.yaml")
    with pytest.raises(LoadError) as exc:
        load_sea_text(mapping, sla, "mapping.yaml")
    return exc.value.diagnostics


class TestCauseFirst:
    def test_misspelt_model_is_the_error_not_the_unmapped_model(self) -> None:
        (d,) = mapping_errors("sea: s\nprocessors:\n  lp1: [A, controler]\n  lp2: [B]\n")
        assert (d.code, d.message) == ("E201", "unknown model `controler` on processor `lp1`")
        assert d.help == "did you mean `controller`?"
        assert d.notes == ("`controller` is not mapped to a processor",)

    def test_a_model_that_is_really_missing_is_still_reported(self) -> None:
        diags = mapping_errors("sea: s\nprocessors:\n  lp1: [A, controler]\n")
        assert [d.code for d in diags] == ["E213", "E201"]
        assert diags[0].message == "model `B` is not mapped to a processor"

    def test_duplicate_processor_key_explains_the_unmapped_model(self) -> None:
        (d,) = mapping_errors("sea: s\nprocessors:\n  lp1: [A, controller]\n  lp1: [B]\n")
        assert (d.code, d.message) == ("E102", "duplicate key `lp1`")
        assert d.notes == ("only the first value is read: `B` is not mapped to a processor",)

    def test_misspelt_required_key_is_the_error_not_the_missing_key(self) -> None:
        with pytest.raises(LoadError) as exc:
            load_sla_text(FIG9.replace("A: {period: 10", "A: {periode: 10"), "model.yaml")
        (d,) = exc.value.diagnostics
        assert (d.code, d.message) == ("E103", "unknown key `periode` in model `A`")
        assert d.help == "did you mean `period`?"
        assert d.notes == ("model `A` is missing `period`, which is required",)

    def test_a_required_key_missing_without_a_near_miss_is_still_reported(self) -> None:
        with pytest.raises(LoadError) as exc:
            load_sla_text(FIG9.replace("A: {period: 10", "A: {speed: 10"), "model.yaml")
        assert [d.code for d in exc.value.diagnostics] == ["E105", "E103"]


FIG9_FULL = (FsPath(__file__).resolve().parents[1] / "examples/fig9/model.yaml").read_text(
    encoding="utf-8"
)


def model_errors(old: str, new: str) -> tuple[Diagnostic, ...]:
    """The errors of Fig. 9's model with ``old`` replaced by ``new`` (line 14: `A.t -> C.a`)."""
    assert old in FIG9_FULL
    with pytest.raises(LoadError) as exc:
        load_sla_text(FIG9_FULL.replace(old, new), "typo.yaml")
    return exc.value.diagnostics


#: The two constraints of Fig. 9 use the hop `A -> C`, at lines 21 and 24.
BOTH_HOPS = (
    "the hop `A -> C` at line 21 needs this dataflow",
    "the hop `A -> C` at line 24 needs this dataflow",
)


class TestConsequencesAreNotes:
    """One mistake, one error: what it leaves unresolved is a note on it."""

    def test_misspelt_model_in_a_dataflow(self) -> None:
        """`Aa.t -> C.a`: E201 with "did you mean `A`?", and no E209 for the paths `A -> C`."""
        (d,) = model_errors("  - A.t -> C.a", "  - Aa.t -> C.a")
        assert (d.code, d.message) == ("E201", "unknown model `Aa` in dataflow `Aa.t -> C.a`")
        assert d.help == "did you mean `A`?"
        assert d.notes == BOTH_HOPS

    def test_unknown_model_without_a_suggestion(self) -> None:
        """`Zzq.t -> C.a` names no model like `A`, but it is the only dataflow into `C.a`."""
        (d,) = model_errors("  - A.t -> C.a", "  - Zzq.t -> C.a")
        assert (d.code, d.help, d.notes) == ("E201", "declare it under `models`", BOTH_HOPS)

    def test_misspelt_consumer(self) -> None:
        (d,) = model_errors("  - A.t -> C.a", "  - A.t -> Cc.a")
        assert (d.code, d.help, d.notes) == ("E201", "did you mean `C`?", BOTH_HOPS)

    @pytest.mark.parametrize(
        ("new", "message"),
        [
            ("  - A.tt -> C.a", "model `A` has no output port `tt`"),
            ("  - A.t -> C.aa", "model `C` has no input port `aa`"),
        ],
    )
    def test_misspelt_port(self, new: str, message: str) -> None:
        """A bad port used to leave the paths silently unchecked: now they are named."""
        (d,) = model_errors("  - A.t -> C.a", new)
        assert (d.code, d.message, d.notes) == ("E202", message, BOTH_HOPS)

    def test_path_given_as_a_list_of_dataflows(self) -> None:
        """`latency: [A.t -> C.a]` after a broken `Aa.t -> C.a`: a note, not an E209."""
        text = FIG9_FULL.replace("  - A.t -> C.a", "  - Aa.t -> C.a").replace(
            "    latency: A -> C", "    latency: [A.t -> C.a]"
        )
        with pytest.raises(LoadError) as exc:
            load_sla_text(text, "typo.yaml")
        (d,) = exc.value.diagnostics
        assert d.notes == (BOTH_HOPS[0], "the hop `A.t -> C.a` at line 24 needs this dataflow")

    def test_the_same_unknown_name_is_one_error(self) -> None:
        """`A` declared as `Aa`: the dataflow and both paths name `A`; one E201."""
        (d,) = model_errors("  A: {period: 10", "  Aa: {period: 10")
        assert (d.code, d.message) == ("E201", "unknown model `A` in dataflow `A.t -> C.a`")
        assert d.help == "did you mean `Aa`?"
        assert d.notes == (
            "the same name is written at line 21 too",
            "the same name is written at line 24 too",
        )

    def test_a_model_whose_ports_cannot_be_read(self) -> None:
        """`outputs: 5`: what uses `A`'s ports is named as not checked yet."""
        (d,) = model_errors("  A: {period: 10, outputs: [t]}", "  A: {period: 10, outputs: 5}")
        assert (d.code, d.message) == (
            "E104",
            "`outputs` of `A` must be a list, not the integer `5`",
        )
        assert d.notes == (
            "the dataflow `A.t -> C.a` is not checked until then",
            "the path `A -> C` at line 21 is not checked until then",
            "the path `A -> C` at line 24 is not checked until then",
        )

    def test_many_consequences_are_counted(self) -> None:
        """Beyond five, one note counts the rest."""
        extra = "".join(f"  - {{name: l{i}, latency: A -> C, max: 10}}\n" for i in range(5))
        text = FIG9_FULL.replace("  - A.t -> C.a", "  - Aa.t -> C.a") + extra
        with pytest.raises(LoadError) as exc:
            load_sla_text(text, "typo.yaml")
        (d,) = exc.value.diagnostics
        assert len(d.notes) == 6
        assert d.notes[-1] == "and 2 more places like these"

    def test_a_processor_entry_that_cannot_be_read(self) -> None:
        """`lp2: {models: [C]}`: its error explains that `C` is unmapped (no E213)."""
        diags = mapping_errors(
            "sea: s\nprocessors:\n  lp1: [A, B]\n  lp2: {models: [controller]}\n"
        )
        assert [d.code for d in diags] == ["E105", "E103"]
        assert diags[1].notes == ("`controller` is not mapped to a processor",)

    def test_misspelt_coincidence_consumer_once(self) -> None:
        (d,) = model_errors("    coincidence: C", "    coincidence: Cc")
        assert (d.code, d.help) == ("E201", "did you mean `C`?")


UNWIRED = """
sla: x
time_unit: ms
models:
  A: {period: 10, outputs: [t, u]}
  B: {period: 10, inputs: [a, b]}
dataflows: [A.t -> B.a]
"""


class TestUnconnectedPorts:
    """``B.b`` is fed by nothing; ``A.u`` is read by nothing while ``A.t`` is."""

    @pytest.mark.parametrize(("strict", "code"), [([], 0), (["--strict"], 1)])
    def test_warnings_fail_only_under_strict(
        self,
        tmp_path: FsPath,
        capsys: pytest.CaptureFixture[str],
        strict: list[str],
        code: int,
    ) -> None:
        model = tmp_path / "model.yaml"
        model.write_text(UNWIRED, encoding="utf-8")
        mapping = tmp_path / "mapping.yaml"
        mapping.write_text("sea: s\nprocessors: {lp1: [A, B]}\n", encoding="utf-8")
        assert check_main([str(model), str(mapping), *strict]) == code
        out = capsys.readouterr().out
        assert "warning[W407]: input `B.b` is fed by no dataflow" in out
        assert "warning[W408]: output `A.u` is read by no dataflow" in out

    def test_a_sinks_outputs_are_its_results_not_warnings(self) -> None:
        """fig9's ``C.diff`` is read by nobody: it is the system's result."""
        root = FsPath(__file__).resolve().parents[1] / "examples"
        for model, mapping in [
            ("fig9/model.yaml", "fig9/partition-2.yaml"),
            ("rrosace/model.yaml", "rrosace/mappings/centralized.yaml"),
        ]:
            sla = load_sla(root / model)
            report = check(sla, load_sea(root / mapping, sla))
            assert [d.code for d in report.diagnostics if d.code.startswith("W")] == []
