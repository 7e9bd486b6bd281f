"""Linearising a twin about its present state: the discrete transition Jacobian and its modes.

The closed loop of an ffstwin model is its MuJoCo step: the servo and the hydraulics run
inside it (their states are activations), so the Jacobian of one ``mj_step`` with respect to
the state, ``x+ = A x`` with x = (dq, qvel, act) in MuJoCo's tangent space, *is* the
linearised closed loop at the physics rate, controllers included. Its eigenvalues z map to
continuous poles s = ln(z) / dt, and a complex pair to a mode of natural frequency |s| and
damping ratio -Re(s) / |s|.

Differences are centred. The mechanical columns come from MuJoCo's own
``mjd_transitionFD`` (a perturbation of 1e-6 in position and velocity); the activation
columns are perturbed here, each by ``relative`` times its magnitude (``relative`` if it is
0): a chamber pressure of 1e7 Pa needs a perturbation of 10 Pa, not the 1e-6 Pa a single
absolute epsilon would give, whose rounding error (1e-9 / 1e-6) would read as eigenvalue
errors of several 1/s; a spool at 0.5 um needs 5e-13 m, not a micrometre that would jump
across the valve's clearance region.
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass

import mujoco
import numpy as np

__all__ = ["transition_jacobian", "input_jacobian", "Mode", "modes"]

_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION


@contextmanager
def converged_solver(model: mujoco.MjModel, iterations: int = 200):
    """The constraint solver run to convergence while differences are taken: a solver that
    stops at a tolerance is not smooth in the state, and its early exits would read as
    derivatives (a 1e-15 change of a gain moved decay rates by 30 %)."""
    saved = (model.opt.tolerance, model.opt.ls_tolerance, model.opt.iterations)
    model.opt.tolerance = 0.0
    model.opt.ls_tolerance = 0.0
    model.opt.iterations = max(iterations, model.opt.iterations)
    try:
        yield
    finally:
        model.opt.tolerance, model.opt.ls_tolerance, model.opt.iterations = saved


def _tangent(model, data, qpos0: np.ndarray) -> np.ndarray:
    """(dq, qvel, act) of ``data`` relative to ``qpos0`` (positions in the tangent space)."""
    dq = np.zeros(model.nv)
    mujoco.mj_differentiatePos(model, dq, 1.0, qpos0, data.qpos)
    return np.concatenate([dq, data.qvel, data.act])


def transition_jacobian(
    model: mujoco.MjModel, data: mujoco.MjData, relative: float = 1e-6
) -> np.ndarray:
    """A = d x+ / d x of one ``mj_step`` at ``data``'s state, shape (2 nv + na, 2 nv + na).

    ``data`` is left as it was. The ffstwin callback must be installed (a
    :class:`~ffstwin.sim.Simulation` entered, or a ``CallbackLease``).
    """
    with converged_solver(model):
        return _transition_jacobian(model, data, relative)


def _transition_jacobian(model, data, relative):
    nv, na = model.nv, model.na
    n = 2 * nv + na
    a = np.zeros((n, n))
    mujoco.mjd_transitionFD(model, data, 1e-6, 1, a, None, None, None)
    size = mujoco.mj_stateSize(model, _SPEC)
    saved = np.empty(size)
    mujoco.mj_getState(model, data, saved, _SPEC)
    scratch = mujoco.MjData(model)
    mujoco.mj_setState(model, scratch, saved, _SPEC)
    mujoco.mj_step(model, scratch)
    qpos_next = scratch.qpos.copy()
    for i in range(na):
        eps = relative * (abs(float(data.act[i])) or 1.0)
        cols = []
        for sign in (1.0, -1.0):
            mujoco.mj_setState(model, scratch, saved, _SPEC)
            scratch.act[i] += sign * eps
            mujoco.mj_step(model, scratch)
            cols.append(_tangent(model, scratch, qpos_next))
        a[:, 2 * nv + i] = (cols[0] - cols[1]) / (2 * eps)
    return a


def input_jacobian(model: mujoco.MjModel, data: mujoco.MjData, actuators, eps: float) -> np.ndarray:
    """B = d x+ / d ctrl of one ``mj_step`` for the ``actuators`` (ids), by centred differences
    of ``eps`` (in the ctrl's units), shape (2 nv + na, len(actuators)); ``data`` unchanged."""
    with converged_solver(model):
        return _input_jacobian(model, data, actuators, eps)


def _input_jacobian(model, data, actuators, eps):
    size = mujoco.mj_stateSize(model, _SPEC)
    saved = np.empty(size)
    mujoco.mj_getState(model, data, saved, _SPEC)
    scratch = mujoco.MjData(model)
    mujoco.mj_setState(model, scratch, saved, _SPEC)
    scratch.ctrl[:] = data.ctrl
    mujoco.mj_step(model, scratch)
    qpos_next = scratch.qpos.copy()
    out = np.zeros((2 * model.nv + model.na, len(actuators)))
    for c, i in enumerate(actuators):
        cols = []
        for sign in (1.0, -1.0):
            mujoco.mj_setState(model, scratch, saved, _SPEC)
            scratch.ctrl[:] = data.ctrl
            scratch.ctrl[i] += sign * eps
            mujoco.mj_step(model, scratch)
            cols.append(_tangent(model, scratch, qpos_next))
        out[:, c] = (cols[0] - cols[1]) / (2 * eps)
    return out


@dataclass(frozen=True)
class Mode:
    """An oscillatory mode of a linearised loop."""

    frequency: float  # Hz, undamped natural frequency |s| / 2 pi
    damping: float  # -Re(s) / |s|
    eigenvalue: complex  # s [1/s]
    shape: np.ndarray  # the eigenvector (of the states the modes were computed over)


def modes(a: np.ndarray, dt: float, f_min: float = 0.5, f_max: float | None = None) -> list[Mode]:
    """The complex-pair modes of x+ = A x with f_min <= f <= f_max [Hz] (default: up to a
    quarter of the sample rate), ascending in frequency; one per pair."""
    f_max = 0.25 / dt if f_max is None else f_max
    z, vectors = np.linalg.eig(a)
    out = []
    for k, zk in enumerate(z):
        if abs(zk) < 1e-12 or zk.imag <= 1e-12:
            continue
        s = complex(np.log(complex(zk))) / dt
        f = abs(s) / (2 * math.pi)
        if f_min <= f <= f_max:
            out.append(Mode(f, -s.real / abs(s), s, vectors[:, k]))
    return sorted(out, key=lambda m: m.frequency)
