"""The motion base linearised at neutral: its closed-loop modes and pose frequency response.

The twin is engaged at neutral, held for ``settle`` seconds, and its physics step
linearised (:func:`ffstwin.sim.linearization.transition_jacobian`): servos, valves, oil
columns, legs and payload in one matrix at 2 kHz. The states kept are the mechanical ones
(tangent positions, velocities), each jack's servo filters and its hydraulics (coil, spool,
chamber pressures); dropped are the command interpolation's bookkeeping, the status, and the
piston force (a function of the pressures).

Inputs, per jack: its reference extension (the servo's interpolated command, the column of
that state) and a valve current added for one step (the notch memory's column, which enters
the current directly); the servo's velocity feed-forward is the current
``velocity_feedforward * (r_k - r_k-1) / dt``. Output: the platform's pose (its free
joint's tangent coordinates, world translation and rotation, equal to the pose's small
angles at neutral). A pose command reaches the legs through the leg Jacobian at neutral.
So ``frequency_response`` is the linear counterpart of ``ffstwin qtg motion`` (small
amplitudes), and ``modes`` the closed-loop poles behind it, each named by the platform DOF
its shape moves most.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from ffstwin.controllers.jack_servo import SERVO_STATE
from ffstwin.mjcf.stewart_kinematics import DOF_NAMES, leg_jacobian
from ffstwin.sim.actuators import layout
from ffstwin.sim.linearization import Mode, input_jacobian, modes, transition_jacobian
from ffstwin.sim.motion.run import MotionBaseConfig, MotionBaseSimulation

__all__ = ["MotionLinearModel", "NamedMode"]

_FILTERS = (
    "highpass_input",
    "highpass_output",
    "notch_z1",
    "notch_z2",
    "last_velocity",
    "delayed_command",
)
_HYDRAULICS = 5  # coil current, spool position and velocity, both pressures


@dataclass(frozen=True)
class NamedMode:
    """A closed-loop mode and the platform DOF it moves most."""

    frequency: float  # Hz
    damping: float
    dof: str  # the platform DOF with the largest share of the mode's velocity
    decay_rate: float  # -Re(s) [1/s]


class MotionLinearModel:
    """The linearised motion base (see module doc); built on entry of a twin."""

    def __init__(
        self,
        config: MotionBaseConfig | None = None,
        settle: float = 1.0,
        heave_velocity: float = 0.0,
        ramp: float = 0.5,
    ):
        cfg = config or MotionBaseConfig()
        legs = leg_jacobian(cfg.geometry, np.zeros(6))
        with MotionBaseSimulation(cfg) as mb:
            mb.start("neutral")
            m, d = mb.model, mb.data
            for _ in range(int(round(settle / m.opt.timestep))):
                mujoco.mj_step(m, d)
            if heave_velocity:  # moving: the spools open beyond their clearance region
                start = d.ctrl[mb._jack_u].copy()
                tick = mb.steps_per_tick * m.opt.timestep
                ticks = int(round(ramp / tick))
                for k in range(ticks + 1):  # a new command every motion tick
                    d.ctrl[mb._jack_u] = start + legs[:, 2] * heave_velocity * k * tick
                    for _ in range(mb.steps_per_tick if k < ticks else 1):
                        mujoco.mj_step(m, d)
                # linearised one step into a tick: the interpolation runs on at its rate
                # through the perturbed steps (at a tick's end it would stop: a step change)
            if mb.sim.coupling.status_adr.size and np.any(d.act[mb.sim.coupling.status_adr]):
                mb.sim.check()  # raises SimulationError naming the failure
            a = transition_jacobian(m, d)
            # the load-pressure references: 1 kPa is linear (a few uA of valve current)
            b_load = input_jacobian(m, d, mb._load_u, 1e3)
            self.leg_inertia = mb.leg_inertia.copy()
            nv = m.nv
            keep = list(range(2 * nv))
            ref, cur = [], []
            for k in range(6):
                adr = 2 * nv + int(m.actuator_actadr[mb._jack_u[k]])
                keep += [adr + SERVO_STATE[n] for n in _FILTERS]
                h = adr + len(SERVO_STATE) + layout.STATUS_COUNT
                keep += list(range(h, h + _HYDRAULICS))
                ref.append(adr + SERVO_STATE["interpolated_command"])
                cur.append(adr + SERVO_STATE["notch_z1"])
            free = int(m.jnt_dofadr[m.joint("platform").id])
            self.dt = float(m.opt.timestep)
        self.config = cfg
        self.a = a[np.ix_(keep, keep)]
        self.b_reference = a[np.ix_(keep, ref)]
        self.b_current = a[np.ix_(keep, cur)]  # a one-step current of 1 A per jack
        self.b_load = b_load[keep]  # per Pa of load-pressure reference
        self.c_pose = np.zeros((6, len(keep)))
        self.c_pose[:, free : free + 6] = np.eye(6)
        self._velocity = slice(nv + free, nv + free + 6)
        self.legs = legs  # d leg / d pose at neutral
        self.velocity_feedforward = cfg.servo.velocity_feedforward + cfg.servo.velocity_gain
        self.acceleration_feedforward = cfg.servo.acceleration_gain

    def modes(self, f_min: float = 0.5, f_max: float = 40.0) -> list[NamedMode]:
        """The closed loop's oscillatory modes in [f_min, f_max] Hz, ascending."""
        out = []
        for mode in modes(self.a, self.dt, f_min, f_max):
            share = np.abs(mode.shape[self._velocity])
            dof = DOF_NAMES[int(np.argmax(share))] if share.max() > 0 else "none"
            out.append(NamedMode(mode.frequency, mode.damping, dof, -mode.eigenvalue.real))
        return out

    def unstable(self) -> list[Mode]:
        """Every pole with Re(s) > 0 (of any frequency)."""
        return [m for m in modes(self.a, self.dt, 0.0, math.inf) if m.damping < 0]

    def command_filter(self, frequency: float) -> complex:
        """The motion control module's command low-pass at ``frequency`` [Hz]: its exact
        discrete response (semi-implicit Euler at the motion rate, as the compiled tick runs
        it)."""
        c = self.config.control
        wn, zeta, t = c.lowpass_frequency, c.lowpass_damping, 1.0 / self.config.motion_rate
        z = np.exp(2j * math.pi * frequency * t)
        # v+ = v + t (wn^2 (u - x) - 2 zeta wn v), x+ = x + t v+
        a = np.array(
            [
                [1 - t * t * wn * wn, t * (1 - 2 * zeta * wn * t)],
                [-t * wn * wn, 1 - 2 * zeta * wn * t],
            ]
        )
        b = np.array([t * t * wn * wn, t * wn * wn])
        x = np.linalg.solve(z * np.eye(2) - a, b)
        return complex(x[0] * z)  # the legs see x after the tick's update

    def frequency_response(self, dof: str, frequencies) -> np.ndarray:
        """Complex pose response of ``dof`` to its own (faded) cue at ``frequencies`` [Hz],
        through the command low-pass, the legs, the servos and the base."""
        k = DOF_NAMES.index(dof)
        legs = self.legs[:, k]
        n = self.a.shape[0]
        out = []
        for f in np.atleast_1d(frequencies):
            z = np.exp(2j * math.pi * f * self.dt)
            derivative = (1 - 1 / z) / self.dt
            feedforward = (
                self.velocity_feedforward * derivative
                + self.acceleration_feedforward * derivative * derivative
            )
            b = (self.b_reference + self.b_current * feedforward) @ legs + self.b_load @ (
                self.leg_inertia @ legs
            ) * (derivative * derivative)
            x = np.linalg.solve(z * np.eye(n) - self.a, b)
            out.append((self.c_pose[k] @ x) * self.command_filter(f))
        return np.array(out)
