"""The predicted execution: per processor, per step, the models run in order.

This is the data behind the paper's Figs. 14 and 15. It is built on demand
for a time window (a hyperperiod of a large system can hold millions of jobs),
and every job carries the producer instance each of its inputs reads
(``docs/semantics.md`` section 4), or ``None`` for a port's initial value.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from sla_sea.model import Sea, Sla
from sla_sea.semantics.chain import Instance
from sla_sea.semantics.clock import hyperperiod, step_instants
from sla_sea.semantics.readrule import ReadRule, read_rule

if TYPE_CHECKING:
    from sla_sea.analysis.report import Report


@dataclass(frozen=True, slots=True)
class Read:
    """What one input port of a job reads: the producer instance, or the initial value."""

    input: str
    producer: str
    output: str
    time: int | None  # None: the initial value


@dataclass(frozen=True, slots=True)
class Job:
    """One model instance in the timeline, with its position in the step."""

    model: str
    time: int
    processor: str
    rank: int  # 0-based position among the models run in this step
    reads: tuple[Read, ...]

    @property
    def instance(self) -> Instance:
        return Instance(self.model, self.time)


@dataclass(frozen=True, slots=True)
class Step:
    """One step of a processor at ``time``: the jobs it runs, in order."""

    processor: str
    time: int
    jobs: tuple[Job, ...]


class Timeline:
    """Lazy view of the predicted execution of ``sla`` under ``sea``."""

    def __init__(self, sla: Sla, sea: Sea, *, report: Report | None = None) -> None:
        self.sla = sla
        self.sea = sea
        self.report = report
        self.hyperperiod = hyperperiod(sla, sea)
        self._rules: dict[str, tuple[ReadRule, ...]] = {
            m.name: tuple(read_rule(sla, sea, df) for df in sla.inputs_of(m.name))
            for m in sla.models
        }

    def __repr__(self) -> str:
        n = len(self.sea.processors)
        return (
            f"<Timeline {self.sla.name!r} on {self.sea.name!r}: {n} processor{'s' * (n != 1)}, "
            f"hyperperiod {self.hyperperiod} {self.sla.time_unit}>"
        )

    def steps(
        self, start: int = 0, stop: int | None = None, processors: Collection[str] | None = None
    ) -> Iterator[Step]:
        """Every processor step with ``start <= time < stop``, by time then processor.

        ``processors`` keeps only the steps of the processors it names.
        """
        end = self.hyperperiod if stop is None else stop
        for t in step_instants(self.sea, start, end):
            for proc in self.sea.processors:
                if not proc.steps_at(t) or (
                    processors is not None and proc.name not in processors
                ):
                    continue
                jobs: list[Job] = []
                for name in proc.order:
                    model = self.sla.model(name)
                    if not model.runs_at(t):
                        continue
                    reads = tuple(
                        Read(r.dataflow.input, r.dataflow.producer, r.dataflow.output, r.read(t))
                        for r in self._rules[name]
                    )
                    jobs.append(Job(name, t, proc.name, len(jobs), reads))
                yield Step(proc.name, t, tuple(jobs))

    def jobs(self, start: int = 0, stop: int | None = None) -> Iterator[Job]:
        """Every job with ``start <= time < stop``, in execution order per processor."""
        for step in self.steps(start, stop):
            yield from step.jobs

    def to_records(self, start: int = 0, stop: int | None = None) -> list[dict[str, Any]]:
        """One row per job: processor, time, rank, model."""
        return [
            {"processor": j.processor, "time": j.time, "rank": j.rank, "model": j.model}
            for j in self.jobs(start, stop)
        ]


def predict(sla: Sla, sea: Sea) -> Timeline:
    """The predicted execution of ``sla`` under ``sea`` (``docs/semantics.md`` sections 3 and 4)."""
    return Timeline(sla, sea)
