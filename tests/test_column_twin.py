"""The control-loading twin: followers judged by the Part 60 free-response check (thesis
Figs 48-52: the velocity follower has no visible lag, the position follower lags) and the
load-cell ring of the compliant linkage."""

import math

import pytest

from ffstwin.qtg.column_metrics import column_metrics
from ffstwin.sim.column.run import ColumnConfig, ColumnSimulation

DT = 5e-4


def _run(scheme, input_name, linkage="compliant", **kw):
    cfg = ColumnConfig(scheme=scheme, linkage=linkage, **kw)
    with ColumnSimulation(cfg) as cs:
        rec = cs.run(input_name)
    return rec, column_metrics(input_name, rec, cfg, DT)


@pytest.mark.slow
def test_velocity_follower_passes_part60_and_position_follower_lags():
    _, vel = _run("velocity", "release")
    _, pos = _run("position", "release")
    assert vel["part60"]["passed"]
    v, p = vel["free_response"], pos["free_response"]
    # the model is critically damped (3.3 % overshoot): judged on 0.9 -> 0.1 A_d
    assert v["kind"].startswith("critically")
    lag_pos = p["time_90_to_10_column_s"] - p["time_90_to_10_model_s"]
    lag_vel = v["time_90_to_10_column_s"] - v["time_90_to_10_model_s"]
    assert abs(lag_vel) < 0.1 * v["time_90_to_10_model_s"]
    assert lag_pos > 0.02 and lag_pos > lag_vel + 0.02  # measurably later (thesis Fig 48 vs Fig 52)
    # why the position follower fails: Appendix B's linear closed loop (its own model, not the
    # twin) predicts the column 0.9 -> 0.1 time 33 % beyond the model's, outside Part 60's
    # +/-10 %; the twin on the thesis' loop (as Appendix B has it: no inertia or static
    # compensation) lags as predicted within 25 % (measured 23 %: the valve's orifice and its
    # pressure-dependent flow gain, linearised away there)
    predicted = _linear_release_lag()
    assert predicted > 0.1 * p["time_90_to_10_model_s"]
    _, thesis = _run("position", "release", inertia_compensation=False, static_compensation=False)
    t = thesis["free_response"]
    lag_thesis = t["time_90_to_10_column_s"] - t["time_90_to_10_model_s"]
    assert lag_thesis == pytest.approx(predicted, rel=0.25)
    assert not pos["part60"]["passed"] and not thesis["part60"]["passed"]


def _linear_release_lag() -> float:
    """Appendix B's compliant closed loop (Eq 37/39) released from a 100 N steady push: the
    column base's 0.9 -> 0.1 time less the model output's [s] (python-control)."""
    import control as ct
    import numpy as np

    from ffstwin.controllers.linear import compliant_closed

    sys = compliant_closed()
    model = np.zeros((1, sys.nstates))
    model[0, sys.state_labels.index("delta")] = 1.0
    both = ct.ss(sys.A, sys.B, np.vstack([sys.C[:1], model]), np.zeros((2, 2)))
    x0 = np.linalg.solve(sys.A, -sys.B[:, 1] * 100.0)  # the steady state under the push
    t = np.arange(0.0, 3.0, 1e-4)
    column, delta = ct.forced_response(both, t, np.zeros((2, t.size)), X0=x0).outputs

    def fall(y):
        a = (y - y[-1]) / (y[0] - y[-1])
        return t[np.argmax(a <= 0.1)] - t[np.argmax(a <= 0.9)]

    return fall(column) - fall(delta)


@pytest.mark.slow
def test_loadcell_rings_with_the_compliant_linkage_only():
    from ffstwin.controllers.linear import compliant_closed, modes

    f_link = math.sqrt(1.0695e6 * 0.59**2 * 0.254**2 / 4.2256) / (2 * math.pi)  # 12.0 Hz by hand
    f_linear = [f for f, z in modes(compliant_closed()) if 0.8 * f_link < f < 1.2 * f_link][
        0
    ]  # 11.50 Hz
    # the thesis' loop (no inertia or static compensation), as Appendix B's linear model has it
    thesis = {"inertia_compensation": False, "static_compensation": False}
    _, compliant = _run("position", "pilot-step", "compliant", **thesis)
    _, rigid = _run("position", "pilot-step", "rigid", **thesis)
    # the tolerance: within 5 % of the linear model (measured 12.02 Hz, 4.5 %)
    assert abs(compliant["loadcell_ring_hz"] - f_linear) < 0.05 * f_linear
    # the rigid link has no linkage mode: what rings there (the 20 Hz load-cell low-pass's own
    # 17 Hz mode, damping 0.55) is off the linkage frequency and weaker than its ring
    f_rigid = rigid["loadcell_ring_hz"]
    assert f_rigid is None or (
        abs(f_rigid - f_link) > 0.3 * f_link  # 17 Hz is 42 % off the 12 Hz
        and rigid["loadcell_ring_peak_to_peak_n"] < compliant["loadcell_ring_peak_to_peak_n"]
    )


