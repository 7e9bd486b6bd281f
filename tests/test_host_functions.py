"""The control loader's host functions: trim following at the trim rate, autopilot back-drive
with pilot override, stick force per g - the functions alone and on the twin."""

import math

import pytest

from ffstwin.controllers.host_functions import (
    AutopilotBackdrive,
    AutopilotParams,
    StickForcePerG,
    TrimFollower,
)
from ffstwin.sim.column.host import FORCE_PER_G, LOAD_FACTOR_PER_RAD, host_scenario
from ffstwin.sim.column.run import ColumnConfig, ColumnSimulation


def test_the_trim_moves_at_its_rate_and_stops_on_its_command():
    trim = TrimFollower(1000.0, trim_rate=math.radians(1.0))
    dt = 0.005
    for _ in range(200):  # 1 s: 1 deg of the 2 deg command
        torque = trim(math.radians(2.0), dt)
    # 200 equal rate-limited increments: rounding only
    assert trim.angle == pytest.approx(math.radians(1.0), rel=1e-9)
    assert torque == pytest.approx(1000.0 * math.radians(1.0))
    for _ in range(400):
        trim(math.radians(2.0), dt)
    # clamped on the command: rounding only
    assert trim.angle == pytest.approx(math.radians(2.0), abs=1e-15)
    with pytest.raises(ValueError, match="finite"):
        trim(math.nan, dt)


def test_the_autopilot_disengages_only_on_a_held_override_and_stays_off():
    # 0.0975 s of override: off on the 20th 5 ms tick held (0.100 s), not the 19th (0.095 s)
    ap = AutopilotBackdrive(1000.0, AutopilotParams(override_force=100.0, override_time=0.0975))
    dt = 0.005
    t = 0.0
    for _ in range(10):  # a 50 ms jab above the override: not held long enough
        ap(t, 0.1, 150.0, dt)
        t += dt
    ap(t, 0.1, 50.0, dt)  # let go: the count starts again
    t += dt
    assert ap.engaged
    for _ in range(19):  # 95 ms held
        ap(t, 0.1, -150.0, dt)
        t += dt
    assert ap.engaged
    ap(t, 0.1, -150.0, dt)  # 100 ms: off, at this tick
    assert not ap.engaged and ap.disengaged_at == pytest.approx(t)
    held = ap.trim.angle
    for _ in range(100):  # latched: no force brings it back, the trim stays where it was
        ap(t, 0.3, 0.0, dt)
    assert not ap.engaged and ap.trim.angle == held


def test_the_g_feel_pushes_against_the_pull():
    assert StickForcePerG(20.0).torque(2.0, 0.8) == pytest.approx(16.0)
    assert StickForcePerG(20.0).torque(1.0, 0.8) == 0.0


@pytest.mark.parametrize("scheme, linkage", [("velocity", "compliant"), ("lqr", "rigid")])
def test_the_host_scenarios_on_the_twin(scheme, linkage):
    cfg = ColumnConfig(scheme=scheme, linkage=linkage)
    with ColumnSimulation(cfg) as cs:
        _, trim = host_scenario("trim-follow", cs)
        _, ap = host_scenario("autopilot-override", cs)
        _, pull = host_scenario("pull-up", cs)
    # the column follows the trim at the trim rate (1 deg/s within 0.5 %), lagging < 0.2 deg
    # while it moves and on it within 0.1 % at the end (measured 0.09-0.14 deg, 0.02 %)
    assert trim["measured_rate_deg_s"] == pytest.approx(trim["trim_rate_deg_s"], rel=5e-3)
    assert trim["lag_during_ramp_deg"] < 0.2 and abs(trim["final_error_fraction"]) < 1e-3
    # back-driven to the autopilot's 5 deg (within 0.01 deg), disengaged once the pilot's
    # force (ramping from 3 s at 150 N/s) held above 25 lb for 0.1 s: at 3.84 s by hand
    # measured +0.001 / -0.00006 deg; 0.01 deg (0.2 %) guards a back-drive not settled by 2 s
    assert ap["column_before_override_deg"] == pytest.approx(5.0, abs=0.01)
    # measured 3.84 (hand 3.841 on the 5 ms host ticks); 0.02 s = 4 ticks, 3 N of the ramp: the
    # cell's lag on the grip force
    assert ap["disengaged"] and ap["disengaged_at_s"] == pytest.approx(3.84, abs=0.02)
    # stick force per g: G / (R_p k_n) + F/g by hand, within 1 % (measured -0.4 %)
    g = cfg.geometry
    hand = cfg.feel.scheduled_spring_rate / (g.pilot_lever * LOAD_FACTOR_PER_RAD) + FORCE_PER_G
    assert pull["stick_force_per_g_design_n"] == pytest.approx(hand)
    assert abs(pull["error_fraction"]) < 0.01
