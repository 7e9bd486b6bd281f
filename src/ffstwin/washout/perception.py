"""Vestibular perception for scoring a cueing run: semicircular canals (angular velocity) and
otoliths (specific force), two published parameter sets, and the scores of a run - perceived
error RMS, false cues, missing cues - per axis.

Models (``../shared/design/REFERENCES.md``), each normalised to unit gain where it passes the
stimulus (so perceived quantities are in the stimulus' own units and the thresholds apply to
them):

* **Telban & Cardullo**: canals tau_L tau_a s^2 / ((tau_L s + 1)(tau_a s + 1)), tau_L 5.73 s,
  adaptation tau_a 80 s; otoliths (10 s + 1) / ((5 s + 1)(0.016 s + 1)) (the published
  0.4 (10 s + 1) / ((5 s + 1)(0.016 s + 1)) without its 0.4); thresholds 3.0/3.6/2.6 deg/s
  (roll/pitch/yaw) and 0.17/0.17/0.28 m/s^2 (x/y/z);
* **Ormsby**: canals tau_L s / (tau_L s + 1) * tau_A s / (tau_A s + 1) with tau_L 18 s,
  tau_A 30 s (the short tau_S 0.005 s and lead tau_R 0.01 s dropped: they act above 16 Hz);
  otoliths 2 (s + 0.1) / (s + 0.2) (90 (s + 0.1) / (s + 0.2) / g, normalised to DC 1); the
  thesis' thresholds 2.5 deg/s and 0.02 m/s^2 on every axis (section 9.4).

A **false cue** is the cab's perceived signal above threshold with the opposite sign of the
aircraft's (the aircraft's beyond a tenth of the threshold: a sign); a **spurious cue** the cab's
above threshold while the aircraft's is within a tenth of it; a **missing cue** the aircraft's
above threshold while the cab's is below it. Each is reported as the share of the run's
samples. Both signals start from rest in level flight (0 rates, 1 g down); z is scored about
that 1 g.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ffstwin.washout.frames import GRAVITY

__all__ = ["PerceptionModel", "MODELS", "perceive", "score"]


@dataclass(frozen=True)
class PerceptionModel:
    """Transfer functions (num, den) of the canals and otoliths and their thresholds."""

    name: str
    canal: tuple[tuple[float, ...], tuple[float, ...]]
    otolith: tuple[tuple[float, ...], tuple[float, ...]]
    rate_threshold: tuple[float, float, float]  # rad/s, roll pitch yaw
    force_threshold: tuple[float, float, float]  # m/s^2, x y z


def _canal(tau_l: float, tau_a: float):
    num = (tau_l * tau_a, 0.0, 0.0)
    den = tuple(np.polymul([tau_l, 1.0], [tau_a, 1.0]))
    return num, den


MODELS = {
    "telban": PerceptionModel(
        "Telban & Cardullo",
        _canal(5.73, 80.0),
        ((10.0, 1.0), tuple(np.polymul([5.0, 1.0], [0.016, 1.0]))),
        tuple(math.radians(v) for v in (3.0, 3.6, 2.6)),
        (0.17, 0.17, 0.28),
    ),
    "ormsby": PerceptionModel(
        "Ormsby",
        _canal(18.0, 30.0),
        ((2.0, 0.2), (1.0, 0.2)),
        (math.radians(2.5),) * 3,
        (0.02, 0.02, 0.02),
    ),
}


def _filters(model: PerceptionModel, dt: float) -> list:
    """The canal's and the otolith's (b, a, zi): zero-order-hold discretised at ``dt`` [s]."""
    from scipy.signal import cont2discrete, lfilter_zi

    filters = []
    for num, den in (model.canal, model.otolith):
        b, a, _ = cont2discrete((num, den), dt, method="zoh")
        b = np.atleast_1d(np.squeeze(b))
        b = np.concatenate([np.zeros(len(a) - len(b)), b]) if len(b) < len(a) else b
        filters.append((b, a, lfilter_zi(b, a)))
    return filters


def perceive(model: PerceptionModel, t: np.ndarray, rates, specific_force) -> tuple:
    """Perceived angular velocity (n, 3) and specific force (n, 3) of signals sampled at ``t``
    (uniform), each axis through the model's canal / otolith (zero-order-hold discretised, run
    as a difference equation by ``scipy.signal.lfilter``), started at rest in level flight (no
    rate, 1 g down)."""
    from scipy.signal import lfilter

    rates = np.asarray(rates, dtype=float)
    force = np.asarray(specific_force, dtype=float)
    out_w, out_f = np.zeros_like(rates), np.zeros_like(force)
    (bc, ac, zc), (bo, ao, zo) = _filters(model, float(t[1] - t[0]))
    for k in range(3):
        out_w[:, k] = lfilter(bc, ac, rates[:, k], zi=zc * 0.0)[0]
        rest = -GRAVITY if k == 2 else 0.0
        out_f[:, k] = lfilter(bo, ao, force[:, k], zi=zo * rest)[0]
    return out_w, out_f


def _axis_score(aircraft: np.ndarray, cab: np.ndarray, threshold: float) -> dict:
    above_cab = np.abs(cab) > threshold
    above_ac = np.abs(aircraft) > threshold
    signed = np.abs(aircraft) > 0.1 * threshold
    false = above_cab & signed & (np.sign(cab) != np.sign(aircraft))
    spurious = above_cab & ~signed
    missing = above_ac & ~above_cab
    return {
        "perceived_error_rms": float(np.sqrt(np.mean((cab - aircraft) ** 2))),
        "false_cue_fraction": float(np.mean(false)),
        "spurious_cue_fraction": float(np.mean(spurious)),
        "missing_cue_fraction": float(np.mean(missing)),
        "threshold": threshold,
    }


def score(
    model: PerceptionModel,
    t: np.ndarray,
    aircraft_rates,
    aircraft_force,
    cab_rates,
    cab_force,
) -> dict:
    """Per axis (``roll pitch yaw`` for rates, ``x y z`` for specific force): the perceived
    error RMS, the false-cue and missing-cue shares of a run (module doc)."""
    # one axis at a time (as perceive() filters them): an hour's run holds two signals, not 12
    from scipy.signal import lfilter

    (bc, ac, zc), (bo, ao, zo) = _filters(model, float(t[1] - t[0]))
    out = {}
    for k, axis in enumerate(("roll", "pitch", "yaw")):
        aircraft = lfilter(bc, ac, np.asarray(aircraft_rates, dtype=float)[:, k], zi=zc * 0.0)[0]
        cab = lfilter(bc, ac, np.asarray(cab_rates, dtype=float)[:, k], zi=zc * 0.0)[0]
        out[axis] = _axis_score(aircraft, cab, model.rate_threshold[k])
    for k, axis in enumerate(("x", "y", "z")):
        one_g = -GRAVITY if axis == "z" else 0.0  # the otoliths' steady load is not a cue
        aircraft = lfilter(bo, ao, np.asarray(aircraft_force, dtype=float)[:, k], zi=zo * one_g)[0]
        cab = lfilter(bo, ao, np.asarray(cab_force, dtype=float)[:, k], zi=zo * one_g)[0]
        out[axis] = _axis_score(aircraft - one_g, cab - one_g, model.force_threshold[k])
    return out
