"""ROSACE / R-ROSACE model implementations for the ``sla_sea`` executor.

Every model of the R-ROSACE SLA (``model.yaml`` next to this file) as an object
with ``step(t, inputs) -> outputs`` (``sla_sea.engines.implementation``). The numbers
and equations are those of the public R-ROSACE library (H. Deschamps,
``hnrck/rrosace`` v1.3.0, "S1") and of the ONERA ROSACE node functions ("S3");
the expressions here keep S1's operation order, so a run is bit-for-bit
reproducible and matches the figures of S1's C implementation.

Conventions:

- every model integrates with forward Euler at **its own period in the SLA**
  (``dt = period / ticks_per_second``), and outputs its state *before* the
  update of the same call;
- the sensor filters take their coefficient set from their period: 10 ms ->
  the 100 Hz set, 20 ms -> 50 Hz, 30 ms -> the "33 Hz" set (designed for
  Ts = 0.03 s), 40 ms -> 25 Hz; any other period is refused;
- Vz is positive *downwards*; ``va_c`` is the absolute airspeed (230 at trim);
- the FCC lanes use S1's altitude hold (integrator re-initialised on every
  entry into the +-50 m band, and at the first call) and S1's ``mode`` input;
- the MON lanes compare with S1's tolerance 1e-3 on both channels and have no
  memory; the cables pick the first FCC with both relays closed,
  else send 0.0 / 0.0.

``build(sla, scenario=N)`` wires the FCU and flight-mode settings of scenario
N (see :data:`SCENARIOS` and ``docs/rrosace.md``); ``faults=`` injects an
elevator command bias into a COM lane, the paper's FCC-fault case.
"""

from __future__ import annotations

from math import atan, cos, sin, sqrt
from typing import TYPE_CHECKING, Final, cast

from sla_sea.engines.implementation import ImplementationError
from sla_sea.engines.metrics import Requirement, Scenario

if TYPE_CHECKING:
    from collections.abc import Mapping

    from sla_sea.engines.implementation import Implementation
    from sla_sea.model import Sla, Value


# --------------------------------------------------------------------------
# Trim

H_EQ: Final = 10000.0
VA_EQ: Final = 230.0
VZ_EQ: Final = 0.0
Q_EQ: Final = 0.0
AZ_EQ: Final = 0.0
THETA_EQ: Final = 0.026485847681737
DELTA_E_EQ: Final = 0.012009615652468
DELTA_TH_EQ: Final = 1.5868660794926
T_EQ: Final = 41813.9211946300056297

#: Flight modes: the integer values of S1's enum.
MODE_UNDEFINED: Final = 0
MODE_ALTITUDE_HOLD: Final = 1
MODE_COMMANDED: Final = 2

# --------------------------------------------------------------------------
# Actuators

ENGINE_TAU: Final = 0.75
ENGINE_GAIN: Final = 26350.0
ELEVATOR_OMEGA: Final = 25.0
ELEVATOR_XI: Final = 0.85

# --------------------------------------------------------------------------
# Flight dynamics

RHO_0: Final = 1.225
G_0: Final = 9.80665
T0_0: Final = 288.15
T0_H: Final = -0.0065
RS: Final = 287.05
MASS: Final = 57837.5
I_Y: Final = 3781272.0
S_WING: Final = 122.6
C_BAR: Final = 4.29
CD_0: Final = 0.016
CD_ALPHA: Final = 2.5
CD_DELTA_E: Final = 0.05
CL_ALPHA: Final = 5.5
CL_DELTA_E: Final = 0.193
ALPHA_0: Final = -0.05
CM_0: Final = 0.04
CM_ALPHA: Final = -0.83
CM_DELTA_E: Final = -1.5
CM_Q: Final = -30.0

# --------------------------------------------------------------------------
# Controllers

H_SWITCH: Final = 50.0
KP_H: Final = 0.1014048
KI_H: Final = 0.0048288
K1_INT_VA: Final = 0.049802610664357
K1_VA: Final = -0.486813084356079
K1_VZ: Final = -0.077603095495388
K1_Q: Final = 21.692383376322041
K2_INT_VZ: Final = 0.000627342822264
K2_VZ: Final = -0.003252836726554
K2_Q: Final = 0.376071446897134
K2_AZ: Final = -0.001566907423747

