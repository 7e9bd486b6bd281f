"""Closed-loop runs of the hydraulic motion base: motion control -> native jack servos -> EHVs.

A :class:`MotionProfile` gives the cue pose over time and mode events (engage, fade in,
park, power loss). :class:`MotionBaseSimulation` runs it at the motion rate, the jack servos
and hydraulics at the physics rate (natively), and records every motion tick: commanded
and actual pose, per-jack commands, lengths, pressures and currents, the loop-closure gap,
and (optionally) the full MuJoCo state for replay.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np

import dataclasses

from ffstwin.controllers.jack_servo import SERVO_STATE, JackServoParams
from ffstwin.controllers.motion_control import MotionControl, MotionControlParams, quintic
from ffstwin.errors import FfstwinError, SimulationError
from ffstwin.mjcf.stewart import JACKS, TIMESTEP
from ffstwin.mjcf.stewart_geometry import StewartGeometry
from ffstwin.mjcf.stewart_kinematics import DOF_NAMES, euler_from_rotation
from ffstwin.sim.hydraulics import STATE, EhvActuatorParams
from ffstwin.sim.motion_base import build_motion_base, jack_params, preloaded_states
from ffstwin.sim.recording import StateLog
from ffstwin.sim.simulation import Simulation
from ffstwin.validation import check_range

__all__ = ["AccumulatorParams", "MotionBaseConfig", "MotionProfile", "MotionRecord", "MotionBaseSimulation",
           "EVENTS"]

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
    motion_rate: float = 500.0  # Hz, an integer divisor of the physics rate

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
                raise FfstwinError(f"profile {self.name!r}: unknown event {action!r} at t={t} s; known: {EVENTS}")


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
    prp_specific_force: np.ndarray | None = None  # (n, 3) accelerometer at the PRP, site frame [m/s^2]

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns of ``ffstwin motion``."""
        cols = {"t": self.t}
        for k, name in enumerate(DOF_NAMES):
            cols[f"{name}_cmd"] = self.pose_cmd[:, k]
        for k, name in enumerate(DOF_NAMES):
            cols[name] = self.pose[:, k]
        for k in range(6):
            cols[f"leg_length_cmd_{k}"] = self.leg_length_cmd[:, k]
            cols[f"leg_length_{k}"] = self.leg_length[:, k]
            cols[f"pressure_a_{k}"] = self.pressure_a[:, k]
            cols[f"pressure_b_{k}"] = self.pressure_b[:, k]
            cols[f"current_{k}"] = self.current[:, k]
        return cols


