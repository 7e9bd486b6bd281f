"""Fast unit tests of ffstwin.qtg.control_dynamics (Part 60 Attachment 2 free-response check)
on hand-built inputs: piecewise-linear records whose crossings are exact by hand, closed-form
damped rings, hand-made FreeResponse features and CSV files. No simulation runs."""

import math
import os

import numpy as np
import pytest

from ffstwin.errors import ScenarioError
from ffstwin.qtg import control_dynamics as cd
from ffstwin.qtg.control_dynamics import (
    ComparisonResult,
    Criterion,
    FreeResponse,
    analyse_free_response,
    compare_free_responses,
    read_response_csv,
)


def feat(
    ad=1.0,
    t_90=0.1,
    zeros=(),
    overshoots=(),
    t_10=None,
    peak=0.0,
    release=0.0,
    trim=0.0,
):
    return FreeResponse(release, ad, trim, t_90, list(zeros), list(overshoots), t_10, peak)


# --- FreeResponse properties, by hand ---------------------------------------------------------


def test_free_response_properties_by_hand():
    f = feat(
        ad=-2.0,
        t_90=0.25,
        zeros=[1.0, 1.5, 2.1, 2.8, 3.6, 4.0],
        overshoots=[0.6, 0.1, 0.11, 0.05],
        t_10=0.9,
        peak=0.6,
        release=0.2,
    )
    # 5 % of |A_d| = 0.1: an overshoot counts strictly beyond it (0.1 itself does not)
    assert f.significant_overshoots == [0.6, 0.11]
    assert f.underdamped is True
    assert f.time_to_first_zero == pytest.approx(0.75, abs=1e-12)  # 1.0 - 0.25
    # periods between alternate crossings: 2.1 - 1.0, 3.6 - 2.1 (4.0 has no partner)
    assert f.periods == pytest.approx([1.1, 1.5], abs=1e-12)
    assert f.time_90_to_10 == pytest.approx(0.65, abs=1e-12)  # 0.9 - 0.25
    assert f.release_to_first_zero == pytest.approx(0.8, abs=1e-12)  # 1.0 - 0.2
    assert f.release_to_10 == pytest.approx(0.7, abs=1e-12)  # 0.9 - 0.2
    assert f.critically_damped is False  # 0.6 > 0.1


def test_free_response_without_crossings_or_10_percent():
    f = feat(ad=-2.0, zeros=[], overshoots=[0.1], t_10=None, peak=0.1)
    assert f.significant_overshoots == [] and f.underdamped is False
    assert f.time_to_first_zero is None and f.release_to_first_zero is None
    assert f.time_90_to_10 is None and f.release_to_10 is None
    assert f.periods == []
    # no overshoot beyond 5 % of |A_d| (0.1 exactly is not beyond): critically damped
    assert f.critically_damped is True
    assert feat(ad=-2.0, peak=0.1001).critically_damped is False
    # three crossings give one period, two give none
    assert feat(zeros=[1.0, 2.0, 3.5]).periods == pytest.approx([2.5])
    assert feat(zeros=[1.0, 2.0]).periods == []


# --- analyse_free_response on an exact piecewise-linear record ---------------------------------

DT = 0.1
T0 = 5.0
AD = -2.0
TRIM = 0.5
# normalised response s = (x - trim) / A_d after a 2-sample push; the last 10 samples sit on trim
S = [0.5, 1.0, 0.7, 0.4, 0.16, -0.2, -0.35, -0.3, -0.04, 0.01, -0.01, 0.12, 0.3, 0.2, 0.02]
S += [-0.03] + [0.0] * 20
# the last 10 % (4 samples of 40) average to trim; the last 3 do not
S += [0.02, -0.02, 0.01, -0.01]


def pw_record():
    s = np.array(S)
    assert s.size == 40
    t = T0 + DT * np.arange(s.size)
    return t, TRIM + AD * s