#: MON tolerances (S1 reuses ``RROSACE_TIME_RESOLUTION`` for both channels).
EPSILON_DELTA_E_C: Final = 1e-3
EPSILON_DELTA_TH_C: Final = 1e-3

# --------------------------------------------------------------------------
# Sensor filters: (a0, a1, b0, b1) by filter family and period in
# microseconds. Va and Vz share a family, as do q and h.

FilterCoefficients = tuple[float, float, float, float]

_SPEED_FILTERS: Final[dict[int, FilterCoefficients]] = {
    10_000: (0.956543675476034, -1.955578398054313, 0.000479064865372430, 0.000486212556348925),
    20_000: (0.914975803093201, -1.911199519984605, 0.001860178914816, 0.001916104193780),
    30_000: (0.874036784828483, -1.865563793814790, 0.004141433623051, 0.004331557390642),
    40_000: (0.837180720246048, -1.822731999002980, 0.007010380719078, 0.007438340523990),
}
_RATE_FILTERS: Final[dict[int, FilterCoefficients]] = {
    10_000: (0.766000101841272, -1.734903205885821, 0.014857648981438, 0.016239246974013),
    20_000: (0.586756156020839, -1.477888930110354, 0.049596808318647, 0.059270417591839),
    30_000: (0.445839214374383, -1.227970132817902, 0.094268996251840, 0.123600085304640),
    40_000: (0.344282786628352, -1.010643377701049, 0.137177088974822, 0.196462319952482),
}
_AZ_FILTERS: Final[dict[int, FilterCoefficients]] = {
    10_000: (0.411240701442774, -1.158045899830964, 0.107849979167580, 0.145344822444230),
    20_000: (0.169118914523145, -0.518588903229759, 0.229019233988375, 0.421510777305010),
    30_000: (0.067700864731348, -0.115832026705568, 0.263451167882487, 0.688417670143293),
    40_000: (0.028601207249487, 0.069303378493245, 0.228783762747218, 0.869120822995514),
}

#: filter model -> (input port, output port, coefficient family, equilibrium value)
_FILTERS: Final[dict[str, tuple[str, str, dict[int, FilterCoefficients], float]]] = {
    "h_filter": ("h", "h_f", _RATE_FILTERS, H_EQ),
    "vz_filter": ("vz", "vz_f", _SPEED_FILTERS, VZ_EQ),
    "va_filter": ("va", "va_f", _SPEED_FILTERS, VA_EQ),
    "q_filter": ("q", "q_f", _RATE_FILTERS, Q_EQ),
    "az_filter": ("az", "az_f", _AZ_FILTERS, AZ_EQ),
}

_TICKS_PER_SECOND: Final[dict[str, int]] = {
    "s": 1,
    "ms": 1000,
    "us": 1_000_000,
    "ns": 1_000_000_000,
}


# --------------------------------------------------------------------------
# Plant


class Engine:
    """First-order throttle lag: ``T = 26350 x``, ``dx/dt = 0.75 (delta_th_c - x)``."""

    __slots__ = ("dt", "x")

    def __init__(self, dt: float) -> None:
        self.dt = dt
        self.x = DELTA_TH_EQ

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        """Output the thrust of the current state, then integrate one period."""
        command = cast("Mapping[str, float]", inputs)["delta_th_c"]
        x = self.x
        thrust = ENGINE_GAIN * x
        self.x = x + self.dt * (-ENGINE_TAU * x + ENGINE_TAU * command)
        return {"T": thrust}


