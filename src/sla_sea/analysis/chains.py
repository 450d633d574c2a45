"""Cause-effect chain figures: data age and reaction time, with their job chains.

The end-to-end timing literature (Dürr et al. 2019; Günzel et al. 2021, 2023)
describes a chain of tasks by four figures. Here they are computed from the
instance chains of the SLA/SEA semantics, for any SEA:

- a *backward* job chain starts at a job of the last model and follows the read
  rule (:meth:`sla_sea.semantics.readrule.ReadRule.read`) hop by hop to the first model:
  it is the trace behind a path latency;
- a *forward* job chain starts at a job of the first model and takes, hop by
  hop, the first consumer job that reads that job or a later one
  (:meth:`sla_sea.semantics.readrule.ReadRule.first_defined`): the first job to see it.

A job *reads* at its instant ``t``; the last model's job *writes* at ``t + ts``
(the instant its output reaches a reader on another processor), and its result
is overwritten by the next job's write. Then, over one steady window of the path:

- reduced data age of a backward chain: last write - first read;
- data age: the next last-model write (the overwrite) - first read;
- reaction time of an event just after the read of a first-model job ``J``:
  the write ending the forward chain that starts at the job after ``J``, minus
  ``J``'s read (the supremum over events in that interval);
- reduced reaction time: the same write minus the read of the chain's first job.

See ``docs/semantics.md`` (section 8) for the pictures and the identities.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

from sla_sea.diagnostics import Label
from sla_sea.model import Path, Sea, Sla
from sla_sea.semantics.chain import DEFAULT_MAX_INSTANCES, Chain, Instance, check_instance_budget
from sla_sea.semantics.readrule import ReadArithmetic, first_instance_at_or_after

#: The figures, in the order of the JSON contract.
FIGURES: tuple[str, ...] = (
    "max_data_age",
    "max_reduced_data_age",
    "min_reduced_data_age",
    "max_reaction_time",
    "max_reduced_reaction_time",
)


@dataclass(frozen=True, slots=True)
class JobChain:
    """A job chain and the interval it measures: ``end - start``.

    ``jobs`` runs from the first model's job to the last model's job. ``start``
    is the first job's read (for a reaction time: the read of the job before it,
    just after which the event occurs); ``end`` is the last job's write (for a
    data age: the next job's write, which overwrites it).
    """

    direction: Literal["backward", "forward"]
    jobs: tuple[Instance, ...]
    start: int
    end: int

    @property
    def length(self) -> int:
        return self.end - self.start

    def to_dict(self) -> dict[str, Any]:
        return {
            "direction": self.direction,
            "start": self.start,
            "end": self.end,
            "length": self.length,
            "jobs": [{"model": j.model, "time": j.time} for j in self.jobs],
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> JobChain:
        """The chain back from its JSON form (:meth:`to_dict`), for the JSON's readers.

        Raises:
            ValueError: ``d`` is not a job chain's JSON form.
        """
        msg = f"not a job chain: {d!r}"
        try:
            direction = d["direction"]
            jobs = tuple(Instance(str(j["model"]), int(j["time"])) for j in d["jobs"])
            start, end = int(d["start"]), int(d["end"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(msg) from exc
        if direction not in ("backward", "forward") or not jobs:
            raise ValueError(msg)
        return cls(direction, jobs, start, end)


@dataclass(frozen=True, slots=True)
class ChainMetrics:
    """The chain figures of one path over one steady window, with witnesses."""

    path: Path
    max_data_age: int
    max_reduced_data_age: int
    min_reduced_data_age: int
    max_reaction_time: int
    max_reduced_reaction_time: int
    witness_max_data_age: JobChain
    witness_max_reduced_data_age: JobChain
    witness_min_reduced_data_age: JobChain
    witness_max_reaction_time: JobChain
    witness_max_reduced_reaction_time: JobChain
    #: The lcm of the path's periods: both chain patterns repeat with it.
    window: int
    #: First last-model job of the backward window (the path's steady state).
    backward_from: int
    #: First first-model job of the forward window.
    forward_from: int

    @property
    def witnesses(self) -> dict[str, JobChain]:
        return {name: getattr(self, f"witness_{name}") for name in FIGURES}

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (``docs/cli.md``): figures in the SLA's time unit."""
        out: dict[str, Any] = {name: getattr(self, name) for name in FIGURES}
        out["witnesses"] = {k: w.to_dict() for k, w in self.witnesses.items()}
        out["window"] = self.window
        return out


def write_instant(sea: Sea, model: str, t: int) -> int:
    """When the output of ``model``'s job at ``t`` reaches a reader on another processor."""
    return t + sea.processor_of(model).timestep