def test_features_of_a_piecewise_linear_record_by_hand():
    t, x = pw_record()
    f = analyse_free_response(t, x)
    t_at = lambda i: T0 + DT * i  # noqa: E731
    assert f.trim == pytest.approx(TRIM, abs=1e-12)
    assert f.initial_displacement == pytest.approx(AD, abs=1e-12)
    assert f.release_time == pytest.approx(t_at(1), abs=1e-12)  # the largest displacement
    # 0.9 between s = 1.0 (i=1) and 0.7 (i=2): 1/3 of the way
    assert f.t_90 == pytest.approx(t_at(1) + DT / 3, abs=1e-9)
    # |s| first <= 0.1 at i=8 (-0.04), from |s| = 0.3 at i=7: (0.3 - 0.1) / (0.3 - 0.04)
    assert f.t_10 == pytest.approx(t_at(7) + DT * 0.2 / 0.26, abs=1e-9)
    # first passage through +/-5 %: 0.16 -> -0.2, crossing 0.16/0.36 of the step after i=4
    z1 = t_at(4) + DT * 0.16 / 0.36
    # second passage (-0.3, -0.04, 0.01, -0.01, 0.12): three sign changes, at i=8 + 0.04/0.05,
    # i=9 + 0.5, i=10 + 0.01/0.13; their median is the middle one
    z2 = t_at(9) + DT * 0.5
    # third passage (0.3, 0.2, 0.02, -0.03, 0...): 0.02 -> -0.03 never leaves the band: none
    assert f.zero_crossings == pytest.approx([z1, z2], abs=1e-9)
    # half cycles after each passage's last sign change (not the 0.4 before it): i=4 -> 10
    # holds |s| 0.35, the rest 0.3
    assert f.overshoots == pytest.approx([0.35 * 2.0, 0.3 * 2.0], abs=1e-9)
    assert f.peak_overshoot == pytest.approx(0.35 * 2.0, abs=1e-9)  # s = -0.35 opposite A_d


def test_a_positive_release_and_the_trim_of_a_short_record():
    # 20 samples: the trim is the mean of the last 2 (max(2, 20 // 10)), not of 3
    s = [1.0, 0.8, 0.5, 0.2, -0.08, -0.15, -0.08, 0.0, 0.02, 0.01]
    s += [0.0] * 7 + [0.3, 0.0, 0.0]
    t = np.arange(20) * 0.01
    x = 3.0 + 1.0 * np.array(s)
    f = analyse_free_response(t, x)
    assert f.trim == pytest.approx(3.0, abs=1e-12)
    assert f.initial_displacement == pytest.approx(1.0, abs=1e-12)
    assert f.release_time == 0.0
    assert f.t_90 == pytest.approx(0.005, abs=1e-12)  # halfway from 1.0 to 0.8
    # |s| first <= 0.1 at 0.04 s (-0.08), from 0.2: (0.2 - 0.1) / (0.2 - 0.08) of a step
    assert f.t_10 == pytest.approx(0.03 + 0.01 * 0.1 / 0.12, abs=1e-12)


def test_the_release_is_the_largest_displacement_in_the_first_half():
    # a 60-sample record pushed up to 1.0 at sample 25 (inside the first half: 30 samples),
    # released, then a larger late bump (sample 45, second half) that is not the release
    n = 60
    y = np.zeros(n)
    y[:26] = np.linspace(0.0, 1.0, 26)
    y[26:30] = [0.6, 0.2, -0.2, -0.1]
    y[45] = -3.0
    t = np.arange(n) * 0.01
    f = analyse_free_response(t, y)
    assert f.release_time == pytest.approx(0.25, abs=1e-12)
    assert f.initial_displacement == pytest.approx(1.0, abs=1e-12)


def test_analytic_ring_features_match_the_closed_form():
    # x = e^(-zeta wn t) (cos wd t + zeta/sqrt(1-zeta^2) sin wd t): zero crossings where
    # tan(wd t) = -sqrt(1-zeta^2)/zeta, half a damped period apart; overshoot n is
    # exp(-n zeta pi / sqrt(1 - zeta^2)); 0.9 from a root of the closed form
    from scipy.optimize import brentq

    zeta, wn = 0.2, 2 * math.pi * 1.5
    wd = wn * math.sqrt(1 - zeta**2)
    t = np.arange(0.0, 6.0, 1e-3)

    def x(tt):
        return np.exp(-zeta * wn * tt) * (
            np.cos(wd * tt) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * tt)
        )

    f = analyse_free_response(t, 0.1 + 0.5 * x(t))
    t90 = brentq(lambda tt: x(tt) - 0.9, 0.0, 0.2)
    t10 = brentq(lambda tt: x(tt) - 0.1, 0.0, 0.2 + math.pi / wd / 2)
    z1 = (math.pi - math.atan(math.sqrt(1 - zeta**2) / zeta)) / wd
    # the trim (mean of the last 0.6 s) is off the true 0.1 by < 1e-4 of A_d, which moves a
    # crossing on a slope of ~wn A_d by < 1e-5 s; linear interpolation at 1 kHz errs < 1e-6 s
    assert f.t_90 == pytest.approx(t90, abs=2e-5)
    assert f.t_10 == pytest.approx(t10, abs=2e-5)
    assert f.zero_crossings[0] == pytest.approx(z1, abs=2e-5)
    assert f.periods[0] == pytest.approx(2 * math.pi / wd, abs=4e-5)
    ratio = math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))
    # the sampled peak misses the true one by < (wd dt)^2 / 2 ~ 4e-5 of its amplitude
    assert f.overshoots[0] == pytest.approx(0.5 * ratio, rel=1e-3)
    assert f.overshoots[1] == pytest.approx(0.5 * ratio**2, rel=1e-3)
    assert f.peak_overshoot == pytest.approx(0.5 * ratio, rel=1e-3)
    assert f.time_to_first_zero == pytest.approx(z1 - t90, abs=4e-5)