class Elevator:
    """Second-order actuator, omega = 25 rad/s, xi = 0.85; no rate or position limit."""

    __slots__ = ("dt", "x1", "x2")

    def __init__(self, dt: float) -> None:
        self.dt = dt
        self.x1 = DELTA_E_EQ
        self.x2 = 0.0

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        """Output the current deflection, then integrate one period."""
        command = cast("Mapping[str, float]", inputs)["delta_e_c"]
        x1 = self.x1
        x2 = self.x2
        x2_dot = (
            -ELEVATOR_OMEGA * ELEVATOR_OMEGA * x1
            - 2.0 * ELEVATOR_XI * ELEVATOR_OMEGA * x2
            + ELEVATOR_OMEGA * ELEVATOR_OMEGA * command
        )
        self.x1 = x1 + self.dt * x2
        self.x2 = x2 + self.dt * x2_dot
        return {"delta_e": x1}


#: Exponent of the standard-atmosphere density law.
_RHO_EXPONENT: Final = -G_0 / (RS * T0_H) - 1.0


class FlightDynamics:
    """Longitudinal rigid-body dynamics, state (u, w, q, theta, h), started at trim."""

    __slots__ = ("dt", "h", "q", "theta", "u", "w")

    def __init__(self, dt: float) -> None:
        self.dt = dt
        self.u = VA_EQ * cos(THETA_EQ)
        self.w = VA_EQ * sin(THETA_EQ)
        self.q = Q_EQ
        self.theta = THETA_EQ
        self.h = H_EQ

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        """Output h, Vz, Va, q, az of the current state, then integrate one period."""
        numbers = cast("Mapping[str, float]", inputs)
        delta_e = numbers["delta_e"]
        thrust = numbers["T"]
        u = self.u
        w = self.w
        q = self.q
        theta = self.theta
        h = self.h
        dt = self.dt

        rho = RHO_0 * (1.0 + T0_H / T0_0 * h) ** _RHO_EXPONENT
        alpha = atan(w / u)
        v = sqrt(u * u + w * w)
        qbar = 0.5 * rho * v * v
        cl = CL_DELTA_E * delta_e + CL_ALPHA * (alpha - ALPHA_0)
        cd = CD_0 + CD_DELTA_E * delta_e + CD_ALPHA * (alpha - ALPHA_0) * (alpha - ALPHA_0)
        cm = CM_0 + CM_DELTA_E * delta_e + CM_ALPHA * alpha + 0.5 * CM_Q * q * C_BAR / v
        cos_a = cos(alpha)
        sin_a = sin(alpha)
        xa = -qbar * S_WING * (cd * cos_a - cl * sin_a)
        za = -qbar * S_WING * (cd * sin_a + cl * cos_a)
        ma = qbar * C_BAR * S_WING * cm
        cos_t = cos(theta)
        sin_t = sin(theta)

        out: dict[str, Value] = {
            "h": h,
            "vz": w * cos_t - u * sin_t,
            "va": v,
            "q": q,
            "az": G_0 * cos_t + za / MASS,
        }

        self.u = u + dt * (-G_0 * sin_t - q * w + (xa + thrust) / MASS)
        self.w = w + dt * (G_0 * cos_t + q * u + za / MASS)
        self.q = q + dt * (ma / I_Y)
        self.theta = theta + dt * q
        self.h = h + dt * (u * sin_t - w * cos_t)
        return out


class SensorFilter:
    """Second-order discrete low-pass ``H(z) = (b1 z + b0) / (z^2 + a1 z + a0)``.

    Started at the equilibrium of input ``y_eq``: ``x2 = y_eq``,
    ``x1 = y_eq (1 + a1 - b1)``.
    """

    __slots__ = ("a0", "a1", "b0", "b1", "in_port", "out_port", "x1", "x2")

    def __init__(
        self, in_port: str, out_port: str, coefficients: FilterCoefficients, y_eq: float
    ) -> None:
        self.in_port = in_port
        self.out_port = out_port
        self.a0, self.a1, self.b0, self.b1 = coefficients
        self.x1 = y_eq * (1.0 + self.a1 - self.b1)
        self.x2 = y_eq

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        """Output the filtered value (one sample of delay), then update the state."""
        u = cast("Mapping[str, float]", inputs)[self.in_port]
        x2 = self.x2
        self.x2 = self.x1 + (-self.a1 * x2 + self.b1 * u)
        self.x1 = -self.a0 * x2 + self.b0 * u
        return {self.out_port: x2}


