"""The R-ROSACE models reproduce the figures of the R-ROSACE specification ("the spec").

The spec gives the ROSACE equations and the figures measured with the public C
implementation of ROSACE; ``docs/rrosace.md`` summarises the case study.

The models run here under a plain synchronous loop, the one of S1's example
(spec section 4, "Execution order inside one 5 ms base step"): every 5 ms base
step, elevator, engine and flight dynamics (reading the fresh actuator
outputs), the filters that are due, flight mode and FCU, the FCC lanes that are
due in the order COM1, COM2, MON1, MON2, then the cables; the actuators read
the cables' output of the previous base step. ``other_master_in_law`` is
cross-wired as the spec's labelled assumption says: MON2 reads MON1's fresh
flag, MON1 reads MON2's flag of the previous cycle. The sample at
``t = k * 0.005 s`` is the plant output of base step ``k`` (spec section 6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from types import MappingProxyType, ModuleType
from typing import TYPE_CHECKING, Any

import pytest

from sla_sea.engines.implementation import ImplementationError, load_module
from sla_sea.engines.metrics import evaluate, settling_time
from sla_sea.model import Model, Port, Sla

if TYPE_CHECKING:
    from collections.abc import Mapping

    from sla_sea.model import Value

MODELS_FILE = Path(__file__).resolve().parents[1] / "examples" / "rrosace" / "models.py"

#: Periods in ms of S1's example (spec section 4).
PERIODS: dict[str, int] = {
    "engine": 5,
    "elevator": 5,
    "flight_dynamics": 5,
    "h_filter": 20,
    "vz_filter": 10,
    "va_filter": 10,
    "q_filter": 10,
    "az_filter": 10,
    "flight_mode": 20,
    "fcu": 20,
    "fcc1_com": 20,
    "fcc1_mon": 20,
    "fcc2_com": 20,
    "fcc2_mon": 20,
    "cables": 5,
}


@cache
def rrosace() -> ModuleType:
    """Import the models module once, from its file."""
    return load_module(str(MODELS_FILE))


def make_sla(periods: Mapping[str, int] | None = None) -> Sla:
    """Build an R-ROSACE SLA (models only) with the module's port names and initial values."""
    mod = rrosace()
    chosen = {**PERIODS, **(periods or {})}
    models = []
    for name, period in chosen.items():
        ins, outs = mod.PORTS[name]
        models.append(
            Model(
                name=name,
                period=period,
                inputs=tuple(Port(p) for p in ins),
                outputs=tuple(Port(p) for p in outs),
                initial=MappingProxyType(dict(mod.INITIAL_VALUES[name])),
            )
        )
    return Sla(name="rrosace", time_unit="ms", models=tuple(models))


def num(value: Value) -> float:
    """Convert a scalar port value to ``float``."""
    assert not isinstance(value, tuple)
    return float(value)


@dataclass
class Run:
    """Traces of one plain-loop run, sampled every base step (5 ms)."""

    t: list[float] = field(default_factory=list)
    h: list[float] = field(default_factory=list)
    vz: list[float] = field(default_factory=list)
    va: list[float] = field(default_factory=list)
    az: list[float] = field(default_factory=list)
    vz_f: list[float] = field(default_factory=list)
    delta_e_c: list[float] = field(default_factory=list)
    delta_th_c: list[float] = field(default_factory=list)
    #: Per FCC cycle (20 ms): time in ms, COM1's outputs, relays and flags.
    fcc_t: list[int] = field(default_factory=list)
    com1: list[tuple[float, float]] = field(default_factory=list)
    mon: list[tuple[bool, bool, bool, bool, bool, bool]] = field(default_factory=list)