@pytest.mark.parametrize(
    "trim, ad, raises",
    [
        (0.0, 0.5, False),
        (0.0, 1.5e-12, False),  # beyond 1e-12 of max(1, |trim|)
        (0.0, 5e-13, True),
        (0.0, 1e-12, True),  # 1e-12 itself is none
        (-1e6, 5e-7, True),  # under 1e-12 of |trim| = 1e-6
        (-1e6, 5e-5, False),
    ],
)
def test_the_smallest_usable_displacement(trim, ad, raises):
    t = np.arange(40) * 0.01
    y = np.zeros(40)
    y[:5] = [1.0, 0.5, -0.2, 0.1, 0.0]
    x = trim + ad * y
    if raises:
        with pytest.raises(ScenarioError, match="^the record holds no initial displacement from"):
            analyse_free_response(t, x)
    else:
        assert analyse_free_response(t, x).initial_displacement == pytest.approx(ad, rel=1e-3)


def test_a_non_finite_record_and_a_short_record_are_refused():
    t = np.arange(40) * 0.01
    x = np.zeros(40)
    x[0] = 1.0
    x[-1] = math.nan
    with pytest.raises(ScenarioError, match="no initial displacement"):
        analyse_free_response(t, x)
    with pytest.raises(ScenarioError, match=r"^a free response needs >= 20 samples, got 19$"):
        analyse_free_response(t[:19], np.linspace(1, 0, 19))
    assert analyse_free_response(t[:20], np.r_[1.0, 0.5, -0.1, np.zeros(17)]).t_90 > 0


def test_two_zero_samples_inside_a_passage_do_not_break_its_timing():
    # -0.04, 0, 0, 0.12 inside the band: the 0 -> 0 pair is no sign change (its interpolation
    # would be 0/0); the crossings at the two zero samples (i=7 and i=8) have median 0.75 steps
    s = [1.0, 0.6, 0.2, -0.2, -0.3, -0.04, 0.0, 0.0, 0.12, 0.2] + [0.0] * 30
    t = np.arange(40) * 1.0
    f = analyse_free_response(t, np.array(s) * 4.0)
    assert f.zero_crossings[0] == pytest.approx(2.5, abs=1e-12)
    assert f.zero_crossings[1] == pytest.approx(6.5, abs=1e-12)


# --- comparison: hand-made features, hand-applied tolerances -----------------------------------

REF_ZEROS = [0.30, 0.55, 0.80, 1.06, 1.32, 1.59, 1.86]  # periods 0.50, 0.52, 0.54


def under_ref(overshoots=(0.4, 0.16, 0.064, 0.02), zeros=REF_ZEROS):
    return feat(ad=1.0, t_90=0.1, zeros=zeros, overshoots=overshoots, t_10=0.25, peak=0.4)


def rows(res):
    return [
        (c.name, c.reference, c.response, c.tolerance, c.passed, c.judged) for c in res.criteria
    ]


