"""A path's composition of read rules, and the one scan of a steady-state window.

A path's latency at a consumer instance ``(m_k, t)`` is ``t - t_0``, where
``t_0`` is the origin instance reached by applying the read rule hop by hop,
backwards from the consumer (``docs/semantics.md`` section 5). Reads are
monotone, so a path's warm-up ends at one instant (:func:`warmup_end`), and
its pattern repeats with the lcm of its periods (its *window*): one window
after the warm-up is the steady state, enumerated instance by instance
(composition of read functions), never path by path.

:class:`Chain` is that composition for one path; :func:`scan` walks the
consumer instants of one window, measuring each, and is what latency,
coincidence and the allocator's checks all run.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from itertools import pairwise

from sla_sea.diagnostics import AnalysisLimitError, Diagnostic, Label
from sla_sea.model import Path, Sea, Sla
from sla_sea.semantics.clock import lcm_of, periods_lcm
from sla_sea.semantics.readrule import (
    ReadArithmetic,
    first_instance_at_or_after,
    hop_rule,
    read_rule,
)

#: How many violating instances a result lists one by one.
MAX_LISTED = 1000

#: Default cap on consumer instances one analysis may enumerate.
DEFAULT_MAX_INSTANCES = 2_000_000


@dataclass(frozen=True, slots=True)
class Instance:
    """One run of a model: ``model`` at logical time ``time``."""

    model: str
    time: int

    def __str__(self) -> str:
        return f"{self.model}@{self.time}"


@dataclass(frozen=True, slots=True)
class Trace:
    """The instances a path's data went through, origin first, consumer last.

    ``delays[i]`` is the age added by hop ``i`` (``instances[i+1].time -
    instances[i].time``).
    """

    path: Path
    instances: tuple[Instance, ...]

    @property
    def origin(self) -> Instance:
        return self.instances[0]

    @property
    def consumer(self) -> Instance:
        return self.instances[-1]

    @property
    def latency(self) -> int:
        return self.consumer.time - self.origin.time

    @property
    def delays(self) -> tuple[int, ...]:
        ts = [i.time for i in self.instances]
        return tuple(b - a for a, b in pairwise(ts))

    def __str__(self) -> str:
        return " -> ".join(str(i) for i in self.instances)


def warmup_end(earliest: int, rules: Iterable[ReadArithmetic]) -> int:
    """The first instant of the last model of ``rules`` (producer side first) that reads,
    through every hop, an instance at or after ``earliest`` of the first model.

    Reads are monotone, so the chain is defined from there on: this is where a
    path's warm-up ends when ``earliest`` is its origin's first instance.
    """
    for rule in rules:
        earliest = rule.first_defined(earliest)
    return earliest


@dataclass(frozen=True, slots=True)
class Chain:
    """Follows the read rule backwards along a path (precomputed per hop)."""

    path: Path
    rules: tuple[ReadArithmetic, ...]
    consumer_period: int
    consumer_offset: int
    #: The lcm of the path's periods: its latency pattern repeats with it.
    window: int
    #: The first consumer instant whose every hop reads a produced value.
    steady_from: int

    @classmethod
    def of(cls, sla: Sla, sea: Sea, path: Path) -> Chain:
        """The chain of ``path`` under ``sea``."""
        return cls._build(sla, path, tuple(read_rule(sla, sea, h) for h in path.hops))

    @classmethod
    def with_delays(
        cls, sla: Sla, path: Path, delays: Sequence[int], exchanges: Sequence[int] = ()
    ) -> Chain:
        """The chain of ``path`` when hop ``i`` has ``delays[i]`` (and, under common-step
        exchange, reads at the multiples of ``exchanges[i]``), before any placement exists."""
        every = exchanges or (0,) * len(path.hops)
        rules = tuple(
            hop_rule(sla, h, d, e) for h, d, e in zip(path.hops, delays, every, strict=True)
        )
        return cls._build(sla, path, rules)

    @classmethod
    def _build(cls, sla: Sla, path: Path, rules: tuple[ReadArithmetic, ...]) -> Chain:
        consumer = sla.model(path.consumer)
        return cls(
            path=path,
            rules=rules,
            consumer_period=consumer.period,
            consumer_offset=consumer.offset,
            window=periods_lcm(sla, path.models),
            steady_from=warmup_end(sla.model(path.source).offset, rules),
        )

    def origin(self, t: int) -> int | None:
        """The origin instant of the consumer instance at ``t`` (None: initial value)."""
        x: int | None = t
        for rule in reversed(self.rules):
            assert x is not None
            x = rule.read(x)
            if x is None:
                return None
        return x

    def trace(self, t: int) -> Trace | None:
        """Every instance the data read at ``t`` went through, origin first."""
        times = [t]
        x: int | None = t
        for rule in reversed(self.rules):
            assert x is not None
            x = rule.read(x)
            if x is None:
                return None
            times.append(x)
        times.reverse()
        models = self.path.models
        return Trace(self.path, tuple(Instance(m, tt) for m, tt in zip(models, times, strict=True)))

    def instants(self, start: int, count: int) -> Iterator[int]:
        """``count`` consumer instants from the first at or after ``start``."""
        return consumer_instants(self.consumer_offset, self.consumer_period, start, count)

    def latency(self, t: int) -> int:
        """The latency at the steady consumer instance ``t``."""
        o = self.origin(t)
        assert o is not None  # steady state: every hop reads a produced value
        return t - o


def group_window(chains: Sequence[Chain], consumer_period: int) -> int:
    """The window of a group of paths into one consumer: its pattern repeats with it."""
    return lcm_of([consumer_period, *(ch.window for ch in chains)])


def group_spread(chains: Sequence[Chain], t: int) -> int:
    """Newest minus oldest origin of ``chains`` at the consumer instant ``t``.

    Paths still reading an initial value at ``t`` are left out; from the
    group's steady state on (the latest ``steady_from``) there are none.
    """
    known = [o for o in (ch.origin(t) for ch in chains) if o is not None]
    return max(known) - min(known)


def consumer_instants(offset: int, period: int, start: int, count: int) -> Iterator[int]:
    """``count`` instants ``offset + k*period`` from the first at or after ``start``."""
    t = first_instance_at_or_after(offset, period, start)
    for _ in range(count):
        yield t
        t += period


def check_instance_budget(
    count: int,
    what: str,
    max_instances: int,
    label: Label | None,
    *,
    periods: Iterable[int] = (),
    unit: int | None = None,
) -> None:
    """Refuse, with the numbers, an enumeration larger than ``max_instances``.

    ``periods`` are those whose lcm is the window, ``unit`` the period of the
    instances counted: the note then says how the count arises, and the help
    proposes harmonic periods only where they would shrink the window.
    """
    if count <= max_instances:
        return
    distinct = sorted(set(periods))
    note = "the window is the lcm of the periods involved"
    if distinct and unit:
        shown = ", ".join(str(p) for p in distinct)
        note = (
            f"the window is the lcm of the periods involved ({shown}): {lcm_of(distinct)}, "
            f"which holds {count} instances of period {unit}"
        )
    fix = f"raise the limit to what it needs: `--max-instances {count}`"
    if len(distinct) > 1 and any(b % a for a, b in pairwise(distinct)):
        fix += (
            "; or make the periods harmonic (each dividing the next), which shrinks the "
            "window to the largest period"
        )
    raise AnalysisLimitError(
        Diagnostic(
            code="E304",
            message=(
                f"{what} needs {count} instances per steady-state window, "
                f"more than the limit of {max_instances}"
            ),
            primary=label,
            notes=(note,),
            help=fix,
        )
    )


@dataclass(frozen=True, slots=True)
class Scan:
    """A measure over one window: its extremes, and the instants outside given bounds."""

    min: int
    min_at: int
    max: int
    max_at: int
    violations: int
    first_violation: int | None
    #: ``(instant, value)`` of the violating instants (at most :data:`MAX_LISTED`).
    violating: tuple[tuple[int, int], ...]


def scan(
    instants: Iterable[int],
    measure: Callable[[int], int],
    bounds: tuple[int | None, int | None] = (None, None),
    *,
    stop_at_violation: bool = False,
) -> Scan:
    """``measure`` at every instant (at least one), and those outside ``bounds`` (inclusive).

    ``stop_at_violation`` ends the walk at the first violation (a yes/no question).
    """
    lo, hi = bounds
    best_min: tuple[int, int] | None = None
    best_max: tuple[int, int] | None = None
    violations = 0
    first: int | None = None
    listed: list[tuple[int, int]] = []
    for t in instants:
        v = measure(t)
        if best_min is None or v < best_min[0]:
            best_min = (v, t)
        if best_max is None or v > best_max[0]:
            best_max = (v, t)
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            violations += 1
            if len(listed) < MAX_LISTED:
                listed.append((t, v))
            if first is None:
                first = t
            if stop_at_violation:
                break
    assert best_min is not None and best_max is not None, "a window holds an instant"
    return Scan(
        best_min[0], best_min[1], best_max[0], best_max[1], violations, first, tuple(listed)
    )
