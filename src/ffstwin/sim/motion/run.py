"""Closed-loop runs of the hydraulic motion base: motion control -> native jack servos -> EHVs.

A :class:`MotionProfile` gives the cue pose over time and mode events (engage, fade in,
park, power loss). :class:`MotionBaseSimulation` runs it natively: the motion control module
at the motion rate, the jack servos and hydraulics at the physics rate, the full MuJoCo state
logged every motion tick; the record (commanded and actual pose, per-jack commands, lengths,
pressures and currents, the loop-closure gap, the flow the valves draw from the supply) is
derived from that log.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from ffstwin.controllers.electric_servo import ElectricServoParams
from ffstwin.controllers.jack_servo import SERVO_STATE, JackServoParams
from ffstwin.controllers.motion_control import MODES, MotionControl, MotionControlParams, quintic
from ffstwin.controllers.motion_interlocks import TrackingTripParams
from ffstwin.controllers.motion_layout import MODE_CODES
from ffstwin.errors import FfstwinError, RunInterrupted
from ffstwin.mjcf.stewart import JACKS, TIMESTEP
from ffstwin.mjcf.stewart_geometry import StewartGeometry
from ffstwin.mjcf.stewart_kinematics import (
    DOF_NAMES,
    WorkspaceError,
    cab_pose,
    forward_kinematics,
    leg_jacobian,
)
from ffstwin.sim import interrupt
from ffstwin.sim.actuators.electric import ELECTRIC_STATE, ElectricJackParams
from ffstwin.sim.actuators.hydraulic import (
    STATE,
    EhvActuatorParams,
    HydraulicPowerUnit,
    supply_flow,
)
from ffstwin.sim.motion import electric_base
from ffstwin.sim.motion.base import (
    build_motion_base,
    jack_params,
    preloaded_states,
    static_leg_forces,
)
from ffstwin.sim.motion.jack_capability import jack_capability
from ffstwin.sim.recording import LoadedLog, StateLog, read_record
from ffstwin.sim.runner import reference_times
from ffstwin.sim.simulation import Simulation
from ffstwin.validation import check_choice, check_range

__all__ = [
    "AccumulatorParams",
    "MotionBaseConfig",
    "MotionProfile",
    "MotionRecord",
    "MotionBaseSimulation",
    "StoredMotionRecord",
    "record_table",
    "RECORD_ARRAYS",
    "EVENTS",
]

EVENTS = ("engage", "fade_in", "fade_out", "park", "power_loss")


@dataclass(frozen=True)
class AccumulatorParams:
    """Gas accumulator that keeps the supply up after a pump stop (isothermal gas).

    p = precharge_pressure * volume / (gas volume); the gas volume grows by the oil drawn,
    sum_i A |v_i| over the jacks plus ``leakage_flow``. The default, 100 L precharged to
    10 MPa, holds 52 L of oil at 20.7 MPa: a full descent of the six jacks draws 30 L
    (6 x 8.4e-3 m^2 x 0.6 m) and leaves the supply above 12 MPa.
    """

    precharge_pressure: float = 10e6  # Pa
    volume: float = 0.100  # m^3 of accumulator shell
    leakage_flow: float = 2e-4  # m^3/s drawn by valve null leakage and pilot stages

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "precharge_pressure", self.precharge_pressure, "Pa", 0.0, 1e8, low_open=True)
        check_range(o, "volume", self.volume, "m^3", 0.0, 10.0, low_open=True)
        check_range(o, "leakage_flow", self.leakage_flow, "m^3/s", 0.0, 1.0)


@dataclass(frozen=True)
class MotionBaseConfig:
    """Everything that defines a motion-base twin run."""

    geometry: StewartGeometry = field(default_factory=StewartGeometry)
    jack: EhvActuatorParams | None = None  # default: jack_params(geometry)
    servo: JackServoParams = field(default_factory=JackServoParams)
    control: MotionControlParams = field(default_factory=MotionControlParams)
    accumulator: AccumulatorParams = field(default_factory=AccumulatorParams)
    power_unit: HydraulicPowerUnit = field(default_factory=HydraulicPowerUnit)  # the HPU
    tracking_trip: TrackingTripParams = field(default_factory=TrackingTripParams)
    motion_rate: float = 500.0  # Hz, an integer divisor of the physics rate
    load_feedforward: float = 0.85  # share of the inverse dynamics sent as load pressure [-]
    load_pressure_limit: float = 0.25  # of the supply pressure: the load reference's bound
    # the jacks' technology: "hydraulic" (EHV cylinders, ``jack``/``servo``) or "electric"
    # (ball-screw jacks, ``electric_jack``/``electric_servo``;
    # :mod:`ffstwin.sim.motion.electric_base`)
    actuators: str = "hydraulic"
    electric_jack: ElectricJackParams = field(default_factory=ElectricJackParams)
    electric_servo: ElectricServoParams = field(default_factory=ElectricServoParams)
    # the share of the inverse dynamics the electric servos take as force feed-forward: all of
    # it (their current is the force; the hydraulic servo's 0.85 leaves its pressure feedback
    # room). With 0.85 the electric base's surge peaked +4.1 dB at 4.6 Hz, with 0 +14.7 dB at
    # 5.2 Hz (the platform's lightly damped surge mode on servo-stiff legs), with 1.0 +1.7 dB
    electric_load_feedforward: float = 1.0

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "load_feedforward", self.load_feedforward, "-", 0.0, 2.0)
        check_range(o, "load_pressure_limit", self.load_pressure_limit, "-", 0.0, 1.0)
        check_choice(o, "actuators", self.actuators, electric_base.ACTUATORS)
        check_range(o, "electric_load_feedforward", self.electric_load_feedforward, "-", 0.0,
                    2.0)  # fmt: skip

    @property
    def electric(self) -> bool:
        """Whether the jacks are electric."""
        return self.actuators == "electric"

    @property
    def jack_params(self) -> EhvActuatorParams:
        return self.jack or jack_params(self.geometry)


@dataclass(frozen=True)
class MotionProfile:
    """A test or cueing input: cue pose over time plus mode events.

    Attributes:
        name: identifier. duration: [s]. start_mode: "settled" or "neutral".
        cue: t [s] -> pose (x, y, z, roll, pitch, yaw) relative to neutral.
        events: (time [s], action) with action in ``EVENTS``.
    """

    name: str
    duration: float
    cue: Callable[[float], np.ndarray]
    start_mode: str = "neutral"
    events: tuple[tuple[float, str], ...] = ()
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        for t, action in self.events:
            if action not in EVENTS:
                raise FfstwinError(
                    f"profile {self.name!r}: unknown event {action!r} at t={t} s; known: {EVENTS}"
                )


@dataclass
class MotionRecord:
    """Signals of a run at the motion rate (SI; poses relative to neutral)."""

    t: np.ndarray
    pose_cmd: np.ndarray  # (n, 6) faded cue
    pose: np.ndarray  # (n, 6) actual platform pose
    leg_length_cmd: np.ndarray  # (n, 6) joint-to-joint [m]
    leg_length: np.ndarray
    pressure_a: np.ndarray
    pressure_b: np.ndarray
    current: np.ndarray
    loop_gap: np.ndarray  # (n,) largest connect-joint separation [m]
    supply_pressure: np.ndarray  # (n,)
    leg_velocity: np.ndarray  # (n, 6) [m/s]
    mode: list[str]
    prp_specific_force: np.ndarray | None = (
        None  # (n, 3) accelerometer at the PRP, site frame [m/s^2]
    )
    prp_angular_velocity: np.ndarray | None = None  # (n, 3) gyro at the PRP, site frame [rad/s]
    leg_velocity_limit: float = math.inf  # m/s the motion control held the commands to
    leg_acceleration_limit: float = math.inf  # m/s^2
    # the pressure check: leg inertia over the piston area (6, 6) [Pa per m/s^2] and each
    # leg's budget (6,) [Pa] the commanded accelerations were held to (None: no check)
    leg_pressure: np.ndarray | None = None
    pressure_budget: np.ndarray | None = None
    # each jack's command less its position as its servo measures it, (n, 6) [m]; the
    # tracking-error trip's time [s] and leg (None: it did not trip)
    leg_error: np.ndarray | None = None
    trip_time: float | None = None
    trip_leg: int | None = None
    # the flow the six valves draw from the supply, net: sum over the jacks of P->A + P->B
    # (Eq 4, :func:`ffstwin.sim.actuators.hydraulic.supply_flow`), (n,) [m^3/s] (0 on
    # electric jacks)
    supply_flow: np.ndarray | None = None
    # each jack's force on its rod (n, 6) [N]: the piston force A (p_A - p_B), or the ball
    # screw's; on electric jacks (``pressure_a``/``pressure_b`` NaN, ``current`` the motor's
    # current command, ``supply_pressure`` the DC bus [V]) the energy each drive's winding has
    # drawn so far (n, 6) [J] (0 on hydraulic jacks: their supply is ``supply_flow``)
    jack_force: np.ndarray | None = None
    drive_energy: np.ndarray | None = None

    def cab_specific_force(self) -> np.ndarray | None:
        """The PRP accelerometer in cab axes (x forward, y right, z down) [m/s^2], (n, 3)."""
        return None if self.prp_specific_force is None else self.prp_specific_force * _CAB_AXES

    def cab_angular_velocity(self) -> np.ndarray | None:
        """The PRP gyro in cab axes [rad/s], (n, 3)."""
        w = self.prp_angular_velocity
        return None if w is None else w * _CAB_AXES

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns of ``ffstwin motion`` (electric jacks: their force for the chamber
        pressures)."""
        cols = {"t": self.t}
        for k, name in enumerate(DOF_NAMES):
            cols[f"{name}_cmd"] = self.pose_cmd[:, k]
        for k, name in enumerate(DOF_NAMES):
            cols[name] = self.pose[:, k]
        electric = bool(np.all(np.isnan(self.pressure_a)))  # (no chambers: their force)
        for k in range(6):
            cols[f"leg_length_cmd_{k}"] = self.leg_length_cmd[:, k]
            cols[f"leg_length_{k}"] = self.leg_length[:, k]
            if electric:
                cols[f"force_{k}"] = self.jack_force[:, k]
            else:
                cols[f"pressure_a_{k}"] = self.pressure_a[:, k]
                cols[f"pressure_b_{k}"] = self.pressure_b[:, k]
            cols[f"current_{k}"] = self.current[:, k]
        return cols


