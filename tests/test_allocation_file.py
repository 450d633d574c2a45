"""The allocation options file goes through the loader: spans, limits, duplicate keys, all errors.

Positions are counted by hand in each docstring (1-based line and column of
the first character of the offending value, as for the model file).
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path as FsPath

import pytest

from sla_sea.allocator import AllocationOptions
from sla_sea.allocator.config import CONFIG_KEYS
from sla_sea.cli import main
from sla_sea.diagnostics import Diagnostic, LoadError
from sla_sea.loading.allocation_file import _READERS, load_options, load_options_text
from sla_sea.loading.files import LoadLimits

ROOT = FsPath(__file__).resolve().parent.parent
FIG9 = ROOT / "examples" / "fig9" / "model.yaml"
SOLVER_STACK = all(importlib.util.find_spec(m) for m in ("numpy", "scipy", "cvxpy", "highspy"))


def _errors(text: str, limits: LoadLimits = LoadLimits()) -> tuple[Diagnostic, ...]:
    with pytest.raises(LoadError) as info:
        load_options_text(text, "allocation.yaml", limits=limits)
    return info.value.diagnostics


def _one(text: str) -> str:
    """The only diagnostic of ``text``, as ``str()`` plus its help."""
    (d,) = _errors(text)
    return f"{d}\n= help: {d.help}"


class TestValues:
    def test_every_key_read(self) -> None:
        """Each key's reader gives the value the file says (YAML 1.1 `yes` is true here)."""
        text = (
            "processors: [lp1, hil]\nexact: yes\nobjective: traffic\nload_bound: 2\n"
            "pinned: {engine: hil}\ntogether: [[a, b]]\napart: [[a, c, d]]\n"
            "timesteps: {hil: 5}\ntimestep_rule: free\nphases: true\ntime_limit: 1.5\n"
            "mip_gap: 0.01\nsea: out\nsolver: none\npartitioner: metis\n"
        )
        assert load_options_text(text) == AllocationOptions(
            processors=("lp1", "hil"),
            exact=True,
            objective="traffic",
            load_bound=2.0,
            pinned={"engine": "hil"},
            together=(("a", "b"),),
            apart=(("a", "c", "d"),),
            timesteps={"hil": 5},
            timestep_rule="free",
            phases=True,
            time_limit=1.5,
            mip_gap=0.01,
            sea="out",
            solver="none",
            partitioner="metis",
        )

    def test_every_key_has_a_reader(self) -> None:
        """A key added to ``CONFIG_KEYS`` without a reader would be an internal error."""
        assert set(_READERS) == set(CONFIG_KEYS)

    @pytest.mark.parametrize("text", ["", "# only a comment\n", "---\n"])
    def test_no_document_means_the_defaults(self, text: str) -> None:
        assert load_options_text(text) == AllocationOptions()

    def test_not_a_mapping(self) -> None:
        assert _one("[processors, 3]\n") == (
            "allocation.yaml:1:1: error[E104]: the options file must be a mapping of"
            " option: value, not a list\n= help: start from `processors: 3`"
        )


