"""The allocator with processor phases (``phases: true``) against brute force.

Hand-worked example (``TestTwoLetTasks``): LET tasks ``a`` (period 10, offset 3)
and ``b`` (period 10, offset 7), ``a.o -> b.i``, with ``min: 14`` on that hop.

- Without phases a processor running ``a`` needs a timestep dividing
  gcd(10, 3) = 1, so the hop's delay is 0 (same processor, ``a`` first) or 1:
  ``b`` at 7 reads ``a`` at 3 (3 + 1 <= 7), latency 4, at every instance. And with
  ``b`` before ``a`` on one processor (delay 1) the same. No mapping reaches 14.
- With phases, ``a`` alone on ``lp1`` (timestep 10, phase 3) publishes its
  instance at 3 at 13; ``b`` alone on ``lp2`` (timestep 10, phase 7) at 7 reads
  nothing yet, at 17 reads ``a``'s instance 3 (13 <= 17, 23 > 17): latency 14,
  and every later instance the same (``b`` at 7 + 10k reads 3 + 10(k-1)). So the
  only way to meet ``min: 14`` is the LET mapping, which the allocator returns and
  writes with ``phase:``.

Brute force (``TestPhasesAgainstBruteForce``): every placement, order,
timestep dividing the periods and phase of 2-3 models on 2 processors, each
checked with the checker; the allocator (free timestep rule) is feasible exactly
when one is valid, and optimal for ``traffic``.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path as FsPath

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sla_sea.analysis.checker import is_valid
from sla_sea.model import (
    Dataflow,
    LatencyConstraint,
    Model,
    Path,
    Port,
    Processor,
    Sea,
    Sla,
)
from tests.property.budget import costly

pytest.importorskip("cvxpy")

from sla_sea.allocator import allocate
from sla_sea.allocator.config import AllocationOptions
from sla_sea.allocator.output import render_mapping
from sla_sea.allocator.verify import traffic
from sla_sea.cli import main
from sla_sea.diagnostics import LoadError
from sla_sea.loading.allocation_file import load_options_text

pytestmark = pytest.mark.property


def _let_sla(bound: LatencyConstraint | None = None) -> Sla:
    df = Dataflow("a", "o", "b", "i")
    c = bound or LatencyConstraint("lat", Path((df,)), min=14)
    return Sla(
        "let",
        "ms",
        (
            Model("a", 10, 3, outputs=(Port("o"),)),
            Model("b", 10, 7, inputs=(Port("i"),), outputs=(Port("o"),)),
        ),
        (df,),
        (c,),
    )


class TestTwoLetTasks:
    def test_without_phases_no_mapping_reaches_the_bound(self) -> None:
        result = allocate(_let_sla(), 2, explain=False)
        assert result.status == "infeasible"

    def test_with_phases_the_let_mapping(self) -> None:
        sla = _let_sla()
        result = allocate(sla, 2, phases=True, explain=False)
        assert result.sea is not None, result.message
        assert is_valid(sla, result.sea)
        got = {(p.order, p.timestep, p.phase) for p in result.sea.processors}
        assert got == {(("a",), 10, 3), (("b",), 10, 7)}
        text = render_mapping(result.sea)
        assert "{order: [a], timestep: 10, phase: 3}" in text
        assert "{order: [b], timestep: 10, phase: 7}" in text

    def test_near_keeps_a_phased_mapping(self) -> None:
        """Repairing the LET mapping itself: zero moves, phases kept (its fixed timesteps
        of 10 would forbid ``a`` and ``b``, grain 1, without phases)."""
        sla = _let_sla()
        base = Sea(
            "let-map",
            (
                Processor("lp1", ("a",), 10, True, phase=3),
                Processor("lp2", ("b",), 10, True, phase=7),
            ),
        )
        assert is_valid(sla, base)
        result = allocate(sla, near=base, explain=False)
        assert result.sea is not None, result.message
        got = {(p.name, p.order, p.timestep, p.phase) for p in result.sea.processors}
        assert got == {("lp1", ("a",), 10, 3), ("lp2", ("b",), 10, 7)}

    def test_options_file_key(self) -> None:
        assert load_options_text("phases: true").phases
        assert not AllocationOptions().phases
        with pytest.raises(LoadError) as info:
            load_options_text("phases: 'yes'", "a.yaml")
        assert [str(d) for d in info.value.diagnostics] == [
            "a.yaml:1:9: error[E104]: `phases` must be true or false, not the string `yes`"
        ]

    def test_cli_writes_the_phase(self, tmp_path: FsPath) -> None:
        sla_file = tmp_path / "let.yaml"
        sla_file.write_text(
            "sla: let\ntime_unit: ms\nmodels:\n"
            "  a: {period: 10, offset: 3, outputs: [o]}\n"
            "  b: {period: 10, offset: 7, inputs: [i], outputs: [o]}\n"
            "dataflows:\n  - a.o -> b.i\n"
            "constraints:\n  - {name: lat, latency: a -> b, min: 14}\n"
        )
        out = tmp_path / "m.yaml"
        code = main(["allocate", str(sla_file), "--processors", "2", "--phases", "-o", str(out)])
        assert code == 0
        text = out.read_text()
        assert "phase: 3" in text
        assert "phase: 7" in text
        # The written mapping passes `sla-check` (exit 0: every constraint holds).
        assert main(["check", str(sla_file), str(out)]) == 0


def _phased_processors(sla: Sla, order: tuple[str, ...]) -> list[Processor]:
    """Every processor running ``order`` with a timestep dividing its periods and a phase."""
    models = [sla.model(m) for m in order]
    g = 0
    for m in models:
        g = math.gcd(g, m.period)
    out = []
    for ts in range(1, g + 1):
        if g % ts:
            continue
        residues = {m.offset % ts for m in models}
        if len(residues) == 1:
            out.append(Processor("p", order, ts, timestep_given=True, phase=residues.pop()))
    return out


def _gcd_rule_processor(sla: Sla, order: tuple[str, ...]) -> list[Processor]:
    """The one processor the phase-aware gcd rule gives ``order`` (second implementation)."""
    models = [sla.model(m) for m in order]
    g = 0
    for m in models:
        g = math.gcd(g, m.period, m.offset - models[0].offset)
    return [Processor("p", order, g, timestep_given=True, phase=models[0].offset % g)]


def brute_force(sla: Sla, processors: int, *, gcd_rule: bool = False) -> list[Sea]:
    """Every valid phased SEA on at most ``processors`` processors."""
    names = sla.model_names
    options = _gcd_rule_processor if gcd_rule else _phased_processors
    out: list[Sea] = []
    for assign in itertools.product(range(processors), repeat=len(names)):
        groups = [
            [m for m, a in zip(names, assign, strict=True) if a == p] for p in range(processors)
        ]
        groups = [g for g in groups if g]
        for orders in itertools.product(*(itertools.permutations(g) for g in groups)):
            choices = [options(sla, o) for o in orders]
            for procs in itertools.product(*choices):
                named = tuple(
                    Processor(f"lp{i + 1}", p.order, p.timestep, True, phase=p.phase)
                    for i, p in enumerate(procs)
                )
                sea = Sea("bf", named)
                if is_valid(sla, sea):
                    out.append(sea)
    return out


@st.composite
def phased_slas(draw: st.DrawFn) -> Sla:
    """2-3 models with offsets in a chain, one latency bound on the chain's last hop."""
    n = draw(st.integers(2, 3))
    periods = [draw(st.sampled_from((4, 6, 10))) for _ in range(n)]
    offsets = [draw(st.integers(0, p - 1)) for p in periods]
    models = tuple(
        Model(
            f"m{i}",
            periods[i],
            offsets[i],
            inputs=(Port("i"),) if i else (),
            outputs=(Port("o"),),
        )
        for i in range(n)
    )
    dfs = tuple(Dataflow(f"m{i}", "o", f"m{i + 1}", "i") for i in range(n - 1))
    lo = draw(st.sampled_from((None, 4, 8, 12)))
    hi = draw(st.sampled_from((None, 6, 12, 20)))
    if lo is None and hi is None:
        lo = 8
    c = LatencyConstraint("lat", Path(dfs), min=lo, max=hi)
    return Sla("phased", "ms", models, dfs, (c,))


