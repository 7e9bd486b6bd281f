"""Discrete filter designs shared by the servos and followers (bilinear, prewarped).

Each design returns the biquad coefficients ``(b0, b1, b2, a1, a2)`` of

    H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2),

run in direct form II transposed (the jack servo's compiled sample, the followers' filters).
"""

from __future__ import annotations

import math

__all__ = ["notch_coefficients", "lowpass2_coefficients", "highpass1_coefficients", "IDENTITY"]

IDENTITY = (1.0, 0.0, 0.0, 0.0, 0.0)


def notch_coefficients(
    frequency: float, dt: float, damping_zero: float, damping_pole: float
) -> tuple[float, float, float, float, float]:
    """Notch (s^2 + 2 zz w s + w^2) / (s^2 + 2 zp w s + w^2), prewarped at ``frequency``.

    Args:
        frequency: notch centre w [rad/s]; dt: sample period [s].
        damping_zero, damping_pole: zz (depth) and zp (width) [-].
    """
    w = frequency
    c = w / math.tan(w * dt / 2)
    a0 = c * c + 2 * damping_pole * w * c + w * w
    a1 = 2 * (w * w - c * c) / a0
    return (
        (c * c + 2 * damping_zero * w * c + w * w) / a0,
        a1,
        (c * c - 2 * damping_zero * w * c + w * w) / a0,
        a1,
        (c * c - 2 * damping_pole * w * c + w * w) / a0,
    )


def lowpass2_coefficients(
    frequency: float, dt: float, damping: float = 0.7
) -> tuple[float, float, float, float, float]:
    """2nd-order low-pass w^2 / (s^2 + 2 z w s + w^2), unit DC gain, prewarped [rad/s, s]."""
    w = frequency
    c = w / math.tan(w * dt / 2)
    a0 = c * c + 2 * damping * w * c + w * w
    return (
        w * w / a0,
        2 * w * w / a0,
        w * w / a0,
        2 * (w * w - c * c) / a0,
        (c * c - 2 * damping * w * c + w * w) / a0,
    )


def highpass1_coefficients(corner: float, dt: float) -> tuple[float, float]:
    """1st-order high-pass s / (s + wc), bilinear: y = pole y1 + gain (x - x1).

    Returns:
        (pole, gain) for ``corner`` wc [rad/s] and sample period ``dt`` [s].
    """
    k = 2.0 / dt
    return (k - corner) / (k + corner), k / (k + corner)
