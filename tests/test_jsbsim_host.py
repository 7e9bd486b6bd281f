"""JSBSim as the host: the trimmed aircraft (ffstwin.host.jsbsim_aircraft), open-loop script
profiles (ffstwin.host.jsbsim_script) and the sandbox that keeps both from opening sockets or
writing files (ffstwin.host.jsbsim_sandbox)."""

import math
import os
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

import jsbsim
import numpy as np
import pytest

try:
    import psutil
except ImportError:  # the /proc check below still runs
    psutil = None

from ffstwin.errors import ParameterError, ScenarioError
from ffstwin.host.jsbsim_aircraft import CRUISE, JsbsimAircraft
from ffstwin.host.jsbsim_sandbox import root_dir
from ffstwin.host.jsbsim_script import fly_script, script_flight, script_names, warmup_start

G0 = 9.80665

# the jsbsim 1.3.3 package's scripts of the 737, B747 and c172p/r/x (``<use aircraft=...>``)
BUNDLED = {
    "737": ("737_cruise", "737_cruise_steady_turn", "737_cruise_steady_turn_linearize",
            "737_cruise_steady_turn_simplex", "737_test", "B737_Runway", "b737_runway_new",
            "rudder_kick"),
    "B747": ("B747_script1",),
    "c172p": (),
    "c172r": ("c1721",),
    "c172x": ("c1722", "c1723", "c1724", "c172_cross_wind", "c172_cruise_8K",
              "c172_elevation_test", "c172_elevator_doublet", "c172_head_wind",
              "c172_runway_at_rest_cg_shift"),
}  # fmt: skip
# JSBSim 1.3.3 has no simulation/do_simplex_trim: the script stops at its trim (0.108 s)
BROKEN = {"737_cruise_steady_turn_simplex": "do_simplex_trim"}
FLYABLE = [s for names in BUNDLED.values() for s in names if s not in BROKEN]


def normal_gravity(latitude_deg: float, h: float) -> float:
    """WGS84 normal gravity (Somigliana; gravitation less the Earth's centrifugal) at
    ``h`` [m] above the ellipsoid, second-order free-air reduction [m/s^2]."""
    s2 = math.sin(math.radians(latitude_deg)) ** 2
    g = 9.7803253359 * (1 + 0.00193185265241 * s2) / math.sqrt(1 - 0.00669437999013 * s2)
    a, f, m = 6378137.0, 1 / 298.257223563, 0.00344978650684
    return g * (1 - 2 * h / a * (1 + f + m - 2 * f * s2) + 3 * h**2 / a**2)


def socket_inodes() -> set[str]:
    """This process's open sockets (Linux /proc)."""
    fd = Path("/proc/self/fd")
    out = set()
    for entry in fd.iterdir():
        try:
            target = os.readlink(entry)
        except OSError:
            continue
        if target.startswith("socket:"):
            out.add(target)
    return out


def inet_connections() -> set:
    """This process's IP sockets as (type, local address, status)."""
    return {(c.type, c.laddr, c.status) for c in psutil.Process().net_connections(kind="inet")}


@pytest.fixture(scope="module")
def cruise():
    """The default 737 start, not stepped (read only)."""
    return JsbsimAircraft()


# --- the trimmed aircraft -----------------------------------------------------------------


