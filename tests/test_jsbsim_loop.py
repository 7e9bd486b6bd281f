"""JSBSim's 737 flying the composed twin in closed loop (:mod:`ffstwin.host.jsbsim_host`): the
column's position is the elevator command, the host's feel follows the dynamic pressure, the
trim is one trim. Hands off it holds its trimmed cruise; a pull pitches it up and the cab
cues the onset; the force gradient scales with dynamic pressure as the hinge-moment model
says; the model pilot captures a target pitch attitude."""

import math

import jsbsim
import numpy as np
import pytest

from ffstwin.host.feel_schedule import HingeMomentFeel
from ffstwin.host.jsbsim_host import TRANSPORT_PILOT, JsbsimHost
from ffstwin.sim.motion.cueing import cueing_washout
from ffstwin.sim.twin.fly import Flown, fly
from ffstwin.sim.twin.host_loop import HostLoop
from ffstwin.sim.twin.run import TwinSimulation

RATE = 120.0
ELEVATOR_TRAVEL = 0.3  # rad: the 737's elevator at full command (737.xml, "Elevator Control")


@pytest.fixture(scope="module")
def twin():
    with TwinSimulation() as tw:
        yield tw


class Watched:
    """A host whose aircraft is read after every frame (its altitude and the like)."""

    def __init__(self, host):
        self.host, self.aircraft = host, []

    def frame(self, n, readback):
        frame = self.host.frame(n, readback)
        self.aircraft.append(self.host.aircraft_frame)
        return frame

    def hands(self, t):
        return 0.0

    def elevator(self, t, readback):
        return self.host.elevator(t, readback)

    def end(self):
        self.host.end()


def _fly(twin, duration, **kw):
    host = Watched(JsbsimHost("737", column=twin.config.column.geometry, feel=HingeMomentFeel(),
                              **kw))  # fmt: skip
    loop = HostLoop(twin, cueing_washout("adaptive"), duration=duration, keep_washout=True)
    flown = Flown()
    before = jsbsim.get_logger()
    rec = fly(loop, host, int(round(duration * RATE)), flown)
    assert jsbsim.get_logger() is before  # JSBSim's logging backend back when the flight ends
    return host, rec, flown.profile()


@pytest.mark.slow
def test_hands_off_the_trimmed_737_holds_its_cruise_through_the_column(twin):
    """60 s after the release: pitch attitude within 0.5 deg, altitude within 30 m; the column
    sits on its trim (the loader's model angle), and JSBSim's elevator is the column's through
    the gearing."""
    host, rec, flown = _fly(twin, 62.0)
    released = flown.t >= host.host.release
    theta = flown.euler[released, 1]
    alt = np.array([a.altitude for a in host.aircraft])[released]
    assert np.ptp(np.degrees(theta)) < 0.5
    assert np.max(np.abs(alt - alt[0])) < 30.0
    c = rec.column
    settled = c.t > 2.0
    assert np.max(np.abs(c.column_position - c.model_angle)[settled]) < math.radians(0.05)
    assert c.column_position[-1] == pytest.approx(host.host.trim_angle, abs=math.radians(0.02))
    column = np.interp(flown.t, c.t, c.column_position)
    commanded = ELEVATOR_TRAVEL * column / host.host.throw
    assert np.max(np.abs(flown.elevator - commanded)[flown.t > 3.0]) < math.radians(0.05)


def test_a_150_n_pull_pitches_the_aircraft_up_and_the_cab_cues_the_onset(twin):
    pull = 4.0
    host, rec, flown = _fly(twin, 8.0, force=((0, 0), (pull, 0), (pull + 0.01, -150),
                                               (pull + 3, -150), (pull + 3.01, 0)))  # fmt: skip
    q = flown.rates[:, 1]
    before = flown.t < pull
    assert np.max(np.abs(q[before])) < 1e-3
    up = flown.t[(flown.t > pull) & (q > 1e-3)]
    assert up.size and up[0] - pull < 0.5  # q > 0 within 0.5 s of the pull
    m = rec.motion  # the cab pitches nose up with the onset (+ pitch: nose up)
    cab = m.pose_cmd[:, 4]
    onset = (m.t > pull) & (m.t < pull + 1.5)
    assert cab[onset].max() - cab[m.t <= pull][-1] > math.radians(0.2)
    assert np.degrees(flown.euler[-1, 1] - flown.euler[before][-1, 1]) > 2.0


def _gradient(twin, speed):
    """The grip force per column angle the twin shows [N/rad] with a 40 N push held 2 s at
    ``speed`` (calibrated, FL300), and the dynamic pressure then [Pa]."""
    push = 3.0
    host, rec, flown = _fly(twin, push + 2.0, speed=speed,
                            force=((0, 0), (push, 0), (push + 0.01, 40.0)))  # fmt: skip
    c = rec.column
    at = np.argmin(np.abs(c.t - (push + 2.0 - 0.1)))
    moved = c.column_position[at] - host.host.trim_angle
    q = host.aircraft[int(round((push + 1.9) * RATE))].dynamic_pressure
    return 40.0 / moved, q, host.host.trim_angle


def test_the_force_gradient_scales_with_dynamic_pressure_as_the_hinge_moment_model_says(twin):
    """At 230 and 300 KCAS: the measured gradient's ratio is G(q1) / G(q2) of Eq 20-24 within
    5 %, and each is G(q) / R_p within 10 % (the column's own inertia and the follower's
    dynamics still move it 2 s after the push)."""
    feel = HingeMomentFeel()
    lever = twin.config.column.geometry.pilot_lever
    kt = 1852.0 / 3600.0
    (g1, q1, _), (g2, q2, _) = _gradient(twin, 230 * kt), _gradient(twin, 300 * kt)
    assert q2 > 1.5 * q1
    assert g2 / g1 == pytest.approx(feel.spring_rate(q2) / feel.spring_rate(q1), rel=0.05)
    for g, q in ((g1, q1), (g2, q2)):
        assert g == pytest.approx(feel.spring_rate(q) / lever, rel=0.10)


@pytest.mark.slow
def test_the_model_pilot_captures_a_target_pitch_attitude_without_a_limit_cycle(twin):
    """A 3 deg step in target pitch at 5 s: within 0.5 deg from 15 s on (a proportional pilot
    leaves the error the feel spring asks a held force for), no ring in the last 5 s."""
    host0 = JsbsimHost("737")
    theta0 = float(host0.start.euler[1])
    target = theta0 + math.radians(3.0)
    steps = ((0.0, theta0), (5.0, theta0), (5.01, target))
    host, rec, flown = _fly(twin, 25.0, pilot=TRANSPORT_PILOT, pitch_targets=steps)
    theta = flown.euler[:, 1]
    late = flown.t > 15.0
    assert np.max(np.abs(theta[late] - target)) < math.radians(0.5)
    # no ring: the pitch rate's swing in the last 5 s is small
    assert np.ptp(flown.rates[flown.t > 20.0, 1]) < math.radians(0.3)
