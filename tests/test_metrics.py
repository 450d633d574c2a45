"""Step-response metrics (the R-ROSACE specification's requirements) on synthetic records."""

from __future__ import annotations

import math

import pytest

from sla_sea.engines.metrics import (
    Requirement,
    Scenario,
    StepMetrics,
    crossing_time,
    evaluate,
    overshoot,
    peak,
    rise_time,
    settling_time,
    steady_state_error,
)

DT = 0.001


def first_order(
    tau: float, duration: float, start: float = 0.0, command: float = 1.0
) -> tuple[list[float], list[float]]:
    """Sample ``start + (command - start)(1 - exp(-t / tau))`` every ``DT``."""
    n = round(duration / DT) + 1
    times = [i * DT for i in range(n)]
    values = [start + (command - start) * (1.0 - math.exp(-t / tau)) for t in times]
    return times, values


def second_order(zeta: float, wn: float, duration: float) -> tuple[list[float], list[float]]:
    """Sample the unit step response of an underdamped second-order system every ``DT``."""
    wd = wn * math.sqrt(1.0 - zeta * zeta)
    phi = math.acos(zeta)
    n = round(duration / DT) + 1
    times = [i * DT for i in range(n)]
    values = [
        1.0 - math.exp(-zeta * wn * t) * math.sin(wd * t + phi) / math.sqrt(1.0 - zeta * zeta)
        for t in times
    ]
    return times, values


class TestCrossingTime:
    """First upward crossing of a normalised level, linearly interpolated."""

    def test_interpolates(self) -> None:
        """The crossing lies between the two samples that bracket the level."""
        assert crossing_time([0.0, 1.0, 2.0], [0.0, 0.5, 1.0], 0.0, 1.0, 0.1) == pytest.approx(0.2)
        assert crossing_time([0.0, 1.0, 2.0], [0.0, 0.5, 1.0], 0.0, 1.0, 0.9) == pytest.approx(1.8)

    def test_first_crossing_only(self) -> None:
        """A later dip and re-crossing does not move the first crossing."""
        times = [0.0, 1.0, 2.0, 3.0, 4.0]
        values = [0.0, 1.0, 0.0, 1.0, 1.0]
        assert crossing_time(times, values, 0.0, 1.0, 0.5) == pytest.approx(0.5)

    def test_downward_step(self) -> None:
        """A descent is normalised, so it crosses upwards in ``r``."""
        times = [0.0, 1.0, 2.0]
        values = [10.0, 5.0, 0.0]
        assert crossing_time(times, values, 10.0, 0.0, 0.1) == pytest.approx(0.2)

    def test_never_reached(self) -> None:
        """A level the response never reaches gives ``None``."""
        assert crossing_time([0.0, 1.0], [0.0, 0.5], 0.0, 1.0, 0.9) is None

    def test_already_there(self) -> None:
        """A level already reached at the first sample gives the first time."""
        assert crossing_time([3.0, 4.0], [1.0, 1.0], 0.0, 1.0, 0.5) == 3.0


class TestRiseTime:
    """10-90 % rise time."""

    def test_first_order(self) -> None:
        """A first-order lag rises from 10 % to 90 % in ``tau ln 9``."""
        times, values = first_order(2.0, 20.0)
        assert rise_time(times, values, 0.0, 1.0) == pytest.approx(2.0 * math.log(9.0), abs=1e-6)

    def test_custom_levels(self) -> None:
        """The 5-95 % variant uses the given levels."""
        times, values = first_order(1.0, 20.0)
        assert rise_time(times, values, 0.0, 1.0, low=0.05, high=0.95) == pytest.approx(
            math.log(19.0), abs=1e-6
        )

    def test_downward(self) -> None:
        """A downward first-order step has the same rise time as an upward one."""
        times, values = first_order(2.0, 20.0, start=235.0, command=230.0)
        assert rise_time(times, values, 235.0, 230.0) == pytest.approx(
            2.0 * math.log(9.0), abs=1e-6
        )

    def test_not_reached(self) -> None:
        """No rise time if 90 % is never reached."""
        assert rise_time([0.0, 1.0], [0.0, 0.5], 0.0, 1.0) is None


