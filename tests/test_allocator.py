"""The allocator: verified mappings, known optima, repairs, conflicts, options files."""

from __future__ import annotations

from pathlib import Path as FsPath

import pytest

from sla_sea.analysis.checker import check
from sla_sea.model import (
    Dataflow,
    LatencyConstraint,
    Model,
    Path,
    Port,
    Processor,
    Sea,
    Sla,
    default_timestep,
)

pytest.importorskip("cvxpy")

from sla_sea.allocator import (
    AllocationError,
    AllocationOptions,
    allocate,
    render_mapping,
)
from sla_sea.allocator.encoding import candidate_timesteps, encode_constraint
from sla_sea.allocator.verify import loads, traffic
from sla_sea.cli import main
from sla_sea.diagnostics import LoadError
from sla_sea.loader import load_sea, load_sla
from sla_sea.loading.allocation_file import load_options_text

ROOT = FsPath(__file__).resolve().parent.parent
FIG9 = ROOT / "examples" / "fig9" / "model.yaml"
RROSACE = ROOT / "examples" / "rrosace" / "model.yaml"
REVERSE = ROOT / "examples" / "rrosace" / "mappings" / "fcc-reverse-order.yaml"


def _model(name: str, period: int = 10, ins: tuple[str, ...] = ("i",)) -> Model:
    return Model(name, period, inputs=tuple(Port(p) for p in ins), outputs=(Port("o"),))


def _loop_sla() -> Sla:
    """A -> B -> A with zero-latency requirements both ways (no order can give both)."""
    ab = Dataflow("A", "o", "B", "i")
    ba = Dataflow("B", "o", "A", "i")
    bc = Dataflow("B", "o", "C", "i")
    return Sla(
        "loop",
        "ms",
        (_model("A"), _model("B"), _model("C")),
        (ab, ba, bc),
        (
            LatencyConstraint("ab", Path((ab,)), max=0),
            LatencyConstraint("bc", Path((bc,)), max=10),
            LatencyConstraint("ba", Path((ba,)), max=0),
        ),
    )


class TestFig9:
    def test_two_processors_exactly_cost_one_dataflow(self) -> None:
        """On exactly two processors, one dataflow crosses, and C runs before its neighbour."""
        sla = load_sla(str(FIG9))
        r = allocate(sla, 2, exact=True, objective="traffic")
        assert r.status == "optimal"
        assert r.sea is not None
        assert r.objective_value == 1
        assert check(sla, r.sea).ok
        shared = next(p for p in r.sea.processors if "C" in p.order)
        assert shared.order[0] == "C"  # a neighbour before C would read A/B one step early

    def test_one_processor_holds_with_no_traffic(self) -> None:
        """Everything on one processor satisfies Fig. 9 with no inter-processor dataflow."""
        sla = load_sla(str(FIG9))
        r = allocate(sla, 1, objective="traffic")
        assert r.sea is not None
        assert r.objective_value == 0
        assert check(sla, r.sea).ok

    def test_pinned_coincidence_conflict_is_named(self) -> None:
        """With A and C pinned together, B apart, and A->C at zero age, coincidence fails."""
        sla = load_sla(str(FIG9))
        ac = sla.dataflows[0]
        zero = LatencyConstraint("zero-age", Path((ac,)), max=0)
        tight = Sla(sla.name, sla.time_unit, sla.models, sla.dataflows, (*sla.constraints, zero))
        r = allocate(tight, 2, pinned={"A": "lp1", "C": "lp1", "B": "lp2"})
        assert r.status == "infeasible"
        assert r.sea is None
        assert set(r.conflict) == {"c-coincident", "zero-age"}
        assert "cannot both hold" in r.message


class TestRRosace:
    @pytest.mark.parametrize("n", [1, 2, 3, 4])
    def test_balanced_allocation_is_verified(self, n: int) -> None:
        """On exactly n processors the balanced mapping passes the checker, coincidence too."""
        sla = load_sla(str(RROSACE))
        r = allocate(sla, n, objective="balance", exact=True)
        assert r.status == "optimal"
        assert r.sea is not None
        assert len(r.sea.processors) == n
        report = check(sla, r.sea)
        assert report.ok
        assert all(c.ok for c in report.constraints if c.constraint.kind == "coincidence")
        total = sum(loads(sla, r.sea).values())
        biggest = max((m.cost or 0) / m.period for m in sla.models)
        assert r.objective_value is not None
        assert r.objective_value >= max(total / n, biggest) - 1e-9

    def test_repair_moves_each_com_before_its_mon(self) -> None:
        """The smallest repair of the reversed FCC mapping swaps COM and MON of both FCCs."""
        sla = load_sla(str(RROSACE))
        near = load_sea(str(REVERSE), sla)
        assert not check(sla, near).ok
        r = allocate(sla, near=near)
        assert r.sea is not None
        assert r.distance is not None
        assert (r.distance.moves, r.distance.flips) == (0, 2)
        assert r.moves == (
            "put `fcc1_com` before `fcc1_mon` on `lp2`",
            "put `fcc2_com` before `fcc2_mon` on `lp2`",
        )
        assert check(sla, r.sea).ok


