"""Resource limits: hostile sizes get a clear, immediate error or a correct answer.

Every test runs under :func:`tests.fuzz.harness.deadline` (10 s), a guard
against hangs rather than a timing assertion: the real figures are in
``docs/robustness.md``.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path as FsPath

import pytest

from sla_sea.analysis.checker import CheckOptions, check
from sla_sea.analysis.verdicts import LatencyResult
from sla_sea.cli import main
from sla_sea.diagnostics import LoadError
from sla_sea.loader import LoadLimits, load_sea, load_sea_text, load_sla, load_sla_text
from tests.fuzz.harness import deadline

ROOT = FsPath(__file__).resolve().parents[1]
FIG9 = ROOT / "examples/fig9/model.yaml"
FIG9_MAP = ROOT / "examples/fig9/partition-1.yaml"
RROSACE = ROOT / "examples/rrosace/model.yaml"


def _codes(exc: pytest.ExceptionInfo[LoadError]) -> list[str]:
    return [d.code for d in exc.value.diagnostics]


def _cli_json(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, dict[str, object]]:
    capsys.readouterr()
    with deadline():
        code = main(["check", *argv, "--format", "json"])
    out, _ = capsys.readouterr()
    return code, json.loads(out)


def _primes(n: int) -> list[int]:
    out: list[int] = []
    k = 2
    while len(out) < n:
        if all(k % p for p in out):
            out.append(k)
        k += 1
    return out


def billion_laughs(levels: int = 9) -> str:
    """``9**levels`` leaves from a few hundred bytes."""
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * 9)}]" for k in range(1, levels)]
    return "\n".join(lines) + "\nsla: x\n"


class TestAliasBomb:
    def test_billion_laughs_is_e108_at_the_alias_that_overflows(self) -> None:
        """387,420,489 expanded nodes are refused (E108) at line 6, where 2,000,000 is crossed."""
        with deadline(), pytest.raises(LoadError) as exc:
            load_sla_text(billion_laughs(), "m.yaml")
        (d,) = exc.value.diagnostics
        assert d.code == "E108"
        assert d.span is not None
        # Refused inside the anchor chain (line 6 of 10), never expanding the upper levels.
        assert d.span.line == 6
        assert "2000000 nodes" in d.message

    def test_self_containing_alias_is_e115(self) -> None:
        """An anchor used inside its own node is refused as recursive (E115), not followed."""
        with deadline(), pytest.raises(LoadError) as exc:
            load_sla_text("sla: &r [*r]\n", "m.yaml")
        assert _codes(exc) == ["E115"]

    def test_cli_refuses_the_bomb_with_exit_2(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """``sla check`` on an alias bomb exits 2 with E108 located in the model file."""
        model = tmp_path / "model.yaml"
        model.write_text(billion_laughs(), encoding="utf-8")
        code, doc = _cli_json(capsys, str(model), str(FIG9_MAP))
        assert code == 2
        diags = doc["diagnostics"]
        assert isinstance(diags, list)
        assert [(d["code"], d["file"], d["line"]) for d in diags] == [("E108", str(model), 6)]


class TestDocumentSize:
    def test_configured_max_bytes_refuses_before_parsing(self) -> None:
        """With ``max_bytes=100`` the fig9 model (about 700 bytes) is E107, with the limit named."""
        with pytest.raises(LoadError) as exc:
            load_sla(FIG9, limits=LoadLimits(max_bytes=100))
        (d,) = exc.value.diagnostics
        assert d.code == "E107"
        assert "limit of 100 bytes" in d.message

    def test_max_bytes_applies_to_text_too(self) -> None:
        """``load_sla_text`` refuses a valid text one byte over ``max_bytes`` (E107)."""
        text = FIG9.read_text(encoding="utf-8")
        with pytest.raises(LoadError) as exc:
            load_sla_text(text, "m.yaml", limits=LoadLimits(max_bytes=len(text) - 1))
        assert _codes(exc) == ["E107"]
        load_sla_text(text, "m.yaml", limits=LoadLimits(max_bytes=len(text)))

    def test_cli_max_bytes_option(self, capsys: pytest.CaptureFixture[str]) -> None:
        """``--max-bytes 100`` makes ``sla check`` refuse fig9 with E107 and exit 2."""
        code, doc = _cli_json(capsys, str(FIG9), str(FIG9_MAP), "--max-bytes", "100")
        assert code == 2
        diags = doc["diagnostics"]
        assert isinstance(diags, list)
        assert [d["code"] for d in diags] == ["E107"]

    def test_200_mib_file_is_refused_without_reading_it_whole(self, tmp_path: FsPath) -> None:
        """A 200 MiB model is E107 (exit 2) in a child whose peak memory stays under 200 MiB.

        The loader reads at most ``max_bytes + 1`` (64 MiB + 1) bytes, and so
        does the CLI when it keeps sources for snippets.
        """
        big = tmp_path / "model.yaml"
        chunk = ("models: {A: {period: 10}}  # padding padding padding padding\n" * 16384).encode()
        with big.open("wb") as fh:
            for _ in range(200 * 1024 * 1024 // len(chunk) + 1):
                fh.write(chunk)
        assert big.stat().st_size >= 200 * 1024 * 1024
        script = (
            # VmHWM, not ru_maxrss: Linux carries ru_maxrss over from the
            # forking parent (pytest, hundreds of MiB by then) across exec.
            "import sys\n"
            "from sla_sea.cli import main\n"
            "code = main(['check', sys.argv[1], sys.argv[2], '--format', 'json'])\n"
            "status = open('/proc/self/status').read().split('VmHWM:')[1]\n"
            "peak = int(status.split()[0])\n"
            "sys.stderr.write(f'{code} {peak}\\n')\n"
        )
        proc = subprocess.run(
            [sys.executable, "-c", script, str(big), str(FIG9_MAP)],
            capture_output=True,
            text=True,
            timeout=60,
            check=False,
        )
        code, peak_kib = map(int, proc.stderr.split()[-2:])
        assert code == 2
        assert [d["code"] for d in json.loads(proc.stdout)["diagnostics"]] == ["E107"]
        assert peak_kib < 200 * 1024


class TestNodesAndDepth:
    def test_configured_max_nodes(self) -> None:
        """R-ROSACE has more than 100 nodes: with ``max_nodes=100`` it is E108."""
        with pytest.raises(LoadError) as exc:
            load_sla(RROSACE, limits=LoadLimits(max_nodes=100))
        assert _codes(exc) == ["E108"]

    def test_cli_max_nodes_and_max_depth_options(self, capsys: pytest.CaptureFixture[str]) -> None:
        """``--max-nodes 5`` gives E108, ``--max-depth 1`` gives E109, both exit 2."""
        code, doc = _cli_json(capsys, str(FIG9), str(FIG9_MAP), "--max-nodes", "5")
        assert (code, [d["code"] for d in doc["diagnostics"]]) == (2, ["E108"])  # type: ignore[attr-defined]
        code, doc = _cli_json(capsys, str(FIG9), str(FIG9_MAP), "--max-depth", "1")
        assert (code, [d["code"] for d in doc["diagnostics"]]) == (2, ["E109"])  # type: ignore[attr-defined]

    @pytest.mark.parametrize(
        ("text", "line"),
        [
            ("sla: x\nmodels: " + "[" * 100_000 + "]" * 100_000 + "\n", 2),
            ("sla: x\nmodels: " + "{a: " * 50_000 + "1" + "}" * 50_000 + "\n", 2),
            ("sla: x\nmodels:\n" + "".join(" " * i + "a:\n" for i in range(1, 3000)), 102),
        ],
        ids=["flow-seq-100k", "flow-map-50k", "block-3k"],
    )
    def test_deep_nesting_is_e109_not_a_crash(self, text: str, line: int) -> None:
        """Nesting far beyond the default 100 levels is E109 at level 101, with no recursion."""
        with deadline(), pytest.raises(LoadError) as exc:
            load_sla_text(text, "m.yaml")
        (d,) = exc.value.diagnostics
        assert d.code == "E109"
        assert d.span is not None
        assert d.span.line == line

    def test_configured_max_depth(self) -> None:
        """R-ROSACE nests 3 levels (models -> model -> inputs): ``max_depth=2`` refuses it."""
        with pytest.raises(LoadError) as exc:
            load_sla(RROSACE, limits=LoadLimits(max_depth=2))
        assert _codes(exc) == ["E109"]


def prime_chain() -> tuple[str, str, list[int]]:
    """40 models with distinct prime periods 13..197 in a chain, one per processor."""
    periods = _primes(45)[5:]
    lines = ["sla: primes", "time_unit: us", "models:"]
    lines += [
        f"  M{i}: {{period: {p}, inputs: [i, j], outputs: [o]}}" for i, p in enumerate(periods)
    ]
    lines.append("dataflows:")
    lines += [f"  - M{i}.o -> M{i + 1}.i" for i in range(39)]
    lines.append("  - M0.o -> M39.j")
    lines.append("constraints:")
    chain = " -> ".join(f"M{i}" for i in range(40))
    lines.append(f"  - {{name: chain, latency: {chain}, max: 100000}}")
    lines.append("  - {name: pair, latency: M0 -> M1, max: 100000}")
    lines.append("  - {name: co, coincidence: M39, from: M0}")
    mapping = "sea: s\nprocessors:\n" + "".join(f"  lp{i}: [M{i}]\n" for i in range(40))
    return "\n".join(lines) + "\n", mapping, periods


class TestAstronomicalHyperperiod:
    def test_enumerations_refused_with_numbers_closed_forms_answered(self) -> None:
        """Product-of-40-primes windows: E304 with the exact count; dataflows and `pair` answered.

        `chain` and `co` would enumerate lcm(13..197 primes) / 197 consumer
        instances; `pair` (periods 13 and 17, remote) has latency 13 + ((t - 13)
        mod 13), i.e. exactly 13..25, since gcd(13, 17) = 1 reaches every residue.
        """
        model, mapping, periods = prime_chain()
        sla = load_sla_text(model, "m.yaml")
        sea = load_sea_text(mapping, sla, "p.yaml")
        with deadline():
            report = check(sla, sea)
        count = math.prod(periods) // periods[-1]
        limits = [d for d in report.diagnostics if d.code == "E304"]
        assert [d.span.line for d in limits if d.span] == [86, 88]
        assert all(f"needs {count} instances" in d.message for d in limits)
        assert all("limit of 2000000" in d.message for d in limits)
        (pair,) = [r for r in report.constraints if r.constraint.name == "pair"]
        assert isinstance(pair, LatencyResult)
        assert (pair.latency.min, pair.latency.max, pair.ok) == (13, 25, True)
        assert len(report.dataflows) == 40

    def test_cli_exits_2_with_e304(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """``sla check`` on the prime chain exits 2; both E304s name the model file and a line."""
        model, mapping, _ = prime_chain()
        (tmp_path / "m.yaml").write_text(model, encoding="utf-8")
        (tmp_path / "p.yaml").write_text(mapping, encoding="utf-8")
        code, doc = _cli_json(capsys, str(tmp_path / "m.yaml"), str(tmp_path / "p.yaml"))
        assert code == 2
        diags = doc["diagnostics"]
        assert isinstance(diags, list)
        # The chain leaves inputs `M*.j` unconnected: W407 warnings, not errors.
        errors = [d for d in diags if not d["code"].startswith("W")]
        assert [(d["code"], d["line"]) for d in errors] == [("E304", 86), ("E304", 88)]

    def test_max_instances_option_lowers_the_bound(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """fig9's `age` needs 1 instance: ``--max-instances 0`` refuses both constraints (E304)."""
        code, doc = _cli_json(capsys, str(FIG9), str(FIG9_MAP), "--max-instances", "0")
        assert code == 2
        assert {d["code"] for d in doc["diagnostics"]} == {"E304"}  # type: ignore[attr-defined]