def test_column_cli_writes_csv_and_metrics(tmp_path, capsys):
    import csv
    import json

    from ffstwin.cli import main

    assert (
        main(
            [
                "column",
                "--scheme",
                "velocity",
                "--input",
                "release",
                "--out",
                str(tmp_path),
                "--rerun",
                str(tmp_path / "c.rrd"),
            ]
        )
        == 0
    )
    assert "Part 60 free response: PASS" in capsys.readouterr().out
    with (tmp_path / "velocity_release_compliant.csv").open() as f:
        header = next(csv.reader(f))
    assert header == [
        "t",
        "model_angle",
        "column_position",
        "piston_position",
        "pressure_difference",
        "loadcell_force",
        "pilot_force",
        "valve_current",
    ]
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["part60"]["passed"] is True and m["scheme"] == "velocity"
    assert (tmp_path / "c.rrd").stat().st_size > 1000


@pytest.mark.slow
def test_lqr_follower_passes_part60_without_the_12_hz_ring():
    import numpy as np

    from ffstwin.controllers.followers import LqrFollower
    from ffstwin.qtg.column_metrics import ring_frequency

    # an LQR design is always stable on its own plant; what the weights must buy is damping:
    # the design plant's linkage mode (12 Hz, lightly damped open loop) moves to 16 Hz with
    # damping 0.71; no closed-loop pole is left under 0.45 (measured 0.57, rigid 0.49)
    for rigid in (False, True):
        poles = LqrFollower(rigid=rigid).closed_loop_poles
        damping = -np.real(poles) / np.abs(poles)
        assert damping.min() > 0.45, (rigid, damping)
    # ... and around the linkage mode (10-30 Hz) at least 0.6: a ring there loses 99 % of its
    # amplitude each cycle (exp(-2 pi 0.6 / sqrt(1 - 0.36)))
    poles = LqrFollower().closed_loop_poles
    band = poles[(np.abs(poles) > 2 * np.pi * 10) & (np.abs(poles) < 2 * np.pi * 30)]
    assert band.size and np.all(-band.real / np.abs(band) >= 0.6)
    rec, m = _run("lqr", "release")
    assert m["part60"]["passed"]
    # after the release the load cell of the position follower rings at the linkage mode;
    # under the state feedback nothing above 1 % of the released load rings there
    f_ring, _ = ring_frequency(rec.t, rec.loadcell_force, 1.0, 1.6, floor=0.01 * 860.0)
    assert f_ring is None or f_ring < 10.0


@pytest.mark.parametrize("linkage", ["compliant", "rigid"])
@pytest.mark.parametrize("scheme", ["position", "velocity", "digital", "lqr"])
def test_every_scheme_runs_on_both_linkages(scheme, linkage):
    rec, m = _run(scheme, "release", linkage)
    assert m["valve_current_max_a"] < 0.02  # never saturated
    assert abs(rec.column_position[-1]) < 2e-3  # back on trim after the release


SCHEMES = ["position", "velocity", "digital", "lqr", "mrac"]