class TestInfeasible:
    def test_zero_latency_loop_names_both_constraints(self) -> None:
        """A loop with zero-latency requirements both ways is infeasible, blamed on the pair."""
        r = allocate(_loop_sla(), 2)
        assert r.status == "infeasible"
        assert r.conflict == ("ab", "ba")
        assert r.message == "`ab` and `ba` cannot both hold with at most 2 processors"

    def test_structural_conflict_is_reported(self) -> None:
        """Three models that must be apart cannot fit on two processors, whatever the SLA."""
        r = allocate(_loop_sla(), 2, apart=[("A", "B", "C")])
        assert r.status == "infeasible"
        assert r.conflict == ()
        assert "processor requirements" in r.message


class TestRequirements:
    def test_load_bound_splits_the_models(self) -> None:
        """A load bound below the total load forces two processors, each within the bound."""
        models = tuple(
            Model(f"m{i}", 10, cost=4.0, inputs=(Port("i"),), outputs=(Port("o"),))
            for i in range(3)
        )
        dfs = (Dataflow("m0", "o", "m1", "i"), Dataflow("m1", "o", "m2", "i"))
        sla = Sla("chain", "ms", models, dfs)
        r = allocate(sla, 3, load_bound=0.8, objective="traffic")
        assert r.sea is not None
        assert len(r.sea.processors) == 2
        assert r.objective_value == 1  # one of the two chain links crosses
        assert max(loads(sla, r.sea).values()) <= 0.8

    def test_pins_together_and_apart_are_honoured(self) -> None:
        """Pinned models stay put, grouped models share, separated models do not."""
        sla = _loop_sla()
        sla = Sla(sla.name, sla.time_unit, sla.models, sla.dataflows, ())
        r = allocate(sla, 3, pinned={"C": "lp3"}, together=[("A", "C")], apart=[("A", "B")])
        assert r.sea is not None
        assert r.sea.processor_of("C").name == "lp3"
        assert r.sea.processor_of("A").name == "lp3"
        assert r.sea.processor_of("B").name != "lp3"
        assert traffic(sla, r.sea) == 3

    def test_unknown_pin_is_an_error(self) -> None:
        """Pinning a model that does not exist is rejected before solving."""
        with pytest.raises(AllocationError, match="`ghost`"):
            allocate(_loop_sla(), 2, pinned={"ghost": "lp1"})

    def test_gcd_rule_gives_a_slow_processor_its_own_timestep(self) -> None:
        """Candidate timesteps are the gcd-closure of the periods; 20 ms alone runs at 20."""
        models = (_model("fast", 5, ()), _model("slow", 20))
        dfs = (Dataflow("fast", "o", "slow", "i"),)
        sla = Sla("two", "ms", models, dfs)
        assert candidate_timesteps(sla) == ((5, 20), (5, 20))
        r = allocate(sla, 2, exact=True)
        assert r.sea is not None
        assert r.sea.processor_of("slow").timestep == 20

    def test_fixed_timestep_is_written_explicitly(self) -> None:
        """A fixed timestep is honoured and written in the mapping file."""
        models = (_model("fast", 5, ()), _model("slow", 20))
        sla = Sla("two", "ms", models, (Dataflow("fast", "o", "slow", "i"),))
        r = allocate(sla, ("a", "b"), exact=True, pinned={"slow": "b"}, timesteps={"b": 10})
        assert r.sea is not None
        assert r.sea.processor("b").timestep == 10
        assert "b: {order: [slow], timestep: 10}" in render_mapping(r.sea)


class TestEncoding:
    def test_fig9_coincidence_forbids_unequal_delays(self) -> None:
        """With equal periods, Fig. 9's coincidence holds exactly when both hops delay equally."""
        sla = load_sla(str(FIG9))
        enc = encode_constraint(sla, sla.constraints[0], (10,))
        assert enc.exact
        assert enc.combinations == 4
        forbidden = {tuple(d for _, d in ng) for ng in enc.nogoods}
        assert forbidden == {(0, 10), (10, 0)}


