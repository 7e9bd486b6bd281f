"""Independent stiff reference of the thesis Part A rig, Eq (1)-(11), for the tests.

Written from the thesis equations directly (not from ffstwin's kernel) and integrated
with scipy's Radau at tight tolerances. Same regularised orifice law
q = Cd A sqrt(2/rho) dp / (dp^2 + p_cr^2)^(1/4) and the same spool travel limit
(handled as a hard stop by event location) as the model under test.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

THESIS = dict(
    Ps=2e7,
    Pr=0.0,
    beta=1.5e9,
    rho=867.0,
    Cd=0.611,
    w=2e-3,
    c=1e-6,
    Ap=645e-6,
    Vc=32.25e-6,
    Ri=1e20,
    Re=1e20,
    Mp=9.0,
    BL=2000.0,
    KL=2000.0,
    wn=534.0,
    zeta=0.48,
    Isat=6.66 * 20e-3,
    Xlim=1e-3,
    p_cr=1e5,
)


def _q(area, dp, k):
    return k["Cd"] * area * np.sqrt(2.0 / k["rho"]) * dp / (dp * dp + k["p_cr"] ** 2) ** 0.25


def rhs(t, y, current, k, spool_stopped=0):
    """y = [xv, vv, pA, pB, xp, vp]; current [A] constant; spool_stopped = +1/-1 at a stop."""
    xv, vv, pa, pb, xp, vp = y
    u = k["Xlim"] * current / k["Isat"]  # Eq 2 input, I* scaled to travel
    av = k["wn"] ** 2 * (u - xv) - 2 * k["zeta"] * k["wn"] * vv
    if spool_stopped:
        vv, av = 0.0, 0.0
    open_ = k["w"] * np.sqrt(xv * xv + k["c"] ** 2)  # Eq 6-7
    shut = k["w"] * k["c"]
    aa, ab = (open_, shut) if xv >= 0 else (shut, open_)
    qa, qb = _q(aa, k["Ps"] - pa, k), _q(ab, pa - k["Pr"], k)  # Eq 4
    qc, qd = _q(aa, pb - k["Pr"], k), _q(ab, k["Ps"] - pb, k)
    QA, QB = qa - qb, qc - qd  # Eq 5
    qli = (pa - pb) / k["Ri"]
    dpa = k["beta"] / (k["Vc"] + k["Ap"] * xp) * (QA - k["Ap"] * vp - qli - pa / k["Re"])  # Eq 8
    dpb = k["beta"] / (k["Vc"] - k["Ap"] * xp) * (-QB + k["Ap"] * vp + qli - pb / k["Re"])  # Eq 9
    force = k["Ap"] * (pa - pb)  # Eq 10
    ap = (force - k["BL"] * vp - k["KL"] * xp) / k["Mp"]  # Eq 11
    return [vv, av, dpa, dpb, vp, ap]


def open_loop(current, t_end=0.05, dt_out=1e-4, k=THESIS, rtol=1e-10, atol=None):
    """Current step at t=0 from rest (spool null, pA=pB=Ps/2, mid-stroke).

    Returns:
        t (n,), y (n, 6) at the output samples.
    """
    if atol is None:
        atol = np.array([1e-12, 1e-9, 1.0, 1.0, 1e-12, 1e-9])
    t_out = np.arange(0.0, t_end + 0.5 * dt_out, dt_out)
    y0 = np.array([0.0, 0.0, k["Ps"] / 2, k["Ps"] / 2, 0.0, 0.0])
    ts, ys = [], []
    t0, stopped = 0.0, 0
    while t0 < t_end:

        def hit(t, y, *a, stopped=stopped):
            return abs(y[0]) - k["Xlim"] if not stopped else 1.0

        hit.terminal = True
        hit.direction = 1

        def leave(t, y, *a, stopped=stopped):
            # at a stop, leave when the spool acceleration points back inside
            if not stopped:
                return 1.0
            u = k["Xlim"] * current / k["Isat"]
            return stopped * (u - y[0])

        leave.terminal = True
        leave.direction = -1
        sel = t_out[(t_out >= t0) & (t_out <= t_end)]
        sol = solve_ivp(
            rhs,
            (t0, t_end),
            y0,
            method="Radau",
            t_eval=sel,
            rtol=rtol,
            atol=atol,
            args=(current, k, stopped),
            events=(hit, leave),
            dense_output=False,
        )
        ts.append(sol.t)
        ys.append(sol.y.T)
        if sol.status == 1:
            t0 = sol.t_events[0][0] if len(sol.t_events[0]) else sol.t_events[1][0]
            y0 = (sol.y_events[0][0] if len(sol.t_events[0]) else sol.y_events[1][0]).copy()
            if not stopped:
                stopped = 1 if y0[0] > 0 else -1
                y0[0] = stopped * k["Xlim"]
                y0[1] = 0.0
            else:
                stopped = 0
            # drop samples already emitted exactly at t0
            t_out = t_out[t_out > t0] if len(ts[-1]) and ts[-1][-1] >= t0 else t_out
        else:
            break
    t = np.concatenate(ts)
    y = np.concatenate(ys)
    _, idx = np.unique(t, return_index=True)
    return t[idx], y[idx]