class TestYamlTraps:
    def test_duplicate_key(self) -> None:
        """`processors` twice: E102 at the second (2:1), the first named (1:1); none read."""
        (d,) = _errors("processors: 2\nprocessors: 3\n")
        assert (d.code, str(d.span), d.message) == (
            "E102",
            "allocation.yaml:2:1",
            "duplicate key `processors`",
        )
        assert [str(label.span) for label in d.secondary] == ["allocation.yaml:1:1"]

    def test_yes_where_a_number_is_expected(self) -> None:
        """`time_limit: yes`: the value starts after `time_limit: ` (12 characters), column 13."""
        assert _one("time_limit: yes\n") == (
            "allocation.yaml:1:13: error[E104]: `time_limit` must be a number,"
            " not the boolean `yes`\n= help: write `time_limit: 30`"
        )

    def test_yes_where_a_count_is_expected(self) -> None:
        assert _one("processors: on\n") == (
            "allocation.yaml:1:13: error[E104]: `processors` must be a number of processors"
            " or a list of their names, not the boolean `on`\n"
            "= help: write `processors: 3`, or name them: `processors: [lp1, hil]`"
        )

    def test_no_where_a_name_is_expected(self) -> None:
        """`sea: no` (value at column 6) and a model called `on` (`pinned: {` is 9 characters)."""
        assert _one("sea: no\n") == (
            "allocation.yaml:1:6: error[E104]: `sea` (the generated mapping's name) must be"
            " a string, not the boolean `no`\n= help: quote it to make it a string: `'no'`"
        )
        assert _one("pinned: {on: hil}\n") == (
            "allocation.yaml:1:10: error[E104]: model name in `pinned` must be a string,"
            " not the boolean `on`\n= help: quote it to make it a string: `'on'`"
        )
        assert load_options_text("pinned: {'on': hil}\n").pinned == {"on": "hil"}

    def test_quoted_boolean(self) -> None:
        assert _one("exact: 'no'\n") == (
            "allocation.yaml:1:8: error[E104]: `exact` must be true or false,"
            " not the string `no`\n= help: write `exact: false`, without quotes"
        )

    def test_octal_looking_timestep(self) -> None:
        """YAML 1.1 reads `010` as 8: refused, as in the model file."""
        assert _one("timesteps: {lp1: 010}\n") == (
            "allocation.yaml:1:18: error[E104]: `010` is read as the octal number 8 by YAML 1.1"
            "\n= help: write 8, or 10 without the leading zero"
        )


class TestUnknownKeys:
    @pytest.mark.parametrize(
        ("key", "meant"),
        [("procesors", "processors"), ("load-bound", "load_bound"), ("timestep", "timesteps")],
    )
    def test_did_you_mean(self, key: str, meant: str) -> None:
        assert _one(f"{key}: 1\n") == (
            f"allocation.yaml:1:1: error[E103]: unknown key `{key}` in the options file"
            f"\n= help: did you mean `{meant}`?"
        )

    def test_a_model_file_given_as_options(self) -> None:
        (d, *_) = _errors("sla: x\ntime_unit: ms\n")
        assert d.code == "E103"
        assert d.help is not None and "looks like a model or mapping file" in d.help


class TestNestedEntries:
    def test_wrong_types_located(self) -> None:
        """Hand-counted positions in a block file.

        Line 5 ``  engine: [hil]``: the list starts at column 11 (2 spaces + ``engine: ``).
        Line 8 ``  - c``: the string at column 5. Line 9 ``timesteps: {hil: five}``:
        ``five`` at column 18 (``timesteps: {hil: `` is 17 characters).
        """
        text = (
            "# allocation.yaml\n"
            "processors: 3\n"
            "objective: balance\n"
            "pinned:\n"
            "  engine: [hil]\n"
            "together:\n"
            "  - [a, b]\n"
            "  - c\n"
            "timesteps: {hil: five}\n"
        )
        got = [(d.code, str(d.span), d.message) for d in _errors(text)]
        assert got == [
            (
                "E104",
                "allocation.yaml:5:11",
                "processor of `engine` in `pinned` must be a string, not a list",
            ),
            (
                "E104",
                "allocation.yaml:8:5",
                "group 2 of `together` must be a list, not the string `c`",
            ),
            (
                "E104",
                "allocation.yaml:9:18",
                "timestep of `hil` in `timesteps` must be an integer number of the time unit,"
                " not the string `five`",
            ),
        ]

    def test_groups(self) -> None:
        """A flat list, a group of one, a group naming one model twice, a number as a name."""
        got = [
            (d.code, str(d.span), d.message)
            for d in _errors("apart: [a, b]\ntogether: [[a], [b, b], [c, 7]]\n")
        ]
        assert got == [
            (
                "E104",
                "allocation.yaml:1:8",
                "`apart` must be a list of groups (lists of model names), not a list of names",
            ),
            (
                "E106",
                "allocation.yaml:2:12",
                "group 1 of `together` must name at least two different models",
            ),
            (
                "E106",
                "allocation.yaml:2:17",
                "group 2 of `together` must name at least two different models",
            ),
            (
                "E104",
                "allocation.yaml:2:29",
                "model name in group 3 of `together` must be a string, not the integer `7`",
            ),
        ]

    def test_mappings_and_processor_lists(self) -> None:
        got = [
            (d.code, str(d.span))
            for d in _errors("pinned: [a, hil]\ntimesteps: {hil: 0}\nprocessors: [lp1, hil, lp1]\n")
        ]
        # `pinned` not a mapping (1:9); timestep 0 out of range (2:18); `lp1` twice (3:24).
        assert got == [
            ("E104", "allocation.yaml:1:9"),
            ("E106", "allocation.yaml:2:18"),
            ("E114", "allocation.yaml:3:24"),
        ]
        assert _errors("processors: []\n")[0].message == "`processors` lists no processor"