# --------------------------------------------------------------------------
# Pilot side: constant holders driven by the scenario


class FlightMode:
    """Outputs the scenario's flight mode (0 UNDEFINED, 1 ALTITUDE_HOLD, 2 COMMANDED)."""

    __slots__ = ("mode",)

    def __init__(self, mode: int) -> None:
        self.mode = mode

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        """Output the mode."""
        return {"mode": self.mode}


class Fcu:
    """Outputs the scenario's ``h_c, vz_c, va_c`` as a step function of time.

    ``schedule`` holds ``(from_tick, h_c, vz_c, va_c)`` rows in increasing
    ``from_tick`` order, the first one from tick 0; the row in force at ``t`` is
    the last one with ``from_tick <= t``.
    """

    __slots__ = ("schedule",)

    def __init__(self, schedule: tuple[tuple[int, float, float, float], ...]) -> None:
        if not schedule or schedule[0][0] != 0:
            msg = "an FCU schedule starts at tick 0"
            raise ValueError(msg)
        self.schedule = schedule

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        """Output the settings in force at ``t``."""
        row = self.schedule[0]
        for candidate in self.schedule:
            if candidate[0] > t:
                break
            row = candidate
        return {"h_c": row[1], "vz_c": row[2], "va_c": row[3]}


# --------------------------------------------------------------------------
# Flight control computers


class FlightControlLaws:
    """One FCC's three laws with their own integrators, in S1's form.

    S1 folds trim and integral gain into the Va and Vz integrators (they start
    at ``delta_th_eq`` and ``delta_e_eq``); the altitude hold re-initialises its
    integrator on each entry into the +-50 m band, and at its first call, so
    that the Vz command is continuous.
    """

    __slots__ = ("dt", "h_integrator", "need_reinit", "old_vz_c", "va_integrator", "vz_integrator")

    def __init__(self, dt: float) -> None:
        self.dt = dt
        self.h_integrator = 0.0
        self.need_reinit = True
        self.old_vz_c = 0.0
        self.va_integrator = DELTA_TH_EQ
        self.vz_integrator = DELTA_E_EQ

    def commands(self, name: str, t: int, inputs: Mapping[str, Value]) -> tuple[float, float]:
        """``(delta_e_c, delta_th_c)`` from the lane's inputs; updates the integrators.

        Raises:
            ValueError: the flight mode is UNDEFINED or unknown (S1's FCC step
                fails there too).
        """
        numbers = cast("Mapping[str, float]", inputs)
        mode = inputs["mode"]
        vz_f = numbers["vz_f"]
        va_f = numbers["va_f"]
        q_f = numbers["q_f"]
        vz_c = numbers["vz_c"]
        dt = self.dt
        if mode == MODE_ALTITUDE_HOLD:
            diff_h = numbers["h_f"] - numbers["h_c"]
            if diff_h < -H_SWITCH:
                vz_cmd = vz_c
                self.need_reinit = True
                self.old_vz_c = vz_cmd
            elif diff_h > H_SWITCH:
                vz_cmd = -vz_c
                self.need_reinit = True
                self.old_vz_c = vz_cmd
            else:
                if self.need_reinit:
                    self.h_integrator = self.old_vz_c - diff_h * KP_H
                    self.need_reinit = False
                vz_cmd = KP_H * diff_h + self.h_integrator
                self.h_integrator += dt * KI_H * diff_h
        elif mode == MODE_COMMANDED:
            vz_cmd = vz_c
        else:
            msg = (
                f"`{name}` at t={t}: flight mode {mode!r} is not ALTITUDE_HOLD (1) or COMMANDED (2)"
            )
            raise ValueError(msg)

        delta_th_c = self.va_integrator + K1_VA * (va_f - VA_EQ) + K1_VZ * vz_f + K1_Q * q_f
        self.va_integrator += dt * K1_INT_VA * (numbers["va_c"] - va_f)

        delta_e_c = self.vz_integrator + K2_VZ * vz_f + K2_Q * q_f + K2_AZ * numbers["az_f"]
        self.vz_integrator += dt * K2_INT_VZ * (vz_cmd - vz_f)
        return delta_e_c, delta_th_c


