"""Motion-base jack servo (thesis Fig 29, after Hagen [29]): one identical loop per jack.

Per jack, at the servo rate (the physics step), with SI signals:

1. **scaling**: sensor readings to engineering units, ``position_scale`` [m/unit] and
   ``pressure_scale`` [Pa/unit] (1 for SI sensors), output ``current_scale`` [A/unit];
2. **calibration offsets**: ``position_offset`` [m] and ``pressure_offset`` [Pa] cancel
   transducer drift, ``valve_null_offset`` [A] cancels the valve's null bias;
3. **position feedback**: KP * L_cmd + KPM * L_meas with KPM = -KP (the thesis: "normally
   equal in magnitude and of opposite sign") [A/m], plus **velocity feed-forward**
   ``velocity_feedforward`` * dL_cmd/dt [A s/m] (~ 1 / the jack's velocity gain);
4. **pressure (load) feedback**: -``pressure_gain`` * HPF(p_A - p_B - p_ref) [A/Pa]; the
   high-pass (corner ``pressure_highpass`` [rad/s]) passes the oil-column oscillation and
   rejects the static weight, so the term acts as a dynamic leakage that damps the oil
   column. p_ref [Pa] is the load pressure the commanded motion needs (the motion computer's
   inverse dynamics), the ctrl of the actuator ``pressure_reference_offset`` places after the
   jack's (the servo card's second input; 0: none): the feedback then acts on the
   oscillation, not on the commanded acceleration;
5. **velocity and acceleration feedback** with matching feed-forward (a three-variable
   servo): ``velocity_gain`` * (dL_cmd/dt - v) [A s/m] and ``acceleration_gain`` *
   (d2L_cmd/dt2 - a) [A s^2/m]; v is the jack velocity, a its one-step difference, the
   commanded acceleration the interpolation's change of rate spread over one motion tick;
6. **compensation network**: a biquad notch (``notch_frequency`` [rad/s], widths
   ``notch_damping_zero``/``notch_damping_pole``) against a mechanical resonance, bypassed
   when ``notch_frequency`` is 0; then saturation at ``current_limit`` [A];
7. **sampling**: one sample per physics step (2 kHz on the motion base's 0.5 ms step), each
   current applied one sample after its sensors were read (``computation_delay`` 1, as a
   servo card computes); toward the stroke's ends the oil column stiffens
   (1 / (1 - (A x / V_c)^2)) and the pressure gain falls as sqrt(1 - (A x / V_c)^2)
   (``pressure_gain_scheduling`` = A / V_c, set by the motion base): without it the delayed
   loop rang at ~60 Hz within 10 mm of the stops; the leg transducer quantised at
   ``position_resolution`` with white
   ``position_noise``, ``pressure_noise`` on p_A - p_B, both off by default and on in the
   QTG runs (:data:`ffstwin.qtg.motion_frequency_response.SENSOR_NOISE`); the noise is a hash
   of (``noise_seed``, actuator, sample), so a rollout reproduces it from the state.

Defaults, designed on the default motion base (``ffstwin analyze motion --design``; the
method: :mod:`ffstwin.sim.motion.servo_design`): the jack's velocity gain is 8.4 m/s per A at
the static load, so KP = 6 A/m is a position-loop gain of 50 1/s against oil-column modes of
6.5-19 Hz; Fig 29 alone (pressure feedback 1.5e-9 A/Pa, no velocity or acceleration terms)
left them with damping ratios of 0.01-0.07 and the surge/sway mode at +17 to +25 dB. With
KDP 4e-9 A/Pa above 0.5 Hz on the deviation from the load pressure (85 % of the inverse
dynamics fed forward: ``MotionBaseConfig.load_feedforward``), KV 0.05 A s/m and KA 3.5e-4
A s^2/m, with the one-sample delay, the linearised twin's modes to 40 Hz have damping >= 0.20
holding and heaving at 0.03 and 0.1 m/s (the slowest: surge/sway 3.9-4.5 Hz), and the
nonlinear twin's steady-state response at the QTG amplitudes, sensor noise on, stays within
+3 dB to 20 Hz, lagging about 3 deg at 1 Hz (``ffstwin qtg motion``).

The servo runs natively inside the MuJoCo step (:mod:`ffstwin.sim.coupling`), one
:func:`~ffstwin.controllers.jack_servo_kernel.servo_sample` per jack and physics step; its
states are activations of the jack's EHV actuator (``SERVO_STATE``), so ``mj_forward``
leaves them alone and rollouts carry them. Its reference is the actuator's ``ctrl``, the
jack extension the motion computer commands once per motion tick; the servo interpolates it
linearly over ``interpolation_steps`` physics steps (a first-order hold, as servo cards do
between host frames) and feeds the interpolation's rate forward.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ffstwin.controllers.filters import IDENTITY, highpass1_coefficients, notch_coefficients
from ffstwin.validation import check_int_range, check_range

__all__ = [
    "JackServoParams",
    "JackServo",
    "servo_initial_state",
    "SERVO_STATE",
    "SERVO_PARAM",
]

# Activations of one jack servo, ahead of the EHV's status and hydraulic states.
SERVO_STATE = {
    name: i
    for i, name in enumerate(
        (
            "valve_command",  # last output current [A] (held for recording)
            "interpolated_command",  # the interpolated extension command [m]
            "command_increment",  # its change per physics step [m]
            "remaining_steps",  # steps left in the present interpolation [-]
            "last_target",  # the ctrl last seen [m]
            "highpass_input",  # pressure high-pass memory: last input [Pa]
            "highpass_output",  # ... and last output [Pa]
            "notch_z1",
            "notch_z2",  # notch memories (direct form II transposed)
            "last_velocity",  # the jack velocity of the last step [m/s]
            "command_rate",  # the interpolation's rate this step [m/s]
            "command_acceleration",  # its last change, spread over one tick [m/s^2]
            "acceleration_steps",  # steps left to apply it [-]
            "delayed_command",  # the current computed last sample, applied this one [A]
        )
    )
}

# Packed parameters (one row per jack), see JackServoParams.packed.
SERVO_PARAM = {
    name: i
    for i, name in enumerate(
        (
            "position_gain",
            "velocity_feedforward",
            "pressure_gain",
            "highpass_pole",
            "highpass_gain",
            "notch_b0",
            "notch_b1",
            "notch_b2",
            "notch_a1",
            "notch_a2",
            "current_limit",
            "position_scale",
            "pressure_scale",
            "current_scale",
            "position_offset",
            "pressure_offset",
            "valve_null_offset",
            "interpolation_steps",
            "timestep",
            "velocity_gain",
            "acceleration_gain",
            "pressure_reference_offset",
            "computation_delay",
            "position_resolution",
            "position_noise",
            "pressure_noise",
            "noise_seed",
            "pressure_gain_scheduling",
        )
    )
}

_S = SERVO_STATE
_P = SERVO_PARAM
_U, _X, _DX, _N, _T = (
    _S["valve_command"],
    _S["interpolated_command"],
    _S["command_increment"],
    _S["remaining_steps"],
    _S["last_target"],
)
_HX, _HY, _Z = _S["highpass_input"], _S["highpass_output"], _S["notch_z1"]
_KP, _KFF, _KDP = _P["position_gain"], _P["velocity_feedforward"], _P["pressure_gain"]
_HPA, _HPG = _P["highpass_pole"], _P["highpass_gain"]
_B0, _B1, _B2, _A1, _A2 = (
    _P["notch_b0"],
    _P["notch_b1"],
    _P["notch_b2"],
    _P["notch_a1"],
    _P["notch_a2"],
)
_LIM, _XS, _PSC, _ISC = (
    _P["current_limit"],
    _P["position_scale"],
    _P["pressure_scale"],
    _P["current_scale"],
)
_XOFF, _POFF, _IOFF = _P["position_offset"], _P["pressure_offset"], _P["valve_null_offset"]
_NINT, _DT = _P["interpolation_steps"], _P["timestep"]
_KV, _KA = _P["velocity_gain"], _P["acceleration_gain"]
_PREF = _P["pressure_reference_offset"]
_DELAY, _QRES, _QNOISE, _PNOISE, _SEED = (
    _P["computation_delay"],
    _P["position_resolution"],
    _P["position_noise"],
    _P["pressure_noise"],
    _P["noise_seed"],
)
_DC = _S["delayed_command"]
_SCHED = _P["pressure_gain_scheduling"]
_VL, _R, _AC, _AN = (
    _S["last_velocity"],
    _S["command_rate"],
    _S["command_acceleration"],
    _S["acceleration_steps"],
)


@dataclass(frozen=True)
class JackServoParams:
    """Gains and calibrations of one jack servo (see module doc for each term)."""

    position_gain: float = 6.0  # KP [A/m]; KPM = -KP
    velocity_feedforward: float = 0.10  # [A s/m]
    pressure_gain: float = 4e-9  # [A/Pa]
    pressure_highpass: float = 2.0 * math.pi * 0.5  # [rad/s]
    velocity_gain: float = 0.05  # KV [A s/m], on (commanded - measured) jack velocity
    acceleration_gain: float = 3.5e-4  # KA [A s^2/m], on (commanded - measured) acceleration
    pressure_reference_offset: int = 0  # the load-pressure reference is the ctrl of the
    # actuator this many places after the jack's (0: none, the pressure feedback sees p_A - p_B)
    computation_delay: int = 1  # samples between reading the sensors and the current: 0 or 1
    position_resolution: float = 0.0  # [m] leg transducer quantisation step (0: none)
    position_noise: float = 0.0  # [m] RMS white noise on the leg transducer
    pressure_noise: float = 0.0  # [Pa] RMS white noise on p_A - p_B
    noise_seed: int = 0  # the noise is a hash of (seed, actuator, sample): reproducible
    pressure_gain_scheduling: float = 0.0  # A / V_c [1/m]: KDP * sqrt(1 - (A x / V_c)^2), 0: none
    notch_frequency: float = 0.0  # [rad/s], 0 = bypass
    notch_damping_zero: float = 0.05
    notch_damping_pole: float = 0.7
    current_limit: float = 0.2  # [A] (the motion-base valve's I_sat)
    position_scale: float = 1.0
    pressure_scale: float = 1.0
    current_scale: float = 1.0
    position_offset: float = 0.0  # [m]
    pressure_offset: float = 0.0  # [Pa]
    valve_null_offset: float = 0.0  # [A]
    interpolation_steps: int = 4  # physics steps per motion tick (2 kHz / 500 Hz)

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "position_gain", self.position_gain, "A/m", 0.0, 1e4)
        check_range(o, "velocity_feedforward", self.velocity_feedforward, "A s/m", 0.0, 1e3)
        check_range(o, "pressure_gain", self.pressure_gain, "A/Pa", 0.0, 1e-3)
        check_range(o, "velocity_gain", self.velocity_gain, "A s/m", 0.0, 1e3)
        check_range(o, "acceleration_gain", self.acceleration_gain, "A s^2/m", 0.0, 10.0)
        check_range(
            o, "pressure_highpass", self.pressure_highpass, "rad/s", 0.0, 1e4, low_open=True
        )
        check_range(o, "notch_frequency", self.notch_frequency, "rad/s", 0.0, 1e5)
        check_range(o, "notch_damping_zero", self.notch_damping_zero, "-", 0.0, 10.0)
        check_range(o, "notch_damping_pole", self.notch_damping_pole, "-", 0.0, 10.0, low_open=True)
        check_range(o, "current_limit", self.current_limit, "A", 0.0, 10.0, low_open=True)
        for name in ("position_scale", "pressure_scale", "current_scale"):
            check_range(o, name, getattr(self, name), "-", 0.0, 1e9, low_open=True)
        check_range(o, "position_offset", self.position_offset, "m", -1.0, 1.0)
        check_range(o, "pressure_offset", self.pressure_offset, "Pa", -1e8, 1e8)
        check_range(o, "valve_null_offset", self.valve_null_offset, "A", -1.0, 1.0)
        check_int_range(o, "interpolation_steps", self.interpolation_steps, 1, 100_000)
        check_int_range(o, "pressure_reference_offset", self.pressure_reference_offset, 0, 1000)
        check_int_range(o, "computation_delay", self.computation_delay, 0, 1)
        check_range(o, "position_resolution", self.position_resolution, "m", 0.0, 0.01)
        check_range(o, "position_noise", self.position_noise, "m", 0.0, 0.01)
        check_range(o, "pressure_noise", self.pressure_noise, "Pa", 0.0, 1e7)
        check_int_range(o, "noise_seed", self.noise_seed, 0, 2**31 - 1)
        check_range(o, "pressure_gain_scheduling", self.pressure_gain_scheduling, "1/m", 0.0, 1e4)

    def packed(self, dt: float) -> np.ndarray:
        """Parameter row (``SERVO_PARAM``) with the filters discretised for ``dt`` [s]."""
        row = np.zeros(len(SERVO_PARAM))
        hp_pole, hp_gain = highpass1_coefficients(self.pressure_highpass, dt)
        notch = (
            notch_coefficients(
                self.notch_frequency, dt, self.notch_damping_zero, self.notch_damping_pole
            )
            if self.notch_frequency > 0
            else IDENTITY
        )
        values = dict(
            position_gain=self.position_gain,
            velocity_feedforward=self.velocity_feedforward,
            pressure_gain=self.pressure_gain,
            highpass_pole=hp_pole,
            highpass_gain=hp_gain,
            notch_b0=notch[0],
            notch_b1=notch[1],
            notch_b2=notch[2],
            notch_a1=notch[3],
            notch_a2=notch[4],
            current_limit=self.current_limit,
            position_scale=self.position_scale,
            pressure_scale=self.pressure_scale,
            current_scale=self.current_scale,
            position_offset=self.position_offset,
            pressure_offset=self.pressure_offset,
            valve_null_offset=self.valve_null_offset,
            interpolation_steps=float(self.interpolation_steps),
            timestep=dt,
            velocity_gain=self.velocity_gain,
            acceleration_gain=self.acceleration_gain,
            pressure_reference_offset=float(self.pressure_reference_offset),
            computation_delay=float(self.computation_delay),
            position_resolution=self.position_resolution,
            position_noise=self.position_noise,
            pressure_noise=self.pressure_noise,
            noise_seed=float(self.noise_seed),
            pressure_gain_scheduling=self.pressure_gain_scheduling,
        )
        for name, v in values.items():
            row[_P[name]] = v
        return row


def servo_initial_state(
    packed: np.ndarray, extension: float, pressure_difference: float
) -> np.ndarray:
    """Servo activations at rest, from a packed row: commanding where the jack is (the
    calibrated reading of the raw ``extension`` [m], which the host should then command
    as ctrl), the pressure high-pass seeded with the present raw p_A - p_B [Pa], so that
    neither the command nor the static load kicks the loop at the start."""
    s = np.zeros(len(SERVO_STATE))
    s[_X] = s[_T] = extension * packed[_XS] + packed[_XOFF]
    s[_HX] = pressure_difference * packed[_PSC] + packed[_POFF]
    return s


class JackServo:
    """The servos of a set of jacks outside MuJoCo (unit tests, studies): parameters,
    states, one call per sample. In the twin the same compiled
    :func:`~ffstwin.controllers.jack_servo_kernel.servo_sample` runs natively.

    Args:
        params: one :class:`JackServoParams` per jack (or one for all).
        count: number of jacks; dt: sample period [s].
    """

    def __init__(self, params: JackServoParams | list[JackServoParams], count: int, dt: float):
        plist = params if isinstance(params, list) else [params] * count
        if len(plist) != count:
            raise ValueError(f"JackServo: {len(plist)} parameter sets for {count} jacks")
        self.params = plist
        self.dt = dt
        self.packed = np.ascontiguousarray(np.stack([p.packed(dt) for p in plist]))
        self.states = np.zeros((count, len(SERVO_STATE)))
        self.samples = 0  # the sample index the sensor noise hashes
        self.current = np.zeros(count)

    def reset(self, extension, pressure_difference) -> None:
        """Rest at ``extension`` [m] with the high-pass seeded by p_A - p_B [Pa], shape (count,)."""
        ext = np.broadcast_to(np.asarray(extension, float), (len(self.params),))
        dp = np.broadcast_to(np.asarray(pressure_difference, float), (len(self.params),))
        for k in range(len(self.params)):
            self.states[k] = servo_initial_state(self.packed[k], ext[k], dp[k])

    def __call__(
        self, target, length_measured, pressure_difference, velocity=None, pressure_reference=None
    ) -> np.ndarray:
        """One sample per jack: commanded extensions [m], measured extensions (sensor units),
        p_A - p_B (sensor units), jack velocities [m/s] and load-pressure references [Pa]
        (both default 0); returns the valve currents [A]."""
        from ffstwin.controllers.jack_servo_kernel import servo_sample

        n = len(self.params)
        velocity = np.zeros(n) if velocity is None else velocity
        pressure_reference = np.zeros(n) if pressure_reference is None else pressure_reference

        for k in range(len(self.params)):
            self.current[k] = servo_sample(
                self.packed[k],
                self.states[k],
                float(target[k]),
                float(length_measured[k]),
                float(pressure_difference[k]),
                float(velocity[k]),
                float(pressure_reference[k]),
                self.samples,
                k,
            )
        self.samples += 1
        return self.current
