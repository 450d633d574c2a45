"""Step-response metrics for the simulated requirements P1-P4 (``docs/rrosace.md``, Scenarios).

Pure functions on a sampled record ``(times_s, values)`` of one signal, with the
step's start value ``y0`` and commanded value ``yc``. Every figure works on the
normalised response ``r = (y - y0) / (yc - y0)``, so a downward step (a descent,
a speed reduction) is measured exactly like an upward one. Definitions, as the
spec recommends them (the R-ROSACE paper names P1-P4 but does not define them):

- rise time: ``t(r = 0.9) - t(r = 0.1)``, each at the first upward crossing,
  interpolated linearly between samples;
- overshoot: ``max(0, max r - 1)`` in %, relative to the command, not to the
  final value;
- settling time: the time of the first sample from which on every sample has
  ``|r - 1| <= band`` (no interpolation), measured from the step time;
- steady-state error: ``(mean of y over the last 10 s - yc) / yc`` in %.

Each figure is measured over the scenario's window, from its step to its end
(``end_time``, else its ``duration``), never over whatever the record happens
to hold: a record that stops early measures only the figures it determines
(the rise time, once the response has crossed 90 %), and leaves the others
unmeasured with the window they need, so that a short run neither passes nor
fails a requirement it cannot judge.

A :class:`Scenario` says which signal a run measures and which requirements
apply; :func:`evaluate` turns a record into :class:`StepMetrics`. No numpy: the
record of a 100 s run is 20,000 floats, and plain loops are fast enough.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Literal

if TYPE_CHECKING:
    from collections.abc import Sequence

#: The figures a requirement can bound (attribute names of :class:`StepMetrics`).
Metric = Literal["rise_time", "overshoot", "settling_time", "steady_state_error"]


def _check_record(times: Sequence[float], values: Sequence[float]) -> None:
    if len(times) != len(values):
        msg = f"record has {len(times)} times but {len(values)} values"
        raise ValueError(msg)
    if not times:
        msg = "record is empty"
        raise ValueError(msg)


def _normaliser(start: float, command: float) -> float:
    span = command - start
    if span == 0.0:
        msg = f"step from {start} to {command} has zero amplitude"
        raise ValueError(msg)
    return span


def crossing_time(
    times: Sequence[float],
    values: Sequence[float],
    start: float,
    command: float,
    level: float,
) -> float | None:
    """Time of the first upward crossing of ``r = level``, linearly interpolated.

    ``None`` if the response never reaches ``level``; ``times[0]`` if it is
    already there at the first sample.

    Raises:
        ValueError: the record is empty or ragged, or ``start == command``.
    """
    _check_record(times, values)
    span = _normaliser(start, command)
    r_prev = (values[0] - start) / span
    if r_prev >= level:
        return times[0]
    for i in range(1, len(values)):
        r = (values[i] - start) / span
        if r >= level:
            t0 = times[i - 1]
            return t0 + (level - r_prev) / (r - r_prev) * (times[i] - t0)
        r_prev = r
    return None


def rise_time(
    times: Sequence[float],
    values: Sequence[float],
    start: float,
    command: float,
    *,
    low: float = 0.1,
    high: float = 0.9,
) -> float | None:
    """``t(r = high) - t(r = low)`` (10-90 % by default); ``None`` if ``high`` is never reached.

    Raises:
        ValueError: the record is empty or ragged, or ``start == command``.
    """
    t_low = crossing_time(times, values, start, command, low)
    t_high = crossing_time(times, values, start, command, high)
    if t_low is None or t_high is None:
        return None
    return t_high - t_low


def peak(
    times: Sequence[float], values: Sequence[float], start: float, command: float
) -> tuple[float, float]:
    """``(time, value)`` of the first sample where ``r`` is largest.

    Raises:
        ValueError: the record is empty or ragged, or ``start == command``.
    """
    _check_record(times, values)
    span = _normaliser(start, command)
    best_i = 0
    best_r = (values[0] - start) / span
    for i in range(1, len(values)):
        r = (values[i] - start) / span
        if r > best_r:
            best_i, best_r = i, r
    return times[best_i], values[best_i]


def overshoot(
    times: Sequence[float], values: Sequence[float], start: float, command: float
) -> float:
    """``max(0, max r - 1)`` in percent of the step amplitude.

    Raises:
        ValueError: the record is empty or ragged, or ``start == command``.
    """
    _, y_peak = peak(times, values, start, command)
    r_peak = (y_peak - start) / _normaliser(start, command)
    return max(0.0, r_peak - 1.0) * 100.0


def settling_time(
    times: Sequence[float],
    values: Sequence[float],
    start: float,
    command: float,
    *,
    band: float = 0.05,
    t0: float = 0.0,
) -> float | None:
    """``t_s - t0``, ``t_s`` the first sample from which on every ``|r - 1| <= band``.

    No interpolation. ``None`` if the last sample is outside the band.

    Raises:
        ValueError: the record is empty or ragged, or ``start == command``.
    """
    _check_record(times, values)
    span = _normaliser(start, command)
    first_in: int | None = None
    for i in range(len(values) - 1, -1, -1):
        if abs((values[i] - start) / span - 1.0) <= band:
            first_in = i
        else:
            break
    if first_in is None:
        return None
    return times[first_in] - t0


def steady_state_error(
    times: Sequence[float],
    values: Sequence[float],
    command: float,
    *,
    window: float = 10.0,
) -> float:
    """``(mean of y over the last window - command) / command``, in percent.

    The window holds the samples with ``t > t_last - window`` (with a 1e-9 s
    margin against rounding in the sample times), so a 100 s record sampled
    every 5 ms, whose last sample is at 99.995 s, averages 90.000-99.995 s.

    Raises:
        ValueError: the record is empty or ragged, or ``command`` is zero.
    """
    _check_record(times, values)
    if command == 0.0:
        msg = "steady-state error relative to a zero command is undefined"
        raise ValueError(msg)
    threshold = times[-1] - window + 1e-9
    total = 0.0
    n = 0
    for t, y in zip(times, values, strict=True):
        if t > threshold:
            total += y
            n += 1
    mean = total / n
    return (mean - command) / command * 100.0


@dataclass(frozen=True, slots=True)
class Requirement:
    """A bound on one step-response figure: ``figure <= limit`` (``|figure|`` if ``absolute``)."""

    name: str
    metric: Metric
    limit: float
    unit: str
    absolute: bool = False
    description: str = ""

    def holds(self, value: float | None) -> bool:
        """Whether ``value`` meets the bound; a figure that does not exist fails."""
        if value is None:
            return False
        return (abs(value) if self.absolute else value) <= self.limit


@dataclass(frozen=True, slots=True)
class Scenario:
    """What one operational scenario runs and measures (``docs/rrosace.md``, Scenarios).

    ``signal`` names the measured output as ``model.port``. The step goes from
    ``start`` to ``command`` at ``step_time`` (seconds); the metrics use the
    samples from ``step_time`` to ``end_time`` (default: the end of the record).
    ``requirements`` is ``None`` where the source defines none.
    """

    number: int
    name: str
    description: str
    duration: float
    signal: str
    start: float
    command: float
    step_time: float = 0.0
    end_time: float | None = None
    requirements: tuple[Requirement, ...] | None = None
    settling_band: float = 0.05
    #: The window of the steady-state error: the last seconds of the scenario.
    steady_window: float = 10.0

    @property
    def end(self) -> float:
        """Where the scenario's measurements end (seconds)."""
        return self.duration if self.end_time is None else self.end_time