class TestPhasesAgainstBruteForce:
    @costly(12)
    @given(phased_slas())
    def test_feasible_exactly_when_brute_force_finds_a_mapping(self, sla: Sla) -> None:
        valid = brute_force(sla, 2)
        result = allocate(
            sla, 2, phases=True, timestep_rule="free", objective="traffic", explain=False
        )
        if not valid:
            assert result.status == "infeasible"
            return
        assert result.sea is not None, result.message
        assert is_valid(sla, result.sea)
        assert traffic(sla, result.sea) == min(traffic(sla, s) for s in valid)

    @costly(12)
    @given(phased_slas(), st.sampled_from(("traffic", "processors")))
    def test_gcd_rule_with_phases(self, sla: Sla, objective: str) -> None:
        """Under the gcd rule each group has one timestep: gcd of periods and offset distances."""
        valid = brute_force(sla, 2, gcd_rule=True)
        result = allocate(sla, 2, phases=True, objective=objective, explain=False)
        if not valid:
            assert result.status == "infeasible"
            return
        assert result.sea is not None, result.message
        assert is_valid(sla, result.sea)
        if objective == "traffic":
            assert traffic(sla, result.sea) == min(traffic(sla, s) for s in valid)
        else:
            assert len(result.sea.processors) == min(len(s.processors) for s in valid)
        for p in result.sea.processors:
            (rule,) = _gcd_rule_processor(sla, p.order)
            assert (p.timestep, p.phase) == (rule.timestep, rule.phase)
