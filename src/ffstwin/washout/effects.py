"""Special motion effects (issue 10; Part 60 characteristic vibrations): runway rumble,
turbulence, buffet - band-limited random vibration of a stated power spectral density - and the
touchdown bump, added to the washout's cab pose after it (the motion control's 30 Hz command
low-pass passes them).

A random effect is synthesised in the frequency domain: its acceleration has the flat
one-sided PSD ``level`` [g^2/Hz] inside ``band`` [Hz] and nothing outside, random phases
from ``seed`` (reproducible); the cab displacement is that acceleration over -(2 pi f)^2, so it
has no DC and no drift: it takes next to no workspace (heavy buffet, 1e-3 g^2/Hz over 5-15 Hz,
is 0.98 m/s^2 RMS and 0.4 mm RMS of heave). Levels per REFERENCES: 1e-3 g^2/Hz heavy buffet,
1e-6 barely perceptible.

The touchdown bump is a raised cosine of heave, up and back (:class:`TouchdownBump`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
from ffstwin.validation import check_range
from ffstwin.washout.frames import GRAVITY

__all__ = ["RandomEffect", "TouchdownBump", "EFFECTS", "effect_poses", "psd"]


@dataclass(frozen=True)
class RandomEffect:
    """Band-limited random vibration on one cab axis (translations only)."""

    name: str
    axis: str  # surge, sway or heave (cab axes: heave positive down)
    level: float  # g^2/Hz, one-sided acceleration PSD inside the band
    band: tuple[float, float]  # Hz
    seed: int = 0

    def __post_init__(self) -> None:
        o = type(self).__name__
        if self.axis not in DOF_NAMES[:3]:
            raise ValueError(f"{o}.axis must be surge, sway or heave, got {self.axis!r}")
        check_range(o, "level", self.level, "g^2/Hz", 0.0, 1.0, low_open=True)
        check_range(o, "band[0]", self.band[0], "Hz", 0.0, 100.0, low_open=True)
        check_range(o, "band[1]", self.band[1], "Hz", self.band[0], 100.0, low_open=True)

    @property
    def rms_acceleration(self) -> float:
        """[m/s^2]: sqrt(level (f2 - f1)) g."""
        return math.sqrt(self.level * (self.band[1] - self.band[0])) * GRAVITY

    def displacement(self, n: int, dt: float) -> np.ndarray:
        """(n,) cab displacement [m] on the axis at ticks k dt."""
        rng = np.random.default_rng(self.seed)
        f = np.fft.rfftfreq(n, dt)
        inside = (f >= self.band[0]) & (f <= self.band[1])
        # a one-sided PSD S [(m/s^2)^2/Hz] over df: |X_k| = sqrt(S df / 2) n for a real series
        s = self.level * GRAVITY**2
        df = 1.0 / (n * dt)
        spectrum = np.zeros(f.size, dtype=complex)
        phase = rng.uniform(0.0, 2 * math.pi, int(inside.sum()))
        spectrum[inside] = math.sqrt(s * df / 2.0) * n * np.exp(1j * phase)
        accel_to_disp = np.zeros(f.size)
        accel_to_disp[inside] = -1.0 / (2 * math.pi * f[inside]) ** 2
        return np.fft.irfft(spectrum * accel_to_disp, n)


@dataclass(frozen=True)
class TouchdownBump:
    """A touchdown: a raised-cosine heave bump, up and back, of peak upward acceleration
    ``amplitude`` [m/s^2] over ``duration`` [s] (height A T^2 / (2 pi^2): 8 mm for 3 m/s^2 over
    0.23 s); the cab returns to where it was."""

    time: float = 3.0  # s
    amplitude: float = 3.0  # m/s^2, the jolt's upward acceleration at the start
    duration: float = 0.23  # s

    def displacement(self, n: int, dt: float) -> np.ndarray:
        t = np.arange(n) * dt - self.time
        height = self.amplitude * self.duration**2 / (2 * math.pi**2)
        inside = (t >= 0) & (t <= self.duration)
        x = np.zeros(n)
        # cab z is down: up is negative
        x[inside] = -height * (1 - np.cos(2 * math.pi * t[inside] / self.duration)) / 2
        return x


EFFECTS = {
    "rumble": RandomEffect("runway rumble", "heave", 1e-4, (8.0, 20.0), seed=1),
    "buffet": RandomEffect("buffet", "heave", 1e-3, (5.0, 15.0), seed=2),
    "turbulence": RandomEffect("turbulence", "heave", 1e-4, (0.5, 5.0), seed=3),
    "touchdown": TouchdownBump(),
}


def effect_poses(names, n: int, dt: float) -> np.ndarray:
    """The cab pose (n, 6) of the effects ``names`` added together."""
    out = np.zeros((n, 6))
    for name in names:
        effect = EFFECTS[name]
        axis = DOF_NAMES.index(effect.axis) if isinstance(effect, RandomEffect) else 2
        out[:, axis] += effect.displacement(n, dt)
    return out


def psd(signal: np.ndarray, dt: float, band: tuple[float, float]) -> float:
    """The mean one-sided PSD [g^2/Hz] of an acceleration ``signal`` [m/s^2] inside ``band``
    (Welch, 2 s segments)."""
    from scipy.signal import welch

    segment = min(len(signal), int(2.0 / dt))
    f, p = welch(np.asarray(signal) / GRAVITY, fs=1.0 / dt, nperseg=segment)
    inside = (f >= band[0]) & (f <= band[1])
    return float(np.mean(p[inside]))