def run_loop(
    duration_s: float,
    *,
    scenario: int = 1,
    faults: Mapping[str, tuple[int, float]] | None = None,
    cross_wire: bool = True,
) -> Run:
    """Run S1's synchronous loop for ``duration_s`` seconds (``duration_s / 0.005`` base steps)."""
    mod = rrosace()
    sla = make_sla()
    impls = mod.build(sla, scenario=scenario, faults=faults)
    elevator = impls["elevator"].step
    engine = impls["engine"].step
    dynamics = impls["flight_dynamics"].step
    h_filter = impls["h_filter"].step
    vz_filter = impls["vz_filter"].step
    va_filter = impls["va_filter"].step
    q_filter = impls["q_filter"].step
    az_filter = impls["az_filter"].step
    flight_mode = impls["flight_mode"].step
    fcu = impls["fcu"].step
    com1 = impls["fcc1_com"].step
    com2 = impls["fcc2_com"].step
    mon1 = impls["fcc1_mon"].step
    mon2 = impls["fcc2_mon"].step
    cables = impls["cables"].step
    init = mod.INITIAL_VALUES

    cab: Mapping[str, Value] = dict(init["cables"])
    filtered: dict[str, Value] = {
        "h_f": init["h_filter"]["h_f"],
        "vz_f": init["vz_filter"]["vz_f"],
        "va_f": init["va_filter"]["va_f"],
        "q_f": init["q_filter"]["q_f"],
        "az_f": init["az_filter"]["az_f"],
    }
    pilot: dict[str, Value] = {**init["flight_mode"], **init["fcu"]}
    c1: Mapping[str, Value] = init["fcc1_com"]
    c2: Mapping[str, Value] = init["fcc2_com"]
    m1: Mapping[str, Value] = init["fcc1_mon"]
    m2: Mapping[str, Value] = init["fcc2_mon"]
    # Without cross-wiring, S1's constants: FCC1 sees "not master", FCC2 "master".
    other1: Value = False
    other2: Value = True

    run = Run()
    steps = round(duration_s * 200)
    for k in range(steps):
        t = 5 * k
        el = elevator(t, {"delta_e_c": cab["delta_e_c"]})
        en = engine(t, {"delta_th_c": cab["delta_th_c"]})
        fd = dynamics(t, {"delta_e": el["delta_e"], "T": en["T"]})
        if t % 20 == 0:
            filtered.update(h_filter(t, {"h": fd["h"]}))
        if t % 10 == 0:
            filtered.update(vz_filter(t, {"vz": fd["vz"]}))
            filtered.update(va_filter(t, {"va": fd["va"]}))
            filtered.update(q_filter(t, {"q": fd["q"]}))
            filtered.update(az_filter(t, {"az": fd["az"]}))
        if t % 20 == 0:
            pilot.update(flight_mode(t, {}))
            pilot.update(fcu(t, {}))
            lane_in = {**filtered, **pilot}
            c1 = com1(t, lane_in)
            c2 = com2(t, lane_in)
            if cross_wire:
                other1 = m2["master_in_law"]
            m1 = mon1(
                t,
                {
                    **lane_in,
                    "delta_e_c_monitored": c1["delta_e_c"],
                    "delta_th_c_monitored": c1["delta_th_c"],
                    "other_master_in_law": other1,
                },
            )
            if cross_wire:
                other2 = m1["master_in_law"]
            m2 = mon2(
                t,
                {
                    **lane_in,
                    "delta_e_c_monitored": c2["delta_e_c"],
                    "delta_th_c_monitored": c2["delta_th_c"],
                    "other_master_in_law": other2,
                },
            )
            run.fcc_t.append(t)
            run.com1.append((num(c1["delta_e_c"]), num(c1["delta_th_c"])))
            run.mon.append(
                (
                    bool(m1["relay_delta_e_c"]),
                    bool(m1["relay_delta_th_c"]),
                    bool(m1["master_in_law"]),
                    bool(m2["relay_delta_e_c"]),
                    bool(m2["relay_delta_th_c"]),
                    bool(m2["master_in_law"]),
                )
            )
        cab = cables(
            t,
            {
                "delta_e_c_partial_1": c1["delta_e_c"],
                "delta_th_c_partial_1": c1["delta_th_c"],
                "relay_delta_e_c_1": m1["relay_delta_e_c"],
                "relay_delta_th_c_1": m1["relay_delta_th_c"],
                "delta_e_c_partial_2": c2["delta_e_c"],
                "delta_th_c_partial_2": c2["delta_th_c"],
                "relay_delta_e_c_2": m2["relay_delta_e_c"],
                "relay_delta_th_c_2": m2["relay_delta_th_c"],
            },
        )
        run.t.append(t / 1000)
        run.h.append(num(fd["h"]))
        run.vz.append(num(fd["vz"]))
        run.va.append(num(fd["va"]))
        run.az.append(num(fd["az"]))
        run.vz_f.append(num(filtered["vz_f"]))
        run.delta_e_c.append(num(cab["delta_e_c"]))
        run.delta_th_c.append(num(cab["delta_th_c"]))
    return run


