"""The Objective Motion Cueing Test (ICAO 9625, Attachment F): the frequency response of the
whole motion cueing chain at the pilot reference point, 10 responses at 12 frequencies,
(a) of the cueing algorithm alone and (b) through the twin (washout -> motion control ->
servos -> hydraulics -> MuJoCo platform, read by the PRP accelerometer and the platform's
attitude).

Inputs (our reading of the test; the ICAO text with its input tables is not in our stored
material, so amplitudes are chosen to keep every part of the chain linear, see
:func:`amplitude`): one sinusoidal aircraft motion at a time about the aircraft's PRP -

* a rotational test (pitch, roll, yaw) rotates the aircraft, attitude A sin(w t), without
  translating it: its body rates are the attitude's rate and its specific force at the PRP is
  gravity seen from the rotated body (pitching up by theta gives f_x = g sin theta), as a host
  would hand them to the washout;
* a translational test (surge, sway, heave) adds A sin(w t) to one axis of the specific force of
  level flight, without rotation.

Outputs: the cab's attitude for the rotational responses (pitch_pitch, roll_roll, yaw_yaw: the
ratio is dimensionless), its specific force at the PRP in cab axes for fx_fx, fy_fy, fz_fz
(m/s^2 over m/s^2) and for the rotation-induced false cues pitch_fx, roll_fy (m/s^2 over rad of
aircraft attitude: the aircraft itself reads g, its gravity share), and its attitude for the
tilt-coordination responses fx_pitch, fy_roll (rad over m/s^2). Gains are ratios (not dB),
phases in degrees (output minus input; negative lags).

The cueing algorithm's cab is the commanded pose moved as a rigid body: the PRP's specific force
from the pose's second differences (:func:`prp_specific_force`). :func:`analytic` is the same
response from the washout's linearised transfer functions alone, for the test that the
algorithm alone reproduces it (0.5 dB / 2 deg at all 12 frequencies).
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
from scipy.signal import freqs

from ffstwin.mjcf.stewart_geometry import StewartGeometry
from ffstwin.qtg.sine_response import fit_sine, measure
from ffstwin.washout.classical import (
    ClassicalWashoutParams,
    rotational_tf,
    tilt_tf,
    translational_tf,
)
from ffstwin.washout.frames import GRAVITY, prp_in_cab, prp_specific_force, rotations

__all__ = [
    "FREQUENCIES",
    "RESPONSES",
    "INPUTS",
    "analytic",
    "mca_response",
    "twin_response",
    "omct",
    "amplitude",
    "prp_in_cab",
]

FREQUENCIES = (0.100, 0.158, 0.251, 0.398, 0.631, 1.000, 1.585, 2.512, 3.981, 6.310, 10.00, 15.85)
# input -> its responses (the first is the direct one), output kind and axis
INPUTS = {
    "pitch": ("pitch_pitch", "pitch_fx"),
    "roll": ("roll_roll", "roll_fy"),
    "yaw": ("yaw_yaw",),
    "fx": ("fx_fx", "fx_pitch"),
    "fy": ("fy_fy", "fy_roll"),
    "fz": ("fz_fz",),
}
RESPONSES = (
    "pitch_pitch", "roll_roll", "yaw_yaw", "fx_fx", "fy_fy", "fz_fz",
    "pitch_fx", "roll_fy", "fx_pitch", "fy_roll",
)  # fmt: skip
UNITS = {
    **{n: "rad/rad" for n in ("pitch_pitch", "roll_roll", "yaw_yaw")},
    **{n: "(m/s^2)/(m/s^2)" for n in ("fx_fx", "fy_fy", "fz_fz")},
    "pitch_fx": "(m/s^2)/rad",
    "roll_fy": "(m/s^2)/rad",
    "fx_pitch": "rad/(m/s^2)",
    "fy_roll": "rad/(m/s^2)",
}
_ATTITUDE = {"roll": 3, "pitch": 4, "yaw": 5}
_FORCE = {"fx": 0, "fy": 1, "fz": 2}
NOMINAL = {"rotation": math.radians(3.0), "translation": 0.5}  # rad, m/s^2
SETTLE = 20.0  # s of sine before the first fit window (doubled until settled)
MAX_SETTLE = 160.0


def _output(name: str) -> tuple[str, int]:
    """("attitude" | "force", index) of a response's output."""
    out = name.split("_")[1]
    return ("attitude", _ATTITUDE[out]) if out in _ATTITUDE else ("force", _FORCE[out])


