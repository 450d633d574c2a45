"""The cause-effect chain figures as text: one table, then the witness job chains.

:func:`job_chain` is the one way a job chain is written for people, by the
text report and the HTML report alike.
"""

from __future__ import annotations

from collections.abc import Sequence

from sla_sea.analysis.chains import ChainMetrics, JobChain


def job_chain(chain: JobChain) -> str:
    """``A@0 -> B@10 -> C@20 [0, 30]``: the jobs, first model to last, and the interval."""
    return f"{' -> '.join(str(j) for j in chain.jobs)} [{chain.start}, {chain.end}]"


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
        lines.append(
            f"{indent}  max data age {m.max_data_age}: {job_chain(m.witness_max_data_age)}"
        )
        lines.append(
            f"{indent}  max reaction time {m.max_reaction_time}: "
            f"{job_chain(m.witness_max_reaction_time)}"
        )
        lines.append(
            f"{indent}  min reduced data age {m.min_reduced_data_age}: "
            f"{job_chain(m.witness_min_reduced_data_age)}"
        )
    return lines
