"""``ffstwin run``: TOML scenarios for the composed twin - validation in one line, a run's four
files, the replay frame for frame, the default scenario end to end."""

import json

import imageio.v2 as imageio
import numpy as np
import pytest

from ffstwin.cli import main
from ffstwin.errors import ScenarioError
from ffstwin.sim.scenarios.twin import DEFAULT, load_scenario


def _write(tmp_path, text: str, name: str = "s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize(
    "text, message",
    [
        ("[flight]\nprofil = 'takeoff'\n", "unknown key 'flight.profil'"),
        ("[flihgt]\nprofile = 'takeoff'\n", "unknown table [flihgt]"),
        ("duration = 'long'\n", "duration must be a float, got 'long'"),
        ("duration = -3\n", "duration = -3.0: must be in [0, 900] s"),
        ("duration = 1e9\n", "must be in [0, 900] s"),
        ("[column]\nscheme = 'pid'\n", "column.scheme = 'pid': one of"),
        ("[column]\nmotion_compensation = 1\n", "column.motion_compensation must be a bool"),
        ("[flight]\nprofile = 'barrel-roll'\n", "flight.profile = 'barrel-roll': one of"),
        ("[flight]\naircraft = '737'\n", "flight.aircraft = '737': must be jsbsim:NAME"),
        ("[flight]\naircraft = 'jsbsim:747'\n", "flight.aircraft: no JSBSim aircraft '747'"),
        ("[flight]\naircraft = 'jsbsim:737'\nprofile = 'turn'\n", "instead of flight.profile"),
        ("[flight]\naircraft = 'jsbsim:737'\naltitude = 1e6\n", "flight.altitude = 1000000.0"),
        ("[flight]\naircraft = 'jsbsim:737'\nspeed = -5\n", "flight.speed = -5"),
        ("[flight]\nspeed = 100\n", "flight.speed = 100: only with flight.aircraft"),
        ("[pilot]\npitch = [[0, 3]]\n", "pilot.pitch = [[0, 3]]: only with flight.aircraft"),
        (
            "[flight]\naircraft = 'jsbsim:737'\n[pilot]\npitch = [[0, 45]]\n",
            "pilot.pitch[0]: 45 deg is beyond +/-30 deg",
        ),
        ("[flight]\nprofile = 'jsbsim:nope'\n", "flight.profile: no JSBSim script 'nope'"),
        ("[flight]\neffects = ['quake']\n", "flight.effects = 'quake'"),
        ("[pilot]\nforce = [[0, 1], [0, 2]]\n", "pilot.force[1]: time 0 s must follow 0 s"),
        ("[pilot]\nforce = [[0, 'x']]\n", "pilot.force[0] must be [t, value]"),
        ("name = 'a'\n[flight\nprofile = 'x'\n", "is not TOML"),
        ("name = 'a'\nname = 'b'\n", "line 2"),
        ("[pilot]\nforce = [[0, 1e300]]\n", "pilot.force[0]: 1e+300 N is beyond +/-2000 N"),
        ("[flight]\nprofile = 'missing.csv'\n", "flight.profile: "),
        ("[flight]\npreset = 'nope.json'\n", "flight.preset '"),
        ("[[faults]]\nkind = 'meteor'\ntime = 1\n", "faults[0]: fault kind 'meteor'"),
        ("[[faults]]\nkind = 'host-freeze'\n", "faults[0] needs both kind and time"),
        ("[[faults]]\nkind = 'host-freeze'\ntime = -1\n", "time must be a number >= 0 s"),
        ("[[faults]]\nkind = 'host-freeze'\ntime = 1\nwhere = 2\n", "unknown key 'where'"),
        ("[motion]\nactuators = 'pneumatic'\n", "motion.actuators = 'pneumatic': one of"),
        ("[motion]\nactuators = 1\n", "motion.actuators must be a str"),
        (
            "[motion]\nactuators = 'electric'\n[[faults]]\nkind = 'valve-stuck'\ntime = 1\n",
            "faults[0].kind = 'valve-stuck': a servo valve's fault: the electric jacks have none",
        ),
    ],
)
def test_bad_scenarios_are_one_line(tmp_path, capsys, text, message):
    p = _write(tmp_path, text)
    with pytest.raises(ScenarioError, match=None) as err:
        load_scenario(p)
    assert message in str(err.value), str(err.value)
    assert main(["run", str(p), "--out", str(tmp_path / "o")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert (
        len(lines) == 1 and lines[0].startswith("ffstwin: error: scenario") and message in lines[0]
    )


def test_binary_and_missing_scenarios(tmp_path, capsys):
    p = tmp_path / "b.toml"
    p.write_bytes(bytes(range(256)))
    assert main(["run", str(p), "--out", str(tmp_path / "o")]) == 2
    assert "is not UTF-8 text" in capsys.readouterr().err
    assert main(["run", str(tmp_path / "none.toml"), "--out", str(tmp_path / "o")]) == 2
    assert "cannot read it" in capsys.readouterr().err


def test_an_empty_scenario_is_the_default(tmp_path):
    s = load_scenario(_write(tmp_path, ""))
    assert s == DEFAULT and s.profile == "circuit" and s.washout == "adaptive"


@pytest.mark.slow
def test_a_short_scenario_writes_four_files_and_replays_frame_for_frame(tmp_path, capsys):
    """4 s of the take-off with the pilot pushing 50 N from 1 s: twin.h5, summary.json,
    twin.mp4, twin.rrd; the replay of the log renders the same frames, pixel for pixel."""
    p = _write(tmp_path, 'name = "short"\nduration = 4.0\n[flight]\nprofile = "takeoff"\n'
                         "[pilot]\nforce = [[0.0, 0.0], [1.0, 0.0], [1.2, 50.0]]\n")  # fmt: skip
    out = tmp_path / "o"
    assert main(["run", str(p), "--out", str(out)]) == 0
    for name in ("twin.h5", "summary.json", "twin.mp4", "twin.rrd"):
        assert (out / name).stat().st_size > 1000
    s = json.loads((out / "summary.json").read_text())
    # the pilot input is 50 N: its logged peak (> 49 N: any sampling of the 1.2 s ramp end)
    assert s["duration_s"] == pytest.approx(4.0) and s["column"]["pilot_force_peak_n"] > 49.0
    assert "short" in capsys.readouterr().out
    assert main(["replay", str(out / "twin.h5"), "--video", str(tmp_path / "r.mp4")]) == 0
    a = imageio.mimread(out / "twin.mp4", memtest=False)
    b = imageio.mimread(tmp_path / "r.mp4", memtest=False)
    assert len(a) == len(b) == 121 and np.mean(a[60]) > 5  # 0 .. 4 s at 30 frames/s, not black
    assert a[0].shape == (360, 960, 3)  # the external view beside the cab camera
    assert a[60][:20].max() > 200 and a[60][:20].mean() < 60  # the caption: white on dark
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))