@cache
def scenario1() -> Run:
    """Scenario 1 over its 100 s, computed once for all tests."""
    return run_loop(100.0, scenario=1)


def max_step(values: list[float]) -> tuple[float, int]:
    """Largest ``|v[i] - v[i-1]|`` and its index ``i``."""
    best, at = 0.0, 0
    for i in range(1, len(values)):
        d = abs(values[i] - values[i - 1])
        if d > best:
            best, at = d, i
    return best, at


class TestScenario1:
    """Case 1, Vz 0 -> 2.5 m/s in COMMANDED mode, against spec section 6."""

    def test_rise_time(self) -> None:
        """P3: 10-90 % rise time 5.184 s, from t10 = 2.522 s to t90 = 7.706 s."""
        run = scenario1()
        m = evaluate(rrosace().SCENARIOS[1], run.t, run.vz)
        assert m.t10 == pytest.approx(2.522, abs=5e-4)
        assert m.t90 == pytest.approx(7.706, abs=5e-4)
        assert m.rise_time == pytest.approx(5.184, abs=5e-4)

    def test_overshoot(self) -> None:
        """P2: overshoot 3.82 %, peak 2.5954 m/s at t = 11.84 s."""
        run = scenario1()
        m = evaluate(rrosace().SCENARIOS[1], run.t, run.vz)
        assert m.overshoot == pytest.approx(3.82, abs=5e-3)
        assert m.peak_value == pytest.approx(2.5954, abs=5e-5)
        assert m.peak_time == pytest.approx(11.84, abs=5e-3)

    def test_settling_time(self) -> None:
        """P1: settling 8.36 s at +-5 % and 14.91 s at +-2 %."""
        run = scenario1()
        m = evaluate(rrosace().SCENARIOS[1], run.t, run.vz)
        assert m.settling_time == pytest.approx(8.36, abs=5e-3)
        assert settling_time(run.t, run.vz, 0.0, 2.5, band=0.02) == pytest.approx(14.91, abs=5e-3)

    def test_steady_state_error(self) -> None:
        """P4: mean Vz over 90-100 s is 2.47951 m/s, an error of -0.82 %."""
        run = scenario1()
        m = evaluate(rrosace().SCENARIOS[1], run.t, run.vz)
        mean = sum(run.vz[18000:]) / len(run.vz[18000:])
        assert run.t[18000] == 90.0
        assert mean == pytest.approx(2.47951, abs=5e-6)
        assert m.steady_state_error == pytest.approx(-0.82, abs=5e-3)

    def test_requirements_met(self) -> None:
        """All four requirements P1-P4 hold on case 1."""
        run = scenario1()
        m = evaluate(rrosace().SCENARIOS[1], run.t, run.vz)
        assert m.verdicts is not None
        assert [v.requirement.name for v in m.verdicts] == ["P1", "P2", "P3", "P4"]
        assert m.passed is True

    def test_filtered_vz(self) -> None:
        """On vz_f: rise 5.186 s, overshoot 3.82 %, settling 8.82 s (15.37 s at +-2 %)."""
        run = scenario1()
        m = evaluate(rrosace().SCENARIOS[1], run.t, run.vz_f)
        assert m.rise_time == pytest.approx(5.186, abs=5e-4)
        assert m.overshoot == pytest.approx(3.82, abs=5e-3)
        assert m.settling_time == pytest.approx(8.82, abs=5e-3)
        assert m.steady_state_error == pytest.approx(-0.82, abs=5e-3)
        assert settling_time(run.t, run.vz_f, 0.0, 2.5, band=0.02) == pytest.approx(15.37, abs=5e-3)

    def test_other_figures(self) -> None:
        """5-95 % rise 6.33 s (2.03 -> 8.36 s); first reach of 2.5 m/s at 9.34 s."""
        from sla_sea.engines.metrics import crossing_time, rise_time

        run = scenario1()
        assert rise_time(run.t, run.vz, 0.0, 2.5, low=0.05, high=0.95) == pytest.approx(
            6.33, abs=5e-3
        )
        assert crossing_time(run.t, run.vz, 0.0, 2.5, 0.05) == pytest.approx(2.03, abs=5e-3)
        assert crossing_time(run.t, run.vz, 0.0, 2.5, 0.95) == pytest.approx(8.36, abs=5e-3)
        assert crossing_time(run.t, run.vz, 0.0, 2.5, 1.0) == pytest.approx(9.34, abs=5e-3)

    def test_other_signals(self) -> None:
        """Va in 229.952-230.16 m/s, h 9763.71 m at 100 s, commands as in the spec."""
        run = scenario1()
        assert min(run.va) == pytest.approx(229.952, abs=5e-4)
        assert max(run.va) == pytest.approx(230.16, abs=5e-3)
        # The spec's "h at 100 s" is the last sample (t = 99.995 s), which S1's example
        # prints under the label 100.000 s.
        assert run.h[-1] == pytest.approx(9763.71, abs=5e-3)
        assert run.delta_th_c[0] == pytest.approx(1.5869, abs=5e-5)
        assert run.delta_th_c[-1] == pytest.approx(1.3606, abs=5e-5)
        assert run.delta_e_c[0] == pytest.approx(0.012010, abs=5e-7)
        assert run.delta_e_c[-1] == pytest.approx(0.013249, abs=5e-7)
        assert max(run.delta_e_c) == pytest.approx(0.014245, abs=5e-7)

    def test_com_output_changes(self) -> None:
        """Largest change between FCC cycles: 3.14e-5 rad on delta_e_c, 8.46e-4 on delta_th_c."""
        run = scenario1()
        de, _ = max_step([c[0] for c in run.com1])
        dth, at = max_step([c[1] for c in run.com1])
        assert de == pytest.approx(3.14e-5, abs=5e-8)
        assert dth == pytest.approx(8.46e-4, abs=5e-7)
        assert (run.fcc_t[at - 1], run.fcc_t[at]) == (5660, 5680)

    def test_relays_never_trip(self) -> None:
        """FCC1 stays master with its relays closed; FCC2's stay open."""
        run = scenario1()
        assert set(run.mon) == {(True, True, True, False, False, False)}