class FccCom:
    """An FCC's command lane: the laws' outputs are the partial commands.

    ``delta_e_bias_after = (tick, bias)`` adds ``bias`` (rad) to the elevator
    command output from logical time ``tick`` on: a faulty lane, for testing
    the MON. The laws' state is not affected by the bias.
    """

    __slots__ = ("bias", "bias_from", "laws", "name")

    def __init__(
        self, name: str, dt: float, *, delta_e_bias_after: tuple[int, float] | None = None
    ) -> None:
        self.name = name
        self.laws = FlightControlLaws(dt)
        if delta_e_bias_after is None:
            self.bias_from: int | None = None
            self.bias = 0.0
        else:
            self.bias_from, self.bias = delta_e_bias_after

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        """Output the partial commands (biased if a fault is active)."""
        delta_e_c, delta_th_c = self.laws.commands(self.name, t, inputs)
        if self.bias_from is not None and t >= self.bias_from:
            delta_e_c += self.bias
        return {"delta_e_c": delta_e_c, "delta_th_c": delta_th_c}


class FccMon:
    """An FCC's monitor lane: own copy of the laws, relay comparison, master in law.

    Stateless decision each cycle: a relay is opened when its
    channel differs from COM's by at least 1e-3, or when the other FCC is
    master in law. If ``other_master_in_law`` is not wired (S1's own example
    leaves it at its initial constant), ``other_default`` is used.
    """

    __slots__ = ("laws", "name", "other_default")

    def __init__(self, name: str, dt: float, *, other_default: bool) -> None:
        self.name = name
        self.laws = FlightControlLaws(dt)
        self.other_default = other_default

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        """Output the relay states and the master-in-law flag of this cycle."""
        delta_e_c, delta_th_c = self.laws.commands(self.name, t, inputs)
        numbers = cast("Mapping[str, float]", inputs)
        e_ok = abs(delta_e_c - numbers["delta_e_c_monitored"]) < EPSILON_DELTA_E_C
        th_ok = abs(delta_th_c - numbers["delta_th_c_monitored"]) < EPSILON_DELTA_TH_C
        other = inputs.get("other_master_in_law", self.other_default)
        free = not other
        return {
            "relay_delta_e_c": e_ok and free,
            "relay_delta_th_c": th_ok and free,
            "master_in_law": e_ok and th_ok and free,
        }


class Cables:
    """Relay wiring: the commands of the first FCC with both relays closed, else 0.0 / 0.0."""

    __slots__ = ()

    def step(self, t: int, inputs: Mapping[str, Value]) -> Mapping[str, Value]:
        """Route the selected FCC's commands to the actuators."""
        if inputs["relay_delta_e_c_1"] and inputs["relay_delta_th_c_1"]:
            return {
                "delta_e_c": inputs["delta_e_c_partial_1"],
                "delta_th_c": inputs["delta_th_c_partial_1"],
            }
        if inputs["relay_delta_e_c_2"] and inputs["relay_delta_th_c_2"]:
            return {
                "delta_e_c": inputs["delta_e_c_partial_2"],
                "delta_th_c": inputs["delta_th_c_partial_2"],
            }
        return {"delta_e_c": 0.0, "delta_th_c": 0.0}


# --------------------------------------------------------------------------
# Ports and initial values

_FCC_INPUTS: Final = ("mode", "h_f", "vz_f", "va_f", "q_f", "az_f", "h_c", "vz_c", "va_c")
_MON_INPUTS: Final = (
    *_FCC_INPUTS,
    "delta_e_c_monitored",
    "delta_th_c_monitored",
    "other_master_in_law",
)
_CABLES_INPUTS: Final = tuple(
    f"{port}_{n}"
    for n in (1, 2)
    for port in ("delta_e_c_partial", "delta_th_c_partial", "relay_delta_e_c", "relay_delta_th_c")
)

