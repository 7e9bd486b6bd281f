"""The control-loading twin linearised: the closed-loop modes of every follower on both
linkages, from the twin itself (the follower design's check).

As for the motion base (:mod:`ffstwin.sim.linearization`), the Jacobian of one MuJoCo step,
the loop's states included (feel model, filters, follower, hydraulics: activations), *is* the
linearised closed loop at 2 kHz. It is taken at rest after 1 s of settling, or holding the
column at ``hold`` of the 30 % pilot force. The followers' gains were set on it: on the rigid
linkage every mode is damped by >= 0.15, the least the valve's own near 56-60 Hz (the digital
servo's acceleration feed halved to 2.5e-5 A s^2/m, the LQR redesigned on the rigid plant and
the rigid load-cell low-pass at 20 Hz for it: before, 0.045-0.09 and limit cycles); on the
compliant linkage the least damped is its 12 Hz mode - the load-cell ring of the thesis, Figs
43-44 - at 0.05 (digital) and 0.09 (position), which the velocity follower moves to 15.6 Hz at
0.28 and the LQR to 26 Hz at 0.35. Then checked on the nonlinear twin: no limit cycle, no trip
of the oscillation monitor, Part 60 (``tests/test_column_twin.py``).
"""

from __future__ import annotations

from ffstwin.sim.linearization import Mode, converged_solver, modes, transition_jacobian

__all__ = ["twin_modes"]


def twin_modes(
    scheme: str, linkage: str, hold: float = 0.0, f_max: float = 400.0, config=None
) -> list[Mode]:
    """The oscillatory modes (1 Hz .. ``f_max``) of the twin's closed loop, least damped first."""
    from ffstwin.sim.column.run import ColumnConfig, ColumnSimulation, _input_profile

    cfg = config or ColumnConfig(scheme=scheme, linkage=linkage)
    with ColumnSimulation(cfg) as cs:
        pilot, _, _ = _input_profile("pilot-step", cfg)
        force = hold * pilot(1.0)
        cs.run_custom(lambda t: force, lambda t: 0.0, 1.0)
        m, d = cs.model, cs.sim.data
        with converged_solver(m):
            a = transition_jacobian(m, d)
    found = modes(a, m.opt.timestep, f_min=1.0, f_max=f_max)
    return sorted(found, key=lambda mode: mode.damping)