class TestOvershoot:
    """Overshoot relative to the command, in percent."""

    def test_second_order(self) -> None:
        """An underdamped system overshoots by ``exp(-zeta pi / sqrt(1 - zeta^2))``."""
        zeta = 0.5
        times, values = second_order(zeta, 2.0, 20.0)
        expected = 100.0 * math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta * zeta))
        assert overshoot(times, values, 0.0, 1.0) == pytest.approx(expected, abs=1e-4)
        t_peak, _ = peak(times, values, 0.0, 1.0)
        assert t_peak == pytest.approx(math.pi / (2.0 * math.sqrt(0.75)), abs=DT)

    def test_no_overshoot_is_zero(self) -> None:
        """A response that stays below the command has 0 % overshoot."""
        times, values = first_order(1.0, 10.0)
        assert overshoot(times, values, 0.0, 1.0) == 0.0

    def test_reference_is_command(self) -> None:
        """Overshoot is measured against the command, not the final value."""
        assert overshoot([0.0, 1.0, 2.0], [0.0, 2.6, 2.4], 0.0, 2.5) == pytest.approx(4.0)

    def test_downward(self) -> None:
        """Going below a lower command is overshoot on a downward step."""
        assert overshoot([0.0, 1.0, 2.0], [10.0, -1.0, 0.0], 10.0, 0.0) == pytest.approx(10.0)


class TestSettlingTime:
    """First sample from which on the response stays within the band."""

    def test_first_order(self) -> None:
        """A first-order lag enters the 5 % band at ``tau ln 20`` (first sample after)."""
        times, values = first_order(1.0, 10.0)
        t_s = settling_time(times, values, 0.0, 1.0)
        assert t_s is not None
        assert math.log(20.0) <= t_s < math.log(20.0) + DT + 1e-12

    def test_leaving_band_resets(self) -> None:
        """A sample outside the band after entering it moves the settling time later."""
        times = [0.0, 1.0, 2.0, 3.0, 4.0]
        values = [0.0, 1.0, 1.2, 1.01, 1.0]
        assert settling_time(times, values, 0.0, 1.0) == 3.0

    def test_no_interpolation_and_band(self) -> None:
        """The figure is a sample time; a wider band settles no later."""
        times = [0.0, 1.0, 2.0, 3.0]
        values = [0.0, 0.9, 0.97, 0.99]
        assert settling_time(times, values, 0.0, 1.0) == 2.0
        assert settling_time(times, values, 0.0, 1.0, band=0.02) == 3.0
        assert settling_time(times, values, 0.0, 1.0, band=0.2) == 1.0

    def test_relative_to_step_time(self) -> None:
        """With ``t0`` the time is counted from the step."""
        assert settling_time([50.0, 51.0, 52.0], [0.0, 1.0, 1.0], 0.0, 1.0, t0=50.0) == 1.0

    def test_never_settles(self) -> None:
        """A record that ends outside the band has no settling time."""
        assert settling_time([0.0, 1.0], [0.0, 0.5], 0.0, 1.0) is None


class TestSteadyStateError:
    """Mean of the last 10 s relative to the command, in percent."""

    def test_window(self) -> None:
        """Only samples with ``t > t_last - 10`` count."""
        times = [float(i) for i in range(21)]
        values = [0.0] * 11 + [2.0] * 10
        assert steady_state_error(times, values, 2.5) == pytest.approx(-20.0)

    def test_5ms_record(self) -> None:
        """A 100 s record sampled every 5 ms averages its 2000 samples from 90 s on."""
        times = [k * 5 / 1000 for k in range(20000)]
        values = [0.0 if t < 90.0 else 2.0 for t in times]
        assert steady_state_error(times, values, 2.0) == pytest.approx(0.0, abs=1e-12)

    def test_zero_command(self) -> None:
        """A zero command has no relative error."""
        with pytest.raises(ValueError, match="zero command"):
            steady_state_error([0.0], [0.0], 0.0)


class TestValidation:
    """Malformed records are refused with a clear error."""

    def test_ragged(self) -> None:
        """Times and values of different lengths are an error."""
        with pytest.raises(ValueError, match="2 times but 1 values"):
            rise_time([0.0, 1.0], [0.0], 0.0, 1.0)

    def test_empty(self) -> None:
        """An empty record is an error."""
        with pytest.raises(ValueError, match="empty"):
            overshoot([], [], 0.0, 1.0)

    def test_zero_amplitude(self) -> None:
        """A step from a value to itself cannot be normalised."""
        with pytest.raises(ValueError, match="zero amplitude"):
            settling_time([0.0], [1.0], 1.0, 1.0)


class TestRequirement:
    """A bound on one figure."""

    def test_holds(self) -> None:
        """``value <= limit`` holds; a missing figure fails."""
        req = Requirement("P1", "settling_time", 10.0, "s")
        assert req.holds(10.0)
        assert not req.holds(10.01)
        assert not req.holds(None)

    def test_absolute(self) -> None:
        """An absolute bound compares ``|value|``."""
        req = Requirement("P4", "steady_state_error", 5.0, "%", absolute=True)
        assert req.holds(-4.9)
        assert not req.holds(-5.1)