#: model -> (input ports, output ports), exactly as ``model.yaml`` names them.
PORTS: Final[dict[str, tuple[tuple[str, ...], tuple[str, ...]]]] = {
    "engine": (("delta_th_c",), ("T",)),
    "elevator": (("delta_e_c",), ("delta_e",)),
    "flight_dynamics": (("delta_e", "T"), ("h", "vz", "va", "q", "az")),
    **{name: ((spec[0],), (spec[1],)) for name, spec in _FILTERS.items()},
    "flight_mode": ((), ("mode",)),
    "fcu": ((), ("h_c", "vz_c", "va_c")),
    "fcc1_com": (_FCC_INPUTS, ("delta_e_c", "delta_th_c")),
    "fcc2_com": (_FCC_INPUTS, ("delta_e_c", "delta_th_c")),
    "fcc1_mon": (_MON_INPUTS, ("relay_delta_e_c", "relay_delta_th_c", "master_in_law")),
    "fcc2_mon": (_MON_INPUTS, ("relay_delta_e_c", "relay_delta_th_c", "master_in_law")),
    "cables": (_CABLES_INPUTS, ("delta_e_c", "delta_th_c")),
}

#: Inputs a model can run without (it then uses S1's constant, see :class:`FccMon`).
OPTIONAL_INPUTS: Final[dict[str, frozenset[str]]] = {
    "fcc1_mon": frozenset({"other_master_in_law"}),
    "fcc2_mon": frozenset({"other_master_in_law"}),
}

#: Initial value of every output port (as in S1's example): the plant and the
#: filters at trim, partial and cable commands at
#: trim, FCC1 relays closed and master, FCC2 relays opened and not master. The
#: flight mode and the FCU start at a scenario-independent "hold trim" setting:
#: COMMANDED with h_c = 10000 m, vz_c = 0 m/s, va_c = 230 m/s (S1's example
#: also starts in COMMANDED). They only matter to a consumer that reads them
#: before their first run.
INITIAL_VALUES: Final[dict[str, dict[str, Value]]] = {
    "engine": {"T": T_EQ},
    "elevator": {"delta_e": DELTA_E_EQ},
    "flight_dynamics": {"h": H_EQ, "vz": VZ_EQ, "va": VA_EQ, "q": Q_EQ, "az": AZ_EQ},
    "h_filter": {"h_f": H_EQ},
    "vz_filter": {"vz_f": VZ_EQ},
    "va_filter": {"va_f": VA_EQ},
    "q_filter": {"q_f": Q_EQ},
    "az_filter": {"az_f": AZ_EQ},
    "flight_mode": {"mode": MODE_COMMANDED},
    "fcu": {"h_c": H_EQ, "vz_c": 0.0, "va_c": VA_EQ},
    "fcc1_com": {"delta_e_c": DELTA_E_EQ, "delta_th_c": DELTA_TH_EQ},
    "fcc2_com": {"delta_e_c": DELTA_E_EQ, "delta_th_c": DELTA_TH_EQ},
    "fcc1_mon": {"relay_delta_e_c": True, "relay_delta_th_c": True, "master_in_law": True},
    "fcc2_mon": {"relay_delta_e_c": False, "relay_delta_th_c": False, "master_in_law": False},
    "cables": {"delta_e_c": DELTA_E_EQ, "delta_th_c": DELTA_TH_EQ},
}

# --------------------------------------------------------------------------
# Scenarios

#: scenario -> (flight mode, FCU rows ``(from_second, h_c, vz_c, va_c)``).
FCU_SETTINGS: Final[dict[int, tuple[int, tuple[tuple[float, float, float, float], ...]]]] = {
    1: (MODE_COMMANDED, ((0.0, H_EQ, 2.5, VA_EQ),)),
    2: (MODE_COMMANDED, ((0.0, H_EQ, 0.0, 235.0),)),
    3: (MODE_ALTITUDE_HOLD, ((0.0, H_EQ, -2.5, VA_EQ), (50.0, 11000.0, -2.5, VA_EQ))),
    4: (
        MODE_ALTITUDE_HOLD,
        (
            (0.0, H_EQ, -2.5, VA_EQ),
            (50.0, 10500.0, -2.5, VA_EQ),
            (350.0, 11000.0, -2.5, VA_EQ),
            (650.0, 11500.0, -2.5, VA_EQ),
            (950.0, 8000.0, -2.5, VA_EQ),
        ),
    ),
}