def test_an_underdamped_comparison_item_by_item():
    ref = under_ref()
    # first zero 0.2 s -> 0.215 (+7.5 %); P1 0.5 -> 0.59 (+18 %, inside +/-20 %);
    # P2 0.52 -> 0.695 (+34 %, outside +/-30 %); overshoots within 0.04 of the reference's,
    # the third 0.105 off; 3 significant overshoots against 2 (+/-1)
    resp = feat(
        ad=1.0,
        t_90=0.1,
        zeros=[0.315, 0.6, 0.905, 1.2, 1.6],
        overshoots=[0.43, 0.125, 0.01, 0.0],
        t_10=0.3,
        peak=0.43,
        release=0.02,
    )
    res = compare_free_responses(ref, resp)
    assert res.kind == "underdamped"
    got = rows(res)
    assert [g[0] for g in got] == [
        "time 0.9 Ad -> first zero [s]",
        "time release -> first zero [s]",
        "period P1 [s]",
        "period P2 [s]",
        "overshoot 1 amplitude",
        "overshoot 2 amplitude",
        "overshoot 3 amplitude",
        "significant overshoots (count)",
    ]
    assert got[0][1:] == (pytest.approx(0.2), pytest.approx(0.215), "+/-10 %", True, True)
    # the release timing is only reported, with its deviation: 0.30 s -> 0.295 s
    assert got[1][1:] == (pytest.approx(0.30), pytest.approx(0.295), "-1.7%", True, False)
    assert got[2][1:] == (pytest.approx(0.5), pytest.approx(0.59), "+/-20 %", True, True)
    assert got[3][1:] == (pytest.approx(0.52), pytest.approx(0.695), "+/-30 %", False, True)
    assert got[4][1:] == (0.4, 0.43, "+/-0.04 (10 % of 1st)", True, True)
    assert got[5][1:] == (0.16, 0.125, "+/-0.04 (10 % of 1st)", True, True)
    assert got[6][1:] == (0.064, 0.01, "+/-0.04 (10 % of 1st)", False, True)
    assert got[7][1:] == (3.0, 2.0, "+/-1", True, True)
    assert res.passed is False


@pytest.mark.parametrize(
    "p1, passed",
    [(0.5 * 1.19, True), (0.5 * 1.21, False), (0.5 * 0.81, True), (0.5 * 0.79, False)],
)
def test_the_first_period_is_held_to_20_percent(p1, passed):
    ref = under_ref(overshoots=(0.4, 0.2))  # 2 significant: one period judged
    resp = feat(zeros=[0.30, 0.55, 0.30 + p1], overshoots=[0.4, 0.2], peak=0.4)
    res = compare_free_responses(ref, resp)
    periods = [c for c in res.criteria if c.name.startswith("period")]
    assert [c.name for c in periods] == ["period P1 [s]"]
    assert periods[0].passed is passed and res.passed is passed


@pytest.mark.parametrize(
    "n_sig, n_periods",
    [(1, 1), (2, 1), (3, 2), (4, 2), (5, 3)],
)
def test_the_number_of_periods_judged(n_sig, n_periods):
    # one period per two significant overshoots, at least one (Fig A2A)
    over = [0.5 - 0.05 * k for k in range(n_sig)] + [0.01]
    ref = under_ref(overshoots=over)
    res = compare_free_responses(ref, under_ref(overshoots=over))
    names = [c.name for c in res.criteria if c.name.startswith("period")]
    assert names == [f"period P{n} [s]" for n in range(1, n_periods + 1)]
    assert res.passed is True


def test_missing_periods_and_overshoots_fail_and_read_none():
    ref = under_ref(zeros=[0.3, 0.55, 0.8, 1.05, 1.3])  # two periods
    resp = feat(zeros=[0.3, 0.55, 0.8], overshoots=[0.4], peak=0.4)
    res = compare_free_responses(ref, resp)
    p2 = next(c for c in res.criteria if c.name == "period P2 [s]")
    assert p2.response is None and p2.passed is False
    o2 = next(c for c in res.criteria if c.name == "overshoot 2 amplitude")
    assert o2.response is None and o2.passed is False
    # 1 significant against 3: off by 2, outside +/-1
    count = res.criteria[-1]
    assert (count.reference, count.response, count.passed) == (3.0, 1.0, False)
    # a reference with fewer periods than are owed stops at the last it has
    short = compare_free_responses(under_ref(zeros=[0.3, 0.55, 0.8]), under_ref())
    assert [c.name for c in short.criteria if c.name.startswith("period")] == ["period P1 [s]"]
    # no crossing in the response at all
    none = compare_free_responses(under_ref(), feat(overshoots=[], peak=0.0))
    first = none.criteria[0]
    assert first.response is None and first.passed is False
    assert none.criteria[1].tolerance == ""  # no deviation to state


@pytest.mark.parametrize("b, ok", [(0.4 + 0.039, True), (0.4 - 0.039, True), (0.4 + 0.041, False)])
def test_overshoot_amplitude_tolerance_is_10_percent_of_the_first(b, ok):
    # the 2nd overshoot (0.16) is held to 10 % of the FIRST (0.04), not of itself (0.016)
    ref = under_ref(overshoots=(0.4, 0.16))
    resp = under_ref(overshoots=(b, 0.16 + 0.035))
    res = compare_free_responses(ref, resp)
    o1, o2 = (c for c in res.criteria if c.name.startswith("overshoot"))
    assert o1.passed is ok and o2.passed is True


