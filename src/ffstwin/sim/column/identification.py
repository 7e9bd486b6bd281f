"""Linkage identification by spectrum analysis (thesis 10.4: k and c "chosen to fit the
experimental result"): from a chirp run, estimate the compliant linkage's k and c.

The valve is driven with a chirp (plus a weak position loop that keeps the piston centred),
the pilot is hands-off. Measured: piston position x_p (the actuator's LVDT) and the load
cell F. With the column free, the column-base side of the link is the reflected column
inertia J_r = J / (alpha R_b)^2, so the link transfers

    F(s) / X_p(s) = (k + c s) J_r s^2 / (J_r s^2 + c s + k)

(the load cell positive in tension, pulling the piston back). The H1 estimate of F/X_p over
the band where the coherence is high is fitted to this form in k and c (complex least
squares, relative error), starting from the resonance peak.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import optimize, signal

from ffstwin.errors import FfstwinError

__all__ = ["chirp_command", "link_frf", "identify_linkage"]


def chirp_command(t: np.ndarray, amplitude: float, f0: float, f1: float) -> np.ndarray:
    """Linear chirp f0 -> f1 over the record [A]."""
    return amplitude * signal.chirp(t, f0=f0, t1=t[-1], f1=f1, method="linear")


def link_frf(frequency_hz: np.ndarray, k: float, c: float, reflected_inertia: float) -> np.ndarray:
    """F/X_p of the link on the free column (module doc) [N/m]."""
    s = 2j * math.pi * np.asarray(frequency_hz)
    jr = reflected_inertia
    return -(k + c * s) * jr * s * s / (jr * s * s + c * s + k)


def identify_linkage(
    t: np.ndarray,
    piston: np.ndarray,
    loadcell: np.ndarray,
    column_inertia: float,
    gear_ratio: float,
    base_lever: float,
    band=(3.0, 40.0),
    min_coherence: float = 0.95,
) -> dict:
    """Estimate k [N/m] and c [N s/m] of the linkage from recorded x_p and load cell.

    Raises:
        FfstwinError: too short a record or too little coherent excitation in ``band``.
    """
    t = np.asarray(t, float)
    if len(t) < 1000:
        raise FfstwinError(f"linkage identification needs >= 1000 samples, got {len(t)}")
    fs = 1.0 / float(np.median(np.diff(t)))
    x = signal.detrend(np.asarray(piston, float))
    f_lc = signal.detrend(np.asarray(loadcell, float))
    nper = min(len(t) // 4, int(fs * 2))
    f, pxx = signal.welch(x, fs=fs, nperseg=nper)
    _, pxf = signal.csd(x, f_lc, fs=fs, nperseg=nper)
    _, coh = signal.coherence(x, f_lc, fs=fs, nperseg=nper)
    h = pxf / pxx
    sel = (f >= band[0]) & (f <= band[1]) & (coh >= min_coherence)
    if sel.sum() < 8:
        raise FfstwinError(
            f"only {int(sel.sum())} coherent frequency points in {band} Hz: excite the linkage more"
        )
    fr, hr = f[sel], h[sel]
    jr = column_inertia / (gear_ratio * base_lever) ** 2
    # start from the resonance: |F/X| peaks near sqrt(k / J_r)
    f_peak = fr[np.argmax(np.abs(hr))]
    k0 = jr * (2 * math.pi * f_peak) ** 2
    c0 = 0.2 * 2 * math.sqrt(k0 * jr)

    def resid(p):
        model = link_frf(fr, p[0] * k0, p[1] * c0, jr)
        r = (model - hr) / np.abs(hr)
        return np.concatenate([r.real, r.imag])

    sol = optimize.least_squares(resid, [1.0, 1.0], bounds=([1e-3, 1e-4], [1e3, 1e3]))
    k, c = sol.x[0] * k0, sol.x[1] * c0
    return {
        "stiffness": float(k),
        "damping": float(c),
        "resonance_hz": float(math.sqrt(k / jr) / (2 * math.pi)),
        "damping_ratio": float(c / (2 * math.sqrt(k * jr))),
        "points": int(sel.sum()),
        "band_hz": [float(fr[0]), float(fr[-1])],
        "fit_cost": float(sol.cost),
    }