MESH = """
sla: mesh
time_unit: ms
models:
  S: {period: 10, outputs: [o], cost: 1.0}
  A: {period: 20, inputs: [s], outputs: [o], cost: 2.0}
  B: {period: 10, inputs: [s, a], outputs: [o], cost: 1.0}
  C: {period: 20, inputs: [a, b, s], outputs: [o], cost: 2.0}
  K: {period: 40, inputs: [c, b], outputs: [o], cost: 4.0}
dataflows: ["S.o -> A.s", "S.o -> B.s", "A.o -> B.a", "A.o -> C.a", "B.o -> C.b",
            "S.o -> C.s", "C.o -> K.c", "B.o -> K.b"]
constraints:
  - {name: mesh, coincidence: K, from: S, tolerance: 10}
"""


def _all_mappings(sla: Sla, processors: int) -> list[Sea]:
    """Every SEA on at most ``processors`` processors with gcd-rule timesteps."""
    import itertools
    from math import gcd

    names = sla.model_names
    out: list[Sea] = []
    for assign in itertools.product(range(processors), repeat=len(names)):
        groups = [
            [m for m, a in zip(names, assign, strict=True) if a == p] for p in range(processors)
        ]
        groups = [g for g in groups if g]
        for orders in itertools.product(*(itertools.permutations(g) for g in groups)):
            procs = []
            for i, o in enumerate(orders):
                ts = 0
                for m in o:
                    ts = gcd(ts, sla.model(m).period)
                procs.append(Processor(f"lp{i + 1}", o, ts))
            out.append(Sea("all", tuple(procs)))
    return out


class TestPairwiseEncoding:
    def test_from_group_is_exact_and_needs_no_cut(self) -> None:
        """A six-path `from:` group is encoded pairwise: one solve, no cut, the optimum."""
        from sla_sea.loader import load_sla_text

        sla = load_sla_text(MESH, "model.yaml")
        _, cands = candidate_timesteps(sla)
        enc = encode_constraint(sla, sla.constraints[0], cands)
        assert enc.exact
        assert enc.pairwise is not None
        assert len(enc.pairwise.paths) == 6
        valid = [sea for sea in _all_mappings(sla, 2) if check(sla, sea).ok]
        best = min(max(loads(sla, sea).values()) for sea in valid)
        r = allocate(sla, 2, objective="balance", exact=True, explain=False)
        assert r.status == "optimal"
        assert (r.solves, r.cuts) == (1, 0)
        assert r.sea is not None and check(sla, r.sea).ok
        assert max(loads(sla, r.sea).values()) == pytest.approx(best)

    def test_encoding_agrees_with_checker_on_the_mesh(self) -> None:
        """On every 2-processor mapping, the pairwise rows accept what the checker accepts."""
        from sla_sea.loader import load_sla_text
        from sla_sea.semantics.readrule import read_rule

        sla = load_sla_text(MESH, "model.yaml")
        _, cands = candidate_timesteps(sla)
        enc = encode_constraint(sla, sla.constraints[0], cands)
        assert enc.pairwise is not None
        verdicts = set()
        for sea in _all_mappings(sla, 2):
            delays = {h: read_rule(sla, sea, h).delay for h in enc.hops}
            accepted = enc.pairwise.violated_pair(delays) is None
            assert accepted == check(sla, sea).ok
            verdicts.add(accepted)
        assert verdicts == {True, False}

    def test_generated_ten_path_group_agrees_with_checker(self) -> None:
        """The generated ten-path `from:` group: the rows match the checker on random mappings."""
        import random

        from sla_sea.semantics.readrule import read_rule

        sla = _generated(100)
        group = next(c for c in sla.constraints if c.name == "coin3")
        _, cands = candidate_timesteps(sla)
        enc = encode_constraint(sla, group, cands)
        assert enc.exact and enc.pairwise is not None
        assert len(enc.pairwise.paths) == 10
        sub = Sla(sla.name, sla.time_unit, sla.models, sla.dataflows, (group,))
        rng = random.Random(7)
        seen = set()
        names = sla.model_names
        for trial in range(60):
            # Few processors and a shuffled order: both verdicts occur.
            k = 1 + trial % 3
            assign = {m: rng.randrange(k) for m in names}
            procs = []
            for p in range(k):
                members = [m for m in names if assign[m] == p]
                if rng.random() < 0.5:
                    rng.shuffle(members)
                if members:
                    ts = default_timestep(tuple(sla.model(m).period for m in members))
                    procs.append(Processor(f"lp{p}", tuple(members), ts))
            sea = Sea("random", tuple(procs))
            delays = {h: read_rule(sla, sea, h).delay for h in enc.hops}
            accepted = enc.pairwise.violated_pair(delays) is None
            assert accepted == check(sub, sea).ok
            seen.add(accepted)
        assert seen == {True, False}


