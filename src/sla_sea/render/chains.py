"""The cause-effect chain figures as text: one table, then the witness job chains."""

from __future__ import annotations

from collections.abc import Sequence

from sla_sea.analysis.chains import ChainMetrics


def chain_table(items: Sequence[tuple[str, ChainMetrics]], indent: str = "  ") -> list[str]:
    """One row per (name, figures): reduced data age min..max, data age, reaction times."""
    head = ["", "reduced data age", "max data age", "max reaction", "max reduced reaction"]
    rows = [head]
    for name, m in items:
        rows.append(
            [
                name,
                f"{m.min_reduced_data_age}..{m.max_reduced_data_age}",
                str(m.max_data_age),
                str(m.max_reaction_time),
                str(m.max_reduced_reaction_time),
            ]
        )
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    lines = [
        indent + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
        for r in rows
    ]
    for name, m in items:
        lines.append(f"{indent}{name}:")
        lines.append(f"{indent}  max data age {m.max_data_age}: {m.witness_max_data_age}")
        lines.append(
            f"{indent}  max reaction time {m.max_reaction_time}: {m.witness_max_reaction_time}"
        )
        lines.append(
            f"{indent}  min reduced data age {m.min_reduced_data_age}: "
            f"{m.witness_min_reduced_data_age}"
        )
    return lines