def test_first_frame_is_trimmed_level_flight(cruise):
    f = cruise.read()
    assert f.time == 0.0 and not f.weight_on_wheels
    assert f.altitude == pytest.approx(9144.0, abs=0.01)
    assert f.calibrated_airspeed == pytest.approx(280 * 1852 / 3600, rel=1e-6)
    # level unaccelerated flight: |f| is the local gravity (47 deg, 9144 m: 9.7799 m/s^2, not
    # 9.81: altitude takes 0.29 %, the Earth's rotation 0.16 %), tilted by the pitch attitude
    g = normal_gravity(47.0, f.altitude)
    theta = f.euler[1]
    assert np.linalg.norm(f.specific_force) == pytest.approx(g, rel=2e-3)
    assert f.specific_force[2] == pytest.approx(-g * math.cos(theta), rel=2e-3)
    assert f.specific_force[0] == pytest.approx(g * math.sin(theta), rel=2e-2)
    assert abs(f.specific_force[1]) < 0.01
    assert np.all(np.abs(f.rates) < 1e-6)
    assert abs(f.euler[0]) < math.radians(0.5)
    assert f.alpha == pytest.approx(theta, abs=1e-4)  # gamma = 0
    assert f.load_factor == pytest.approx(-f.specific_force[2] / G0, rel=2e-3)
    rho = 1.225 * (1 - 2.25577e-5 * f.altitude) ** 4.2559  # ISA troposphere [kg/m^3]
    assert f.dynamic_pressure == pytest.approx(0.5 * rho * f.true_airspeed**2, rel=5e-3)
    # the trim set the pitch trim: elevator surface trailing edge up (nose up, JSBSim's sign)
    assert f.elevator_cmd_norm == 0.0
    assert cruise.trim_elevator_norm == pytest.approx(f.pitch_trim_norm) and f.elevator < 0
    assert f.elevator == pytest.approx(0.3 * cruise.trim_elevator_norm)  # 737: +-0.3 rad


def test_trim_holds_hands_off_with_the_trim_moved_to_the_column():
    ac = JsbsimAircraft()
    start = ac.read()
    ac.set_pitch_trim(0.0)  # one trim: the column holds what the pitch trim held
    ac.set_elevator_cmd(ac.trim_elevator_norm)
    theta, h = [], []
    for _ in range(60 * 60):
        ac.step(1 / 60)
        f = ac.read()
        theta.append(f.euler[1])
        h.append(f.altitude)
    assert f.time == pytest.approx(60.0, abs=1e-6)
    assert f.elevator == pytest.approx(start.elevator, abs=1e-9)
    assert np.max(np.abs(np.array(theta) - start.euler[1])) < math.radians(0.5)
    assert np.max(np.abs(np.array(h) - start.altitude)) < 30.0  # measured: +13 m
    assert abs(f.euler[0]) < math.radians(0.5)


def test_step_covers_the_host_frames_at_jsbsims_rate():
    ac = JsbsimAircraft(rate=120.0)
    steps = [ac.step(0.01) for _ in range(100)]  # a 100 Hz host
    assert sum(steps) == 120 and set(steps) == {1, 2}
    assert ac.time == pytest.approx(1.0, abs=1e-9)
    assert ac.step(0.0) == 0
    fast = JsbsimAircraft(rate=200.0)
    assert fast.dt == 0.005 and sum(fast.step(0.01) for _ in range(100)) == 200
    assert fast.time == pytest.approx(1.0, abs=1e-9)


def test_jsbsims_messages_go_to_logging_not_stdout(capfd, caplog):
    caplog.set_level("INFO", logger="ffstwin.host.jsbsim")
    before = jsbsim.get_logger()
    ac = JsbsimAircraft("c172x")
    ac.fdm.set_debug_level(1)  # JSBSim's default (process-wide: another test may have lowered it)
    ac.fdm["position/h-agl-ft"] = 0.5  # dropped onto its gear: JSBSim reports the contacts
    ac.step(0.1)
    assert ac.read().weight_on_wheels
    out, err = capfd.readouterr()
    assert "GEAR_CONTACT" not in out + err and "JSBSim" not in out + err
    assert any("GEAR_CONTACT" in r.getMessage() for r in caplog.records)
    # the backend stays in while it flies (a swap a frame cost more than a 737 step) and the
    # one found goes back after
    assert jsbsim.get_logger() is ac._log
    ac.release_log()
    assert jsbsim.get_logger() is before
    ac.release_log()  # (twice: nothing)
    assert jsbsim.get_logger() is before


