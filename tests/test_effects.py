"""Special effects: band-limited vibration of the stated PSD, a touchdown bump that returns, and
both through the twin, measured at the PRP."""

import json

import numpy as np
import pytest

from ffstwin.cli import main
from ffstwin.washout.effects import EFFECTS, psd

DT = 2e-3


@pytest.mark.parametrize("name", ["rumble", "buffet", "turbulence"])
def test_the_synthesised_vibration_has_its_psd_and_takes_no_workspace(name):
    # the acceleration's PSD in the band within 5 % of the spec (Welch over 60 s), nothing at
    # DC: a few millimetres of heave at most (turbulence, 0.5-5 Hz, the largest: ~10 mm)
    e = EFFECTS[name]
    x = e.displacement(int(60 / DT), DT)
    a = np.gradient(np.gradient(x, DT), DT)
    inner = (e.band[0] + 0.5, e.band[1] - 0.5)
    # seeded draw: Welch's scatter ~1/sqrt(30 segments x 20 bins) ~ 4 %, and np.gradient twice
    # keeps (sin(w dt)/(w dt))^4 of the PSD: -4 % at 20 Hz
    assert psd(a, DT, inner) == pytest.approx(e.level, rel=0.05)
    assert abs(x.mean()) < 1e-15 and np.abs(x).max() < 0.015  # no DC line: the mean is rounding
    # the line amplitudes are exact: only np.gradient's loss, <= 1.2 % of the RMS over 8-20 Hz
    assert a.std() == pytest.approx(e.rms_acceleration, rel=0.02)


def test_the_touchdown_bump_jolts_and_returns():
    x = EFFECTS["touchdown"].displacement(int(6 / DT), DT)
    a = np.gradient(np.gradient(x, DT), DT)
    # 3 m/s^2 upward (cab z is down); the +/-2 dt stencil misses the start's kink: the peak reads
    # A cos(2 w dt) (sin(w dt)/(w dt))^2 = 0.993 A, w = 2 pi / 0.23 s
    assert a.min() == pytest.approx(-3.0, rel=0.01)
    assert x[-1] == 0.0 and -0.01 < x.min() < 0.0


def test_buffet_through_the_twin_at_the_prp(tmp_path, capsys):
    # heavy buffet (1e-3 g^2/Hz, 5-15 Hz) on a level flight: the cab's accelerometer shows it
    # within 3 dB (the base's gain there is +1 to +2.5 dB; measured +1.2 dB)
    csv = tmp_path / "level.csv"
    csv.write_text("t,f_x,f_y,f_z,omega_x,omega_y,omega_z\n0,0,0,-9.80665,0,0,0\n"
                   "10,0,0,-9.80665,0,0,0\n")  # fmt: skip
    argv = ["motion", "--profile", str(csv), "--effects", "buffet", "--out", str(tmp_path / "o"),
            "--no-plots"]  # fmt: skip
    assert main(argv) == 0
    m = json.loads((tmp_path / "o" / "metrics.json").read_text())["effects"]["buffet"]
    ratio_db = 10 * np.log10(m["prp_psd_g2_hz"] / m["target_psd_g2_hz"])
    assert -3.0 < ratio_db < 3.0
    bad = ["motion", "--profile", "sine-heave", "--effects", "buffet", "--out", str(tmp_path)]
    assert main(bad) == 2 and "--effects: only for a flight profile" in capsys.readouterr().err
    bad = ["motion", "--profile", str(csv), "--effects", "hail", "--out", str(tmp_path)]
    assert main(bad) == 2 and "unknown effect 'hail'" in capsys.readouterr().err