_CAB_AXES = np.array([1.0, -1.0, -1.0])  # the PRP site's MuJoCo axes (y left, z up) -> cab

# the record's per-tick arrays (the rest are constants of the run); with ``mode``, as its code,
# the columns of a log's ``/record`` table
RECORD_ARRAYS = (
    "t", "pose_cmd", "pose", "leg_length_cmd", "leg_length", "pressure_a", "pressure_b",
    "current", "loop_gap", "supply_pressure", "leg_velocity", "prp_specific_force",
    "prp_angular_velocity", "leg_error", "supply_flow", "jack_force", "drive_energy",
)  # fmt: skip


def sample(fn: Callable[[float], object], times: np.ndarray, width: int) -> np.ndarray:
    """``fn(t)`` at each of ``times`` [s], rows of ``width`` floats; a Ctrl-C is seen every
    4096 samples (an hour's cues take seconds to sample)."""
    out = np.empty((len(times), width))
    for k0 in range(0, len(times), 4096):
        interrupt.check(0.0)
        block = [fn(t) for t in times[k0 : k0 + 4096]]
        out[k0 : k0 + len(block)] = np.asarray(block, dtype=float).reshape(len(block), width)
    return out


def record_table(rec: MotionRecord) -> dict[str, np.ndarray]:
    """``rec``'s per-tick arrays as a log's ``/record`` table (the mode as its code)."""
    table = {name: getattr(rec, name) for name in RECORD_ARRAYS}
    table["mode"] = np.array([MODE_CODES[m] for m in rec.mode], dtype=float)
    return table