def aircraft_inputs(name: str, a: float, w: float, t: np.ndarray):
    """The aircraft's (specific force (n, 3), body rates (n, 3), input signal (n,)) of test
    ``name`` at amplitude ``a`` and frequency ``w`` [rad/s] (module doc)."""
    s, c = np.sin(w * t), np.cos(w * t)
    f = np.zeros((t.size, 3))
    rates = np.zeros((t.size, 3))
    f[:, 2] = -GRAVITY
    if name in _ATTITUDE:
        angle = a * s
        k = _ATTITUDE[name] - 3
        rates[:, k] = a * w * c  # one axis from level: the body rate is the Euler rate
        if name != "yaw":  # gravity seen from the rotated body: -R^T g
            zero = np.zeros_like(angle)
            rot = rotations(angle if name == "roll" else zero,
                             angle if name == "pitch" else zero, zero)  # fmt: skip
            f = -rot[:, 2, :] * GRAVITY
        return f, rates, angle
    f[:, _FORCE[name]] += a * s
    return f, rates, a * s


def _tf(num_den, w) -> complex:
    return complex(freqs(num_den[0], num_den[1], worN=[w])[1][0])


def _chain(params: ClassicalWashoutParams, w: float, name: str, r: np.ndarray):
    """The linearised washout and rigid cab per unit input of test ``name`` at ``w``: complex
    (cab position (3,), cab attitude (3,), tilt (roll, pitch), PRP specific force (3,))."""
    p = params
    s = 1j * w
    kt, kr = np.array(p.translational_gain), np.array(p.rotational_gain)
    trans = [_tf(translational_tf(*z), w)
             for z in zip(p.translational_frequency, p.translational_damping,
                          p.translational_break, strict=True)]  # fmt: skip
    rot = [_tf(rotational_tf(*z), w)
           for z in zip(p.rotational_frequency, p.rotational_damping, strict=True)]  # fmt: skip
    lp = _tf(tilt_tf(p.tilt_frequency, p.tilt_damping), w)
    df = np.zeros(3, complex)  # the specific force's change per unit input
    rate = np.zeros(3, complex)
    if name in _ATTITUDE:
        k = _ATTITUDE[name] - 3
        rate[k] = s
        if name == "pitch":
            df[0] = GRAVITY  # f_x = g sin theta
        elif name == "roll":
            df[1] = -GRAVITY  # f_y = -g sin phi
    else:
        df[_FORCE[name]] = 1.0
    fs = kt * df
    tilt = np.array([-lp * fs[1] / GRAVITY, lp * fs[0] / GRAVITY])  # roll, pitch
    att = np.array([rot[k] * kr[k] * rate[k] for k in range(3)])
    att[:2] += tilt
    a = fs + GRAVITY * np.array([-att[1], att[0], 0.0])  # L_IS (f + g_body) + g, linearised
    pos = np.array([trans[k] * a[k] for k in range(3)])
    force = s * s * pos + GRAVITY * np.array([att[1], -att[0], 0.0])
    force += s * s * np.cross(att, r)  # the PRP off the rotation's centre
    return pos, att, tilt, force


def analytic(params: ClassicalWashoutParams, w: float, r: np.ndarray) -> dict[str, complex]:
    """Every response at ``w`` [rad/s] from the washout's linearised continuous transfer
    functions and the rigid cab's kinematics (small motions about level; the module doc's
    inputs): a classical washout's exact answer, without the discretisation's half tick."""
    out = {}
    for name, responses in INPUTS.items():
        _, att, _, force = _chain(params, w, name, r)
        for resp in responses:
            kind, i = _output(resp)
            out[resp] = att[i - 3] if kind == "attitude" else force[i]
    return out