DEFAULT_SCENARIO: Final = 1

#: P1-P4 of the R-ROSACE paper (S5), for case 1 on Vz.
CASE1_REQUIREMENTS: Final = (
    Requirement("P1", "settling_time", 10.0, "s", description="settling time (+-5 %) <= 10 s"),
    Requirement("P2", "overshoot", 10.0, "%", description="overshoot <= 10 %"),
    Requirement("P3", "rise_time", 6.0, "s", description="rise time (10-90 %) <= 6 s"),
    Requirement(
        "P4",
        "steady_state_error",
        5.0,
        "%",
        absolute=True,
        description="|steady-state error| <= 5 %",
    ),
)

SCENARIOS: Final[dict[int, Scenario]] = {
    1: Scenario(
        number=1,
        name="vz-step",
        description="COMMANDED mode, Vz_c = +2.5 m/s (a descent) from t = 0",
        duration=100.0,
        signal="flight_dynamics.vz",
        start=VZ_EQ,
        command=2.5,
        requirements=CASE1_REQUIREMENTS,
    ),
    2: Scenario(
        number=2,
        name="va-step",
        description="COMMANDED mode, Vz_c = 0, Va_c = 235 m/s from t = 0",
        duration=60.0,
        signal="flight_dynamics.va",
        start=VA_EQ,
        command=235.0,
    ),
    3: Scenario(
        number=3,
        name="altitude-step",
        description=(
            "ALTITUDE_HOLD mode, Vz_c = -2.5 m/s; h_c = 10000 m, then 11000 m from "
            "t = 50 s (the FCU run at t = 50 s already outputs 11000)"
        ),
        duration=600.0,
        signal="flight_dynamics.h",
        start=H_EQ,
        command=11000.0,
        step_time=50.0,
    ),
    4: Scenario(
        number=4,
        name="altitude-staircase",
        description=(
            "ALTITUDE_HOLD mode, Vz_c = -2.5 m/s; h_c = 10500 m at 50 s, 11000 m at "
            "350 s, 11500 m at 650 s, 8000 m at 950 s. The paper gives no timing: "
            "this timing is our choice. Measured: the last step, "
            "11500 -> 8000 m, from 950 s"
        ),
        duration=2500.0,
        signal="flight_dynamics.h",
        start=11500.0,
        command=8000.0,
        step_time=950.0,
    ),
}


# --------------------------------------------------------------------------
# Factory


def _ticks_per_second(sla: Sla) -> int:
    per_s = _TICKS_PER_SECOND.get(sla.time_unit)
    if per_s is None:
        msg = f"unknown time unit `{sla.time_unit}` in `{sla.file}`"
        raise ImplementationError(msg)
    return per_s


