"""The control-loading column MJCF: linkage resonance, load cell statics, contact end stops."""

import math

import mujoco
import numpy as np
import pytest

from ffstwin.errors import ParameterError
from ffstwin.mjcf.column import ColumnGeometry, LinkageForce, build_column_spec

G = ColumnGeometry()


def _run_held_piston(model, pilot_force, steps):
    """Compliant: the piston clamped at mid-stroke; rigid: the column clamped through it."""
    d = mujoco.MjData(model)
    d.ctrl[model.actuator("pilot").id] = pilot_force
    reader = LinkageForce(model, G.piston_mass)
    held = "piston" if model.njnt == 2 else "column"
    q, v = model.joint(held).qposadr[0], model.joint(held).dofadr[0]
    lc, th = [], []
    for _ in range(steps):
        d.qpos[q] = 0.0
        d.qvel[v] = 0.0
        if held == "column":  # the clamped piston holds the column: its force is the reaction
            d.ctrl[model.actuator("cylinder").id] = -pilot_force * 0.796925 / (0.59 * 0.254)
        mujoco.mj_step(model, d)
        lc.append(reader(d))
        th.append(d.joint("column").qpos[0])
    return np.array(lc), np.array(th), d


def test_compliant_link_rings_at_sqrt_k_alpha2_rb2_over_j():
    model = build_column_spec(G, "compliant").compile()
    lc, _, _ = _run_held_piston(model, 100.0, 2000)
    y = lc - lc[-1]
    z = np.flatnonzero(np.diff(np.sign(y)) != 0)
    f = 1.0 / (2 * np.mean(np.diff(z[:8])) * model.opt.timestep)
    f_hand = math.sqrt(1.0695e6 * 0.59**2 * 0.254**2 / 4.2256) / (2 * math.pi)  # 12.0 Hz
    assert f == pytest.approx(f_hand, rel=0.03)  # damped by c: zeta = c / (2 sqrt(k m_eff)) ~ 0.2


def test_loadcell_reads_the_link_force():
    for linkage in ("compliant", "rigid"):
        model = build_column_spec(G, linkage).compile()
        lc, th, _ = _run_held_piston(model, 100.0, 3000)
        # statics, Eq 35 with no acceleration: loadcell = R_p F_p / (alpha R_b); what is left
        # of the ring at 1.5 s: measured -1e-5 (2.7e-5 over the last 0.1 s; rigid: 0): 1e-4 ~4x
        assert lc[-1] == pytest.approx(0.796925 * 100 / (0.59 * 0.254), rel=1e-4)
        if linkage == "compliant":
            assert th[-1] == pytest.approx(
                lc[-1] / (1.0695e6 * 0.59 * 0.254), rel=1e-4
            )  # stretch = force / k: the damper's c L' of that ring, measured 1.5e-6; 1e-4 as above


def test_contact_end_stop_holds_the_column():
    model = build_column_spec(G, "compliant").compile()
    d = mujoco.MjData(model)
    d.ctrl[model.actuator("pilot").id] = 300.0
    link = model.actuator("linkage_spring").id
    model.actuator_biasprm[link, :3] = 0.0  # free the column from the piston
    model.actuator_dyntype[model.actuator("cylinder").id] = mujoco.mjtDyn.mjDYN_NONE
    for _ in range(4000):
        mujoco.mj_step(model, d)
    # the flat stop face halts the pad asin(x) - x ~ 2e-4 rad short (x = 0.03 m / pad_r), and the
    # soft contact (solref 5 ms) sinks it ~1e-4 rad back: 1e-3 rad holds both
    assert d.joint("column").qpos[0] == pytest.approx(G.stop_angle, abs=1e-3)
    assert d.ncon >= 1


def test_bad_geometry():
    with pytest.raises(ParameterError, match="linkage_stiffness"):
        ColumnGeometry(linkage_stiffness=0.0)
    with pytest.raises(ParameterError, match="stop_timeconst"):
        ColumnGeometry(stop_timeconst=1e-4)