def amplitude(name: str, w: float, params: ClassicalWashoutParams) -> float:
    """The test's amplitude at ``w``: the nominal (3 deg, 0.5 m/s^2), less where the linear
    response would take the cab past a fifth of its rated excursion, velocity or acceleration,
    its tilt past half the tilt-rate limit, or the scaled input past a tenth of the washout's
    soft limit (where the washout and the base are linear)."""
    from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
    from ffstwin.sim.scenarios.motion_profiles import (
        ACCELERATION_LIMIT,
        ANGULAR_ACCELERATION_LIMIT,
        EXCURSIONS,
        VELOCITY_LIMITS,
    )

    pos, att, tilt, _ = _chain(params, w, name, np.zeros(3))
    limit = NOMINAL["rotation" if name in _ATTITUDE else "translation"]
    for k, dof in enumerate(DOF_NAMES):
        g = abs(pos[k] if k < 3 else att[k - 3])
        if g < 1e-12:
            continue
        acc = ACCELERATION_LIMIT if k < 3 else ANGULAR_ACCELERATION_LIMIT
        limit = min(limit, 0.2 * EXCURSIONS[dof] / g, 0.2 * VELOCITY_LIMITS[dof] / (w * g),
                    0.2 * acc / (w * w * g))  # fmt: skip
    tilt_gain = float(np.abs(tilt).max())
    if tilt_gain > 0:
        limit = min(limit, 0.5 * params.tilt_rate_limit / (w * tilt_gain))
    # and within a tenth of the soft limits on the scaled inputs (tanh: -0.03 dB there)
    if name in _ATTITUDE:
        k = _ATTITUDE[name] - 3
        limit = min(limit, 0.1 * params.rate_limit[k] / (w * params.rotational_gain[k]))
    else:
        k = _FORCE[name]
        limit = min(limit, 0.1 * params.specific_force_limit[k] / params.translational_gain[k])
    return float(limit)


@dataclass(frozen=True)
class OmctPoint:
    """One response at one frequency: gain (ratio, UNITS), phase [deg], as measured."""

    response: str
    frequency: float  # rad/s
    gain: float
    phase_deg: float
    amplitude: float  # of the input, rad or m/s^2
    settled: bool
    distortion: float


def _points(name, w, a, run) -> list[OmctPoint]:
    """Measure test ``name`` at ``w`` with ``run(settle, periods) -> (t, input, {response:
    signal})``: the direct response settles by :func:`measure`, the cross one is fitted over
    the same window."""
    last = {}

    def primary(settle, periods):
        t, u, outs = run(settle, periods)
        last.update(t=t, u=u, outs=outs)
        return t, u, outs[INPUTS[name][0]], settle

    hz = w / (2 * math.pi)
    point, _ = measure(primary, hz, fit_periods=4, settle=SETTLE, max_settle=MAX_SETTLE)
    out = [OmctPoint(INPUTS[name][0], w, 10 ** (point.gain_db / 20), point.phase_deg, a,
                     point.settled, point.distortion)]  # fmt: skip
    t0, t1 = point.window
    cmd = fit_sine(last["t"], last["u"], hz, t0, t1)
    for resp in INPUTS[name][1:]:
        y = fit_sine(last["t"], last["outs"][resp], hz, t0, t1)
        phase = (y.phase - cmd.phase + math.pi) % (2 * math.pi) - math.pi
        out.append(OmctPoint(resp, w, y.amplitude / cmd.amplitude, math.degrees(phase), a,
                             point.settled, y.residual_rms / max(y.amplitude, 1e-300)))  # fmt: skip
    return out


def _signals(name, pose, force):
    return {
        resp: pose[:, i] if kind == "attitude" else force[:, i]
        for resp in INPUTS[name]
        for kind, i in (_output(resp),)
    }


def mca_response(params=None, adaptive=None, geometry=None, dt: float = 2e-3,
                 inputs=tuple(INPUTS), frequencies=FREQUENCIES) -> list[OmctPoint]:  # fmt: skip
    """(a) The cueing algorithm alone: the washout's commanded cab, moved rigidly."""
    from ffstwin.sim.motion.washout_engine import Washout

    params = params or ClassicalWashoutParams()
    geometry = geometry or StewartGeometry()
    r = prp_in_cab(geometry)
    points = []
    for name in inputs:
        for w in frequencies:
            a = amplitude(name, w, params)

            def run(settle, periods, name=name, w=w, a=a):
                n = int(round((settle + periods * 2 * math.pi / w) / dt)) + 3
                t = np.arange(n) * dt
                f, rates, u = aircraft_inputs(name, a, w, t)
                pose = Washout(params, adaptive, dt, geometry).run(f, rates).pose
                return t, u, _signals(name, pose, prp_specific_force(pose, dt, r))

            points += _points(name, w, a, run)
    return points