def test_every_error_at_once() -> None:
    """Six faults in six keys: six diagnostics, in file order, nothing stops the reading."""
    text = (
        "processors: 0\n"
        "objective: speed\n"
        "colour: blue\n"
        "phases: 'yes'\n"
        "load_bound: -1\n"
        "solver: higs\n"
    )
    diags = _errors(text)
    assert [(d.code, d.span.line if d.span else 0) for d in diags] == [
        ("E106", 1),
        ("E106", 2),
        ("E103", 3),
        ("E104", 4),
        ("E106", 5),
        ("E106", 6),
    ]
    assert diags[-1].help == "did you mean `highs`?"


class TestLimits:
    def test_billion_laughs(self) -> None:
        """Nine levels of ten aliases expand to 10**9 nodes: refused at the node limit."""
        lines = ["together:", "  - &a [x, x, x, x, x, x, x, x, x, x]"]
        for prev, name in zip("abcdefgh", "bcdefghi", strict=True):
            lines.append(f"  - &{name} [{', '.join([f'*{prev}'] * 10)}]")
        (d,) = _errors("\n".join(lines) + "\n")
        assert d.code == "E108"
        assert d.message == "document expands to more than 2000000 nodes (alias expansion?)"

    def test_too_deep(self) -> None:
        (d,) = _errors("together: " + "[" * 150 + "]" * 150 + "\n")
        assert d.code == "E109"

    def test_too_large_text(self) -> None:
        (d,) = _errors("processors: 3\n" * 10, LoadLimits(max_bytes=100))
        assert (d.code, d.message) == (
            "E107",
            "`allocation.yaml` is larger than the limit of 100 bytes",
        )

    def test_too_large_file_is_not_read(self, tmp_path: FsPath) -> None:
        """A sparse 64 MiB + 1 byte file: refused from its size, before reading."""
        big = tmp_path / "allocation.yaml"
        with big.open("wb") as f:
            f.truncate(64 * 1024 * 1024 + 1)
        with pytest.raises(LoadError) as info:
            load_options(big)
        assert [d.code for d in info.value.diagnostics] == ["E107"]

    def test_syntax_error_located(self) -> None:
        """The unclosed `{` of line 1 is found at the end of the text (2:1)."""
        (d,) = _errors("pinned: {a: lp1\n")
        assert (d.code, str(d.span)) == ("E101", "allocation.yaml:2:1")


def test_only_the_loading_package_imports_pyyaml() -> None:
    """The YAML boundary is ``loading/`` (``yamlnodes.py`` says so): nothing else imports PyYAML."""
    statement = re.compile(r"^\s*(?:import|from)\s+yaml\b", re.MULTILINE)
    offenders = [
        path.relative_to(ROOT).as_posix()
        for path in sorted((ROOT / "src" / "sla_sea").rglob("*.py"))
        if statement.search(path.read_text(encoding="utf-8"))
    ]
    assert offenders and all(p.startswith("src/sla_sea/loading/") for p in offenders), offenders