@dataclass(frozen=True, slots=True)
class Verdict:
    """One requirement checked against the measured figure.

    ``passed`` is ``None`` when the record does not cover the window the figure
    needs (``needs``, in seconds): the requirement is not measured.
    """

    requirement: Requirement
    value: float | None
    passed: bool | None
    needs: tuple[float, float] | None = None


@dataclass(frozen=True, slots=True)
class StepMetrics:
    """The four P1-P4 figures of one record, with supporting detail and verdicts.

    Times are in seconds, ``settling_time`` from the step time; ``overshoot``
    and ``steady_state_error`` are in percent.
    """

    rise_time: float | None
    overshoot: float | None
    settling_time: float | None
    steady_state_error: float | None
    t10: float | None
    t90: float | None
    peak_time: float
    peak_value: float
    verdicts: tuple[Verdict, ...] | None = None
    #: The figures the record does not determine, with the window (seconds) each needs.
    unmeasured: Mapping[str, tuple[float, float]] = field(
        default_factory=lambda: MappingProxyType({})
    )
    #: Where the record ends (seconds): one sample period after its last sample.
    until: float = 0.0

    @property
    def passed(self) -> bool | None:
        """Every measured requirement met; ``None`` if the scenario has none.

        An unmeasured requirement (the record is shorter than its window) counts
        neither way.
        """
        if self.verdicts is None:
            return None
        return all(v.passed is not False for v in self.verdicts)


