"""The jacks' capability the motion control is held to: the hand-calculated orifice law, and
the twin's jacks driven flat out."""

import math

import mujoco
import numpy as np
import pytest

from ffstwin.mjcf.stewart_kinematics import leg_jacobian
from ffstwin.sim.actuators.hydraulic import PARAM
from ffstwin.sim.motion.run import MotionBaseSimulation


@pytest.fixture(scope="module")
def base():
    with MotionBaseSimulation() as mb:
        yield mb


def test_velocity_is_the_orifice_law_at_full_opening(base):
    # hand calculation: meter-in and meter-out pass the same flow, so both drop
    # (P_S - P_R - dp_L) / 2; q = K_q w sqrt(x^2 + c^2) dp / (dp^2 + p_cr^2)^(1/4) (the
    # regularised Eq 3), less the closed port's clearance flow K_q w c (dp') / (...)^(1/4)
    cap = base.capability
    row = base.config.jack_params.packed(1e-3)
    ps, pr, kq, w, c, pcr, x = (
        row[PARAM[k]]
        for k in ("supply_pressure", "return_pressure", "flow_coefficient", "port_width",
                  "radial_clearance", "transition_pressure", "spool_travel_limit")
    )  # fmt: skip
    load = cap.static_load_pressure[0]
    drop = (ps - pr - load) / 2
    pa = (ps + pr + load) / 2
    law = lambda area, dp: kq * area * dp / (dp * dp + pcr * pcr) ** 0.25  # noqa: E731
    q = law(w * math.hypot(x, c), drop) - law(w * c, pa - pr)
    area = base.config.jack_params.cylinder.piston_area
    assert cap.velocity == pytest.approx(q / area, rel=1e-12)  # the same closed form: rounding
    assert base.control.leg_velocity_limit == pytest.approx(0.85 * cap.velocity)


def test_the_twins_jacks_flat_out_reach_the_capability(base):
    # every jack commanded far above itself: the servo saturates the valve and the base
    # heaves up at the jacks' top speed under the payload; steady within 5 % of the
    # capability (the legs' inclinations share the payload alike in heave, as at neutral)
    base.start("neutral")
    m, d = base.model, base.data
    d.ctrl[base._jack_u] = 0.55
    speeds = []
    for i in range(400):  # 0.2 s: about 0.3 m of travel, still 0.25 m short of the command
        mujoco.mj_step(m, d)
        if i >= 200:
            speeds.append(d.qvel[base._jack_v].copy())
    v = np.mean(speeds, axis=0)
    assert np.all(np.abs(v - base.capability.velocity) < 0.05 * base.capability.velocity), v


def test_acceleration_bounds_order(base):
    cap = base.capability
    # any pattern of leg accelerations is harder than all legs alike (the rotations' legs
    # push against each other): and the rated 0.6 g heave needs 0.6 g times the heave leg
    # factor of the alike bound
    heave_leg = np.abs(leg_jacobian(base.config.geometry, np.zeros(6))[:, 2]).max()
    assert cap.acceleration_any < cap.acceleration
    assert cap.acceleration > 0.6 * 9.81 * heave_leg