class StoredMotionRecord(MotionRecord):
    """A :class:`MotionRecord` whose per-tick arrays stay in a log's ``/record`` table
    (:meth:`~ffstwin.sim.recording.LogStream.add_record`), each read from the file when used:
    metrics over an hour's run hold one signal at a time. ``like``: a record of the same run
    for the constants (limits, budgets, the trip)."""

    def __init__(self, path: str | Path, like: MotionRecord):
        self.path = Path(path)
        for f in dataclasses.fields(MotionRecord):
            if f.name not in RECORD_ARRAYS and f.name != "mode":
                setattr(self, f.name, getattr(like, f.name))


def _stored(name: str) -> property:
    return property(lambda self: read_record(self.path, name),
                    doc=f"``/record/{name}`` of the log, read now")  # fmt: skip


for _name in RECORD_ARRAYS:
    setattr(StoredMotionRecord, _name, _stored(_name))
StoredMotionRecord.mode = property(
    lambda self: [MODES[int(c)] for c in read_record(self.path, "mode")],
    doc="the mode at each tick, from ``/record/mode``",
)


def leg_inertia(model: mujoco.MjModel, geometry: StewartGeometry) -> np.ndarray:
    """The legs' inertia matrix at neutral, (6, 6) [kg]: leg forces per leg acceleration,
    J^-T M J^-1 of the platform and payload (M: the platform's free-joint block of MuJoCo's
    mass matrix at the ``neutral`` keyframe; J: the leg Jacobian) plus each jack's moving mass
    on its diagonal. The motion computer's inverse dynamics (rigid bodies, velocity terms and
    gravity left out: the servo's pressure high-pass rejects the static load)."""
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, model.key("neutral").id)
    mujoco.mj_forward(model, d)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, d, full)
    a = int(model.jnt_dofadr[model.joint("platform").id])
    inv = np.linalg.inv(leg_jacobian(geometry, np.zeros(6)))
    legs = inv.T @ full[a : a + 6, a : a + 6] @ inv
    moving = [model.body_subtreemass[model.jnt_bodyid[model.joint(n).id]] for n in JACKS]
    return legs + np.diag(moving)