@pytest.mark.parametrize("aircraft", sorted(CRUISE))
def test_every_default_cruise_trims_and_holds(aircraft):
    ac = JsbsimAircraft(aircraft)
    f0 = ac.read()
    g = normal_gravity(47.0, f0.altitude)
    assert f0.specific_force[2] == pytest.approx(-g * math.cos(f0.euler[1]), rel=5e-3)
    for _ in range(10 * 30):
        ac.step(1 / 30)
    f = ac.read()
    assert abs(f.euler[1] - f0.euler[1]) < math.radians(0.5)
    assert abs(f.altitude - f0.altitude) < 10.0


def test_a_true_airspeed_start():
    ac = JsbsimAircraft("737", altitude=3048.0, speed=200.0, speed_kind="true")
    f = ac.read()
    assert f.true_airspeed == pytest.approx(200.0, rel=1e-6)
    assert f.calibrated_airspeed < f.true_airspeed


def test_bad_inputs_name_the_field(cruise):
    with pytest.raises(ParameterError, match="elevator_cmd_norm must be >= -1"):
        cruise.set_elevator_cmd(float("nan"))
    with pytest.raises(ParameterError, match="pitch_trim_norm"):
        cruise.set_pitch_trim(float("inf"))
    with pytest.raises(ParameterError, match="elevator_cmd_norm.*got 1.5"):
        cruise.set_elevator_cmd(1.5)
    with pytest.raises(ParameterError, match=r"JsbsimAircraft.dt"):
        cruise.step(float("nan"))
    with pytest.raises(ParameterError, match="JsbsimAircraft.speed must be > 0"):
        JsbsimAircraft(speed=-1.0)
    with pytest.raises(ParameterError, match="speed_kind"):
        JsbsimAircraft(speed_kind="indicated")


def test_unknown_aircraft_and_untrimmable_starts():
    with pytest.raises(ScenarioError, match=r"no JSBSim aircraft '747'.*B747"):
        JsbsimAircraft("747")
    with pytest.raises(ScenarioError, match="no default cruise for the JSBSim aircraft 'J3Cub'"):
        JsbsimAircraft("J3Cub")
    with pytest.raises(
        ScenarioError,
        match=r"could not trim the c172r at 2438 m, 51.4 m/s "
        r"calibrated airspeed \(Sorry, udot",
    ):
        JsbsimAircraft("c172r", altitude=2438.0, speed=51.4)


# --- no sockets, no litter ------------------------------------------------------------------


@pytest.mark.skipif(not Path("/proc/self/fd").is_dir(), reason="needs Linux /proc")
def test_no_socket_and_no_file(tmp_path, monkeypatch):
    """The 737's XML opens TCP 5137 and UDP 5139 on 0.0.0.0, the c172x's writes
    JSBout172B.csv, 737_cruise's script writes 737_cruise_output.csv and the linearize
    script's action <aircraft>_lin.sce: none of it happens."""
    work, tmp = tmp_path / "cwd", tmp_path / "tmp"
    work.mkdir()
    tmp.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    before = socket_inodes()
    connections_before = inet_connections() if psutil is not None else set()
    one, two = JsbsimAircraft("737"), JsbsimAircraft("737")  # would collide on the ports
    c172 = JsbsimAircraft("c172x")
    for ac in (one, two, c172):
        for _ in range(60):
            ac.step(1 / 60)
    np.testing.assert_array_equal(one.read().specific_force, two.read().specific_force)
    for script in ("737_cruise", "737_cruise_steady_turn_linearize", "c172_head_wind"):
        script_flight(script, duration=2.0)
    assert socket_inodes() <= before
    if psutil is not None:
        assert inet_connections() <= connections_before
    assert list(work.iterdir()) == []
    assert list(tmp.iterdir()) == []  # the sandboxes are gone