RROSACE = ROOT / "examples/rrosace/model.yaml"
DISTRIBUTED = ROOT / "examples/rrosace/mappings/distributed.yaml"


class TestRefusedConstraintsAreCounted:
    """`--max-instances 1` on R-ROSACE's `distributed`: 16 constraints, and the counts say 16."""

    def test_summary_counts_add_up(self, capsys: pytest.CaptureFixture[str]) -> None:
        """10 coincidences are violated (each needs 1 instance of its 20 ms MON), 2 latency
        constraints hold (5 ms hops into a 5 ms consumer: 1 instance), and the 4 whose paths
        reach from 5 ms models through 20 ms FCCs need lcm(5, 10, 20) / 5 = 4 instances."""
        code = main(["check", str(RROSACE), str(DISTRIBUTED), "--max-instances", "1"])
        out = capsys.readouterr().out
        assert code == 2
        assert out.splitlines()[0] == (
            "FAIL: r-rosace on distributed: 10 violated, 2 hold, 4 not analysed (E304)"
        )

    def test_help_gives_the_limit_it_needs(self) -> None:
        """R-ROSACE's periods are harmonic: the help raises the limit to 4, nothing else."""
        sla = load_sla(str(RROSACE))
        sea = load_sea(str(DISTRIBUTED), sla)
        report = check(sla, sea, options=CheckOptions(max_instances=1))
        refused = [d for d in report.diagnostics if d.code == "E304"]
        assert len(refused) == 4
        for d in refused:
            assert d.help == "raise the limit to what it needs: `--max-instances 4`"
            (note,) = d.notes
            # (5, 10, 20) through a filter, (5, 20) from the FCC straight to the cables.
            assert note.startswith("the window is the lcm of the periods involved (5, ")
            assert note.endswith("20): 20, which holds 4 instances of period 5")

    def test_the_limit_it_names_is_enough(self) -> None:
        sla = load_sla(str(RROSACE))
        sea = load_sea(str(DISTRIBUTED), sla)
        report = check(sla, sea, options=CheckOptions(max_instances=4))
        assert not [d for d in report.diagnostics if d.code == "E304"]
        assert len(report.constraints) == 16

    def test_non_harmonic_periods_are_proposed_only_when_they_are_not(self) -> None:
        """A (7) -> B (11): the window 77 holds 7 instances of B; harmonic periods would help."""
        model = (
            "sla: x\ntime_unit: ms\nmodels:\n  A: {period: 7, outputs: [t]}\n"
            "  B: {period: 11, inputs: [a]}\ndataflows: [A.t -> B.a]\n"
            "constraints: [{name: c, latency: A -> B, max: 50}]\n"
        )
        sla = load_sla_text(model, "m.yaml")
        sea = load_sea_text("sea: s\nprocessors: {lp1: [A], lp2: [B]}\n", sla, "p.yaml")
        (d,) = [d for d in check(sla, sea, options=CheckOptions(max_instances=5)).diagnostics
                if d.code == "E304"]
        assert d.help is not None
        assert d.help.startswith("raise the limit to what it needs: `--max-instances 7`; or make")
        assert "harmonic" in d.help