class MotionBaseSimulation:
    """The motion-base twin; a context manager owning the MuJoCo callbacks while open."""

    def __init__(self, config: MotionBaseConfig | None = None, extend=None):
        """``extend(spec)``: adds to the base before it is compiled (the composed twin's
        column; see :func:`ffstwin.sim.motion.base.build_motion_base`)."""
        self.config = config or MotionBaseConfig()
        c = self.config
        dt = TIMESTEP
        self.steps_per_tick = int(round(1.0 / (c.motion_rate * dt)))
        if self.steps_per_tick < 1 or abs(self.steps_per_tick * dt * c.motion_rate - 1.0) > 1e-9:
            raise FfstwinError(
                f"motion_rate {c.motion_rate} Hz is not an integer divisor of the physics rate "
                f"{1 / dt:g} Hz"
            )
        # the servo interpolates each motion tick's command over the tick
        servo = dataclasses.replace(c.servo, interpolation_steps=self.steps_per_tick)
        area = c.jack_params.cylinder.piston_area  # (the load reference's Pa, either way)
        electric = parked = None
        control = c.control
        if c.electric:
            electric = (c.electric_jack, electric_base.electric_servo(
                c.electric_jack, c.electric_servo, area, self.steps_per_tick))  # fmt: skip
            half = c.geometry.jack_stroke / 2
            control = electric_base.electric_control(control, c.electric_jack, half)
            parked = -half + control.park_margin
            # the settled pose (an engage starts from it) and what holds it
            self.parked_pose = forward_kinematics(c.geometry, c.geometry.neutral_leg_length
                                                  + parked)  # fmt: skip
            self.hold_current = electric_base.holding_current(
                c.electric_jack, static_leg_forces(c.geometry, self.parked_pose)
            )
        self.spec, self.model = build_motion_base(
            c.geometry,
            dt,
            jack=c.jack_params,
            servo=servo,
            extend=extend,
            electric=electric,
            parked=parked,
        )
        self.sim = Simulation(self.model)
        m = self.model
        # the jacks among the model's EHV actuators (the twin has the column's beside them)
        self._jk = np.array([self.sim.coupling.names.index(n) for n in JACKS])
        self._jack_u = np.array([m.actuator(n).id for n in JACKS])
        self._jack_q = np.array([m.jnt_qposadr[m.joint(n).id] for n in JACKS])
        self._jack_v = np.array([m.jnt_dofadr[m.joint(n).id] for n in JACKS])
        j = m.joint("platform")
        self._free_q = m.jnt_qposadr[j.id]
        self._free_v = int(m.jnt_dofadr[j.id])
        self._tops = np.array([m.site(f"leg{i}_top").id for i in range(6)])
        self._joints = np.array([m.site(f"platform_joint{i}").id for i in range(6)])
        acc = m.sensor("prp_accelerometer")
        gyro = m.sensor("prp_gyro")
        # sampled every tick: the PRP accelerometer, then its gyro (site frame)
        self._acc_adr = np.concatenate(
            [np.arange(int(s.adr[0]), int(s.adr[0]) + 3) for s in (acc, gyro)]
        ).astype(np.int64)
        self._jack_v = np.ascontiguousarray(self._jack_v, dtype=np.int64)
        self._jack_u = np.ascontiguousarray(self._jack_u, dtype=np.int64)
        self._start_mode = "neutral"
        self._gap_sites = np.ascontiguousarray(
            np.column_stack([self._tops, self._joints]), dtype=np.int64
        )
        self._load_u = np.array([m.actuator(f"{n}_load").id for n in JACKS], dtype=np.int64)
        inertia = leg_inertia(self.model, c.geometry)
        share = c.electric_load_feedforward if c.electric else c.load_feedforward
        self.leg_inertia = share * inertia / area
        if c.electric:
            forces = static_leg_forces(c.geometry)
            self.capability = electric_base.electric_capability(c.electric_jack, forces,
                                                                inertia, area)  # fmt: skip
        else:
            preload = preloaded_states(c.geometry, c.jack_params)
            self.capability = jack_capability(
                c.jack_params,
                preload[:, STATE["pressure_a"]] - preload[:, STATE["pressure_b"]],
                inertia,
            )
        # the motion control commands no leg faster than its valve can move it under the load
        # and plans a lagging leg's catch-up no harder than its pressure budget allows for
        # any leg pattern (else the braking curve promises more than the pressure check gives)
        cap = self.capability
        self.control = dataclasses.replace(
            control,
            leg_velocity_limit=min(control.leg_velocity_limit, cap.velocity_limit()),
            leg_braking_acceleration=min(
                control.leg_braking_acceleration, cap.acceleration_any / cap.overshoot_allowance
            ),
        )
        # ... and scales the legs' accelerations down together where they would need more
        # dynamic pressure than a leg has (MotionControl's pressure check; an electric jack
        # spends force on its rotor too)
        rotor = c.electric_jack.rotor_mass * np.eye(6) if c.electric else 0.0
        self._leg_pressure = (inertia + rotor) / area
        self._jack_row = c.jack_params.packed()  # the jacks' orifice law, for the supply flow

    def __enter__(self) -> MotionBaseSimulation:
        self.sim.__enter__()
        return self

    def __exit__(self, *exc) -> None:
        self.sim.close()

    @property
    def data(self) -> mujoco.MjData:
        return self.sim.data

    def start(self, mode: str) -> MotionControl:
        """Reset to ``mode`` ("neutral": engaged and preloaded, or "settled": on the cushions;
        electric jacks: parked above them on their brakes, the drives off)."""
        c = self.config
        sim = self.sim
        sim.keyframe = "neutral" if mode == "neutral" else "settled"
        self._start_mode = mode
        coupling = sim.coupling
        if c.electric:  # after a trip: the bus back up; the brakes as the mode has them
            user = self.model.actuator_user
            user[self._jack_u, electric_base.BUS_COLUMN] = c.electric_jack.nominal_bus_voltage
            user[self._jack_u, electric_base.BRAKE_COLUMN] = float(mode != "neutral")
            user[self._jack_u, electric_base.ENABLE_COLUMN] = float(mode == "neutral")
        else:
            supply = self.model.actuator_user[coupling.actuator_ids, coupling.supply_column].copy()
            supply[self._jk] = c.jack_params.supply.supply_pressure  # after a power loss
            coupling.set_supply_pressure(supply)
        sim.reset()
        if c.electric:
            mujoco.mj_forward(self.model, sim.data)
            ext = sim.data.actuator_length[self._jack_u]
            forces = static_leg_forces(c.geometry, None if mode == "neutral" else self.parked_pose)
            coupling.set_model_state(self._jk, electric_base.electric_preloaded_states(
                c.electric_jack, forces, ext, parked=mode != "neutral"))  # fmt: skip
            if mode != "neutral":
                self._rest()  # ... and the drives remember the torque its legs need
                rod = coupling.act_adr[self._jk] + ELECTRIC_STATE["rod_force"]
                self.hold_current = electric_base.holding_current(c.electric_jack,
                                                                  sim.data.act[rod])  # fmt: skip
            coupling.reset_controllers()  # the velocity integrals seeded with the current
        elif mode == "neutral":
            states = coupling.state()
            states[self._jk] = preloaded_states(c.geometry, c.jack_params)
            coupling.set_state(states)
            coupling.reset_controllers()  # the pressure high-passes seeded with the preload
        mc = MotionControl(
            c.geometry,
            self.control,
            dt=self.steps_per_tick * self.model.opt.timestep,
            start_mode=mode,
            initial_extension=sim.data.qpos[self._jack_q],
            leg_pressure=self._leg_pressure,
            pressure_available=self.capability.pressure_budget,
        )
        sim.data.ctrl[self._jack_u] = mc.extension
        mujoco.mj_forward(self.model, sim.data)
        return mc

    def _rest(self, seconds: float = 0.4) -> None:
        """Let the parked base sit ``seconds`` on its brakes, then call that the start (time 0,
        at rest): the forces :func:`static_leg_forces` gives leave out the legs' mass and the
        loop closures' give, and with the rotors held by the brakes nothing else would take
        the difference out (the base would start with a 60 Hz ring of 20 um on its screws)."""
        m, d = self.model, self.sim.data
        for _ in range(int(round(seconds / m.opt.timestep))):
            mujoco.mj_step(m, d)
        self.sim.check()
        d.time = 0.0
        d.qvel[:] = 0.0
        rotor = self.sim.coupling.act_adr[self._jk] + ELECTRIC_STATE["rotor_velocity"]
        d.act[rotor] = 0.0
        mujoco.mj_forward(m, d)

    def actual_pose(self) -> np.ndarray:
        """The platform pose now: (x, y, z - neutral height, roll, pitch, yaw) [m, rad]."""
        return self.poses(self.sim.data.qpos[None, :])[0]

    def log_times(self, duration: float) -> np.ndarray:
        """The times [s] of a ``duration`` run's log rows: the start, then every tick's end
        (as :meth:`run` reaches them)."""
        n = int(round(duration * self.config.motion_rate))
        dt = self.model.opt.timestep
        # (a copy: the physics steps' times, 4 per tick, are not kept)
        return reference_times(n * self.steps_per_tick, dt)[:: self.steps_per_tick].copy()

    def poses(self, qpos: np.ndarray) -> np.ndarray:
        """Platform cab poses of logged qpos rows, shape (n, 6): x forward, y right, z down,
        +roll right side down, +pitch nose up, +yaw nose right (Z-Y-X Euler angles; see
        :mod:`ffstwin.mjcf.stewart_kinematics`)."""
        q = qpos[:, self._free_q : self._free_q + 7]
        w, x, y, z = q[:, 3], q[:, 4], q[:, 5], q[:, 6]
        r00 = 1 - 2 * (y * y + z * z)
        r10 = 2 * (x * y + w * z)
        r20 = 2 * (x * z - w * y)
        r21 = 2 * (y * z + w * x)
        r22 = 1 - 2 * (x * x + y * y)
        world = np.column_stack(
            [
                q[:, 0],
                q[:, 1],
                q[:, 2] - self.config.geometry.neutral_height,
                np.arctan2(r21, r22),
                -np.arcsin(np.clip(r20, -1.0, 1.0)),
                np.arctan2(r10, r00),
            ]
        )
        return cab_pose(world)

    @interrupt.guarded
    def run(
        self,
        profile: MotionProfile,
        log: StateLog | None = None,
        inputs: dict | None = None,
        schedule=(),
        chunk_ticks: int | None = None,
        observe: Callable[[np.ndarray, MotionRecord], None] | None = None,
        keep_record: bool = True,
    ) -> MotionRecord:
        """Run ``profile`` from its start mode natively; every motion tick is logged.

        The cue is sampled at every tick start; the events, the accumulator after a power
        loss, the motion control module, the jack servos and the physics run without Python
        (:func:`ffstwin.sim.native_loop.run_motion`); the record is derived from the states,
        chunk by chunk.

        ``inputs``: actuator id -> its ctrl at every tick, (n_ticks,) or a constant, for actuators
        the motion control does not drive (the twin's pilot force and trim torque), set at each
        tick start.

        ``schedule``: (time [s], actuator id, column of ``actuator_user``, value) parameter
        changes applied at the first tick starting at or after the time (the faults of
        :mod:`ffstwin.sim.faults`); the model's parameters are restored after the run.

        ``chunk_ticks``: ticks per native call (default
        :data:`ffstwin.sim.interrupt.MOTION_CHUNK_TICKS`); between two a Ctrl-C stops the run
        as :class:`~ffstwin.errors.RunInterrupted` with the record so far (``partial``). The
        chunking changes no bit of the result. After each chunk ``observe`` (if given) sees the
        chunk's new state rows and their record, and a streaming ``log`` hands them on
        (:meth:`StateLog.flush`): a run holds no more than a chunk of states. Without
        ``keep_record`` the record is not held either (the observer keeps it: a run's memory
        then does not grow with its length) and the returned record's arrays are the first
        chunk's only (:class:`StoredMotionRecord` reads a table the observer stored back).

        Raises:
            FfstwinError: a non-finite cue (naming time and DOF), before anything runs.
            SimulationError: on a hydraulic or mechanical failure, with time and state (the
                record up to then is attached as ``error.partial``); ``RunInterrupted`` on a
                Ctrl-C.
        """
        c = self.config
        n = int(round(profile.duration * c.motion_rate))
        tick_times = self.log_times(profile.duration)[:n]
        cues = sample(profile.cue, tick_times, 6)
        bad_rows = np.flatnonzero(~np.all(np.isfinite(cues), axis=1))
        if bad_rows.size:
            k = int(bad_rows[0])
            bad = [DOF_NAMES[i] for i in range(6) if not np.isfinite(cues[k, i])]
            raise FfstwinError(
                f"profile {profile.name!r}: the cue pose at t={tick_times[k]:.4f} s "
                f"must be 6 finite numbers, got {cues[k].tolist()} (bad: {bad})"
            )
        input_ids = np.array(list(inputs or {}), dtype=np.int64)
        input_values = np.zeros((n, input_ids.size))
        for j, values in enumerate((inputs or {}).values()):
            input_values[:, j] = np.broadcast_to(np.asarray(values, dtype=float), (n,))
        if not np.all(np.isfinite(input_values)):
            k, j = np.argwhere(~np.isfinite(input_values))[0]
            raise FfstwinError(
                f"profile {profile.name!r}: the input of actuator "
                f"{self.model.actuator(int(input_ids[j])).name!r} at t={tick_times[k]:.4f} s "
                f"is not finite ({input_values[k, j]})"
            )
        from ffstwin.sim.motion.session import MotionSession

        chunk = max(1, int(chunk_ticks or interrupt.MOTION_CHUNK_TICKS))
        session = MotionSession(
            self, profile.start_mode, profile.events, schedule, input_ids, log, observe,
            keep_record, chunk=min(chunk, max(1, n)), capacity=n,
        )  # fmt: skip
        # in chunks of ticks (an interrupt is honoured between two; chunked and whole runs are
        # bit-identical: every state the loop carries lives in the session)
        stopped = None
        with interrupt.guard():
            for k0 in range(0, n, chunk):
                k1 = min(n, k0 + chunk)
                session.advance(cues[k0:k1], input_values[k0:k1])
                try:  # (after the last chunk too: a Ctrl-C is never dropped)
                    interrupt.check(session.time)
                except RunInterrupted as err:
                    stopped = err
                    break
        return session.finish(stopped)

    def _record_rows(self, states: np.ndarray, v: dict, guess: list) -> dict:
        """The record's arrays for the state rows ``states`` and the loop's outputs ``v`` for
        them (copies: the rows and outputs are reused chunk after chunk)."""
        loaded = LoadedLog(model=self.model, model_xml="", states=states)
        neutral = self.config.geometry.neutral_leg_length
        qpos, qvel, act = loaded.qpos, loaded.qvel, loaded.act
        coupling = self.sim.coupling
        codes = v["modes"]
        hyd = coupling.act_adr[self._jk]
        if self.config.electric:
            electric = electric_base.electric_record_rows(act, hyd, coupling.block_adr[self._jk])
            pa = pb = np.full(electric["current"].shape, np.nan)  # (no chambers)
            flows = np.zeros_like(pa)
        else:
            pa, pb = act[:, hyd + STATE["pressure_a"]], act[:, hyd + STATE["pressure_b"]]
            flows = supply_flow(act[:, hyd + STATE["spool_position"]], pa, pb, self._jack_row,
                                np.asarray(v["supplies"])[:, None])  # fmt: skip
            electric = {
                "current": act[:, coupling.block_adr[self._jk] + SERVO_STATE["valve_command"]],
                "jack_force": act[:, hyd + STATE["piston_force"]],
                "drive_energy": np.zeros_like(pa),
            }
        part = {
            "t": loaded.time,
            "pose_cmd": self._commanded_poses(
                v["cues"] * v["weights"][:, None], v["extensions"], codes, guess
            ),  # fmt: skip
            "pose": self.poses(qpos),
            "leg_length_cmd": neutral + v["extensions"],
            "leg_length": neutral + qpos[:, self._jack_q],
            "pressure_a": pa,
            "pressure_b": pb,
            "current": electric["current"],
            "jack_force": electric["jack_force"],
            "drive_energy": electric["drive_energy"],
            "loop_gap": v["gaps"],
            "supply_pressure": v["supplies"],
            "leg_velocity": qvel[:, self._jack_v],
            "prp_specific_force": v["sensors"][:, :3],
            "prp_angular_velocity": v["sensors"][:, 3:],
            "leg_error": v["leg_errors"],
            "supply_flow": flows.sum(axis=1),
        }
        part = {k: np.array(a, dtype=float) for k, a in part.items()}
        part["mode"] = [MODES[int(x)] for x in codes]
        return part

    def _record(self, parts: list[dict], trip_time, trip_leg) -> MotionRecord:
        """The MotionRecord of a run from its chunks' arrays."""
        fields = {k: np.concatenate([p[k] for p in parts]) for k in parts[0] if k != "mode"}
        return MotionRecord(
            **fields,
            mode=[x for p in parts for x in p["mode"]],
            leg_velocity_limit=self.control.leg_velocity_limit,
            leg_acceleration_limit=self.control.leg_acceleration_limit,
            leg_pressure=self._leg_pressure,
            pressure_budget=self.capability.pressure_budget,
            trip_time=trip_time,
            trip_leg=trip_leg,
        )

    def _commanded_poses(self, cue_poses, extensions, codes, guess: list) -> np.ndarray:
        """The commanded cab pose per tick: the faded cue in neutral; outside it (settling,
        engaging, parking) the pose of the commanded leg extensions (forward kinematics, from
        ``guess[0]``, which it updates), so a descent after a power loss shows as the path it
        commands."""
        poses = np.array(cue_poses, dtype=float)
        outside = np.flatnonzero(codes != MODE_CODES["neutral"])
        neutral = self.config.geometry.neutral_leg_length
        for i in outside:
            try:
                guess[0] = forward_kinematics(self.config.geometry, neutral + extensions[i],
                                              guess[0])  # fmt: skip
            except WorkspaceError:  # legs no pose has (cannot happen inside the stroke)
                poses[i] = np.nan
                continue
            poses[i] = cab_pose(guess[0])
        return poses

    def _loop_gap_now(self) -> float:
        """Largest connect-joint separation in the data now [m]."""
        xpos = self.sim.data.site_xpos
        diff = xpos[self._gap_sites[:, 0]] - xpos[self._gap_sites[:, 1]]
        return float(math.sqrt(np.max(np.einsum("ij,ij->i", diff, diff))))


def sine_cue(
    dof: str, amplitude: float, frequency: float, start: float = 0.0
) -> Callable[[float], np.ndarray]:
    """Single-DOF sine cue ramped in over one period from ``start`` [s].

    The amplitude envelope is a quintic step (zero slope and curvature at both ends): the cue's
    acceleration never steps (a linear ramp steps it by 2 f w A at its end), and its envelope
    terms (2 r' w A cos, r'' A sin) lift the ramp's peak acceleration to 1.11 w^2 A at most.
    """
    k = DOF_NAMES.index(dof)

    def cue(t: float) -> np.ndarray:
        pose = np.zeros(6)
        tau = t - start
        if tau > 0:
            ramp = quintic(tau * frequency)
            pose[k] = amplitude * ramp * math.sin(2 * math.pi * frequency * tau)
        return pose

    return cue