class TestTrim:
    """The plant at trim and the altitude hold with the 50 s wait."""

    def test_trim_az(self) -> None:
        """At trim the computed az is 6.96e-6 m/s^2, not exactly 0 (rounded trim values)."""
        impls = rrosace().build(make_sla())
        fd = impls["flight_dynamics"]
        out = fd.step(0, {"delta_e": rrosace().DELTA_E_EQ, "T": rrosace().T_EQ})
        assert out["az"] == pytest.approx(6.96e-6, abs=5e-9)
        assert out["h"] == 10000.0
        assert out["va"] == pytest.approx(230.0, abs=1e-12)
        assert out["vz"] == pytest.approx(0.0, abs=1e-12)

    def test_altitude_hold_50s(self) -> None:
        """Scenario 3's first 50 s: h stays within 2.61e-3 m of 10000 m (+2.604e-3 at 9.18 s)."""
        run = run_loop(50.0, scenario=3)
        dev = [h - 10000.0 for h in run.h]
        worst = max(range(len(dev)), key=lambda i: abs(dev[i]))
        assert abs(dev[worst]) <= 2.61e-3
        assert dev[worst] == pytest.approx(2.604e-3, abs=5e-7)
        assert run.t[worst] == pytest.approx(9.18, abs=5e-3)


class TestScenario2:
    """Case 2, Va 230 -> 235 m/s, for information (spec section 6)."""

    def test_figures(self) -> None:
        """Rise 11.65 s, overshoot 3.53 %, settling 17.285 s (30.545 s at +-2 %), Vz in range."""
        run = run_loop(60.0, scenario=2)
        m = evaluate(rrosace().SCENARIOS[2], run.t, run.va)
        assert m.rise_time == pytest.approx(11.65, abs=5e-3)
        assert m.overshoot == pytest.approx(3.53, abs=5e-3)
        assert m.settling_time == pytest.approx(17.285, abs=5e-4)
        assert settling_time(run.t, run.va, 230.0, 235.0, band=0.02) == pytest.approx(
            30.545, abs=5e-4
        )
        assert min(run.vz) == pytest.approx(-0.233, abs=5e-4)
        assert max(run.vz) == pytest.approx(0.011, abs=5e-4)
        assert m.verdicts is None
        assert m.passed is None


