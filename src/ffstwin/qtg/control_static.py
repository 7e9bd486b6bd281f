"""Part 60 static control check, pitch (14 CFR Part 60 Appendix A, Table A2A 2.a.1.a): the
column's force against its position in a slow sweep, compared with the feel model.

The pilot force ramps slowly from 0 to the force that holds 90 % of the throw, to minus it and
back to 0 (a triangle of ``period`` seconds, 40 s: the column moves at <= 0.03 rad/s); the twin
records the grip force and the column angle. The reference is the feel model's own static
characteristic, computed from its parameters - never from the twin: R_p F = G theta + B theta'
(+ the breakout and Coulomb friction of the forward/aft model, signed with the motion; its
cable in series with the spring), the viscous term at the rate the column actually moved.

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

from ffstwin.qtg.control_dynamics import ComparisonResult, Criterion

__all__ = ["StaticSweep", "static_sweep", "static_check", "LB"]

LB = 4.4482216  # N per pound-force
FORCE_TOLERANCE = 0.10  # of the reference force ...
FORCE_FLOOR = 5.0 * LB  # ... or 5 lb, whichever is larger
BREAKOUT_TOLERANCE = 2.0 * LB
MOVED = math.radians(0.1)  # the column has broken out


@dataclass
class StaticSweep:
    """A sweep's record: time [s], grip force [N], column angle [rad], its rate [rad/s]."""

    t: np.ndarray
    force: np.ndarray
    angle: np.ndarray
    rate: np.ndarray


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
    from ffstwin.sim.column_run import ColumnSimulation

    pilot = _triangle(peak_force(config), period)
    with ColumnSimulation(config) as cs:
        rec = cs.run_custom(pilot, lambda t: 0.0, period, feel=feel)
    rate = np.gradient(rec.column_position, rec.t)
    return StaticSweep(rec.t, rec.pilot_force, rec.column_position, rate)


def reference_force(angle, rate, feel_params, lever: float, forces=None, cable=None):
    """The feel model's grip force [N] at ``angle`` [rad] moving at ``rate`` [rad/s] (module
    doc): (G_eff theta + B theta' + sign(theta') (breakout + Coulomb)) / R_p."""
    g, b = feel_params.scheduled_spring_rate, feel_params.scheduled_damping
    if cable is not None:  # spring and cable in series
        g = 1.0 / (1.0 / g + 1.0 / cable)
    torque = g * np.asarray(angle) + b * np.asarray(rate)
    if forces is not None:
        torque = torque + np.sign(rate) * (forces.breakout + forces.coulomb)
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


def static_check(
    sweep: StaticSweep, reference, lever: float, stop: float, forces=None, cable=None
) -> ComparisonResult:
    """The Part 60 static criteria (module doc) of ``sweep`` against the feel parameters
    ``reference`` (a FeelParams), grip lever R_p [m], throw ``stop`` [rad]."""
    res = ComparisonResult("static (pitch)")
    ref = reference_force(sweep.angle, sweep.rate, reference, lever, forces, cable)
    in_range = (np.abs(sweep.angle) >= 0.1 * stop) & (np.abs(sweep.angle) <= 0.9 * stop)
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
    moved = np.flatnonzero(np.abs(sweep.angle) > MOVED)
    breakout = float(abs(sweep.force[moved[0]])) if moved.size else None
    ref_breakout = 0.0 if forces is None else (forces.breakout) / lever
    g_ref = reference_force(1.0, 0.0, reference, lever, None, cable)
    # the reference's force to move 0.1 deg: its breakout plus the spring's share
    ref_moved = ref_breakout + g_ref * MOVED
    res.criteria.append(
        Criterion(
            "breakout [N]",
            float(ref_moved),
            breakout,
            "+/-2 lb (8.9 N)",
            breakout is not None and abs(breakout - ref_moved) <= BREAKOUT_TOLERANCE,
        )
    )
    up, down = _branches(sweep)
    per_deg = math.radians(1.0)
    grads = [_gradient(sweep.angle, sweep.force, sel, stop) for sel in (up, down)]
    gradient = 0.5 * sum(grads) * per_deg
    ref_gradient = float(g_ref) * per_deg
    res.criteria.append(
        Criterion(
            "gradient [N/deg]",
            ref_gradient,
            gradient,
            "+/-10 %",
            abs(gradient - ref_gradient) <= FORCE_TOLERANCE * ref_gradient,
        )
    )
    grid = np.linspace(0.3 * stop, 0.7 * stop, 9)
    friction = float(np.mean(_branch_difference(sweep.angle, sweep.force, up, down, grid)))
    # the model's, the same way: its force on the sweep's path (viscous and Coulomb parts)
    ref_friction = float(np.mean(_branch_difference(sweep.angle, ref, up, down, grid)))
    res.criteria.append(Criterion("friction [N]", ref_friction, friction, "", True, judged=False))
    fgrid = np.linspace(0.3, 0.7, 9) * float(np.max(np.abs(sweep.force)))
    hyst = float(np.mean(_branch_difference(sweep.force, sweep.angle, up, down, fgrid)))
    res.criteria.append(
        Criterion("hysteresis [deg]", None, 2 * math.degrees(hyst), "", True, judged=False)
    )
    return res


def scaled_feel(config, spring_rate_scale: float):
    """``config`` with its feel's spring rate times ``spring_rate_scale`` (a mistuned feel)."""
    feel = dataclasses.replace(
        config.feel,
        spring_rate=config.feel.spring_rate * spring_rate_scale,
        spring_rate_per_q=config.feel.spring_rate_per_q * spring_rate_scale,
    )
    return dataclasses.replace(config, feel=feel)