@pytest.mark.parametrize("linkage", ["compliant", "rigid"])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_a_steady_pilot_force_settles_the_column_on_the_feel_model(scheme, linkage):
    # issue 9: within 1 % of the feel model's static angle F R_p / G (measured <= 0.58 %; it
    # was +10 % on the compliant linkage, +3.2 % on the rigid one, from the linkage stretch and
    # the valve leakage), and the same run without the compensation is the old, soft column
    import numpy as np

    for compensated, bound in ((True, 0.01), (False, None)):
        cfg = ColumnConfig(scheme=scheme, linkage=linkage, static_compensation=compensated)
        with ColumnSimulation(cfg) as cs:
            rec = cs.run("pilot-step", duration=3.0)
        static = rec.pilot_force[-1] * cfg.geometry.pilot_lever / cfg.feel.scheduled_spring_rate
        error = np.mean(rec.column_position[rec.t > 2.5]) / static - 1.0
        if bound is not None:
            assert abs(error) < bound, (scheme, linkage, error)
        else:
            assert error > 0.005, (scheme, linkage, error)  # beyond the model, as it was


@pytest.mark.parametrize("linkage", ["compliant", "rigid"])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_every_scheme_settles_without_a_limit_cycle(scheme, linkage):
    # issue 9: after a release or a trim step the pressure difference stays within 2 % of supply
    # peak to peak over the last 0.5 s (digital and LQR on the rigid linkage rang at 55 and
    # 115 Hz with 70-100 % of supply); measured <= 0.1 %
    # ... and the oscillation monitor never trips on a default run
    cfg = ColumnConfig(scheme=scheme, linkage=linkage)
    with ColumnSimulation(cfg) as cs:
        for name in ("release", "trim-step", "pilot-step"):
            rec = cs.run(name, duration=3.0)
            m = column_metrics(name, rec, cfg, DT, cs.params.supply.supply_pressure)
            assert not m["limit_cycle"]["detected"], (scheme, linkage, name, m["limit_cycle"])
            assert m["limit_cycle"]["ripple_fraction"] < 0.005  # 5 x the measured, 1/4 the issue's
            assert not m["oscillation_trip"]["tripped"], (scheme, linkage, name)


@pytest.mark.parametrize(
    "scheme, linkage, scale, trip_by",
    [("digital", "rigid", 3.0, 0.1), ("velocity", "rigid", 4.0, 0.1)],
)
def test_a_mistuned_loop_trips_the_oscillation_monitor(scheme, linkage, scale, trip_by):
    # three or four times the position gain: the loop oscillates after the trim step at 0.1 s
    # (the monitor off, it rings on: a limit cycle, or it cavitates); the monitor trips within
    # ``trip_by`` of the step (measured 0.063 and 0.068 s: three cycles of the ~60 Hz swing once
    # it exceeds 1 % of supply), nulls the valve and opens the bypass: the chambers equalise
    # and the column is left free (no pressure difference over the last 0.5 s)
    import dataclasses

    import numpy as np

    from ffstwin.controllers.oscillation_monitor import OscillationMonitorParams

    cfg = ColumnConfig(scheme=scheme, linkage=linkage, position_gain_scale=scale)
    with ColumnSimulation(cfg) as cs:
        rec = cs.run("trim-step", duration=2.0)
        supply = cs.params.supply.supply_pressure
    m = column_metrics("trim-step", rec, cfg, DT, supply)
    assert m["oscillation_trip"]["tripped"]
    assert 0.1 < m["oscillation_trip"]["time_s"] < 0.1 + trip_by
    after = rec.t > m["oscillation_trip"]["time_s"]
    assert np.all(rec.valve_current[after] == 0.0)
    # measured 6e-13 / 1.3e-12 of supply; 1e-3 is a tenth of the 1 % swing the monitor trips at
    assert np.abs(rec.pressure_difference[rec.t > 1.5]).max() < 1e-3 * supply
    off = dataclasses.replace(cfg, monitor=OscillationMonitorParams(enabled=False))
    with ColumnSimulation(off) as cs:
        try:
            rec = cs.run("trim-step", duration=2.0)
        except Exception:  # noqa: BLE001 - an unchecked oscillation may also cavitate
            return
    m = column_metrics("trim-step", rec, off, DT, supply)
    # the 2 % of supply: a limit cycle
    assert m["limit_cycle"]["ripple_fraction"] > 0.02 and not m["oscillation_trip"]["tripped"]


