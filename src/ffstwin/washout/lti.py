"""Continuous transfer functions run at the motion rate, discretised exactly.

A washout channel is a rational transfer function of the Laplace variable s; at the motion
rate its input is held for a tick, so the zero-order-hold discretisation of its state-space
realisation (``scipy.signal.cont2discrete``, ``zoh``: x+ = e^{A dt} x + int e^{A t} B u) is
exact for that input - no bilinear warping to correct. Its frequency response differs from the
continuous one by the hold's half-tick delay only: at 500 Hz and 10 rad/s, 0.57 deg and
0.0001 dB (tested against ``scipy.signal.freqs``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["DiscreteLti", "ChannelBank"]


class DiscreteLti:
    """One SISO transfer function ``num(s) / den(s)`` (coefficients, highest power first),
    proper, stepped at ``dt`` [s] by exact zero-order-hold discretisation."""

    def __init__(self, num, den, dt: float):
        from scipy.signal import cont2discrete, tf2ss

        num = np.atleast_1d(np.asarray(num, dtype=float))
        den = np.atleast_1d(np.asarray(den, dtype=float))
        if num.size > den.size:
            raise ValueError(f"improper transfer function: num {num.tolist()}, den {den.tolist()}")
        if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))) or den[0] == 0:
            raise ValueError(f"transfer function needs finite coefficients, den[0] != 0: {den}")
        self.num, self.den, self.dt = num, den, float(dt)
        a, b, c, d = tf2ss(num, den)
        ad, bd, cd, dd, _ = cont2discrete((a, b, c, d), dt, method="zoh")
        self.a, self.b = np.asarray(ad), np.asarray(bd)[:, 0]
        self.c, self.d = np.asarray(cd)[0], float(np.asarray(dd)[0, 0])
        self.x = np.zeros(self.a.shape[0])

    def reset(self, u0: float = 0.0) -> None:
        """To rest (at the steady state of a constant input ``u0``)."""
        n = self.a.shape[0]
        self.x = np.linalg.solve(np.eye(n) - self.a, self.b * u0) if n else self.x

    def __call__(self, u: float) -> float:
        """One tick: the output for input ``u`` held over the tick, then the state advances."""
        y = float(self.c @ self.x + self.d * u)
        self.x = self.a @ self.x + self.b * u
        return y

    def frequency_response(self, w) -> np.ndarray:
        """The discrete filter's complex response at ``w`` [rad/s] (z = e^{j w dt})."""
        z = np.exp(1j * np.asarray(w, dtype=float) * self.dt)
        n = self.a.shape[0]
        out = []
        for zk in np.atleast_1d(z):
            out.append(self.c @ np.linalg.solve(zk * np.eye(n) - self.a, self.b) + self.d)
        return np.array(out)


class ChannelBank:
    """Several :class:`DiscreteLti` channels stepped together: one block-diagonal state, one
    matrix product a tick (channel k takes input u[k], gives output y[k])."""

    def __init__(self, channels: list[DiscreteLti]):
        sizes = [c.a.shape[0] for c in channels]
        n, m = sum(sizes), len(channels)
        self.a = np.zeros((n, n))
        self.b = np.zeros((n, m))
        self.c = np.zeros((m, n))
        self.d = np.array([c.d for c in channels])
        i = 0
        for k, (ch, size) in enumerate(zip(channels, sizes, strict=True)):
            self.a[i : i + size, i : i + size] = ch.a
            self.b[i : i + size, k] = ch.b
            self.c[k, i : i + size] = ch.c
            i += size
        self.x = np.zeros(n)

    def reset(self) -> None:
        self.x[:] = 0.0

    def __call__(self, u: np.ndarray) -> np.ndarray:
        y = self.c @ self.x + self.d * u
        self.x = self.a @ self.x + self.b @ u
        return y