@pytest.mark.slow
def test_the_default_scenario_end_to_end(tmp_path):
    """The built-in circuit without video: the legs off their cushions, the column loop not
    tripped, the pose tracked within 1 cm."""
    out = tmp_path / "d"
    assert main(["run", "--out", str(out), "--no-video", "--no-rerun"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["duration_s"] > 190.0
    assert s["motion"]["leg_use_of_usable_max"] < 0.8
    assert s["motion"]["tracking_error_max"]["translation_m"] < 0.01
    assert not s["column"]["tripped"] and s["column"]["pilot_force_peak_n"] > 100.0
    # the interlocks did not fire on a healthy run: the legs tracked within a sixth of the
    # 30 mm trip limit
    assert s["motion"]["tracking_trip_s"] is None
    assert s["motion"]["leg_tracking_error_max_m"] < 0.005


def _run_fault(tmp_path, kind: str, duration: float):
    p = _write(tmp_path, f'name = "{kind}"\nduration = {duration}\n[flight]\nprofile = "takeoff"\n'
                         f'[[faults]]\nkind = "{kind}"\ntime = 2.0\n', f"{kind}.toml")  # fmt: skip
    out = tmp_path / kind
    assert main(["run", str(p), "--out", str(out), "--no-video", "--no-rerun"]) == 0
    (fault,) = json.loads((out / "summary.json").read_text())["faults"]
    from ffstwin.sim.recording import load_log

    log = load_log(out / "twin.h5")
    assert log.time[-1] == pytest.approx(duration)  # the log intact to the end
    return fault


def test_a_host_freeze_trips_the_watchdog_and_fades_the_motion_out(tmp_path):
    """The host's frames stop at 2 s: after the 0.1 s watchdog timeout the motion fades out
    (2 s) and the cab is back in neutral - within 0.1 mm."""
    f = _run_fault(tmp_path, "host-freeze", 6.0)
    assert f["interlock"] == "host watchdog fade-out" and f["final_mode"] == "neutral"
    # the fade-out event at 0.1 s, its 2 s fade: zero on a 2 ms motion tick, one tick or two
    assert f["faded_out_after_s"] == pytest.approx(2.1, abs=0.01)
    assert np.abs(f["final_pose"][:3]).max() < 1e-4


def test_a_supply_loss_parks_the_base(tmp_path):
    """The pump stops at 2 s: the power-loss interlock parks the base on its cushions on the
    accumulator's pressure (measured 9.3 s)."""
    f = _run_fault(tmp_path, "supply-loss", 14.0)
    assert f["interlock"] == "power-loss park" and f["final_mode"] == "settled"
    assert 5.0 < f["parked_after_s"] < 12.0


@pytest.mark.slow
def test_a_scenario_flies_the_twin_on_electric_jacks_and_a_leg_sensor_fault_trips_it(tmp_path):
    """``[motion] actuators = "electric"``: the composed twin on the electric base, its
    tracking-error trip on a failed leg transducer as on the hydraulic base (the brakes on, the
    drives off), the log intact to the end."""
    text = ('name = "e"\nduration = 6.0\n[flight]\nprofile = "takeoff"\n[motion]\n'
            'actuators = "electric"\n[[faults]]\nkind = "leg-sensor-failure"\ntime = 3.0\n'
            "jack = 2\n")  # fmt: skip
    p = _write(tmp_path, text)
    out = tmp_path / "e"
    assert main(["run", str(p), "--out", str(out), "--no-video", "--no-rerun"]) == 0
    s = json.loads((out / "summary.json").read_text())
    (fault,) = s["faults"]
    assert fault["trip_leg"] == 2 and fault["tripped_after_s"] < 0.1
    assert s["scenario"]["actuators"] == "electric" and "pressure_min_pa" not in s["motion"]
    assert s["motion"]["jack_force_max_n"] > 20e3  # (no chambers: the screws' force)
    from ffstwin.sim.recording import load_log

    assert load_log(out / "twin.h5").time[-1] == pytest.approx(6.0)