def evaluate(
    scenario: Scenario,
    times: Sequence[float],
    values: Sequence[float],
    *,
    until: float | None = None,
) -> StepMetrics:
    """Measure the scenario's step response in ``(times, values)`` and check its requirements.

    ``until`` is where the record ends, in seconds (default: one sample period
    after its last sample, the end of a run sampled at every step); the figures
    whose window reaches beyond it are left unmeasured.

    Raises:
        ValueError: the record is empty or ragged, has no sample in the
            scenario's window, or the step has zero amplitude.
    """
    _check_record(times, values)
    end = scenario.end
    if until is None:
        until = times[-1] + (times[-1] - times[-2] if len(times) > 1 else 0.0)
    lo = scenario.step_time - 1e-9
    hi = end + 1e-9
    idx = [i for i, t in enumerate(times) if lo <= t <= hi]
    if not idx:
        msg = f"no sample between {scenario.step_time} s and {end} s"
        raise ValueError(msg)
    ts = [times[i] for i in idx]
    ys = [values[i] for i in idx]
    y0, yc = scenario.start, scenario.command
    t10 = crossing_time(ts, ys, y0, yc, 0.1)
    t90 = crossing_time(ts, ys, y0, yc, 0.9)
    rise = None if t10 is None or t90 is None else t90 - t10
    t_peak, y_peak = peak(ts, ys, y0, yc)
    over = max(0.0, (y_peak - y0) / (yc - y0) - 1.0) * 100.0
    settle = settling_time(ts, ys, y0, yc, band=scenario.settling_band, t0=scenario.step_time)
    sse = steady_state_error(ts, ys, yc, window=scenario.steady_window)
    figures: dict[str, float | None] = {
        "rise_time": rise,
        "overshoot": over,
        "settling_time": settle,
        "steady_state_error": sse,
    }
    unmeasured = _unmeasured(scenario, until, rise_known=rise is not None)
    for metric in unmeasured:
        figures[metric] = None
    verdicts = None
    if scenario.requirements is not None:
        verdicts = tuple(
            Verdict(req, None, None, unmeasured[req.metric])
            if req.metric in unmeasured
            else Verdict(req, figures[req.metric], req.holds(figures[req.metric]))
            for req in scenario.requirements
        )
    return StepMetrics(
        rise_time=figures["rise_time"],
        overshoot=figures["overshoot"],
        settling_time=figures["settling_time"],
        steady_state_error=figures["steady_state_error"],
        t10=t10,
        t90=t90,
        peak_time=t_peak,
        peak_value=y_peak,
        verdicts=verdicts,
        unmeasured=MappingProxyType(unmeasured),
        until=until,
    )


def _unmeasured(
    scenario: Scenario, until: float, *, rise_known: bool
) -> dict[str, tuple[float, float]]:
    """The figures a record ending at ``until`` cannot determine, and the window each needs.

    The peak, the settling and the final mean can all change until the
    scenario's end; the rise time is final once the response has crossed 90 %.
    """
    end = scenario.end
    if until >= end - 1e-9:
        return {}
    whole = (scenario.step_time, end)
    out = {"overshoot": whole, "settling_time": whole}
    out["steady_state_error"] = (max(scenario.step_time, end - scenario.steady_window), end)
    if not rise_known:
        out["rise_time"] = whole
    return out
