"""Value time: the age of a value counted from the instant it describes (``docs/semantics.md`` 4).

The read rule says which producer instance ``t_m`` a consumer instance at ``t``
reads; its latency is ``t - t_m``, counted from the *start* of the producer's
step. An FMU's outputs after ``doStep(t_m, T_m)`` are its state at the *end*
of that step, ``t_m + T_m``: in value time the read is ``t - (t_m + T_m)`` old.
Negative means the consumer, at ``t``, reads the state of a later instant:
its own future. The rule is written here once; the checker's W410 and the
dataflow reports use it.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from math import lcm

from sla_sea.semantics.readrule import ReadArithmetic, first_instance_at_or_after


def value_age(t: int, read: int, producer_period: int) -> int:
    """Consumer step start minus the end of the producer step read (negative: from the future)."""
    return t - (read + producer_period)


def value_age_range(rule: ReadArithmetic) -> tuple[int, int]:
    """(min, max) of the value age over the steady state: the latency range, read in value time."""
    # Latency is t - t_m; value_age(t, t_m, T) = (t - t_m) - T: the same shift for every read.
    return (
        value_age(rule.latency_min, 0, rule.producer_period),
        value_age(rule.latency_max, 0, rule.producer_period),
    )


@dataclass(frozen=True, slots=True)
class FutureRead:
    """A consumer instance that reads a producer step ending after it starts."""

    time: int
    read: int
    #: How far ahead of ``time`` the value's instant is (``-value_age``, > 0).
    ahead: int


def future_reads(rule: ReadArithmetic, limit: int) -> tuple[list[FutureRead], int] | None:
    """The future reads of one steady-state window, and its consumer instance count.

    The window is the lcm of both periods (and the exchange step), from the
    end of the warm-up: the pattern repeats with it. None when it holds more
    than ``limit`` consumer instances.
    """
    window = lcm(rule.consumer_period, rule.producer_period, rule.exchange or 1)
    count = window // rule.consumer_period
    if count > limit:
        return None
    return list(_reads(rule, rule.first_defined(), count)), count


def _reads(rule: ReadArithmetic, start: int, count: int) -> Iterator[FutureRead]:
    t = first_instance_at_or_after(rule.consumer_offset, rule.consumer_period, start)
    for _ in range(count):
        read = rule.read(t)
        if read is not None and (age := value_age(t, read, rule.producer_period)) < 0:
            yield FutureRead(t, read, -age)
        t += rule.consumer_period