class TestEvaluate:
    """A scenario's figures and verdicts from one record."""

    REQS = (
        Requirement("P1", "settling_time", 10.0, "s"),
        Requirement("P2", "overshoot", 10.0, "%"),
        Requirement("P3", "rise_time", 6.0, "s"),
        Requirement("P4", "steady_state_error", 5.0, "%", absolute=True),
    )

    def test_figures_and_verdicts(self) -> None:
        """A second-order response gets all four figures and one verdict per requirement."""
        times, values = second_order(0.5, 1.0, 60.0)
        values = [2.5 * v for v in values]
        scenario = Scenario(1, "vz", "", 60.0, "fd.vz", 0.0, 2.5, requirements=self.REQS)
        m = evaluate(scenario, times, values)
        assert isinstance(m, StepMetrics)
        assert m.rise_time == rise_time(times, values, 0.0, 2.5)
        assert m.overshoot == pytest.approx(
            100.0 * math.exp(-0.5 * math.pi / math.sqrt(0.75)), abs=1e-4
        )
        assert m.settling_time == settling_time(times, values, 0.0, 2.5)
        assert m.steady_state_error == pytest.approx(0.0, abs=1e-6)
        assert m.verdicts is not None
        assert [(v.requirement.name, v.passed) for v in m.verdicts] == [
            ("P1", True),
            ("P2", False),
            ("P3", True),
            ("P4", True),
        ]
        assert m.passed is False

    def test_no_requirements(self) -> None:
        """Without requirements there are no verdicts and no overall result."""
        times, values = first_order(1.0, 20.0)
        m = evaluate(Scenario(2, "x", "", 20.0, "m.y", 0.0, 1.0), times, values)
        assert m.verdicts is None
        assert m.passed is None

    def test_window(self) -> None:
        """The step time and end time select the samples; settling counts from the step."""
        times = [float(i) for i in range(100)]
        values = [0.0 if t < 50.0 else (1.0 if t < 80.0 else 5.0) for t in times]
        scenario = Scenario(3, "h", "", 100.0, "m.y", 0.0, 1.0, step_time=50.0, end_time=79.0)
        m = evaluate(scenario, times, values)
        assert m.settling_time == 0.0
        assert m.overshoot == 0.0
        assert m.steady_state_error == pytest.approx(0.0)

    def test_a_short_record_measures_only_what_it_determines(self) -> None:
        """20 s of a 60 s scenario, tau = 4 s: the rise (8.8 s) is final, the rest is not.

        The rise time 4 ln 9 = 8.79 s breaks P3 (<= 6 s): a measured failure
        fails the run. The peak, the settling and the mean of the last 10 s
        (50-60 s) can still change: unmeasured, with the window each needs.
        """
        times, values = first_order(4.0, 20.0)
        scenario = Scenario(1, "vz", "", 60.0, "fd.vz", 0.0, 1.0, requirements=self.REQS)
        m = evaluate(scenario, times, values, until=20.0)
        assert m.rise_time == pytest.approx(4.0 * math.log(9.0), abs=2e-3)
        assert (m.overshoot, m.settling_time, m.steady_state_error) == (None, None, None)
        assert dict(m.unmeasured) == {
            "overshoot": (0.0, 60.0),
            "settling_time": (0.0, 60.0),
            "steady_state_error": (50.0, 60.0),
        }
        assert m.verdicts is not None
        assert [(v.requirement.name, v.passed, v.needs) for v in m.verdicts] == [
            ("P1", None, (0.0, 60.0)),
            ("P2", None, (0.0, 60.0)),
            ("P3", False, None),
            ("P4", None, (50.0, 60.0)),
        ]
        assert m.passed is False

    def test_a_record_before_the_rise_decides_nothing(self) -> None:
        times, values = first_order(4.0, 2.0)
        scenario = Scenario(1, "vz", "", 60.0, "fd.vz", 0.0, 1.0, requirements=self.REQS)
        m = evaluate(scenario, times, values)
        assert "rise_time" in m.unmeasured
        assert m.verdicts is not None
        assert all(v.passed is None for v in m.verdicts)
        assert m.passed is True  # nothing measured fails

    def test_a_longer_record_measures_the_scenario_window(self) -> None:
        """A 90 s record of a 60 s scenario: P4 averages 50-60 s, not the record's 80-90 s."""
        times, values = first_order(1.0, 90.0)
        values = [v + (1.0 if t > 60.0 else 0.0) for t, v in zip(times, values, strict=True)]
        m = evaluate(Scenario(1, "x", "", 60.0, "m.y", 0.0, 1.0), times, values)
        assert m.steady_state_error == pytest.approx(0.0, abs=1e-6)
        assert not m.unmeasured

    def test_empty_window(self) -> None:
        """A window with no sample is an error."""
        scenario = Scenario(3, "h", "", 10.0, "m.y", 0.0, 1.0, step_time=50.0)
        with pytest.raises(ValueError, match="no sample"):
            evaluate(scenario, [0.0, 1.0], [0.0, 1.0])