@pytest.mark.parametrize("n_resp, ok", [(1, True), (3, True), (4, False), (0, False)])
def test_the_overshoot_count_is_held_to_plus_minus_one(n_resp, ok):
    ref = under_ref(overshoots=(0.4, 0.3))
    over = [0.4, 0.3, 0.2, 0.1][:n_resp] + [0.04]
    res = compare_free_responses(ref, under_ref(overshoots=over))
    count = res.criteria[-1]
    assert count.name == "significant overshoots (count)" and count.passed is ok
    assert count.response == float(n_resp)


def test_the_first_zero_criterion_edges():
    # 0.9 Ad -> first zero 0.2 s in the reference: +/-10 % is [0.18, 0.22]
    for first, ok in ((0.219, True), (0.221, False), (0.181, True), (0.179, False)):
        resp = under_ref(zeros=[0.1 + first] + REF_ZEROS[1:])
        assert compare_free_responses(under_ref(), resp).criteria[0].passed is ok


def overdamped(t90=0.1, t10=0.5, peak=0.0, ad=2.0, release=0.0):
    return feat(ad=ad, t_90=t90, t_10=t10, peak=peak, overshoots=[], release=release)


def test_an_overdamped_comparison_item_by_item():
    ref = overdamped(peak=0.02, release=0.05)  # 1 % of Ad: still critically damped
    resp = overdamped(t90=0.12, t10=0.55, peak=0.08, ad=-2.0, release=0.06)
    res = compare_free_responses(ref, resp)
    assert res.kind == "critically damped / overdamped"
    got = rows(res)
    assert got[0] == (
        "time 0.9 Ad -> 0.1 Ad [s]",
        pytest.approx(0.4),
        pytest.approx(0.43),
        "+/-10 %",
        True,
        True,
    )
    # 0.08 of |Ad| = 2 is 4 %: inside the 5 % that makes it critically damped
    assert got[1] == (
        "response critically damped [% Ad]",
        pytest.approx(1.0),
        pytest.approx(4.0),
        "overshoot <= 5 % Ad",
        True,
        True,
    )
    # release -> 0.1 Ad: 0.45 s against 0.49 s, +8.9 %, reported only
    assert got[2] == (
        "time release -> 0.1 Ad [s]",
        pytest.approx(0.45),
        pytest.approx(0.49),
        "+8.9%",
        True,
        False,
    )
    assert res.passed is True
    worse = compare_free_responses(ref, overdamped(t90=0.1, t10=0.545, peak=0.12, ad=-2.0))
    assert [c.passed for c in worse.criteria] == [False, False, True]  # +11.25 %, 6 % overshoot
    assert worse.passed is False


def test_an_overdamped_response_without_displacement_or_10_percent():
    res = compare_free_responses(overdamped(), overdamped(t10=None, ad=0.0))
    assert res.criteria[0].response is None and res.criteria[0].passed is False
    assert res.criteria[1].response is None
    assert res.criteria[2].tolerance == ""


def test_relative_and_info_criteria_by_hand():
    # a negative reference is held to a band of its magnitude
    assert cd._relative("x", -2.0, -2.15, 0.1).passed is True
    assert cd._relative("x", -2.0, -2.25, 0.1).passed is False
    assert cd._relative("x", 2.0, None, 0.1).passed is False
    assert cd._relative("x", None, 2.0, 0.1).passed is False
    assert cd._relative("x", 2.0, 2.0, 0.25).tolerance == "+/-25 %"
    assert cd._relative("x", 2.0, 2.0, 0.6).tolerance == "+/-60 %"  # P5's
    # "within": a deviation of exactly the tolerance passes (binary-exact numbers)
    assert cd._relative("x", 0.5, 0.625, 0.25).passed is True
    assert cd._info("x", -0.5, -0.56).tolerance == "-12.0%"  # (-0.56 + 0.5) / 0.5
    assert cd._info("x", 0.5, 0.56).tolerance == "+12.0%"
    assert cd._info("x", 0.0, 0.56).tolerance == ""
    assert cd._info("x", 0.5, None).tolerance == ""
    info = cd._info("x", None, 0.5)
    assert (info.tolerance, info.passed, info.judged) == ("", True, False)


# --- report: JSON and table --------------------------------------------------------------------


