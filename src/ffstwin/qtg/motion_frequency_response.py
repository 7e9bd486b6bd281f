"""Part 60 test 3.a: the motion system's frequency response, measured in steady state.

Per DOF alone, at two amplitudes (the QTG amplitude and a third of it: a gain that moves
with amplitude is a nonlinearity, reported as the spread), over ``points`` log-spaced
frequencies 0.1-20 Hz; then refined: three more points around every gain peak (geometric
midpoints with its neighbours, twice), and the interval where the unwrapped phase crosses
-90 deg bisected until its phase step is below 15 deg. Every point is a steady-state
measurement (:func:`ffstwin.qtg.sine_response.measure`: >= 4 whole periods, fitted only once
the two halves of the window agree), carries its settling time, drift and distortion, and
the lowest chamber pressure of its run (a cavitating jack shows there before anywhere else).

Amplitudes: 10 % of the DOF's excursion, reduced to the base's rated acceleration (0.6 g,
300 deg/s^2), above 2 Hz to a sixth of it (a vibration-level input near the oil-column
modes, where 0.6 g would need more than A P_S). The DOFs run in parallel threads, each with
its own twin (the native loops release the GIL): results do not depend on the thread count.
"""

from __future__ import annotations

import dataclasses
import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from ffstwin.errors import RunInterrupted, SimulationError
from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
from ffstwin.qtg.sine_response import SinePoint, log_grid, measure, unwrap_deg
from ffstwin.sim.motion.run import MotionBaseConfig, MotionBaseSimulation, MotionProfile, sine_cue
from ffstwin.sim.scenarios.motion_profiles import rated_amplitude

__all__ = [
    "GRID",
    "AMPLITUDES",
    "FrequencyResponse",
    "frequency_response",
    "qtg_config",
    "qtg_amplitude",
    "TARGETS",
    "design_targets",
]

GRID = tuple(log_grid(0.1, 20.0, 30))  # Hz
AMPLITUDES = {"qtg": 1.0, "third": 1.0 / 3.0}  # of the QTG amplitude
HIGH_FREQUENCY_SCALE = 1.0 / 6.0  # of the rated acceleration, above 2 Hz
PHASE_STEP = 15.0  # deg: the -90 deg interval is bisected until its step is below this
MAX_SETTLE = 24.0  # s of sine before the fit window, at most


# Sensor imperfections the QTG runs with (a magnetostrictive leg transducer, 0.1 % of a
# 20 MPa pressure transducer), unless the configuration sets its own
SENSOR_NOISE = {"position_resolution": 1e-6, "position_noise": 1e-6, "pressure_noise": 2e4}


def qtg_config(base: MotionBaseConfig | None = None) -> MotionBaseConfig:
    """The base's configuration with a 0.5 s cue fade (the tests start from neutral) and, where
    its servo has none, the sensor noise of ``SENSOR_NOISE``."""
    base = base or MotionBaseConfig()
    servo = base.servo
    if not (servo.position_resolution or servo.position_noise or servo.pressure_noise):
        servo = dataclasses.replace(servo, **SENSOR_NOISE)
    return dataclasses.replace(
        base, servo=servo, control=dataclasses.replace(base.control, fade_time=0.5)
    )


def _least(values):
    """The least of ``values``, None if there is none (electric jacks have no chambers)."""
    known = [v for v in values if v is not None]
    return min(known) if known else None


def qtg_amplitude(dof: str, frequency: float, fraction: float = 0.10) -> float:
    """The QTG amplitude of ``dof`` at ``frequency`` [m or rad]."""
    scale = 1.0 if frequency <= 2.0 else HIGH_FREQUENCY_SCALE
    return rated_amplitude(dof, frequency, fraction, scale=scale)


