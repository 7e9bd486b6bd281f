"""Vestibular models and the run scores, against hand calculations."""

import math

import numpy as np
import pytest

from ffstwin.washout.perception import MODELS, perceive, score

T = np.arange(0.0, 60.0, 0.01)


@pytest.mark.parametrize("name, tau_l, tau_a", [("telban", 5.73, 80.0), ("ormsby", 18.0, 30.0)])
def test_the_canals_wash_out_a_held_rate_by_hand(name, tau_l, tau_a):
    # a 10 deg/s step of roll rate at t = 1 s through tau_L tau_a s^2 / ((tau_L s+1)(tau_a s+1)):
    # by hand (a e^-at - b e^-bt) / (a - b) of it, a = 1/tau_L, b = 1/tau_a (0.5 % : the hold)
    w = np.zeros((T.size, 3))
    w[T >= 1.0, 0] = math.radians(10.0)
    pw, _ = perceive(MODELS[name], T, w, np.zeros((T.size, 3)))
    a, b = 1 / tau_l, 1 / tau_a
    for tau in (0.05, 2.0, tau_l, 40.0):
        k = np.searchsorted(T, 1.0 + tau)
        tt = T[k] - 1.0
        hand = 10.0 * (a * math.exp(-a * tt) - b * math.exp(-b * tt)) / (a - b)
        assert math.degrees(pw[k, 0]) == pytest.approx(hand, rel=5e-3, abs=1e-3)


def test_the_otoliths_pass_a_sustained_specific_force():
    # steady specific force is perceived (unit DC gain), z about its 1 g
    f = np.zeros((T.size, 3))
    f[:, 2] = -9.80665
    f[T >= 1.0, 0] = 1.0
    _, pf = perceive(MODELS["telban"], T, np.zeros((T.size, 3)), f)
    # the 5 s otolith pole leaves e^(-59/5) ~ 8e-6 of the step at t = 59 s
    assert pf[-1, 0] == pytest.approx(1.0, rel=1e-4) and pf[-1, 2] == pytest.approx(-9.80665)


def test_the_scores_of_perfect_reversed_and_missing_cues():
    f = np.zeros((T.size, 3))
    f[:, 2] = -9.80665
    f[(T > 5) & (T < 15), 0] = 1.0
    w = np.zeros((T.size, 3))
    w[(T > 5) & (T < 6), 1] = math.radians(20.0)
    m = MODELS["telban"]
    same = score(m, T, w, f, w, f)
    assert all(s["perceived_error_rms"] < 1e-12 and s["false_cue_fraction"] == 0
               and s["missing_cue_fraction"] == 0 for s in same.values())  # fmt: skip
    reversed_ = f.copy()
    reversed_[:, 0] *= -1
    s = score(m, T, w, f, w, reversed_)["x"]  # felt, the wrong way: false, not missing
    assert s["false_cue_fraction"] > 0.15 and s["missing_cue_fraction"] == 0.0
    still = f.copy()
    still[:, 0] = 0.0
    s = score(m, T, w, f, np.zeros_like(w), still)
    assert s["x"]["missing_cue_fraction"] > 0.15 and s["x"]["false_cue_fraction"] == 0.0
    assert s["pitch"]["missing_cue_fraction"] > 0.0
    # a cab cue where the aircraft has none is spurious, not false
    extra = f.copy()
    extra[(T > 30) & (T < 35), 1] = 1.0
    s = score(m, T, w, f, w, extra)["y"]
    assert s["spurious_cue_fraction"] > 0.05 and s["false_cue_fraction"] == 0.0