def mesh(width: int = 10, layers: int = 10, split: str | None = None) -> tuple[str, str]:
    """S -> `layers` fully connected layers of `width` -> C: width**layers simple paths."""
    lines = ["sla: mesh", "time_unit: ms", "models:", "  S: {period: 10, outputs: [o]}"]
    all_inputs = "[" + ", ".join(f"i{k}" for k in range(width)) + "]"
    for layer in range(layers):
        for w in range(width):
            ins = "[i]" if layer == 0 else all_inputs
            lines.append(f"  N{layer}_{w}: {{period: 10, inputs: {ins}, outputs: [o]}}")
    lines.append(f"  C: {{period: 10, inputs: {all_inputs}}}")
    lines.append("dataflows:")
    lines += [f"  - S.o -> N0_{w}.i" for w in range(width)]
    for layer in range(1, layers):
        for w in range(width):
            lines += [f"  - N{layer - 1}_{k}.o -> N{layer}_{w}.i{k}" for k in range(width)]
    lines += [f"  - N{layers - 1}_{k}.o -> C.i{k}" for k in range(width)]
    lines += ["constraints:", "  - {name: all-from-s, coincidence: C, from: S}"]
    order = ["S", *(f"N{la}_{w}" for la in range(layers) for w in range(width)), "C"]
    if split is None:
        mapping = f"sea: one\nprocessors:\n  lp1: [{', '.join(order)}]\n"
    else:
        rest = [m for m in order if m != split]
        mapping = f"sea: two\nprocessors:\n  lp1: [{', '.join(rest)}]\n  lp2: [{split}]\n"
    return "\n".join(lines) + "\n", mapping


class TestBillionsOfPaths:
    def test_ten_billion_paths_on_one_processor_hold(self) -> None:
        """10**10 paths S -> C, all on one LP in topological order: every origin is `t`, holds."""
        model, mapping = mesh()
        sla = load_sla_text(model, "m.yaml")
        sea = load_sea_text(mapping, sla, "p.yaml")
        with deadline():
            report = check(sla, sea)
        assert [d.code for d in report.diagnostics] == []
        assert report.ok

    def test_one_model_moved_out_breaks_it_by_two_steps(self) -> None:
        """Moving `N5_3` to its own LP delays its paths by 10 in and 10 back: E303, spread 20."""
        model, mapping = mesh(split="N5_3")
        sla = load_sla_text(model, "m.yaml")
        sea = load_sea_text(mapping, sla, "p.yaml")
        with deadline():
            report = check(sla, sea)
        (d,) = report.diagnostics
        assert d.code == "E303"
        assert "origins differ by 20" in d.message
        assert not report.ok
