"""The control-loading twin: column MJCF + EHV actuator whose native controller is the
load cell, feel model and follower (:mod:`ffstwin.controllers.column_loop`).

EHV sizing (thesis Part B / Appendix B): A = 15.22 cm^2, P_S = 1200 psi, beta = 250 000 psi,
V_E = 11.7 in^3 (each chamber V_E/2, Eq 28), valve omega_n = 377 rad/s and zeta = 0.2 as in
the state-space model; rated flow 100 in^3/s at the 1000 psi rating gives w x X_lim =
3.0e-5 m^2 (w = 30 mm, X_lim = 1 mm), and the Appendix B current gain C_i = 89.3 cm^3/s/mA at
null load then puts I_sat at 20 mA. The valve's flow-pressure coefficient C_p of Eq 27 enters
as a cross-port leakage 1/R_i = C_p: without it the linkage mode of the twin sat 10 % above
the linear model's (12.7 vs 11.5 Hz), with it 4.8 % (12.05 Hz, pilot step, compliant link).

Inputs (magnitudes give 30 % of the column's throw, inside Part 60's 25-50 %):
``trim-step`` (host trim torque stepped at 0.1 s), ``pilot-step`` (pilot force stepped at
0.1 s), ``release`` (the pilot holds the column deflected, lets go at 1.0 s: the free
response Part 60 judges).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ffstwin.controllers.appendix_b import ColumnLinearParams
from ffstwin.controllers.column_loop import ColumnLoop
from ffstwin.controllers.feel import FeelParams, SecondOrderFeel
from ffstwin.controllers.filters import lowpass2_coefficients
from ffstwin.controllers.followers import (
    DigitalServo,
    LqrFollower,
    MracFollower,
    PositionFollower,
    VelocityFollower,
)
from ffstwin.controllers.loadcell_monitor import LoadCellMonitorParams
from ffstwin.controllers.oscillation_monitor import OscillationMonitorParams
from ffstwin.errors import FfstwinError, SimulationError
from ffstwin.mjcf.column import ColumnGeometry, build_column_spec
from ffstwin.sim.actuators.hydraulic import (
    STATE,
    CylinderParams,
    EhvActuatorParams,
    HydraulicSupplyParams,
    ServoValveParams,
)
from ffstwin.sim.recording import StateLog
from ffstwin.sim.runner import reference_times, run_steps
from ffstwin.sim.simulation import Simulation
from ffstwin.validation import check_range

__all__ = [
    "column_actuator_params",
    "ColumnConfig",
    "ColumnRecord",
    "ColumnSimulation",
    "SCHEMES",
    "INPUTS",
    "reference_model_response",
]

SCHEMES = {
    "position": PositionFollower,
    "velocity": VelocityFollower,
    "digital": DigitalServo,
    "lqr": LqrFollower,
    "mrac": MracFollower,
}
INPUTS = ("trim-step", "pilot-step", "release")
# The rigid linkage's load cell carries the oil column's ring (~100 Hz) into the model; a 20 Hz
# low-pass keeps every loop mode below the valve's at damping >= 0.17 on the linearised twin
# with the inertia-compensated model (30 Hz left the velocity and digital followers at 0.09 and
# 0.045, and the oscillation monitor tripped them; 10 Hz delays the free response 10 %).
RIGID_LOADCELL_LOWPASS_HZ = 20.0


def column_actuator_params(timestep: float = 5e-4) -> EhvActuatorParams:
    """EHV + cylinder of the control-loading actuator (module doc).

    The 2 kg piston on this oil column, k_h = 2 beta A^2 / (V_E/2) = 8.3e7 N/m, rings at
    ~1 kHz, which a 0.5 ms step cannot resolve explicitly: ``implicit_damping`` = k_h dt lets
    ``implicitfast`` integrate it implicitly (the thesis' own model has a massless piston).
    """
    b = ColumnLinearParams()  # Appendix B: beta 250 000 psi, A 15.22 cm^2, V_E 11.7 in^3, 1200 psi
    chamber = b.effective_volume / 2  # each chamber V_E / 2 (Eq 28)
    k_h = 2 * b.bulk_modulus * b.piston_area**2 / chamber
    return EhvActuatorParams(
        valve=ServoValveParams(
            spool_natural_frequency=b.valve_natural_frequency,
            spool_damping_ratio=b.valve_damping_ratio,
            saturation_current=0.020,
            spool_travel_limit=1e-3,
            port_width=0.030,
        ),
        supply=HydraulicSupplyParams(
            supply_pressure=b.supply_pressure,
            bulk_modulus=b.bulk_modulus,
            laminar_transition_pressure=5e4,
        ),
        # Appendix B's valve pressure gain C_p = 0.24243 cm^5/(N s) (Eq 27, q = q_i - C_p p) as a
        # cross-port conductance: the orifice model alone has ~50x less at null
        cylinder=CylinderParams(
            piston_area=b.piston_area,
            chamber_volume=chamber,
            half_stroke=0.05,
            internal_leakage_resistance=1.0 / b.valve_pressure_gain,
        ),
        substeps=4,
        implicit_damping=k_h * timestep,
    )


@dataclass(frozen=True)
class ColumnConfig:
    geometry: ColumnGeometry = field(default_factory=ColumnGeometry)
    linkage: str = "compliant"
    scheme: str = "velocity"
    feel: FeelParams = field(default_factory=FeelParams)
    deflection_fraction: float = 0.30  # of the throw to the stop
    # 2nd-order low-pass on the load cell into the model [Hz]; None: 20 Hz for the rigid
    # linkage (its load cell carries the ~100 Hz oil-column ring, which drives the velocity and
    # LQR followers unstable unfiltered), none for the compliant one. The digital servo always
    # uses its own compensation filter.
    loadcell_lowpass_hz: float | None = None
    # the followers' static compensation (ffstwin.controllers.static_compensation): the
    # linkage stretch and the valve leakage under a steady load, low-passed at this [Hz]
    static_compensation: bool = True
    static_filter_hz: float = 2.0
    monitor: OscillationMonitorParams = field(default_factory=OscillationMonitorParams)
    loadcell_monitor: LoadCellMonitorParams = field(default_factory=LoadCellMonitorParams)
    # the in-loop Eq 24 model's inertia less the column's own (the load cell, in the linkage,
    # does not feel it): the pilot then feels the model's inertia, not model + column
    inertia_compensation: bool = True
    # the linkage stiffness the static compensation assumes [N/m] (None: the geometry's own,
    # the designer's nominal); a robustness study sets the geometry's off and this nominal
    controller_linkage_stiffness: float | None = None
    # the follower's position gain(s) times this: a tuning study, or a mistuned loop
    position_gain_scale: float = 1.0
    # in the composed twin: take the cab's angular acceleration's load (the column's inertia
    # times it) out of the load cell before the feel model (a fixed column: no effect)
    motion_compensation: bool = True

    def __post_init__(self) -> None:
        check_range(
            "ColumnConfig", "position_gain_scale", self.position_gain_scale, "-", 0.0, 1e3,
            low_open=True,
        )  # fmt: skip
        if self.scheme not in SCHEMES:
            raise FfstwinError(
                f"unknown follower scheme {self.scheme!r}; known: {', '.join(SCHEMES)}"
            )


@dataclass
class ColumnRecord:
    t: np.ndarray
    model_angle: np.ndarray
    column_position: np.ndarray  # column angle [rad]
    piston_position: np.ndarray
    pressure_difference: np.ndarray
    loadcell_force: np.ndarray
    pilot_force: np.ndarray
    valve_current: np.ndarray
    tripped: np.ndarray | None = None  # (n,) 1 once a monitor tripped the channel
    trip_cause: np.ndarray | None = None  # (n,) its TRIP_CAUSES code (loadcell_monitor)

    @property
    def trip_cause_name(self) -> str | None:
        """Which monitor tripped the channel (a ``TRIP_CAUSES`` name), None if none did."""
        from ffstwin.controllers.loadcell_monitor import TRIP_CAUSES

        if self.tripped is None or not np.any(self.tripped > 0):
            return None
        return TRIP_CAUSES[1 if self.trip_cause is None else int(self.trip_cause[-1])]

    def columns(self) -> dict[str, np.ndarray]:
        return {
            k: getattr(self, k)
            for k in (
                "t",
                "model_angle",
                "column_position",
                "piston_position",
                "pressure_difference",
                "loadcell_force",
                "pilot_force",
                "valve_current",
            )
        }


def _input_profile(name: str, cfg: ColumnConfig):
    """(pilot force [N], trim torque [N m]) as functions of time, and the duration."""
    if name not in INPUTS:
        raise FfstwinError(f"unknown input {name!r}; known: {', '.join(INPUTS)}")
    theta = cfg.deflection_fraction * cfg.geometry.stop_angle
    torque = cfg.feel.scheduled_spring_rate * theta
    force = torque / cfg.geometry.pilot_lever
    if name == "trim-step":
        return (lambda t: 0.0), (lambda t: torque if t >= 0.1 else 0.0), 1.5
    if name == "pilot-step":
        return (lambda t: force if t >= 0.1 else 0.0), (lambda t: 0.0), 1.5
    # release: ramp to hold over 0.4 s, hold, let go at 1.0 s
    return (
        (lambda t: force * min(1.0, max(0.0, (t - 0.1) / 0.4)) if t < 1.0 else 0.0),
        (lambda t: 0.0),
        3.0,
    )


def _scale_position_gain(follower, scale: float) -> None:
    """Multiply the follower's position feedback (the LQR's position-error gains) by ``scale``."""
    if isinstance(follower, PositionFollower):
        follower.gain *= scale
    elif isinstance(follower, LqrFollower):
        follower.gain = follower.gain.copy()
        follower.gain[[0, 4]] *= scale
    else:
        follower.position_gain *= scale


def reference_model_response(
    name: str, cfg: ColumnConfig, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """The stand-alone model (thesis "model" curves) under the same input: Eq 24/25, I theta''
    + B theta' + G theta = R_p F(t) + T(t), solved exactly on the grid k dt.

    The inputs are piecewise linear (steps, the release's 0.4 s ramp and its let-go), so each
    piece between the steps - samples where the input's left limit differs from its value - is
    propagated with the exact first-order-hold transition (``scipy.signal.lsim``), its start
    state carried over, ending on the left limit: the semi-implicit Euler model the loop runs
    (what this returned before) is 0.5 % slow at 2 kHz (0.9 -> 0.1 A_d 0.1452 vs 0.1444 s),
    enough to flip a +/-10 % verdict near its edge.
    """
    from scipy.signal import lsim

    pilot, trim, duration = _input_profile(name, cfg)
    f = cfg.feel
    inertia, b, g = f.inertia, f.scheduled_damping, f.scheduled_spring_rate
    a = np.array([[0.0, 1.0], [-g / inertia, -b / inertia]])
    bmat = np.array([[0.0], [1.0 / inertia]])
    system = (a, bmat, np.array([[1.0, 0.0]]), np.array([[0.0]]))
    n = int(round(duration / dt))
    t = np.arange(n + 1) * dt

    def torque(tk: float) -> float:
        return pilot(tk) * cfg.geometry.pilot_lever + trim(tk)

    eps = 1e-9 * dt
    right = np.array([torque(tk) for tk in t])
    left = np.array([torque(tk - eps) for tk in t])
    jump = 1e-6 * max(1.0, float(np.abs(right).max()))  # a step, not a slope times eps
    steps = [k for k in range(1, n) if abs(left[k] - right[k]) > jump]
    out = np.zeros(n + 1)
    state = np.zeros(2)
    start = 0
    for stop in [*steps, n]:
        u = right[start : stop + 1].copy()
        u[-1] = left[stop]  # the piece ends on the input's left limit
        _, y, x = lsim(system, u, t[start : stop + 1] - t[start], X0=state, interp=True)
        out[start : stop + 1] = np.atleast_1d(y)
        state = np.atleast_2d(x)[-1]
        start = stop
    return t, out


def loadcell_filter(cfg: ColumnConfig, follower, dt: float):
    """The compensation biquad (b0, b1, b2, a1, a2) on the load-cell torque, or None.

    The digital servo's own: a notch at the linkage resonance (compliant) or its low-pass
    against the oil-column ring (rigid). The other followers: ``cfg.loadcell_lowpass_hz``,
    by default 20 Hz for the rigid linkage and none for the compliant one.
    """
    if isinstance(follower, DigitalServo):  # and the MRAC follower built on it
        compliant = cfg.linkage == "compliant"
        return follower.compensation(dt, cfg.geometry.linkage_frequency if compliant else None)
    fc = (
        cfg.loadcell_lowpass_hz
        if cfg.loadcell_lowpass_hz is not None
        else (RIGID_LOADCELL_LOWPASS_HZ if cfg.linkage == "rigid" else 0.0)
    )
    return lowpass2_coefficients(2 * math.pi * fc, dt) if fc > 0.0 else None


class ColumnSimulation:
    """The elevator control-loading twin; a context manager.

    The load cell, feel model and follower run natively inside every MuJoCo step
    (:mod:`ffstwin.controllers.column_loop`): the cylinder's ctrl is the trim torque [N m]
    and the pilot motor's ctrl the pilot force [N]. With ``native_loop=False`` the
    cylinder's ctrl is the valve current [A] (open-loop studies, the linkage chirp).
    """

    def __init__(self, config: ColumnConfig | None = None, native_loop: bool = True):
        from ffstwin.sim.column.channel import ColumnChannel

        self.config = cfg = config or ColumnConfig()
        self.spec = build_column_spec(cfg.geometry, cfg.linkage)
        self.channel = ch = ColumnChannel(self.spec, cfg, native_loop=native_loop)
        self.params, self.follower, self.native_loop = ch.params, ch.follower, native_loop
        self.model = self.spec.compile()
        self.sim = Simulation(self.model, keyframe="neutral")
        ch.bind(self.model)
        self._pilot, self._cyl = ch.pilot, ch.cylinder
        self._col_q, self._col_v = ch.column_q, ch.column_v
        self.loadcell = ch.loadcell

    @property
    def loop_feel_params(self) -> FeelParams:
        """The channel's (:attr:`ffstwin.sim.column.channel.ColumnChannel.loop_feel_params`)."""
        return self.channel.loop_feel_params

    def loop(self, feel) -> ColumnLoop:
        """The native loop's parameters with ``feel`` (a SecondOrderFeel or ForwardAftFeel)."""
        return self.channel.loop(feel)

    def __enter__(self) -> ColumnSimulation:
        self.sim.__enter__()
        return self

    def __exit__(self, *exc) -> None:
        self.sim.close()

    def run(
        self, input_name: str, log: StateLog | None = None, duration: float | None = None
    ) -> ColumnRecord:
        """Run one built-in input (``INPUTS``) with the Eq 24/25 feel model."""
        pilot, trim, default_duration = _input_profile(input_name, self.config)
        return self.run_custom(
            pilot, trim, default_duration if duration is None else duration, log=log
        )

    def run_custom(
        self, pilot, trim, duration: float, feel=None, log: StateLog | None = None
    ) -> ColumnRecord:
        """Run pilot force [N] and trim torque [N m] functions of time for ``duration`` [s].

        The inputs are sampled at the start of every physics step; the feel model (``feel``,
        default Eq 24/25; or a :class:`ForwardAftFeel`) and the follower run natively.

        Raises:
            SimulationError: on a hydraulic/mechanical failure (``error.partial`` holds the record).
        """
        if not self.native_loop:
            raise FfstwinError(
                "run_custom needs the native loop (ColumnSimulation(native_loop=True))"
            )
        sim, m = self.sim, self.model
        self.sim.coupling.set_controller(
            "cylinder", self.loop(SecondOrderFeel(self.loop_feel_params) if feel is None else feel)
        )
        sim.reset()
        dt = m.opt.timestep
        n = int(round(duration / dt))
        t = reference_times(n, dt)[:-1]
        controls = np.array([[pilot(tk), trim(tk)] for tk in t], dtype=float).reshape(n, 2)
        log = log if log is not None else StateLog(m, "", capacity=n + 1)
        try:
            run_steps(sim, controls, actuators=[self._pilot, self._cyl], log=log)
        except SimulationError as err:
            err.partial = self.record(log)
            raise
        return self.record(log)

    def record(self, log: StateLog) -> ColumnRecord:
        """The run's signals, derived from its state log (``ColumnRecord``, SI)."""
        return self.channel.record(log)


def linkage_chirp_run(
    config: ColumnConfig | None = None,
    duration: float = 8.0,
    amplitude: float = 2e-3,
    f0: float = 2.0,
    f1: float = 40.0,
) -> ColumnRecord:
    """Hands-off chirp on the valve (with a weak centring loop) for linkage identification."""
    from ffstwin.sim.column.identification import chirp_command

    cfg = config or ColumnConfig()
    with ColumnSimulation(cfg, native_loop=False) as cs:
        m, d, sim = cs.model, cs.sim.data, cs.sim
        sim.reset()
        dt = m.opt.timestep
        n = int(round(duration / dt))
        t = np.arange(n + 1) * dt
        cmd = chirp_command(t, amplitude, f0, f1)
        rows = np.zeros((n + 1, 8))
        adr = int(sim.coupling.act_adr[0])
        for k in range(n + 1):
            rows[k] = (
                d.time,
                0.0,
                d.qpos[cs._col_q],
                d.actuator_length[cs._cyl],
                d.act[adr + STATE["pressure_a"]] - d.act[adr + STATE["pressure_b"]],
                cs.loadcell(d),
                0.0,
                d.ctrl[cs._cyl],
            )
            if k == n:
                break
            d.ctrl[cs._cyl] = cmd[k] - 0.2 * d.actuator_length[cs._cyl]
            sim.step()
    return ColumnRecord(*rows.T)