class TestOutput:
    def test_mapping_text(self) -> None:
        """The mapping file has the header, flow lists, and explicit timesteps only when given."""
        sea = Sea(
            "s",
            (
                Processor("lp1", ("a", "b"), 5),
                Processor("lp2", ("c",), 20, timestep_given=True),
            ),
        )
        assert render_mapping(sea, ("generated by `sla allocate`",)) == (
            "# generated by `sla allocate`\n"
            "sea: s\n"
            "processors:\n"
            "  lp1: [a, b]\n"
            "  lp2: {order: [c], timestep: 20}\n"
        )


class TestConfig:
    def test_every_problem_is_reported(self) -> None:
        """An options file with several mistakes lists all of them, each at its line."""
        with pytest.raises(LoadError) as info:
            load_options_text("processors: 0\nobjective: speed\ncolour: 1\n", "a.yaml")
        got = [(d.code, str(d.span)) for d in info.value.diagnostics]
        assert got == [("E106", "a.yaml:1:13"), ("E106", "a.yaml:2:12"), ("E103", "a.yaml:3:1")]

    def test_valid_file_parses(self) -> None:
        """A complete options file becomes the matching AllocationOptions."""
        opts = load_options_text(
            "processors: [lp1, hil]\n"
            "objective: balance\n"
            "load_bound: 0.5\n"
            "pinned: {engine: hil}\n"
            "together: [[a, b]]\n"
            "timesteps: {hil: 5}\n"
        )
        assert opts == AllocationOptions(
            processors=("lp1", "hil"),
            objective="balance",
            load_bound=0.5,
            pinned={"engine": "hil"},
            together=(("a", "b"),),
            timesteps={"hil": 5},
        )


class TestCli:
    def test_allocate_then_check(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """`sla allocate` writes a mapping that `sla-check` accepts (exit codes 0 and 0)."""
        out = tmp_path / "m.yaml"
        code = main(["allocate", str(FIG9), "--processors", "2", "--exact", "-o", str(out)])
        assert code == 0
        text = out.read_text()
        assert text.startswith("# generated by `sla allocate`")
        capsys.readouterr()
        assert main(["check", str(FIG9), str(out)]) == 0

    def test_infeasible_exits_1(self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]) -> None:
        """No mapping on the pinned conflict: exit 1 and the conflicting constraints named."""
        cfg = tmp_path / "allocation.yaml"
        cfg.write_text("processors: 2\npinned: {A: lp1, B: lp1}\napart: [[A, B]]\n")
        code = main(["allocate", str(FIG9), "--config", str(cfg)])
        assert code == 1
        assert "no mapping" in capsys.readouterr().err  # a person's line: stderr

    def test_bad_config_exits_2(self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]) -> None:
        """An invalid options file is an input error (exit 2) naming the key."""
        cfg = tmp_path / "allocation.yaml"
        cfg.write_text("processors: two\n")
        assert main(["allocate", str(FIG9), "--config", str(cfg)]) == 2
        assert "`processors`" in capsys.readouterr().err


class TestGeneratedSystems:
    """The benchmark generator's constraints, which the allocator benchmark asks for."""

    def test_constraints_hold_on_one_processor(self) -> None:
        """Every emitted constraint holds with all models on one processor in dataflow order."""
        from math import gcd

        sla = _generated(100)
        assert len(sla.constraints) == 10
        ts = 0
        for m in sla.models:
            ts = gcd(ts, m.period)
        # Models are numbered layer by layer, so declaration order is dataflow order.
        one = Sea("one", (Processor("lp0", sla.model_names, ts, timestep_given=True),))
        assert check(sla, one).ok


def _generated(n: int) -> Sla:
    """The benchmark generator's system of ``n`` models (seed 1), as the benchmark builds it."""
    import importlib.util
    import sys

    from sla_sea.loader import load_sla_text

    path = ROOT / "benchmarks" / "generate.py"
    spec = importlib.util.spec_from_file_location("generate", path)
    assert spec is not None
    assert spec.loader is not None
    gen = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("generate", gen)
    spec.loader.exec_module(gen)
    k = max(2, n // 20)
    model, _ = gen.generate(n, 8, 1, latency_constraints=k, coincidence_constraints=k)
    return load_sla_text(model, "model.yaml")
