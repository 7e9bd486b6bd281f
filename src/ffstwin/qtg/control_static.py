"""Part 60 static control check, pitch (14 CFR Part 60 Appendix A, Table A2A 2.a.1.a): the
column's force against its position in a slow sweep, compared with the feel model.

The pilot force ramps slowly from 0 to the force that holds 90 % of the throw, to minus it and
back to 0 (a triangle of ``period`` seconds, 40 s: the column moves at <= 0.03 rad/s); the twin
records the grip force and the column angle. The reference is the feel model alone under the
same grip force (:func:`model_sweep`, run in Python, no column, actuator or loop): for Eq 24/25
its law R_p F = G theta + B theta' (:func:`reference_force`, checked against it), for the
forward/aft model with its breakout, friction, cable and stops.

Criteria, with the Part 60 pitch tolerances:

* **force** at every position of the sweep (both branches, 10-90 % of the throw): within
  +/-10 % of the reference or +/-5 lb (22.2 N), whichever is larger;
* **breakout**: the force at which the column first moves (0.1 deg) within +/-2 lb (8.9 N) of
  the reference's breakout;
* **gradient** (N/deg, a straight line through each branch's 20-80 % of the throw): within
  +/-10 % (the force tolerance's slope);

and reported: the friction (half the force difference between the branches at the same
position; the model's from its force on the sweep's own path) and the hysteresis (the position
difference between the branches at the same force).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ffstwin.qtg.column_metrics import trip_cause
from ffstwin.qtg.control_dynamics import ComparisonResult, Criterion

__all__ = ["StaticSweep", "static_sweep", "model_sweep", "static_check", "reference_force", "LB"]

LB = 4.4482216  # N per pound-force
FORCE_TOLERANCE = 0.10  # of the reference force ...
FORCE_FLOOR = 5.0 * LB  # ... or 5 lb, whichever is larger
BREAKOUT_TOLERANCE = 2.0 * LB
MOVED = math.radians(0.1)  # the column has broken out


@dataclass
class StaticSweep:
    """A sweep's record: time [s], grip force [N], column angle [rad], its rate [rad/s]; and,
    for the twin's, the time [s] its oscillation monitor tripped (None: it never did)."""

    t: np.ndarray
    force: np.ndarray
    angle: np.ndarray
    rate: np.ndarray
    tripped_at: float | None = None
    trip_cause: str | None = None  # the monitor that tripped (column_metrics.trip_cause)


def _triangle(peak: float, period: float):
    def force(t: float) -> float:
        u = (t / period) % 1.0
        if u < 0.25:
            return peak * 4 * u
        if u < 0.75:
            return peak * (2 - 4 * u)
        return peak * (4 * u - 4)

    return force


def peak_force(config, fraction: float = 0.9) -> float:
    """The grip force [N] that holds ``fraction`` of the throw on the (unscaled) feel."""
    return (
        fraction
        * config.geometry.stop_angle
        * config.feel.scheduled_spring_rate
        / (config.geometry.pilot_lever)
    )


def static_sweep(config, period: float = 40.0, feel=None) -> StaticSweep:
    """Run the twin of ``config`` through the sweep (module doc); ``feel`` is an optional
    forward/aft model (default the config's Eq 24/25)."""
    from ffstwin.sim.column.run import ColumnSimulation

    pilot = _triangle(peak_force(config), period)
    with ColumnSimulation(config) as cs:
        rec = cs.run_custom(pilot, lambda t: 0.0, period, feel=feel)
    rate = np.gradient(rec.column_position, rec.t)
    tripped = rec.tripped is not None and bool(np.any(rec.tripped > 0))
    tripped_at = float(rec.t[np.argmax(rec.tripped > 0)]) if tripped else None
    return StaticSweep(rec.t, rec.pilot_force, rec.column_position, rate, tripped_at,
                       trip_cause(rec))  # fmt: skip


def reference_force(angle, rate, feel_params, lever: float, forces=None, cable=None):
    """The feel model's grip force [N] at ``angle`` [rad] moving at ``rate`` [rad/s] (module
    doc): (G_eff theta + B theta' + the forward mass's nonlinear torque) / R_p; G_eff is the
    spring in series with the ``cable`` stiffness. The breakout holds only at rest (the
    model's deadband on a still column), so a moving column has none."""
    g, b = feel_params.scheduled_spring_rate, feel_params.scheduled_damping
    if cable is not None:  # spring and cable in series
        g = 1.0 / (1.0 / g + 1.0 / cable)
    angle, rate = np.asarray(angle, dtype=float), np.asarray(rate, dtype=float)
    torque = g * angle + b * rate
    if forces is not None:
        torque = (
            torque
            + forces.viscous * rate
            + forces.coulomb * np.tanh(rate / forces.coulomb_velocity)
            + np.sign(angle)
            * forces.soft_stop_stiffness
            * np.clip(np.abs(angle) - forces.soft_stop_angle, 0.0, None)
        )
    return torque / lever


def _branches(sweep: StaticSweep):
    """Sample masks of the increasing- and decreasing-force branches."""
    df = np.gradient(sweep.force, sweep.t)
    return df > 0, df < 0


def _gradient(angle, force, sel, stop):
    a = np.abs(angle)
    m = sel & (a >= 0.2 * stop) & (a <= 0.8 * stop)
    return float(np.polyfit(angle[m], force[m], 1)[0])