def test_json_and_table_report_the_items_and_verdicts():
    res = ComparisonResult("underdamped")
    res.criteria.append(Criterion("period P1 [s]", 0.5, 0.61, "+/-20 %", False))
    res.criteria.append(Criterion("time release -> first zero [s]", 0.3, None, "", True, False))
    res.criteria.append(Criterion("significant overshoots (count)", 3, 2.0, "+/-1", True))
    doc = res.to_json()
    assert doc == {
        "passed": False,
        "kind": "underdamped",
        "criteria": [
            {
                "name": "period P1 [s]",
                "reference": 0.5,
                "response": 0.61,
                "tolerance": "+/-20 %",
                "passed": False,
                "judged": True,
            },
            {
                "name": "time release -> first zero [s]",
                "reference": 0.3,
                "response": None,
                "tolerance": "",
                "passed": True,
                "judged": False,
            },
            {
                "name": "significant overshoots (count)",
                "reference": 3.0,
                "response": 2.0,
                "tolerance": "+/-1",
                "passed": True,
                "judged": True,
            },
        ],
    }
    assert type(doc["criteria"][2]["reference"]) is float
    lines = res.table().splitlines()
    head = "criterion".ljust(34) + " " + "reference".rjust(11) + " " + "response".rjust(11)
    assert lines[0] == head + " " + "tolerance".rjust(22) + "  result"
    row = "period P1 [s]".ljust(34) + " " + "0.5".rjust(11) + " " + "0.61".rjust(11) + " "
    assert lines[1] == row + "+/-20 %".rjust(22) + "  FAIL"
    assert lines[2].endswith("None".rjust(11) + " " + "".rjust(22) + "  info")
    # an int reference is printed as it is, a float to 4 significant digits
    assert lines[3] == (
        "significant overshoots (count)".ljust(34) + " " + "3".rjust(11) + " " + "2".rjust(11)
        + " " + "+/-1".rjust(22) + "  PASS"
    )  # fmt: skip
    assert lines[4] == "overall (underdamped): FAIL"
    assert len(lines) == 5
    res.criteria[0].passed = True
    assert res.passed is True and res.table().splitlines()[-1] == "overall (underdamped): PASS"
    # floats to 4 significant digits in an 11-wide column
    one = ComparisonResult("k", [Criterion("a", 0.123456, 12345.6, "", True)]).table()
    assert "     0.1235   1.235e+04" in one


def test_a_result_with_nothing_judged_does_not_pass():
    res = ComparisonResult("k", [Criterion("info", 1.0, 1.0, "", True, judged=False)])
    assert res.passed is False and ComparisonResult("k").passed is False
    assert res.to_json()["passed"] is False
    assert res.table().splitlines()[-1] == "overall (k): FAIL"
    assert Criterion("a", None, None, "", 1).as_dict()["passed"] is True
    assert Criterion("a", None, None, "", True, judged=0).as_dict()["judged"] is False


# --- CSV reading --------------------------------------------------------------------------------


def write(path, text):
    path.write_text(text)
    return path


def body(n=25, start=0.0):
    return "".join(f"{start + 0.01 * k!r},{1.0 - 0.04 * k!r}\n" for k in range(n))


def test_a_csv_with_extra_columns_blank_rows_and_padded_header(tmp_path):
    text = " position , t ,note\n" + "".join(
        f"{1.0 - 0.04 * k},{0.01 * k},x\n" + ("\n , ,\n" if k == 3 else "") for k in range(25)
    )
    t, x = read_response_csv(write(tmp_path / "a.csv", text))
    assert t.size == 25 and x.size == 25
    assert t[4] == pytest.approx(0.04) and x[4] == pytest.approx(0.84)


def test_csv_sample_count_and_time_order(tmp_path):
    p = write(tmp_path / "a.csv", "t,position\n" + body(19))
    with pytest.raises(ScenarioError) as e:
        read_response_csv(p)
    assert str(e.value) == f"{str(p)!r} has 19 samples; a free response needs >= 20"
    assert read_response_csv(write(tmp_path / "b.csv", "t,position\n" + body(20)))[0].size == 20
    lines = body(25).splitlines()
    lines[6] = lines[5]  # t repeats at the 7th data row: file row 8
    p = write(tmp_path / "c.csv", "t,position\n" + "\n".join(lines) + "\n")
    with pytest.raises(ScenarioError) as e:
        read_response_csv(p)
    assert str(e.value) == (
        f"{str(p)!r}: time is not strictly increasing at row 8 (t=0.05 then 0.05)"
    )