@pytest.mark.skipif(not SOLVER_STACK, reason="`sla allocate` needs the allocate extra")
class TestCli:
    def test_located_errors_on_stderr(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """A bad options file: the model file's report format (snippet, caret), stderr, exit 2."""
        cfg = tmp_path / "bad.yaml"
        cfg.write_text("processors: 2\nobjective: speed\n")
        code = main(["allocate", str(FIG9), "--config", str(cfg)])
        out, err = capsys.readouterr()
        assert (code, out) == (2, "")
        assert err == (
            "error[E106]: `objective` must be one of `traffic`, `balance`, `processors`,"
            " not `speed`\n"
            f" --> {cfg}:2:12\n"
            "  |\n"
            "2 | objective: speed\n"
            "  |            ^^^^^ unknown value\n"
            "  = help: use one of `traffic`, `balance`, `processors`\n"
        )

    def test_model_and_options_errors_together(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """Both files bad: one report holds the options file's and the model file's errors."""
        cfg = tmp_path / "allocation.yaml"
        cfg.write_text("procesors: 2\n")
        model = tmp_path / "model.yaml"
        model.write_text("sla: x\ntime_unit: ms\nmodels: {A: {period: 0}}\n")
        code = main(["allocate", str(model), "--config", str(cfg)])
        err = capsys.readouterr().err
        assert code == 2
        assert f" --> {cfg}:1:1\n" in err
        assert f" --> {model}:3:22\n" in err
        assert "error[E103]: unknown key `procesors` in the options file" in err
        assert "error[E106]: `period` of `A` must be positive, got 0" in err

    def test_models_the_sla_lacks_are_located(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """fig9 declares A, B, C. Line 2 ``  a: lp1`` puts `a` at 2:3 (did you mean `A`?);
        line 3 ``apart: [[A, Z]]`` puts `Z` at 3:13 (no close name: the models listed)."""
        cfg = tmp_path / "allocation.yaml"
        cfg.write_text("pinned:\n  a: lp1\napart: [[A, Z]]\n")
        code = main(["allocate", str(FIG9), "--config", str(cfg)])
        err = capsys.readouterr().err
        assert code == 2
        assert err.count("error[") == 2
        assert f"error[E201]: unknown model `a` in `pinned`\n --> {cfg}:2:3\n" in err
        assert "= help: did you mean `A`?" in err
        assert f"error[E201]: unknown model `Z` in group 1 of `apart`\n --> {cfg}:3:13\n" in err
        assert "= help: the SLA's models are `A`, `B`, `C`" in err

    def test_model_names_unchecked_without_the_sla(self) -> None:
        """Read alone (no SLA), any model name is accepted: the allocator checks it later."""
        options = load_options_text("pinned: {Z: lp1}\n", "allocation.yaml")
        assert dict(options.pinned) == {"Z": "lp1"}
        with pytest.raises(LoadError) as info:
            load_options_text("pinned: {Z: lp1}\n", "allocation.yaml", models=("A", "B"))
        (d,) = info.value.diagnostics
        assert d.span is not None
        assert (d.code, d.span.line, d.span.column) == ("E201", 1, 10)

    def test_missing_file(self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]) -> None:
        missing = tmp_path / "nothere.yaml"
        assert main(["allocate", str(FIG9), "--config", str(missing)]) == 2
        assert "error[E100]: cannot read" in capsys.readouterr().err


@pytest.mark.skipif(not SOLVER_STACK, reason="the allocator needs the allocate extra")
def test_keyword_arguments_are_checked() -> None:
    """``allocate(..., processors=3)`` from Python still works, and its values are checked."""
    from sla_sea.allocator import AllocationError, allocate
    from sla_sea.loader import load_sla

    sla = load_sla(FIG9)
    with pytest.raises(AllocationError) as info:
        allocate(sla, 2, objective="speed", mip_gap=-3, together=[["a"]], solver="none")
    assert str(info.value) == (
        "`objective` must be one of traffic, balance, processors, not `'speed'`; "
        "`mip_gap` must be a positive number, not `-3`; "
        "group 1 of `together` must name at least two different models; "
        "`together` names `a`, which is not in the SLA"
    )
    result = allocate(sla, 2, exact=True, explain=False)
    assert result.sea is not None and len(result.sea.processors) == 2