class MotionBaseSimulation:
    """The motion-base twin; a context manager owning the MuJoCo callbacks while open."""

    def __init__(self, config: MotionBaseConfig | None = None):
        self.config = config or MotionBaseConfig()
        c = self.config
        dt = TIMESTEP
        self.steps_per_tick = int(round(1.0 / (c.motion_rate * dt)))
        if self.steps_per_tick < 1 or abs(self.steps_per_tick * dt * c.motion_rate - 1.0) > 1e-9:
            raise FfstwinError(f"motion_rate {c.motion_rate} Hz is not an integer divisor of the physics rate "
                               f"{1 / dt:g} Hz")
        # the servo interpolates each motion tick's command over the tick
        servo = dataclasses.replace(c.servo, interpolation_steps=self.steps_per_tick)
        self.spec, self.model = build_motion_base(c.geometry, dt, jack=c.jack_params, servo=servo)
        self.sim = Simulation(self.model)
        m = self.model
        self._jack_u = np.array([m.actuator(n).id for n in JACKS])
        self._jack_q = np.array([m.jnt_qposadr[m.joint(n).id] for n in JACKS])
        self._jack_v = np.array([m.jnt_dofadr[m.joint(n).id] for n in JACKS])
        j = m.joint("platform")
        self._free_q = m.jnt_qposadr[j.id]
        self._tops = np.array([m.site(f"leg{i}_top").id for i in range(6)])
        self._joints = np.array([m.site(f"platform_joint{i}").id for i in range(6)])
        acc = m.sensor("prp_accelerometer")
        self._acc = slice(int(acc.adr[0]), int(acc.adr[0]) + 3)

    def __enter__(self) -> MotionBaseSimulation:
        self.sim.__enter__()
        return self

    def __exit__(self, *exc) -> None:
        self.sim.close()

    @property
    def data(self) -> mujoco.MjData:
        return self.sim.data

    def start(self, mode: str) -> MotionControl:
        """Reset to ``mode`` ("neutral": engaged and preloaded, or "settled" on the cushions)."""
        c = self.config
        sim = self.sim
        sim.keyframe = "neutral" if mode == "neutral" else "settled"
        coupling = sim.coupling
        coupling.set_supply_pressure(c.jack_params.supply.supply_pressure)  # after a power loss
        sim.reset()
        if mode == "neutral":
            coupling.set_state(preloaded_states(c.geometry, c.jack_params))
            coupling.reset_controllers()  # the pressure high-passes seeded with the preload
        mc = MotionControl(c.geometry, c.control, dt=self.steps_per_tick * self.model.opt.timestep,
                           start_mode=mode, initial_extension=sim.data.qpos[self._jack_q])
        sim.data.ctrl[self._jack_u] = mc.extension
        mujoco.mj_forward(self.model, sim.data)
        return mc

    def actual_pose(self) -> np.ndarray:
        d = self.sim.data
        q = d.qpos[self._free_q:self._free_q + 7]
        r = np.empty(9)
        mujoco.mju_quat2Mat(r, q[3:])
        roll, pitch, yaw = euler_from_rotation(r.reshape(3, 3))
        return np.array([q[0], q[1], q[2] - self.config.geometry.neutral_height, roll, pitch, yaw])

    def run(self, profile: MotionProfile, log: StateLog | None = None,
            on_tick: Callable[[MotionBaseSimulation, MotionControl], None] | None = None) -> MotionRecord:
        """Run ``profile`` from its start mode; every motion tick is recorded.

        Raises:
            SimulationError: on a hydraulic or mechanical failure, with time and state (the
                record up to then is attached as ``error.partial``).
        """
        c = self.config
        mc = self.start(profile.start_mode)
        d = self.sim.data
        coupling = self.sim.coupling
        n = int(round(profile.duration * c.motion_rate))
        rows = {k: np.zeros((n + 1, 6)) for k in ("pose_cmd", "pose", "leg_length_cmd", "leg_length",
                                                  "pressure_a", "pressure_b", "current", "leg_velocity")}
        t = np.zeros(n + 1)
        gap = np.zeros(n + 1)
        prp = np.zeros((n + 1, 3))
        supply = np.zeros(n + 1)
        modes: list[str] = []
        events = sorted(profile.events)
        neutral = c.geometry.neutral_leg_length
        area = c.jack_params.cylinder.piston_area
        acc = c.accumulator
        ps0 = c.jack_params.supply.supply_pressure
        gas0 = acc.volume * acc.precharge_pressure / ps0
        gas = gas0
        supply_now = ps0
        cmd_pose = np.zeros(6)
        ext_cmd = mc.extension.copy()

        act = d.act
        adr_a = coupling.act_adr + STATE["pressure_a"]
        adr_b = coupling.act_adr + STATE["pressure_b"]
        adr_current = coupling.block_adr + SERVO_STATE["valve_command"]
        jack_u = self._jack_u
        site_xpos = d.site_xpos

        def record(k):
            t[k] = d.time
            rows["pose_cmd"][k] = cmd_pose
            rows["pose"][k] = self.actual_pose()
            rows["leg_length_cmd"][k] = neutral + ext_cmd
            rows["leg_length"][k] = neutral + d.qpos[self._jack_q]
            rows["leg_velocity"][k] = d.qvel[self._jack_v]
            rows["pressure_a"][k] = act[adr_a]
            rows["pressure_b"][k] = act[adr_b]
            rows["current"][k] = act[adr_current]
            diff = site_xpos[self._tops] - site_xpos[self._joints]
            gap[k] = math.sqrt(np.max(np.einsum("ij,ij->i", diff, diff)))
            supply[k] = supply_now
            prp[k] = d.sensordata[self._acc]
            modes.append(mc.mode)
            if log is not None:
                log.append(d)

        def result(k):
            return MotionRecord(t=t[:k], **{name: v[:k] for name, v in rows.items()}, loop_gap=gap[:k],
                                supply_pressure=supply[:k], mode=modes[:k], prp_specific_force=prp[:k])

        record(0)
        k = 0
        try:
            for k in range(1, n + 1):
                now = d.time
                while events and events[0][0] <= now + 1e-12:
                    action = events.pop(0)[1]
                    getattr(mc, action)()
                if mc.power_lost:
                    drawn = area * np.sum(np.abs(d.qvel[self._jack_v])) + acc.leakage_flow
                    gas = min(acc.volume, gas + drawn * mc.dt)
                    supply_now = acc.precharge_pressure * acc.volume / gas if gas < acc.volume else 0.0
                    coupling.set_supply_pressure(supply_now)
                cue = np.asarray(profile.cue(now), dtype=float)
                ext_cmd, _ = mc.update(cue)
                cmd_pose = cue * _shaped(mc)
                d.ctrl[jack_u] = ext_cmd  # the servos interpolate to it over this tick
                self.sim.step(self.steps_per_tick)
                if on_tick is not None:
                    on_tick(self, mc)
                record(k)
        except SimulationError as err:
            err.partial = result(k)
            raise
        return result(n + 1)


def _shaped(mc: MotionControl) -> float:
    return quintic(mc.fade) if mc.mode == "neutral" else 0.0


def sine_cue(dof: str, amplitude: float, frequency: float, start: float = 0.0) -> Callable[[float], np.ndarray]:
    """Single-DOF sine cue with a smooth 1-period ramp-in from ``start`` [s]."""
    k = DOF_NAMES.index(dof)

    def cue(t: float) -> np.ndarray:
        pose = np.zeros(6)
        tau = t - start
        if tau > 0:
            ramp = min(1.0, tau * frequency)
            pose[k] = amplitude * ramp * math.sin(2 * math.pi * frequency * tau)
        return pose

    return cue