def test_csv_structure_errors_name_the_file_and_the_problem(tmp_path):
    p = write(tmp_path / "empty.csv", "")
    with pytest.raises(ScenarioError) as e:
        read_response_csv(p)
    assert str(e.value) == f"{str(p)!r} is empty"
    p = write(tmp_path / "m.csv", "time, position\n" + body())
    with pytest.raises(ScenarioError) as e:
        read_response_csv(p)
    assert str(e.value) == f"{str(p)!r} lacks column(s) ['t']; header is ['time', 'position']"
    long = ",".join(f"column_{k}" for k in range(30))
    p = write(tmp_path / "long.csv", long + "\n" + body())
    with pytest.raises(ScenarioError) as e:
        read_response_csv(p)
    head = repr(long.split(","))
    assert str(e.value) == (
        f"{str(p)!r} lacks column(s) ['t', 'position']; header is {head[:120]}..."
    )
    p = write(tmp_path / "short.csv", "t,position\n0.0\n")
    with pytest.raises(ScenarioError) as e:
        read_response_csv(p)
    assert str(e.value) == f"{str(p)!r} row 2: t/position not numeric: ['0.0']"
    p = write(tmp_path / "wide.csv", "t,position\n0.0," + "y" * 200 + "\n")
    with pytest.raises(ScenarioError) as e:
        read_response_csv(p)
    shown = repr(["0.0", "y" * 200])[:120]
    assert str(e.value) == f"{str(p)!r} row 2: t/position not numeric: {shown}..."
    p = write(tmp_path / "inf.csv", "t,position\n" + body(5) + "0.05,inf\n" + body(20, 1.0))
    with pytest.raises(ScenarioError) as e:
        read_response_csv(p)
    assert str(e.value) == f"{str(p)!r} row 7: non-finite value t=0.05, position=inf"
    p = write(tmp_path / "tnan.csv", "t,position\nnan,1.0\n" + body(20, 1.0))
    with pytest.raises(ScenarioError, match=r"row 2: non-finite value t=nan, position=1.0$"):
        read_response_csv(p)


def test_csv_file_system_errors(tmp_path, monkeypatch):
    missing = tmp_path / "no.csv"
    with pytest.raises(ScenarioError) as e:
        read_response_csv(missing)
    assert str(e.value) == f"{str(missing)!r} does not exist"
    with pytest.raises(ScenarioError) as e:
        read_response_csv(str(tmp_path))
    assert str(e.value) == f"{str(tmp_path)!r} is a directory, not a CSV file"
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(ScenarioError) as e:
        read_response_csv(fifo)
    assert str(e.value) == f"{str(fifo)!r} is not a regular file"
    p = tmp_path / "bin.csv"
    p.write_bytes(b"t,position\n0,\xe9\n")
    with pytest.raises(ScenarioError) as e:
        read_response_csv(p)
    assert str(e.value) == (
        f"{str(p)!r} is not UTF-8 text (it holds the byte 0xe9): expected a t,position CSV"
    )
    p = write(tmp_path / "huge.csv", "t,position\n0," + "1" * 200_000 + "\n")
    with pytest.raises(ScenarioError) as e:
        read_response_csv(p)
    assert str(e.value).startswith(f"{str(p)!r} is not a readable CSV: field larger than")
    ok = write(tmp_path / "ok.csv", "t,position\n" + body())

    def denied(*a, **k):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(type(ok), "open", denied)
    with pytest.raises(ScenarioError) as e:
        read_response_csv(ok)
    assert str(e.value) == f"cannot read {str(ok)!r}: Permission denied"

    def bare(*a, **k):
        raise OSError("disk gone")

    monkeypatch.setattr(type(ok), "open", bare)
    with pytest.raises(ScenarioError) as e:
        read_response_csv(ok)
    assert str(e.value) == f"cannot read {str(ok)!r}: disk gone"