class TestScenario3:
    """Case 3, hold 10000 m for 50 s, then climb to 11000 m (600 s run)."""

    def test_figures(self) -> None:
        """Band entry at 438.165 s, peak 11001.54 m, 11000.28 m at 500 s, 11000.000 m at 600 s."""
        run = run_loop(600.0, scenario=3)
        assert max(abs(h - 10000.0) for h in run.h[:10000]) <= 2.61e-3
        m = evaluate(rrosace().SCENARIOS[3], run.t, run.h)
        assert m.settling_time is not None
        assert m.settling_time + 50.0 == pytest.approx(438.165, abs=5e-4)
        assert m.peak_value == pytest.approx(11001.54, abs=5e-3)
        assert run.h[100000] == pytest.approx(11000.28, abs=5e-3)
        assert run.h[-1] == pytest.approx(11000.000, abs=5e-4)
        i_min = min(range(len(run.vz)), key=run.vz.__getitem__)
        assert run.vz[i_min] == pytest.approx(-2.599, abs=5e-4)
        assert run.t[i_min] == pytest.approx(61.875, abs=5e-4)
        climb = run.vz[18000:87000]
        assert min(climb) >= -2.4787 - 5e-5
        assert max(climb) <= -2.4756 + 5e-5


@pytest.mark.slow
class TestScenario4:
    """Case 4, the proposed altitude staircase (2500 s run, about 3 s of CPython)."""

    def test_staircase(self) -> None:
        """Each altitude step is reached and held; the final 3500 m descent settles at 8000 m."""
        run = run_loop(2500.0, scenario=4)
        for t_s, h_c in ((349.995, 10500.0), (649.995, 11000.0), (949.995, 11500.0)):
            assert run.h[round(t_s * 200)] == pytest.approx(h_c, abs=1e-2)
        m = evaluate(rrosace().SCENARIOS[4], run.t, run.h)
        assert m.settling_time is not None
        assert m.settling_time + 950.0 < 2500.0
        assert run.h[-1] == pytest.approx(8000.0, abs=1e-2)
        assert max(abs(v) for v in run.vz) < 2.7


class TestFccFault:
    """+0.01 rad on FCC1 COM's elevator command from t = 20 s (spec 3.6)."""

    def test_takeover(self) -> None:
        """MON1 opens its delta_e relay at 20.000 s, FCC2 takes over; delta_th opens at 20.020 s."""
        run = run_loop(21.0, scenario=1, faults={"fcc1_com": (20000, 0.01)})
        states = dict(zip(run.fcc_t, run.mon, strict=True))
        assert states[19980] == (True, True, True, False, False, False)
        assert states[20000] == (False, True, False, True, True, True)
        assert states[20020] == (False, False, False, True, True, True)
        assert states[20980] == (False, False, False, True, True, True)
        # The cables switch to FCC2 in the same cycle: the actuator commands stay continuous.
        de, _ = max_step(run.delta_e_c)
        assert de < 1e-3
        assert all(x != 0.0 for x in run.delta_th_c)

    def test_no_fault_before(self) -> None:
        """The bias is applied only from its start time on."""
        com = rrosace().FccCom("fcc1_com", 0.02, delta_e_bias_after=(40, 0.5))
        inputs: dict[str, Value] = {
            "mode": 2,
            "h_f": 10000.0,
            "vz_f": 0.0,
            "va_f": 230.0,
            "q_f": 0.0,
            "az_f": 0.0,
            "h_c": 10000.0,
            "vz_c": 0.0,
            "va_c": 230.0,
        }
        e0 = com.step(0, inputs)["delta_e_c"]
        e1 = com.step(20, inputs)["delta_e_c"]
        e2 = com.step(40, inputs)["delta_e_c"]
        assert e0 == e1 == rrosace().DELTA_E_EQ
        assert e2 == pytest.approx(rrosace().DELTA_E_EQ + 0.5)