def twin_response(
    params=None, adaptive=None, config=None, inputs=tuple(INPUTS), frequencies=FREQUENCIES,
    threads: int | None = None,
) -> list[OmctPoint]:  # fmt: skip
    """(b) The whole twin: each test's washout cue flown by the hydraulic base, its PRP
    accelerometer (cab axes) and platform attitude measured; one twin per input, run in
    ``threads`` threads (default the CPU count; the native loop releases the GIL)."""
    from ffstwin.qtg.motion_frequency_response import qtg_config
    from ffstwin.sim.motion.run import MotionBaseSimulation, MotionProfile
    from ffstwin.sim.motion.washout_engine import Washout

    params = params or ClassicalWashoutParams()
    cfg = qtg_config(config)
    dt = 1.0 / cfg.motion_rate

    def work(name: str) -> list[OmctPoint]:
        points = []
        with MotionBaseSimulation(cfg) as mb:
            for w in frequencies:
                a = amplitude(name, w, params)

                def run(settle, periods, w=w, a=a):
                    duration = settle + periods * 2 * math.pi / w + 2 * dt
                    n = int(round(duration / dt)) + 2
                    t = np.arange(n) * dt
                    f, rates, _ = aircraft_inputs(name, a, w, t)
                    cues = Washout(params, adaptive, dt, cfg.geometry).run(f, rates).pose

                    def cue(time: float) -> np.ndarray:
                        return cues[min(n - 1, max(0, int(round(time / dt))))]

                    profile = MotionProfile(f"omct-{name}-{w:g}", duration, cue,
                                            events=((0.0, "fade_in"),))  # fmt: skip
                    rec = mb.run(profile)
                    u = aircraft_inputs(name, a, w, rec.t)[2]
                    return rec.t, u, _signals(name, rec.pose, rec.cab_specific_force())

                points += _points(name, w, a, run)
        return points

    n = threads or min(len(inputs), os.cpu_count() or 1)
    with ThreadPoolExecutor(max_workers=max(1, n)) as pool:
        results = list(pool.map(work, inputs))
    return [p for r in results for p in r]


def _table(points: list[OmctPoint]) -> dict:
    out: dict = {}
    for p in sorted(points, key=lambda q: (RESPONSES.index(q.response), q.frequency)):
        row = out.setdefault(p.response, {"gain": [], "phase_deg": [], "amplitude": [],
                                          "settled": []})  # fmt: skip
        row["gain"].append(p.gain)
        row["phase_deg"].append(p.phase_deg)
        row["amplitude"].append(p.amplitude)
        row["settled"].append(p.settled)
    return out


def omct(params=None, adaptive=None, config=None, twin: bool = True,
         frequencies=FREQUENCIES, threads: int | None = None,
         inputs=tuple(INPUTS)) -> dict:  # fmt: skip
    """The test as ``omct.json`` holds it: ``frequencies_rad_s``, ``mca`` and ``twin`` (each
    response's gain, phase, input amplitude, settled), ``analytic`` (the configured filters'
    linear response; for a classical washout the algorithm's exact answer), ``units``.
    ``inputs``: the tests run (default all six, so all 10 responses); ``analytic`` holds all."""
    from ffstwin.sim.motion.run import MotionBaseConfig

    params = params or ClassicalWashoutParams()
    config = config or MotionBaseConfig()
    r = prp_in_cab(config.geometry)
    freqs_ = [float(w) for w in frequencies]
    exact = [analytic(params, w, r) for w in freqs_]
    out = {
        "frequencies_rad_s": freqs_,
        "units": dict(UNITS),
        "inputs": "rotational: aircraft attitude A sin(wt) about the PRP, gravity's specific "
        "force seen from the rotated body, no translation; translational: A sin(wt) added to "
        "one axis of level flight's specific force, no rotation (amplitude per point)",
        "analytic": {
            name: {
                "gain": [abs(e[name]) for e in exact],
                "phase_deg": [math.degrees(float(np.angle(e[name]))) for e in exact],
            }
            for name in RESPONSES
        },
        "mca": _table(
            mca_response(
                params,
                adaptive,
                config.geometry,
                1.0 / config.motion_rate,
                inputs=tuple(inputs),
                frequencies=freqs_,
            )
        ),  # fmt: skip
    }
    if twin:
        out["twin"] = _table(twin_response(params, adaptive, config, inputs=tuple(inputs),
                                           frequencies=freqs_, threads=threads))  # fmt: skip
    return out