def test_passages_ending_on_the_next_sample_and_on_the_records_end():
    # s: 1, 0.5, -0.2 (passage 1 between samples 1 and 2), 0.5 at once (passage 2 between 2
    # and 3: not part of passage 1), ... 0.08, 0.0, -0.1 (passage 3: both sign changes meet
    # at the zero sample 7), ..., -0.1, 0.1 (passage 4 between the last two samples)
    s = [1.0, 0.5, -0.2, 0.5, 0.3, 0.2, 0.08, 0.0, -0.1, -0.15, -0.1, -0.06]
    s += [0.0] * 6 + [-0.1, 0.1]
    t = 2.0 + 0.5 * np.arange(20)
    f = analyse_free_response(t, np.array(s))
    assert f.trim == 0.0 and f.release_time == 2.0
    assert f.t_90 == pytest.approx(2.0 + 0.5 * 0.2, abs=1e-12)  # 0.1 of the 0.5 drop
    assert f.t_10 == pytest.approx(4.5 + 0.5 * 0.1 / 0.12, abs=1e-12)  # 0.2 -> 0.08
    z = [2.5 + 0.5 * 0.5 / 0.7, 3.0 + 0.5 * 0.2 / 0.7, 5.5, 11.0 + 0.25]
    assert f.zero_crossings == pytest.approx(z, abs=1e-12)
    # the half cycles between the passages' last sign changes, the last one the final sample
    assert f.overshoots == pytest.approx([0.2, 0.5, 0.15, 0.1], abs=1e-12)


def test_a_passage_that_touches_zero_inside_the_band():
    # 0.3, 0.01, 0.0, 0.02, -0.1: three sign changes (0.01 -> 0 and 0 -> 0.02 at the zero
    # sample 2, then 0.02 -> -0.1 at 3 + 0.02/0.12): the median is the zero sample
    s = [1.0, 0.3, 0.01, 0.0, 0.02, -0.1, -0.2] + [0.0] * 13
    f = analyse_free_response(np.arange(20.0), np.array(s))
    assert f.zero_crossings[0] == pytest.approx(3.0, abs=1e-12)


def test_a_drop_to_10_percent_in_one_sample_and_a_record_that_never_gets_there():
    s = [1.0, 0.05, -0.08, 0.02] + [0.0] * 16
    f = analyse_free_response(np.arange(20.0), np.array(s))
    # 0.9 and 0.1 both between samples 0 and 1: 0.1/0.95 and 0.9/0.95 of the step
    assert f.t_90 == pytest.approx(0.1 / 0.95, abs=1e-12)
    assert f.t_10 == pytest.approx(0.9 / 0.95, abs=1e-12)
    # +/-0.3 to the end (its last two average to the trim): never within 10 % of A_d
    never = analyse_free_response(np.arange(20.0), np.array([1.0, 0.6] + [0.3, -0.3] * 9))
    assert never.t_10 is None and never.time_90_to_10 is None
    assert never.release_to_10 is None


def test_a_record_that_first_comes_back_to_90_percent_at_its_last_sample():
    # 0.95 A_d, then 5 A_d, until the last sample swings to -5 (the last two average to the
    # trim): only that sample is at or below 0.9 A_d, and t_90 lies between the last two
    s = [0.95, 1.0] + [0.95] * 8 + [5.0] * 9 + [-5.0]
    f = analyse_free_response(np.arange(20.0), np.array(s))
    assert f.t_90 == pytest.approx(18.0 + 4.1 / 10.0, abs=1e-12)


def test_an_overshoot_off_by_exactly_10_percent_of_the_first_passes():
    # binary-exact: the first overshoot 0.625, 10 % of it 0.0625; 0.6875 is exactly that off
    ref = under_ref(overshoots=(0.625, 0.3))
    res = compare_free_responses(ref, under_ref(overshoots=(0.6875, 0.3)))
    assert crit_named(res, "overshoot 1 amplitude").passed is True


def crit_named(res, name):
    return next(c for c in res.criteria if c.name == name)


def test_a_byte_order_mark_is_allowed(tmp_path):
    p = tmp_path / "bom.csv"
    p.write_bytes(b"\xef\xbb\xbft,position\n" + body().encode())
    t, x = read_response_csv(p)
    assert t.size == 25 and x[1] == pytest.approx(0.96)


@pytest.mark.parametrize("n, shown_whole", [(116, True), (117, False)])
def test_a_header_or_row_is_shown_whole_up_to_120_characters(tmp_path, n, shown_whole):
    name = "x" * n  # repr(['x' * n]) is n + 4 characters
    p = write(tmp_path / "h.csv", name + "\n" + body())
    with pytest.raises(ScenarioError) as e:
        read_response_csv(p)
    whole = repr([name])
    shown = whole if shown_whole else whole[:120] + "..."
    assert str(e.value) == f"{str(p)!r} lacks column(s) ['t', 'position']; header is {shown}"
    p = write(tmp_path / "r.csv", "t,position\n" + name + "\n")
    with pytest.raises(ScenarioError) as e:
        read_response_csv(p)
    assert str(e.value) == f"{str(p)!r} row 2: t/position not numeric: {shown}"
