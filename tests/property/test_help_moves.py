"""A move's re-check skips only constraints the move cannot change.

The checker verifies a proposed move by re-running the constraints that
:func:`sla_sea.analysis.hints.touched_constraints` selects, keeping the others'
verdicts. Law, on dense random systems with cycles, self-loops, `from:`
groups and latency constraints: for any move of any model next to any other,
every constraint left out has the same share of violating instances under
the moved mapping as under the original one (a full check of both).
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sla_sea import check
from sla_sea.analysis.hints import Move, apply_move, touched_constraints, touched_dataflows
from sla_sea.model import LatencyConstraint, Path, Sea, Sla
from tests.property.strategies import loopy_systems

pytestmark = pytest.mark.property


def _shares(sla: Sla, sea: Sea) -> dict[str, float]:
    return {
        r.constraint.name: r.violations / max(r.instances, 1) for r in check(sla, sea).constraints
    }


@settings(max_examples=80, deadline=None)
@given(loopy_systems(max_models=6), st.data())
def test_untouched_constraints_keep_their_verdicts(
    system: tuple[Sla, Sea, object], data: st.DataObject
) -> None:
    sla, sea, _ = system
    names = list(sla.model_names)
    latencies = tuple(
        LatencyConstraint(f"lat{k}", Path((df,)), max=data.draw(st.integers(0, 20)))
        for k, df in enumerate(sla.dataflows[:4])
    )
    sla = Sla(sla.name, sla.time_unit, sla.models, sla.dataflows, (*sla.constraints, *latencies))
    model = data.draw(st.sampled_from(names))
    anchor = data.draw(st.sampled_from([n for n in names if n != model] or [model]))
    if anchor == model:
        return
    move = Move(model, anchor, before=data.draw(st.booleans()))
    moved = apply_move(sla, sea, move)
    if moved is None:
        return
    assert sorted(m for p in moved.processors for m in p.order) == sorted(names)
    assert moved.processor_of(model) == moved.processor_of(anchor)
    touched = touched_constraints(sla, touched_dataflows(sla, sea, moved, model))
    before, after = _shares(sla, sea), _shares(sla, moved)
    for name in before:
        if name not in touched:
            assert after[name] == before[name], name