@dataclass
class FrequencyResponse:
    """Measured points per DOF and amplitude label, ascending in frequency."""

    points: dict[str, dict[str, list[SinePoint]]] = field(default_factory=dict)
    pressure_min: dict[str, dict[str, list[float]]] = field(default_factory=dict)  # Pa
    failures: dict[str, list[str]] = field(default_factory=dict)  # dof -> runs that failed

    def series(self, dof: str, label: str = "qtg") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(frequencies [Hz], gain [dB], unwrapped phase [deg]) of one DOF and amplitude."""
        pts = self.points[dof][label]
        f = np.array([p.frequency for p in pts])
        return f, np.array([p.gain_db for p in pts]), unwrap_deg([p.phase_deg for p in pts])

    def peak(self, dof: str, label: str = "qtg") -> tuple[float, float]:
        """(largest gain [dB], its frequency [Hz])."""
        f, g, _ = self.series(dof, label)
        k = int(np.argmax(g))
        return float(g[k]), float(f[k])

    def phase_90_frequency(self, dof: str, label: str = "qtg") -> float | None:
        """First frequency [Hz] where the unwrapped phase reaches -90 deg (log interpolation
        within a refined interval), None if it never does."""
        f, _, ph = self.series(dof, label)
        return _crossing(f, ph)

    def summary(self) -> dict:
        out = {}
        for dof, by_label in self.points.items():
            d = {}
            for label in by_label:
                if not by_label[label]:
                    d[label] = None
                    continue
                peak, f_peak = self.peak(dof, label)
                d[label] = {
                    "peak_gain_db": peak,
                    "peak_frequency_hz": f_peak,
                    "phase_90_frequency_hz": self.phase_90_frequency(dof, label),
                    "all_settled": all(p.settled for p in by_label[label]),
                    "max_distortion": max(p.distortion for p in by_label[label]),
                    "min_chamber_pressure_pa": _least(self.pressure_min[dof][label]),
                }
            labels = [lb for lb in by_label if by_label[lb]]
            if len(labels) > 1:  # the nonlinearity: gain spread between the amplitudes
                grids = [dict(zip(*self.series(dof, lb)[:2], strict=True)) for lb in labels]
                common = sorted(set(grids[0]).intersection(*grids[1:]))
                spread = [max(g[f] for g in grids) - min(g[f] for g in grids) for f in common]
                d["amplitude_spread_db"] = max(spread) if spread else None
            out[dof] = d
        return out

    def to_json(self) -> dict:
        return {
            "summary": self.summary(),
            "points": {
                dof: {
                    label: [
                        {**dataclasses.asdict(p), "pressure_min_pa": pm}
                        for p, pm in zip(pts, self.pressure_min[dof][label], strict=True)
                    ]
                    for label, pts in by_label.items()
                }
                for dof, by_label in self.points.items()
            },
            "failures": [m for messages in self.failures.values() for m in messages],
        }


# Design targets of the motion system (the motion-system issue; Part 60 3.a itself sets none)
TARGETS = {
    "peak_gain_db": 3.0,  # closed-loop gain peak at most +3 dB, 0.1-20 Hz
    "flat_db": 1.0,  # gain within +/-1 dB up to flat_to_hz
    "flat_to_hz": 2.0,
    "lag_at_1hz_deg": 10.0,  # phase lag at 1 Hz below this
}


def design_targets(fr: FrequencyResponse, label: str = "qtg") -> dict:
    """Per DOF, each target met (True/False) at amplitude ``label``, or None where the measured
    band (``band_hz``; ``full_band`` when it spans 0.1-20 Hz) does not reach it (no point to
    2 Hz, or 1 Hz outside it), and ``passed``: every target judged met, every point settled
    and no run failed. Beside each verdict the figure it judged: ``peak_gain_db``,
    ``flat_max_abs_db`` (the largest |gain| to ``flat_to_hz``) and ``lag_at_1hz_deg``, None
    where not measured."""
    out = {}
    for dof, by_label in fr.points.items():
        pts = by_label.get(label) or []
        failed = bool(fr.failures.get(dof))
        if not pts:
            out[dof] = {"passed": False, "failed_runs": failed}
            continue
        f, g, ph = fr.series(dof, label)
        flat = np.abs(g[f <= TARGETS["flat_to_hz"] + 1e-9])
        lag = -float(np.interp(math.log(1.0), np.log(f), ph)) if f[0] <= 1.0 <= f[-1] else None
        r = {
            "peak": bool(g.max() <= TARGETS["peak_gain_db"]),
            "flat": bool(flat.max() <= TARGETS["flat_db"]) if flat.size else None,
            "lag_at_1hz": bool(lag < TARGETS["lag_at_1hz_deg"]) if lag is not None else None,
            "settled": all(p.settled for p in pts),
            "failed_runs": failed,
            "band_hz": [float(f[0]), float(f[-1])],
            "full_band": bool(f[0] <= 0.1 + 1e-9 and f[-1] >= 20.0 - 1e-9),
            "peak_gain_db": float(g.max()),
            "flat_max_abs_db": float(flat.max()) if flat.size else None,
            "lag_at_1hz_deg": lag,
        }
        judged = [r[k] for k in ("peak", "flat", "lag_at_1hz") if r[k] is not None]
        r["passed"] = all(judged) and r["settled"] and not failed
        out[dof] = r
    return out


def _crossing(f: np.ndarray, ph: np.ndarray) -> float | None:
    below = np.flatnonzero(ph <= -90.0)
    if below.size == 0:
        return None
    k = int(below[0])
    if k == 0:
        return float(f[0])
    x0, x1 = math.log(f[k - 1]), math.log(f[k])
    return float(math.exp(x0 + (-90.0 - ph[k - 1]) / (ph[k] - ph[k - 1]) * (x1 - x0)))


class _Sweep:
    """One DOF at one amplitude on its own twin: points measured on demand, kept sorted."""

    def __init__(self, cfg: MotionBaseConfig, dof: str, scale: float, histories: dict | None):
        self.cfg, self.dof, self.scale, self.histories = cfg, dof, scale, histories
        self.k = DOF_NAMES.index(dof)
        self.points: dict[float, tuple[SinePoint, float]] = {}
        self.failed: set[float] = set()
        self.failures: list[str] = []

    def measure(self, mb: MotionBaseSimulation, f: float) -> None:
        if f in self.points or f in self.failed:
            return
        amplitude = self.scale * qtg_amplitude(self.dof, f)
        start = self.cfg.control.fade_time
        lowest = [math.inf]

        def run(settle: float, periods: int):
            t_fit = start + settle
            profile = MotionProfile(
                f"fr-{self.dof}-{f:g}",
                t_fit + periods / f + 2.0 / self.cfg.motion_rate,
                sine_cue(self.dof, amplitude, f, start=start),
                events=((0.0, "fade_in"),),
            )
            rec = mb.run(profile)
            lowest[0] = (
                None
                if self.cfg.electric  # (no chambers on electric jacks)
                else float(min(rec.pressure_a.min(), rec.pressure_b.min()))
            )
            return rec.t, rec.pose_cmd[:, self.k], rec.pose[:, self.k], t_fit

        try:
            point, history = measure(run, f, max_settle=MAX_SETTLE)
        except RunInterrupted:  # a Ctrl-C: the sweep stops, no frequency failed
            raise
        except SimulationError as err:
            self.failed.add(f)
            self.failures.append(f"{self.dof} {f:g} Hz, amplitude {amplitude:.4g}: {err}")
            return
        self.points[f] = (point, lowest[0])
        if self.histories is not None:
            self.histories[f"{self.dof}_{self.scale:.3f}_{f:g}"] = np.column_stack(history)

    def sorted(self) -> tuple[list[SinePoint], list[float]]:
        keys = sorted(self.points)
        return [self.points[f][0] for f in keys], [self.points[f][1] for f in keys]

    def refine(self, mb: MotionBaseSimulation) -> None:
        for _ in range(2):  # around each gain peak: geometric midpoints with the neighbours
            pts, _ = self.sorted()
            f = [p.frequency for p in pts]
            g = [p.gain_db for p in pts]
            for i in range(1, len(f) - 1):
                if g[i] >= g[i - 1] and g[i] >= g[i + 1]:
                    self.measure(mb, math.sqrt(f[i - 1] * f[i]))
                    self.measure(mb, math.sqrt(f[i] * f[i + 1]))
        for _ in range(4):  # the -90 deg crossing, bisected
            pts, _ = self.sorted()
            f = np.array([p.frequency for p in pts])
            ph = unwrap_deg([p.phase_deg for p in pts])
            below = np.flatnonzero(ph <= -90.0)
            if below.size == 0 or below[0] == 0:
                break
            k = int(below[0])
            if abs(ph[k] - ph[k - 1]) < PHASE_STEP:
                break
            self.measure(mb, float(math.sqrt(f[k - 1] * f[k])))


def frequency_response(
    dofs=DOF_NAMES,
    frequencies=GRID,
    config: MotionBaseConfig | None = None,
    amplitudes: dict[str, float] | None = None,
    refine: bool = True,
    histories: dict | None = None,
    threads: int | None = None,
) -> FrequencyResponse:
    """Part 60 3.a: each DOF alone, steady-state sines, gain and phase of the pose.

    Args:
        frequencies: the grid [Hz] (refined around peaks and the -90 deg crossing if
            ``refine``). amplitudes: label -> fraction of the QTG amplitude (``AMPLITUDES``).
        histories: if given, filled with each point's fit window (t, command, response).
        threads: parallel twins (default: the CPU count, at most one per DOF and amplitude).
    """
    cfg = qtg_config(config)
    amplitudes = AMPLITUDES if amplitudes is None else amplitudes
    sweeps = [
        (dof, label, _Sweep(cfg, dof, scale, {} if histories is not None else None))
        for dof in dofs
        for label, scale in amplitudes.items()
    ]

    def work(sweep: _Sweep) -> None:
        with MotionBaseSimulation(cfg) as mb:
            for f in frequencies:
                sweep.measure(mb, float(f))
            if refine:
                sweep.refine(mb)

    n = threads or min(len(sweeps), os.cpu_count() or 1)
    with ThreadPoolExecutor(max_workers=max(1, n)) as pool:
        list(pool.map(work, [s for _, _, s in sweeps]))
    out = FrequencyResponse()
    for dof, label, sweep in sweeps:
        pts, pmin = sweep.sorted()
        out.points.setdefault(dof, {})[label] = pts
        out.pressure_min.setdefault(dof, {})[label] = pmin
        if sweep.failures:
            out.failures.setdefault(dof, []).extend(sweep.failures)
        if histories is not None:
            histories.update(sweep.histories)
    return out