class TestCables:
    """The relay wiring picks the first healthy FCC, else sends zeros."""

    @staticmethod
    def inputs(r1: tuple[bool, bool], r2: tuple[bool, bool]) -> dict[str, Value]:
        """Cable inputs with FCC1 commanding (1.0, 2.0) and FCC2 (3.0, 4.0)."""
        return {
            "delta_e_c_partial_1": 1.0,
            "delta_th_c_partial_1": 2.0,
            "relay_delta_e_c_1": r1[0],
            "relay_delta_th_c_1": r1[1],
            "delta_e_c_partial_2": 3.0,
            "delta_th_c_partial_2": 4.0,
            "relay_delta_e_c_2": r2[0],
            "relay_delta_th_c_2": r2[1],
        }

    def test_priority(self) -> None:
        """FCC1 wins when both have their relays closed; FCC2 when only it has."""
        cables = rrosace().Cables()
        assert cables.step(0, self.inputs((True, True), (True, True))) == {
            "delta_e_c": 1.0,
            "delta_th_c": 2.0,
        }
        assert cables.step(5, self.inputs((True, False), (True, True))) == {
            "delta_e_c": 3.0,
            "delta_th_c": 4.0,
        }

    def test_both_open_sends_zeros(self) -> None:
        """No FCC with both relays closed: 0.0 / 0.0, not the last value."""
        cables = rrosace().Cables()
        cables.step(0, self.inputs((True, True), (False, False)))
        assert cables.step(5, self.inputs((True, False), (False, True))) == {
            "delta_e_c": 0.0,
            "delta_th_c": 0.0,
        }

    def test_both_masters_drop_relays(self) -> None:
        """Two healthy MONs that each see the other as master both open their relays."""
        mod = rrosace()
        impls = mod.build(make_sla())
        lane_in: dict[str, Value] = {
            "mode": 2,
            "h_f": 10000.0,
            "vz_f": 0.0,
            "va_f": 230.0,
            "q_f": 0.0,
            "az_f": 0.0,
            "h_c": 10000.0,
            "vz_c": 0.0,
            "va_c": 230.0,
            "delta_e_c_monitored": mod.DELTA_E_EQ,
            "delta_th_c_monitored": mod.DELTA_TH_EQ,
            "other_master_in_law": True,
        }
        out1 = impls["fcc1_mon"].step(0, lane_in)
        out2 = impls["fcc2_mon"].step(0, lane_in)
        assert (
            out1
            == out2
            == {
                "relay_delta_e_c": False,
                "relay_delta_th_c": False,
                "master_in_law": False,
            }
        )
        cab = impls["cables"].step(
            0,
            {
                "delta_e_c_partial_1": mod.DELTA_E_EQ,
                "delta_th_c_partial_1": mod.DELTA_TH_EQ,
                "relay_delta_e_c_1": out1["relay_delta_e_c"],
                "relay_delta_th_c_1": out1["relay_delta_th_c"],
                "delta_e_c_partial_2": mod.DELTA_E_EQ,
                "delta_th_c_partial_2": mod.DELTA_TH_EQ,
                "relay_delta_e_c_2": out2["relay_delta_e_c"],
                "relay_delta_th_c_2": out2["relay_delta_th_c"],
            },
        )
        assert cab == {"delta_e_c": 0.0, "delta_th_c": 0.0}