def chain_metrics(
    sla: Sla,
    sea: Sea,
    path: Path,
    *,
    max_instances: int = DEFAULT_MAX_INSTANCES,
    label: Label | None = None,
) -> ChainMetrics:
    """Data ages and reaction times of ``path`` under ``sea``, each with its job chain.

    Raises:
        AnalysisLimitError: a window has more first- or last-model jobs than
            ``max_instances`` (``E304``).
    """
    tracer = Chain.of(sla, sea, path)
    first = sla.model(path.source)
    last = sla.model(path.consumer)
    window = tracer.window
    if label is None and path.span:
        label = Label(path.span, "path declared here")
    count = max(window // first.period, window // last.period)
    check_instance_budget(
        count,
        f"the job-chain window of `{path.label}`",
        max_instances,
        label,
        periods=[sla.model(m).period for m in path.models],
        unit=min(first.period, last.period),
    )
    da, rda_max, rda_min, w_da, w_rda_max, w_rda_min = _backward(sla, sea, tracer)
    rt, rrt, w_rt, w_rrt = _forward(sla, sea, tracer)
    return ChainMetrics(
        path=path,
        max_data_age=da,
        max_reduced_data_age=rda_max,
        min_reduced_data_age=rda_min,
        max_reaction_time=rt,
        max_reduced_reaction_time=rrt,
        witness_max_data_age=w_da,
        witness_max_reduced_data_age=w_rda_max,
        witness_min_reduced_data_age=w_rda_min,
        witness_max_reaction_time=w_rt,
        witness_max_reduced_reaction_time=w_rrt,
        window=window,
        backward_from=tracer.steady_from,
        forward_from=_forward_start(sla, path),
    )


def _backward(
    sla: Sla, sea: Sea, tracer: Chain
) -> tuple[int, int, int, JobChain, JobChain, JobChain]:
    """Max data age, max and min reduced data age over the last model's window."""
    last = sla.model(tracer.path.consumer)
    n = tracer.window // last.period
    # Reads are monotone, so the jobs that share an origin are consecutive: one
    # pass per hop over the distinct instants, each keeping the earliest and
    # latest last-model job that reaches it. The window's jobs are streamed into
    # the first hop, so only distinct instants are ever held.
    level: Iterable[tuple[int, int, int]] = (
        (t, t, t) for t in tracer.instants(tracer.steady_from, n)
    )
    for rule in reversed(tracer.rules):
        level = _read_back(rule, level)
    xs, lo, hi = zip(*level, strict=True)
    name = last.name
    best_da = best_rda = worst_rda = None
    for origin, a, b in zip(xs, lo, hi, strict=True):
        rda_max = write_instant(sea, name, b) - origin
        da = write_instant(sea, name, b + last.period) - origin
        rda_min = write_instant(sea, name, a) - origin
        if best_da is None or da > best_da[0]:
            best_da = (da, b)
        if best_rda is None or rda_max > best_rda[0]:
            best_rda = (rda_max, b)
        if worst_rda is None or rda_min < worst_rda[0]:
            worst_rda = (rda_min, a)
    assert best_da is not None and best_rda is not None and worst_rda is not None

    def chain(t: int, overwrite: bool) -> JobChain:
        trace = tracer.trace(t)
        assert trace is not None
        end = write_instant(sea, name, t + last.period if overwrite else t)
        return JobChain("backward", trace.instances, trace.origin.time, end)

    return (
        best_da[0],
        best_rda[0],
        worst_rda[0],
        chain(best_da[1], True),
        chain(best_rda[1], False),
        chain(worst_rda[1], False),
    )


def _forward_start(sla: Sla, path: Path) -> int:
    # From the latest offset on, every hop's "first consumer job at or after"
    # is periodic (no consumer job is missing before its offset).
    latest = max(sla.model(m).offset for m in path.models)
    src = sla.model(path.source)
    return first_instance_at_or_after(src.offset, src.period, latest)


def _read_back(
    rule: ReadArithmetic, level: Iterable[tuple[int, int, int]]
) -> list[tuple[int, int, int]]:
    """(producer instant read, earliest, latest last-model job) per distinct read."""
    out: list[tuple[int, int, int]] = []
    for x, a, b in level:
        y = rule.read(x)
        assert y is not None  # steady state: every hop reads a produced value
        if out and out[-1][0] == y:
            out[-1] = (y, out[-1][1], b)
        else:
            out.append((y, a, b))
    return out


def _read_forward(rule: ReadArithmetic, level: Iterable[tuple[int, int]]) -> list[tuple[int, int]]:
    """(first consumer job to read it, earliest preceding source read) per distinct job."""
    out: list[tuple[int, int]] = []
    for x, j in level:
        y = rule.first_defined(x)
        if not out or out[-1][0] != y:
            out.append((y, j))
    return out


def forward_chain(sla: Sla, sea: Sea, path: Path, t: int) -> tuple[Instance, ...]:
    """The immediate forward job chain from the first model's job at ``t``."""
    return _forward_jobs(Chain.of(sla, sea, path), t)


def _forward_jobs(tracer: Chain, t: int) -> tuple[Instance, ...]:
    path = tracer.path
    jobs = [Instance(path.source, t)]
    for rule, model in zip(tracer.rules, path.models[1:], strict=True):
        t = rule.first_defined(t)
        jobs.append(Instance(model, t))
    return tuple(jobs)


def _forward(sla: Sla, sea: Sea, tracer: Chain) -> tuple[int, int, JobChain, JobChain]:
    """Max reaction time and max reduced reaction time over the first model's window."""
    path = tracer.path
    first = sla.model(path.source)
    n = tracer.window // first.period
    start = _forward_start(sla, path)
    # Per distinct instant: the chain's job, and the earliest read after which
    # the event occurs (the job before the chain's head; the longest reaction).
    level: Iterable[tuple[int, int]] = (
        (start + (k + 1) * first.period, start + k * first.period) for k in range(n)
    )
    for rule in tracer.rules:
        level = _read_forward(rule, level)
    xs, js = zip(*level, strict=True)
    best: tuple[int, int] | None = None
    for end_job, j in zip(xs, js, strict=True):
        rt = write_instant(sea, path.consumer, end_job) - j
        if best is None or rt > best[0]:
            best = (rt, j)
    assert best is not None
    rt, j = best
    jobs = _forward_jobs(tracer, j + first.period)
    end = write_instant(sea, path.consumer, jobs[-1].time)
    reaction = JobChain("forward", jobs, j, end)
    reduced = JobChain("forward", jobs, jobs[0].time, end)
    return rt, reduced.length, reaction, reduced