def test_two_processes_coexist():
    code = textwrap.dedent("""
        import sys
        from ffstwin.host.jsbsim_aircraft import JsbsimAircraft
        ac = JsbsimAircraft("737")
        ac.step(1.0)
        print("flying", round(ac.read().altitude))
        sys.stdout.flush()
        sys.stdin.read()
    """)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    other = subprocess.Popen(
        [sys.executable, "-c", code],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
        text=True,
    )
    try:
        line = other.stdout.readline()
        here = JsbsimAircraft("737")  # while the other one holds its aircraft
        here.step(1.0)
    finally:
        _, err = other.communicate("", timeout=30)
    assert line.startswith("flying 914"), err
    assert other.returncode == 0, err
    assert "bind" not in err.lower()
    assert here.read().altitude == pytest.approx(9144, abs=5)


# --- scripts ----------------------------------------------------------------------------------


def test_the_bundled_scripts_of_737_b747_and_c172_are_these():
    for aircraft, names in BUNDLED.items():
        assert script_names(aircraft) == names


def test_steady_turn_is_coordinated_at_g_over_cos_bank():
    flight = fly_script("737_cruise_steady_turn", duration=120.0)
    p = flight.profile
    assert flight.aircraft == "737" and flight.dt == pytest.approx(0.008333)
    # the script trims (turn mode) at 5.1 s: the untrimmed start before it is dropped
    assert flight.trimmed_at == pytest.approx(5.116, abs=0.01) == flight.start
    assert flight.end == "script end" and p.duration == pytest.approx(
        100.0 - flight.start, abs=0.02
    )
    assert p.t[0] == 0.0 and np.all(np.diff(p.t) > 0)
    phi = p.euler[:, 0]
    turning = p.t > 2.0
    assert np.all(np.abs(np.degrees(phi[turning]) - 30.0) < 0.5)
    assert np.max(np.abs(p.specific_force[turning, 1])) < 0.17  # coordinated
    # level turn: the lift carries g / cos(bank) (hand calc; the local gravity at 7620 m, 47
    # deg is 0.4 % under 9.80665)
    ratio = p.specific_force[turning, 2] / (-G0 / np.cos(phi[turning]))
    assert np.all(np.abs(ratio - 1.0) < 0.03)
    # turn rate g tan(bank) / V, seen in body axes as q = w sin(phi), r = w cos(phi)
    w = G0 * math.tan(math.radians(30.0)) / (750.0 * 0.3048)
    assert np.mean(p.rates[turning, 2]) == pytest.approx(w * math.cos(math.radians(30)), rel=0.05)
    assert np.all(p.elevator < 0)  # trimmed nose up: trailing edge up


@pytest.mark.parametrize("script", FLYABLE)
def test_every_bundled_script_flies_its_first_10_s(script):
    flight = fly_script(script, duration=10.0)
    p = flight.profile
    assert p.name == script and p.t[0] == 0.0 and np.all(np.diff(p.t) > 0)
    assert 0.5 < p.duration <= 10.0 + 1e-9
    assert flight.start < 10.0
    for a in (p.specific_force, p.rates, p.euler, p.elevator):
        assert np.all(np.isfinite(a))
    assert np.min(np.linalg.norm(p.specific_force, axis=1)) > 0.3  # no free fall left at t 0
    assert np.linalg.norm(p.specific_force[0]) > 0.5 * G0


@pytest.mark.parametrize("script", sorted(BROKEN))
def test_scripts_jsbsim_cannot_run_say_why(script):
    with pytest.raises(
        ScenarioError,
        match=rf"stopped the script '{script}' at t = 0.108 s: "
        rf".*{BROKEN[script]}",
    ):
        fly_script(script, duration=10.0)


# (duration flown [s], why it ended) for 120 s asked, measured with jsbsim 1.3.3
FLOWN_120 = {
    "737_cruise": (94.88, "script end"), "737_cruise_steady_turn": (94.88, "script end"),
    "737_cruise_steady_turn_linearize": (9.89, "script end"), "737_test": (0.99, "script end"),
    "B737_Runway": (98.67, "script end"), "b737_runway_new": (89.74, "script end"),
    "rudder_kick": (19.57, "script end"), "B747_script1": (120.0, "duration"),
    "c1721": (10.0, "script end"), "c1722": (120.0, "duration"), "c1723": (120.0, "duration"),
    "c1724": (19.86, "script end"), "c172_cross_wind": (24.9, "script end"),
    "c172_cruise_8K": (23.99, "script reset"), "c172_elevation_test": (120.0, "duration"),
    "c172_elevator_doublet": (39.0, "script end"), "c172_head_wind": (24.9, "script end"),
    "c172_runway_at_rest_cg_shift": (4.02, "script end"),
}  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("script", FLYABLE)
def test_every_bundled_script_flies_120_s(script):
    flight = fly_script(script, duration=120.0)
    duration, end = FLOWN_120[script]
    assert flight.end == end
    assert flight.profile.duration == pytest.approx(duration, abs=0.02)
    assert np.all(np.isfinite(flight.profile.specific_force))