class TestBuild:
    """``build`` wires scenarios, periods and faults, and refuses what it cannot run."""

    def test_covers_every_model(self) -> None:
        """Every model of the SLA gets a fresh implementation with a ``step`` method."""
        sla = make_sla()
        a = rrosace().build(sla)
        b = rrosace().build(sla)
        assert set(a) == set(sla.model_names)
        assert all(a[n] is not b[n] for n in a)

    def test_unknown_model(self) -> None:
        """A model name the module does not know is an error that names it."""
        sla = make_sla()
        extra = Model(name="autopilot", period=20)
        bad = Sla(name="x", time_unit="ms", models=(*sla.models, extra))
        with pytest.raises(ImplementationError, match="`autopilot`"):
            rrosace().build(bad)

    def test_wrong_ports(self) -> None:
        """A port name that differs from the R-ROSACE one is refused."""
        model = Model(name="engine", period=5, inputs=(Port("throttle"),), outputs=(Port("T"),))
        with pytest.raises(ImplementationError, match="`throttle`"):
            rrosace().build(Sla(name="x", time_unit="ms", models=(model,)))

    @pytest.mark.parametrize(
        ("period", "coefficients"),
        [
            (10, (0.766000101841272, -1.734903205885821)),
            (20, (0.586756156020839, -1.477888930110354)),
            (30, (0.445839214374383, -1.227970132817902)),
            (40, (0.344282786628352, -1.010643377701049)),
        ],
    )
    def test_filter_coefficients_from_period(
        self, period: int, coefficients: tuple[float, float]
    ) -> None:
        """The filter's coefficient set is the one designed for its period."""
        impl: Any = rrosace().build(make_sla({"h_filter": period}))["h_filter"]
        assert (impl.a0, impl.a1) == coefficients

    def test_filter_period_without_coefficients(self) -> None:
        """A filter period with no designed coefficient set is refused."""
        with pytest.raises(ImplementationError, match="10, 20, 30 and 40 ms"):
            rrosace().build(make_sla({"q_filter": 5}))

    def test_dt_from_period(self) -> None:
        """Each model integrates at its own SLA period."""
        impls: Any = rrosace().build(make_sla({"flight_dynamics": 10, "fcc1_com": 40}))
        assert impls["flight_dynamics"].dt == 0.01
        assert impls["engine"].dt == 0.005
        assert impls["fcc1_com"].laws.dt == 0.04

    def test_unknown_scenario(self) -> None:
        """An unknown scenario number is an error."""
        with pytest.raises(ImplementationError, match="unknown scenario 7"):
            rrosace().build(make_sla(), scenario=7)

    def test_fault_on_non_com(self) -> None:
        """Faults go only into COM lanes."""
        with pytest.raises(ImplementationError, match="`fcc1_mon`"):
            rrosace().build(make_sla(), faults={"fcc1_mon": (0, 0.1)})

    def test_undefined_mode_fails(self) -> None:
        """An FCC step in UNDEFINED mode raises, as S1's step fails."""
        com = rrosace().build(make_sla())["fcc1_com"]
        inputs: dict[str, Value] = {
            "mode": 0,
            "h_f": 10000.0,
            "vz_f": 0.0,
            "va_f": 230.0,
            "q_f": 0.0,
            "az_f": 0.0,
            "h_c": 10000.0,
            "vz_c": 0.0,
            "va_c": 230.0,
        }
        with pytest.raises(ValueError, match="flight mode 0"):
            com.step(0, inputs)

    def test_fcu_schedules(self) -> None:
        """Scenario 3 switches h_c at 50 s; scenario 4 follows the proposed staircase."""
        fcu3 = rrosace().build(make_sla(), scenario=3)["fcu"]
        assert fcu3.step(49980, {})["h_c"] == 10000.0
        assert fcu3.step(50000, {})["h_c"] == 11000.0
        fcu4 = rrosace().build(make_sla(), scenario=4)["fcu"]
        seen = [fcu4.step(t, {})["h_c"] for t in (0, 50000, 350000, 650000, 950000, 2500000)]
        assert seen == [10000.0, 10500.0, 11000.0, 11500.0, 8000.0, 8000.0]
        assert fcu4.step(0, {})["vz_c"] == -2.5
        assert rrosace().build(make_sla(), scenario=4)["flight_mode"].step(0, {}) == {"mode": 1}

    def test_scenarios(self) -> None:
        """SCENARIOS describes cases 1-4; only case 1 has requirements."""
        sc = rrosace().SCENARIOS
        assert {n: (s.duration, s.signal) for n, s in sc.items()} == {
            1: (100.0, "flight_dynamics.vz"),
            2: (60.0, "flight_dynamics.va"),
            3: (600.0, "flight_dynamics.h"),
            4: (2500.0, "flight_dynamics.h"),
        }
        assert (sc[1].start, sc[1].command) == (0.0, 2.5)
        assert sc[1].requirements is not None
        assert [(r.name, r.metric, r.limit) for r in sc[1].requirements] == [
            ("P1", "settling_time", 10.0),
            ("P2", "overshoot", 10.0),
            ("P3", "rise_time", 6.0),
            ("P4", "steady_state_error", 5.0),
        ]
        assert all(sc[n].requirements is None for n in (2, 3, 4))

    def test_initial_values_cover_outputs(self) -> None:
        """INITIAL_VALUES gives every output port of every model, at trim."""
        mod = rrosace()
        for name, (_, outs) in mod.PORTS.items():
            assert set(mod.INITIAL_VALUES[name]) == set(outs), name
        assert mod.INITIAL_VALUES["fcc1_mon"]["master_in_law"] is True
        assert mod.INITIAL_VALUES["fcc2_mon"]["relay_delta_e_c"] is False
        assert math.isclose(mod.INITIAL_VALUES["engine"]["T"], 26350.0 * mod.DELTA_TH_EQ)