def _filter_coefficients(
    sla: Sla, name: str, family: dict[int, FilterCoefficients]
) -> FilterCoefficients:
    """Pick the coefficient set designed for the filter's period (in whole microseconds)."""
    period = sla.model(name).period
    micro = period * 1_000_000
    per_s = _ticks_per_second(sla)
    coefficients = family.get(micro // per_s) if micro % per_s == 0 else None
    if coefficients is None:
        msg = (
            f"`{name}` has period {period} {sla.time_unit}: the ROSACE filters "
            "have coefficients for 10, 20, 30 and 40 ms only"
        )
        raise ImplementationError(msg)
    return coefficients


def _names(names: list[str] | tuple[str, ...]) -> str:
    return ", ".join(f"`{n}`" for n in names)


def _check_ports(sla: Sla, name: str) -> None:
    model = sla.model(name)
    inputs, outputs = PORTS[name]
    optional = OPTIONAL_INPUTS.get(name, frozenset())
    problems = [
        f"{what} {_names(ports)}"
        for what, ports in (
            ("unknown input(s)", [p for p in model.input_names if p not in inputs]),
            ("unknown output(s)", [p for p in model.output_names if p not in outputs]),
            (
                "missing input(s)",
                [p for p in inputs if p not in model.input_names and p not in optional],
            ),
            ("missing output(s)", [p for p in outputs if p not in model.output_names]),
        )
        if ports
    ]
    if problems:
        msg = f"model `{name}` does not match its R-ROSACE implementation: " + "; ".join(problems)
        raise ImplementationError(msg)


def _check_request(sla: Sla, number: int, faults: Mapping[str, tuple[int, float]]) -> None:
    if number not in FCU_SETTINGS:
        known = ", ".join(str(k) for k in sorted(FCU_SETTINGS))
        msg = f"unknown scenario {number} (known: {known})"
        raise ImplementationError(msg)
    bad_faults = [m for m in faults if m not in ("fcc1_com", "fcc2_com")]
    if bad_faults:
        msg = "faults can be injected only into `fcc1_com` or `fcc2_com`, not " + _names(bad_faults)
        raise ImplementationError(msg)
    unknown = [m for m in sla.model_names if m not in PORTS]
    if unknown:
        msg = f"no R-ROSACE implementation for model(s) {_names(unknown)}; known: " + _names(
            tuple(PORTS)
        )
        raise ImplementationError(msg)
    absent = [m for m in faults if not sla.has_model(m)]
    if absent:
        msg = f"fault on model(s) not in the SLA: {_names(absent)}"
        raise ImplementationError(msg)


def build(
    sla: Sla,
    *,
    scenario: int | None = None,
    faults: Mapping[str, tuple[int, float]] | None = None,
) -> dict[str, Implementation]:
    """Fresh implementations of every model of ``sla``, set up for ``scenario`` (default 1).

    ``faults`` maps a COM lane (``fcc1_com`` or ``fcc2_com``) to
    ``(tick, bias)``: from logical time ``tick`` (in the SLA's time unit) on,
    ``bias`` rad is added to that lane's elevator command.

    Raises:
        ImplementationError: a model name this module does not know, ports that
            differ from the R-ROSACE ones, a filter period without a coefficient
            set (10, 20, 30 or 40 ms), an unknown scenario or time unit, or a
            fault on a model that is not a COM lane of the SLA.
    """
    number = DEFAULT_SCENARIO if scenario is None else scenario
    faults = dict(faults or {})
    _check_request(sla, number, faults)
    ticks_per_s = _ticks_per_second(sla)
    mode, rows = FCU_SETTINGS[number]
    schedule = tuple((round(t_s * ticks_per_s), h_c, vz_c, va_c) for t_s, h_c, vz_c, va_c in rows)

    impls: dict[str, Implementation] = {}
    for name in sla.model_names:
        _check_ports(sla, name)
        dt = sla.model(name).period / ticks_per_s
        impl: Implementation
        if name in _FILTERS:
            in_port, out_port, family, y_eq = _FILTERS[name]
            coefficients = _filter_coefficients(sla, name, family)
            impl = SensorFilter(in_port, out_port, coefficients, y_eq)
        elif name in ("fcc1_com", "fcc2_com"):
            impl = FccCom(name, dt, delta_e_bias_after=faults.get(name))
        elif name in ("fcc1_mon", "fcc2_mon"):
            # S1's constants: FCC1 sees "not master", FCC2 sees "master".
            impl = FccMon(name, dt, other_default=name == "fcc2_mon")
        elif name == "flight_mode":
            impl = FlightMode(mode)
        elif name == "fcu":
            impl = Fcu(schedule)
        elif name == "cables":
            impl = Cables()
        else:
            impl = _PLANT[name](dt)
        impls[name] = impl
    return impls


_PLANT: Final[dict[str, type[Engine | Elevator | FlightDynamics]]] = {
    "engine": Engine,
    "elevator": Elevator,
    "flight_dynamics": FlightDynamics,
}
