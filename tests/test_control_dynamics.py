"""Part 60 control-dynamics checker on synthetic free responses (analytic 2nd-order systems)."""

import json
import math

import numpy as np
import pytest

from ffstwin.cli import main
from ffstwin.errors import ScenarioError
from ffstwin.qtg.control_dynamics import (
    analyse_free_response,
    compare_free_responses,
    read_response_csv,
)


def free(zeta, wn, ad=1.0, trim=0.2, t_end=4.0, dt=1e-3, hold=0.1):
    """Release from ad at t=hold of x'' + 2 zeta wn x' + wn^2 x = 0 about trim."""
    t = np.arange(0, t_end, dt)
    tau = np.clip(t - hold, 0, None)
    if zeta < 1:
        wd = wn * math.sqrt(1 - zeta**2)
        y = np.exp(-zeta * wn * tau) * (
            np.cos(wd * tau) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * tau)
        )
    elif zeta == 1:
        y = np.exp(-wn * tau) * (1 + wn * tau)
    else:
        s1 = -wn * (zeta - math.sqrt(zeta**2 - 1))
        s2 = -wn * (zeta + math.sqrt(zeta**2 - 1))
        y = (s2 * np.exp(s1 * tau) - s1 * np.exp(s2 * tau)) / (s2 - s1)
    return t, trim + ad * y


def test_an_independently_integrated_response_passes():
    """The same release integrated by scipy's Radau (not the closed form), sampled at 1 kHz with
    0.2 % of A_d of seeded measurement noise, against the analytic response: it passes, and its
    first period is the analytic one to 0.5 % (the noise moves a zero crossing by ~0.1 ms of a
    0.5 s period) - far inside the +/-10 % tolerance, so the checker is not merely lenient."""
    from scipy.integrate import solve_ivp

    zeta, wn, hold, ad, trim = 0.15, 2 * math.pi * 2, 0.1, 1.0, 0.2
    t = np.arange(0, 4.0, 1e-3)
    sol = solve_ivp(lambda _, y: [y[1], -2 * zeta * wn * y[1] - wn * wn * y[0]],
                    (hold, 4.0), [ad, 0.0], method="Radau", t_eval=t[t >= hold],
                    rtol=1e-10, atol=1e-12)  # fmt: skip
    x = np.concatenate([np.full(int((t < hold).sum()), ad), sol.y[0]]) + trim
    x += 0.002 * ad * np.random.default_rng(7).standard_normal(t.size)
    ref = analyse_free_response(*free(zeta, wn))
    res = compare_free_responses(ref, analyse_free_response(t, x))
    assert res.kind == "underdamped" and res.passed, [c for c in res.criteria if not c.passed]
    period = next(c for c in res.criteria if c.name == "period P1 [s]")
    assert period.response == pytest.approx(period.reference, rel=5e-3)
    names = [c.name for c in res.criteria]
    assert "significant overshoots (count)" in names


def test_features_match_theory():
    z, wn = 0.15, 2 * math.pi * 2
    f = analyse_free_response(*free(z, wn))
    wd = wn * math.sqrt(1 - z * z)
    assert f.periods[0] == pytest.approx(2 * math.pi / wd, rel=1e-3)
    assert f.overshoots[0] == pytest.approx(math.exp(-z * math.pi / math.sqrt(1 - z * z)), rel=2e-3)
    # the trim is the mean of the last 10 % of the record, where the ring is down to ~1e-4
    assert f.initial_displacement == pytest.approx(1.0, rel=1e-3) and f.trim == pytest.approx(
        0.2, abs=1e-3
    )


@pytest.mark.parametrize(
    "change, should_pass",
    [
        (dict(wn=2 * math.pi * 2 * 1.05), True),  # 5 % shorter period: inside +/-10 %
        (dict(wn=2 * math.pi * 2 * 1.25), False),  # 25 % shorter period: first zero out of +/-10 %
        (dict(zeta=0.25), False),  # smaller overshoots: amplitude and count off
        (dict(zeta=0.05), False),  # many more overshoots
    ],
)
def test_shifted_responses(change, should_pass):
    base = dict(zeta=0.15, wn=2 * math.pi * 2)
    ref = analyse_free_response(*free(**base))
    resp = analyse_free_response(*free(**{**base, **change}))
    assert compare_free_responses(ref, resp).passed is should_pass


def test_overdamped_uses_90_to_10_time():
    ref = analyse_free_response(*free(1.5, 2 * math.pi))
    assert not ref.underdamped
    ok = compare_free_responses(ref, analyse_free_response(*free(1.5, 2 * math.pi * 1.05)))
    bad = compare_free_responses(ref, analyse_free_response(*free(1.5, 2 * math.pi * 1.3)))
    assert ok.kind.startswith("critically") and ok.passed and not bad.passed


def _write(path, t, x, header="t,position"):
    path.write_text(
        header
        + "\n"
        + "\n".join(f"{float(a)!r},{float(b)!r}" for a, b in zip(t, x, strict=True))
        + "\n"
    )
    return path