def _branch_difference(x, y, up, down, grid):
    """Half the difference of y between the branches at the same x, at ``grid`` (each branch
    monotonic over its positive and negative halves is interpolated piecewise)."""

    def at(sel):
        order = np.argsort(x[sel])
        return np.interp(grid, x[sel][order], y[sel][order])

    return 0.5 * np.abs(at(up) - at(down))


def model_sweep(config, period: float = 40.0, feel=None, dt: float = 5e-4) -> StaticSweep:
    """The stand-alone feel model (``feel``, default Eq 24/25 of ``config.feel``) driven by the
    sweep's grip force: the reference the twin is held to, run in Python on its own."""
    from ffstwin.controllers.feel import SecondOrderFeel

    model = SecondOrderFeel(config.feel) if feel is None else feel
    pilot = _triangle(peak_force(config), period)
    n = int(round(period / dt))
    t = np.arange(n + 1) * dt
    force = np.array([pilot(tk) for tk in t])
    angle = np.zeros(n + 1)
    lever = config.geometry.pilot_lever
    for k in range(n):
        angle[k + 1] = model.step(force[k] * lever, dt)[0]
    return StaticSweep(t, force, angle, np.gradient(angle, t))


def _branch(s: StaticSweep, rising: bool, positive: bool) -> np.ndarray:
    """Samples of ``s`` with the force rising (or falling) on the positive (or negative) side."""
    df = np.gradient(s.force, s.t)
    return ((df > 0) if rising else (df < 0)) & ((s.angle > 0) == positive)


def _on_branches(reference: StaticSweep, sweep: StaticSweep) -> np.ndarray:
    """The reference's force at each of ``sweep``'s positions, on the same branch (force
    rising or falling) and side of neutral, interpolated."""
    out = np.full(sweep.t.size, np.nan)
    for rising in (True, False):
        for positive in (True, False):
            r, m = _branch(reference, rising, positive), _branch(sweep, rising, positive)
            order = np.argsort(reference.angle[r])
            out[m] = np.interp(sweep.angle[m], reference.angle[r][order], reference.force[r][order])
    return out


def static_check(sweep: StaticSweep, reference: StaticSweep, stop: float) -> ComparisonResult:
    """The Part 60 static criteria (module doc) of the twin's ``sweep`` against the feel
    model's ``reference`` sweep (:func:`model_sweep`), throw ``stop`` [rad]."""
    res = ComparisonResult("static (pitch)")
    ref = _on_branches(reference, sweep)
    in_range = (np.abs(sweep.angle) >= 0.1 * stop) & (np.abs(sweep.angle) <= 0.9 * stop)
    in_range &= np.isfinite(ref)
    err = np.abs(sweep.force - ref)[in_range]
    allowed = np.maximum(FORCE_TOLERANCE * np.abs(ref[in_range]), FORCE_FLOOR)
    worst = int(np.argmax(err / allowed))
    res.criteria.append(
        Criterion(
            "force vs position, worst [N]",
            float(ref[in_range][worst]),
            float(sweep.force[in_range][worst]),
            "+/-10 % or +/-5 lb",
            bool(np.all(err <= allowed)),
        )
    )
    breakouts = []
    for s in (reference, sweep):
        moved = np.flatnonzero(np.abs(s.angle) > MOVED)
        breakouts.append(float(abs(s.force[moved[0]])) if moved.size else None)
    ref_breakout, breakout = breakouts
    res.criteria.append(
        Criterion(
            "breakout [N]",
            ref_breakout,
            breakout,
            "+/-2 lb (8.9 N)",
            None not in breakouts and abs(breakout - ref_breakout) <= BREAKOUT_TOLERANCE,
        )
    )
    per_deg = math.radians(1.0)
    grads = []
    for s in (reference, sweep):
        up, down = _branches(s)
        grads.append(0.5 * per_deg * sum(_gradient(s.angle, s.force, m, stop) for m in (up, down)))
    ref_gradient, gradient = grads
    res.criteria.append(
        Criterion(
            "gradient [N/deg]",
            ref_gradient,
            gradient,
            "+/-10 %",
            bool(abs(gradient - ref_gradient) <= FORCE_TOLERANCE * abs(ref_gradient)),
        )
    )
    grid = np.linspace(0.3 * stop, 0.7 * stop, 9)
    frictions, hystereses = [], []
    for s in (reference, sweep):
        up, down = _branches(s)
        frictions.append(float(np.mean(_branch_difference(s.angle, s.force, up, down, grid))))
        fgrid = np.linspace(0.3, 0.7, 9) * float(np.max(np.abs(s.force)))
        hyst = np.mean(_branch_difference(s.force, s.angle, up, down, fgrid))
        hystereses.append(2 * math.degrees(float(hyst)))
    res.criteria.append(Criterion("friction [N]", *frictions, "", True, judged=False))
    res.criteria.append(Criterion("hysteresis [deg]", *hystereses, "", True, judged=False))
    return res


def scaled_feel(config, spring_rate_scale: float):
    """``config`` with its feel's spring rate times ``spring_rate_scale`` (a mistuned feel)."""
    feel = dataclasses.replace(
        config.feel,
        spring_rate=config.feel.spring_rate * spring_rate_scale,
        spring_rate_per_q=config.feel.spring_rate_per_q * spring_rate_scale,
    )
    return dataclasses.replace(config, feel=feel)