def test_the_ring_detector_reports_a_ring_and_nothing_where_none_is():
    import numpy as np

    from ffstwin.qtg.column_metrics import limit_cycle, ring_frequency

    t = np.arange(0, 0.6, 5e-4)
    trend = 100.0 * (1 - np.exp(-t / 0.05))  # a step response, nothing oscillating
    f, _ = ring_frequency(t, trend, 0.0, 0.6, floor=1.0)
    assert f is None
    ring = trend + 5.0 * np.exp(-t / 0.2) * np.sin(2 * np.pi * 12.0 * t)
    f, pp = ring_frequency(t, ring, 0.0, 0.6, floor=1.0)
    # the degree-7 trend fit over 0.6 s and the 0.2 s decay pull the peak (measured 12.05 Hz)
    assert f == pytest.approx(12.0, abs=0.2) and pp > 1.0
    # a sustained 115 Hz swing of 10 % of an 8 MPa supply is a limit cycle; 0.5 % is not
    t = np.arange(0, 2.0, 5e-4)
    for amplitude, detected in ((0.4e6, True), (0.02e6, False)):
        lc = limit_cycle(t, 1e6 + amplitude * np.sin(2 * np.pi * 115.0 * t), 8e6)
        assert lc["detected"] is detected
        if detected:
            # a steady sine: the periodogram's grid, 2 kHz / 2^16 = 0.03 Hz (measured 114.99)
            assert lc["frequency_hz"] == pytest.approx(115.0, abs=0.05)


def test_the_column_cli_reports_a_trip_and_exits_1(tmp_path, capsys):
    from ffstwin.cli import main

    argv = ["column", "--scheme", "digital", "--linkage", "rigid", "--input", "trim-step"]
    argv += ["--position-gain-scale", "3", "--out", str(tmp_path), "--no-plots"]
    assert main(argv) == 1
    out = capsys.readouterr().out
    assert "CONTROL-LOADING TRIP at t=0.16" in out and "(oscillation)" in out and "settled" in out


def test_the_part60_reference_is_the_exact_eq24_solution():
    # the stand-alone model under the pilot step is the analytic 2nd-order step response to
    # round-off, and its free response after the release takes 0.1444 s from 0.9 to 0.1 A_d
    # (the loop's semi-implicit Euler model: 0.1452 s)
    import numpy as np

    from ffstwin.qtg.control_dynamics import analyse_free_response
    from ffstwin.sim.column.run import reference_model_response

    cfg = ColumnConfig()
    f = cfg.feel
    inertia, b, g = f.inertia, f.scheduled_damping, f.scheduled_spring_rate
    wn, z = math.sqrt(g / inertia), b / (2 * math.sqrt(g * inertia))
    t, y = reference_model_response("pilot-step", cfg, DT)
    static = 0.3 * cfg.geometry.stop_angle
    tau, wd = np.clip(t - 0.1, 0, None), wn * math.sqrt(1 - z * z)
    exact = static * (
        1 - np.exp(-z * wn * tau) * (np.cos(wd * tau) + z / math.sqrt(1 - z * z) * np.sin(wd * tau))
    )
    np.testing.assert_allclose(y, exact, rtol=0, atol=1e-12 * static)
    t, y = reference_model_response("release", cfg, DT)
    a = analyse_free_response(t[t >= 1.0], y[t >= 1.0])
    # exact 0.144378 s, the 0.5 ms samples' interpolated crossings add 9e-7 (measured); 2e-5
    # still tells it 40x from the loop's semi-implicit Euler 0.1452 s
    assert a.time_90_to_10 == pytest.approx(0.14438, abs=2e-5)


def test_the_linearised_twin_has_every_loop_mode_damped():
    # the followers' design check (ffstwin.sim.column.linear): no mode of any scheme on either
    # linkage grows; the rigid linkage's damped >= 0.15 (measured >= 0.166), the compliant
    # linkage's 12 Hz load-cell ring the least damped (>= 0.05, measured 0.053 digital)
    from ffstwin.sim.column.linear import twin_modes

    for scheme in SCHEMES:
        for linkage, floor in (("rigid", 0.15), ("compliant", 0.05)):
            least = twin_modes(scheme, linkage)[0]
            assert least.damping >= floor, (scheme, linkage, least.frequency, least.damping)