def test_cli_table_json_and_exit_code(tmp_path, capsys):
    ref = _write(tmp_path / "ref.csv", *free(0.15, 2 * math.pi * 2))
    good = _write(tmp_path / "good.csv", *free(0.15, 2 * math.pi * 2 * 1.03))
    bad = _write(tmp_path / "bad.csv", *free(0.15, 2 * math.pi * 2 * 1.4))
    assert (
        main(
            [
                "qtg",
                "control-dynamics",
                "--reference",
                str(ref),
                "--response",
                str(good),
                "--json",
                str(tmp_path / "r.json"),
            ]
        )
        == 0
    )
    assert "overall (underdamped): PASS" in capsys.readouterr().out
    assert json.loads((tmp_path / "r.json").read_text())["passed"] is True
    assert main(["qtg", "control-dynamics", "--reference", str(ref), "--response", str(bad)]) == 1
    assert "FAIL" in capsys.readouterr().out


def test_bad_files_are_clear_errors(tmp_path, capsys):
    t, x = free(0.15, 2 * math.pi * 2)
    with pytest.raises(ScenarioError, match="lacks column"):
        read_response_csv(_write(tmp_path / "a.csv", t, x, header="time,position"))
    rows = np.column_stack([t, x])
    rows[[10, 11]] = rows[[11, 10]]
    with pytest.raises(ScenarioError, match="not strictly increasing at row"):
        read_response_csv(_write(tmp_path / "b.csv", rows[:, 0], rows[:, 1]))
    x2 = x.copy()
    x2[50] = math.nan
    with pytest.raises(ScenarioError, match="row 52: non-finite"):
        read_response_csv(_write(tmp_path / "c.csv", t, x2))
    with pytest.raises(ScenarioError, match="needs >= 20"):
        read_response_csv(_write(tmp_path / "d.csv", t[:5], x[:5]))
    (tmp_path / "e.csv").write_text("t,position\n0,1\nfoo,2\n")
    with pytest.raises(ScenarioError, match="row 3: t/position not numeric"):
        read_response_csv(tmp_path / "e.csv")
    with pytest.raises(ScenarioError, match="no initial displacement"):
        analyse_free_response(t, np.full_like(t, 0.3))
    assert (
        main(
            [
                "qtg",
                "control-dynamics",
                "--reference",
                str(tmp_path / "missing.csv"),
                "--response",
                str(tmp_path / "e.csv"),
            ]
        )
        == 2
    )
    assert "does not exist" in capsys.readouterr().err


def test_files_that_are_not_utf8_csv_text(tmp_path):
    t, x = free(0.15, 2 * math.pi * 2)
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + _write(tmp_path / "plain.csv", t, x).read_bytes())
    assert np.array_equal(read_response_csv(bom)[1], x)  # a spreadsheet's byte-order mark is fine
    (tmp_path / "bin.csv").write_bytes(b"t,position\n\x00\xff\xfe\n")
    with pytest.raises(ScenarioError, match=r"is not UTF-8 text \(it holds the byte 0xff\)"):
        read_response_csv(tmp_path / "bin.csv")
    with pytest.raises(ScenarioError, match="is a directory, not a CSV file"):
        read_response_csv(tmp_path)


def test_an_exact_response_with_measurement_noise_passes():
    # issue 9: 0.25 % of A_d white noise on an exact underdamped response; the crossings are
    # passages through the +/-5 % residual band, so the noise adds none (it made 40)
    z, wn = 0.15, 2 * math.pi * 2
    t, x = free(z, wn)
    noisy = x + 0.0025 * np.random.default_rng(5).standard_normal(x.size)
    ref, resp = analyse_free_response(t, x), analyse_free_response(t, noisy)
    res = compare_free_responses(ref, resp)
    assert res.passed, res.table()
    assert len(resp.zero_crossings) == len(ref.zero_crossings)
    # timed within 2 ms of the noise-free crossings (the first within 0.5 ms: its slope is
    # ~10 A_d/s; the sixth's, 5 half cycles decayed, is ~10x less steep)
    np.testing.assert_allclose(resp.zero_crossings, ref.zero_crossings, atol=2e-3)
    assert abs(resp.zero_crossings[0] - ref.zero_crossings[0]) < 5e-4


def test_a_critically_damped_reference_needs_a_critically_damped_response():
    # Part 60: against a critically damped reference the simulator must be critically damped
    # too; an 8 % overshoot with the right 0.9 -> 0.1 time still fails, on that criterion alone
    ref = analyse_free_response(*free(0.75, 15.5))
    same = analyse_free_response(*free(0.75, 15.5))
    assert ref.critically_damped and compare_free_responses(ref, same).passed
    # zeta 0.63 overshoots 7.7 %; its wn chosen so 0.9 -> 0.1 A_d matches within 10 %
    under = analyse_free_response(*free(0.63, 13.6))
    res = compare_free_responses(ref, under)
    failed = [c.name for c in res.criteria if c.judged and not c.passed]
    assert failed == ["response critically damped [% Ad]"], res.table()
    # the timings from the release are reported, not judged
    info = [c for c in res.criteria if not c.judged]
    assert [c.name for c in info] == ["time release -> 0.1 Ad [s]"] and "info" in res.table()