def test_a_script_file_of_ones_own(tmp_path):
    path = tmp_path / "level.xml"
    path.write_text(
        textwrap.dedent("""\
        <?xml version="1.0"?>
        <runscript name="level 737">
          <use aircraft="737" initialize="cruise_init"/>
          <run start="0" end="4" dt="0.01">
            <event name="engines and trim">
              <condition> simulation/sim-time-sec ge 0.05 </condition>
              <set name="propulsion/set-running" value="-1"/>
              <set name="simulation/do_simple_trim" value="1"/>
            </event>
          </run>
          <output name="mine.csv" type="CSV" rate="100"/>
        </runscript>
        """)
    )
    flight = fly_script(path)
    assert flight.dt == 0.01 and flight.end == "script end"
    assert flight.trimmed_at == pytest.approx(0.06, abs=0.011) and flight.start == flight.trimmed_at
    assert flight.profile.name == "level"
    f_z, theta = flight.profile.specific_force[:, 2], flight.profile.euler[:, 1]
    np.testing.assert_allclose(f_z, -normal_gravity(47.0, 9144.0) * np.cos(theta), rtol=3e-3)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["level.xml"]  # no mine.csv
    assert script_flight(path, rate=50.0).t[1] == pytest.approx(0.02)


def test_unknown_scripts_give_scenario_errors(tmp_path):
    with pytest.raises(
        ScenarioError,
        match=r"no JSBSim script '737_cruise_stedy_turn'.*"
        r"close: 737_cruise_steady_turn",
    ):
        script_flight("737_cruise_stedy_turn")
    with pytest.raises(ScenarioError, match="no JSBSim script file"):
        script_flight(tmp_path / "nothing.xml")
    with pytest.raises(ScenarioError, match=r"is not a JSBSim script \(its root is <output>\)"):
        script_flight(root_dir() / "scripts" / "unitconversions.xml")
    bad = tmp_path / "bad.xml"
    bad.write_text(
        '<runscript><use aircraft="Concorde2" initialize="x"/><run end="1"/></runscript>'
    )
    with pytest.raises(ScenarioError, match=r"no JSBSim aircraft 'Concorde2'.*Concorde"):
        script_flight(bad)
    with pytest.raises(ParameterError, match="duration must be > 0 s"):
        script_flight("737_test", duration=0.0)


def test_warmup_start_drops_the_trim_and_the_touchdown():
    t = np.arange(0, 20, 0.01)
    f = np.tile([0.0, 0.0, -G0], (len(t), 1))
    trimmed = (t >= 5.0).astype(float)
    f[t < 5.0, 2] = -5.0  # untrimmed before the trim
    assert t[warmup_start(t, f, trimmed)] == pytest.approx(5.0)
    f = np.tile([0.0, 0.0, -G0], (len(t), 1))
    f[t < 0.4] = 0.0  # falling onto the gear
    f[(t >= 0.4) & (t < 2.0), 2] = -G0 + 6.0 * np.sin(20 * t[(t >= 0.4) & (t < 2.0)])
    k = warmup_start(t, f, np.zeros_like(t))
    assert 1.9 < t[k] <= 2.0
    f[:, 0] = np.sin(20 * t)  # never steady: nothing more dropped than the trim
    assert warmup_start(t, f, trimmed) == int(np.argmax(trimmed > 0.5))