@pytest.mark.parametrize("linkage", ["compliant", "rigid"])
def test_the_mechanism_is_drawn_and_only_drawn(linkage):
    # issue 9: linkage, bell crank, load cell and stops visible in replays (group <= 2), none
    # of them with mass, contact or stiffness: the physics is that of the undrawn model
    import mujoco

    from ffstwin.mjcf.column import ColumnGeometry, build_column_spec

    m = build_column_spec(ColumnGeometry(), linkage).compile()
    for name in ("stop_pad_drawn", "forward_stop_drawn", "aft_stop_drawn", "bell_crank",
                 "load_cell"):  # fmt: skip
        g = m.geom(name)
        assert g.group[0] <= 2 and g.contype[0] == 0 and g.conaffinity[0] == 0, name
    t = m.tendon("linkage_drawn").id
    assert m.tendon_stiffness[t].max() == 0 and m.tendon_damping[t] == 0
    assert not m.tendon_limited[t] and m.tendon_width[t] > 0
    assert not any(m.actuator_trnid[i, 0] == t and m.actuator_trntype[i] ==
                   mujoco.mjtTrn.mjTRN_TENDON for i in range(m.nu))  # fmt: skip


@pytest.mark.parametrize("stiffness_scale", [0.5, 1.5])
def test_a_linkage_off_its_nominal_stiffness_leaves_the_stretch_error_by_hand(stiffness_scale):
    # the controller assumes the nominal k; the linkage is k s. The compensation then misses
    # the stretch by F (1/(k s) - 1/k), i.e. a column angle error of F (1/s - 1) / (k alpha R_b)
    # over the static angle theta = R_p F_p / G, F = G theta / (alpha R_b) the link's force;
    # on top, the 0.46 % the compensation leaves at nominal (measured +7.23 % and -1.80 %)
    import dataclasses

    import numpy as np

    from ffstwin.mjcf.column import ColumnGeometry

    nominal = ColumnGeometry()
    k = nominal.linkage_stiffness
    g = dataclasses.replace(nominal, linkage_stiffness=k * stiffness_scale)
    cfg = ColumnConfig(geometry=g, controller_linkage_stiffness=k)
    with ColumnSimulation(cfg) as cs:
        rec = cs.run("pilot-step", duration=3.0)
    theta = rec.pilot_force[-1] * g.pilot_lever / cfg.feel.scheduled_spring_rate
    lever = g.gear_ratio * g.base_lever
    link_force = cfg.feel.scheduled_spring_rate * theta / lever
    hand = link_force * (1 / stiffness_scale - 1) / (k * lever) / theta + 0.0046
    error = np.mean(rec.column_position[rec.t > 2.5]) / theta - 1.0
    # hand +7.234 / -1.798 %, measured +7.23 / -1.80 %; 0.3 % is 13 % of the 2.26 % stretch
    # term at 1.5x: a stretch model off by more than that fails
    assert error == pytest.approx(hand, abs=0.003)


@pytest.mark.parametrize("stiffness_scale", [0.5, 1.0, 1.5])
def test_the_mrac_follower_keeps_part60_with_the_linkage_off_by_half(stiffness_scale):
    # issue 9: the model-reference adaptive follower, its controller told the nominal
    # stiffness, the linkage at 0.5x / 1x / 1.5x it, no retuning: the adapted compliance puts
    # the column on the model under a steady force (within 0.1 %, measured 0.000 %; the digital
    # servo it is built on: +7.2 % / +0.46 % / -1.8 %), and the Part 60 free response and static
    # checks pass (0.9 -> 0.1 A_d measured -6.5 / +2.1 / +0.2 %)
    import dataclasses

    import numpy as np

    from ffstwin.mjcf.column import ColumnGeometry
    from ffstwin.qtg.control_static import model_sweep, static_check, static_sweep

    nominal = ColumnGeometry()
    k = nominal.linkage_stiffness
    g = dataclasses.replace(nominal, linkage_stiffness=k * stiffness_scale)
    cfg = ColumnConfig(scheme="mrac", geometry=g, controller_linkage_stiffness=k)
    with ColumnSimulation(cfg) as cs:
        release = cs.run("release")
        m = column_metrics("release", release, cfg, DT, cs.params.supply.supply_pressure)
        steady = cs.run("pilot-step", duration=3.0)
    assert m["part60"]["passed"] and not m["oscillation_trip"]["tripped"]
    theta = steady.pilot_force[-1] * g.pilot_lever / cfg.feel.scheduled_spring_rate
    assert abs(np.mean(steady.column_position[steady.t > 2.5]) / theta - 1.0) < 1e-3
    assert static_check(static_sweep(cfg), model_sweep(cfg), g.stop_angle).passed
