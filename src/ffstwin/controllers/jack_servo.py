"""Motion-base jack servo (thesis Fig 29, after Hagen [29]): one identical loop per jack.

Per jack, at the servo rate (the physics step), with SI signals:

1. **scaling**: sensor readings to engineering units, ``position_scale`` [m/unit] and
   ``pressure_scale`` [Pa/unit] (1 for SI sensors), output ``current_scale`` [A/unit];
2. **calibration offsets**: ``position_offset`` [m] and ``pressure_offset`` [Pa] cancel
   transducer drift, ``valve_null_offset`` [A] cancels the valve's null bias;
3. **position feedback**: KP * L_cmd + KPM * L_meas with KPM = -KP (the thesis: "normally
   equal in magnitude and of opposite sign") [A/m], plus **velocity feed-forward**
   ``velocity_feedforward`` * dL_cmd/dt [A s/m] (~ 1 / the jack's velocity gain);
4. **pressure (load) feedback**: -``pressure_gain`` * HPF(p_A - p_B) [A/Pa]; the high-pass
   (corner ``pressure_highpass`` [rad/s]) passes the oil-column oscillation and rejects the
   static weight, so the term acts as a dynamic leakage that damps the oil column;
5. **compensation network**: a biquad notch (``notch_frequency`` [rad/s], widths
   ``notch_damping_zero``/``notch_damping_pole``) against a mechanical resonance, bypassed
   when ``notch_frequency`` is 0; then saturation at ``current_limit`` [A].

Defaults, tuned on the default motion base (``ffstwin.sim.motion_base``): the jack's
velocity gain is 8.4 m/s per A at the static load, so KP = 6 A/m is a position-loop gain of
50 1/s against oil-column modes of 43-120 rad/s; the pressure feedback (1.5e-9 A/Pa above
0.5 Hz) is what keeps those modes stable - the heave mode at 19 Hz rings for ever below
about 1e-9 A/Pa - while more of it lowers the servo's dynamic stiffness and lifts the
response near 2 Hz above +1 dB. The feed-forward, 0.84 / (8.4 m/s per A), is a little
short of full compensation for the same reason. Measured with these defaults: gain within
+1 dB to 2 Hz in every DOF, closed-loop resonance peaks of about +12 dB (surge/sway near
7 Hz, heave near 15 Hz): see ``ffstwin qtg motion``.

The kernel is vectorised over the six jacks and compiled; states (filter memories) live in
one array per servo (:class:`JackServo`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ffstwin.validation import check_range

__all__ = ["JackServoParams", "JackServo", "jack_servo_step", "N_SERVO_STATE", "N_SERVO_PARAM"]

N_SERVO_STATE = 4  # pressure high-pass memory (last input, last output), notch memories (z1, z2)
N_SERVO_PARAM = 17


@dataclass(frozen=True)
class JackServoParams:
    """Gains and calibrations of one jack servo (see module doc for each term)."""

    position_gain: float = 6.0  # KP [A/m]; KPM = -KP
    velocity_feedforward: float = 0.10  # [A s/m]
    pressure_gain: float = 1.5e-9  # [A/Pa]
    pressure_highpass: float = 2.0 * math.pi * 0.5  # [rad/s]
    notch_frequency: float = 0.0  # [rad/s], 0 = bypass
    notch_damping_zero: float = 0.05
    notch_damping_pole: float = 0.7
    current_limit: float = 0.1  # [A]
    position_scale: float = 1.0
    pressure_scale: float = 1.0
    current_scale: float = 1.0
    position_offset: float = 0.0  # [m]
    pressure_offset: float = 0.0  # [Pa]
    valve_null_offset: float = 0.0  # [A]

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "position_gain", self.position_gain, "A/m", 0.0, 1e4)
        check_range(o, "velocity_feedforward", self.velocity_feedforward, "A s/m", 0.0, 1e3)
        check_range(o, "pressure_gain", self.pressure_gain, "A/Pa", 0.0, 1e-3)
        check_range(o, "pressure_highpass", self.pressure_highpass, "rad/s", 0.0, 1e4, low_open=True)
        check_range(o, "notch_frequency", self.notch_frequency, "rad/s", 0.0, 1e5)
        check_range(o, "notch_damping_zero", self.notch_damping_zero, "-", 0.0, 10.0)
        check_range(o, "notch_damping_pole", self.notch_damping_pole, "-", 0.0, 10.0, low_open=True)
        check_range(o, "current_limit", self.current_limit, "A", 0.0, 10.0, low_open=True)
        for name in ("position_scale", "pressure_scale", "current_scale"):
            check_range(o, name, getattr(self, name), "-", 0.0, 1e9, low_open=True)
        check_range(o, "position_offset", self.position_offset, "m", -1.0, 1.0)
        check_range(o, "pressure_offset", self.pressure_offset, "Pa", -1e8, 1e8)
        check_range(o, "valve_null_offset", self.valve_null_offset, "A", -1.0, 1.0)

    def packed(self, dt: float) -> np.ndarray:
        """Parameter row for :func:`jack_servo_step`, with the filters discretised for ``dt``."""
        # pressure high-pass, bilinear: y = a (y1 + x - x1), a = 1 / (1 + wc dt / 2) * (1 - wc dt / 2) ...
        wc = self.pressure_highpass
        k = 2.0 / dt
        hp_a = (k - wc) / (k + wc)  # pole
        hp_g = k / (k + wc)  # gain on (x - x1)
        notch = np.zeros(5)
        if self.notch_frequency > 0:
            w0 = self.notch_frequency
            # prewarped bilinear notch (s^2 + 2 zz w0 s + w0^2) / (s^2 + 2 zp w0 s + w0^2)
            c = w0 / math.tan(w0 * dt / 2)
            zz, zp = self.notch_damping_zero, self.notch_damping_pole
            a0 = c * c + 2 * zp * w0 * c + w0 * w0
            notch[:] = [(c * c + 2 * zz * w0 * c + w0 * w0) / a0, 2 * (w0 * w0 - c * c) / a0,
                        (c * c - 2 * zz * w0 * c + w0 * w0) / a0, 2 * (w0 * w0 - c * c) / a0,
                        (c * c - 2 * zp * w0 * c + w0 * w0) / a0]
        else:
            notch[:] = [1.0, 0.0, 0.0, 0.0, 0.0]
        return np.array([self.position_gain, self.velocity_feedforward, self.pressure_gain, hp_a, hp_g,
                         *notch, self.current_limit, self.position_scale, self.pressure_scale,
                         self.current_scale, self.position_offset, self.pressure_offset,
                         self.valve_null_offset])


@njit(cache=True)
def jack_servo_step(length_cmd, velocity_cmd, length_raw, pressure_raw, states, params, current):
    """One servo sample for N jacks (arrays of shape (N,); params (N, 17); states (N, 4)).

    Args:
        length_cmd: commanded jack extension from mid-stroke [m]; velocity_cmd: its rate [m/s].
        length_raw: measured extension, in sensor units; pressure_raw: p_A - p_B, sensor units.
        current: output valve currents [A], written.
    """
    for i in range(length_cmd.shape[0]):
        p = params[i]
        s = states[i]
        measured = length_raw[i] * p[11] + p[14]
        dp = pressure_raw[i] * p[12] + p[15]
        # pressure high-pass (bilinear)
        hp = p[3] * s[1] + p[4] * (dp - s[0])
        s[0] = dp
        s[1] = hp
        u = p[0] * length_cmd[i] - p[0] * measured + p[1] * velocity_cmd[i] - p[2] * hp
        # notch, direct form II transposed
        y = p[5] * u + s[2]
        s[2] = p[6] * u - p[8] * y + s[3]
        s[3] = p[7] * u - p[9] * y
        out = y * p[13] + p[16]
        lim = p[10]
        if out > lim:
            out = lim
        elif out < -lim:
            out = -lim
        if not math.isfinite(out):
            out = 0.0
        current[i] = out


class JackServo:
    """The servos of a set of jacks: parameters, filter states, one call per sample.

    Args:
        params: one :class:`JackServoParams` per jack (or one for all).
        count: number of jacks; dt: sample period [s].
    """

    def __init__(self, params: JackServoParams | list[JackServoParams], count: int, dt: float):
        plist = params if isinstance(params, list) else [params] * count
        self.params = plist
        self.dt = dt
        self.packed = np.ascontiguousarray(np.stack([p.packed(dt) for p in plist]))
        self.states = np.zeros((count, N_SERVO_STATE))
        self.current = np.zeros(count)

    def reset(self, pressure_difference: np.ndarray | None = None) -> None:
        """Clear filter memories; seed the pressure high-pass with the present loads."""
        self.states[:] = 0.0
        if pressure_difference is not None:
            p = self.packed
            self.states[:, 0] = np.asarray(pressure_difference) * p[:, 12] + p[:, 15]

    def __call__(self, length_cmd, velocity_cmd, length_measured, pressure_difference) -> np.ndarray:
        jack_servo_step(np.asarray(length_cmd, float), np.asarray(velocity_cmd, float),
                        np.asarray(length_measured, float), np.asarray(pressure_difference, float),
                        self.states, self.packed, self.current)
        return self.current
