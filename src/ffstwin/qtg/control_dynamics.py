"""Part 60 control-dynamics check (14 CFR Part 60, Appendix A, Attachment 2, Figs A2A/A2B):
a free response of a control compared with reference (airplane or model) data.

A free response starts at the release from an initial displacement A_d and settles on
the trim position x_f (the mean of the last 10 % of the record). Criteria:

* underdamped reference (an overshoot beyond 5 % of A_d): time from 0.9 A_d to the first
  zero crossing within +/-10 %; each period P_n (between alternate zero crossings) within
  +/-10 (n+1) % (P1 +/-20 %, P2 +/-30 %, ...); the amplitude of every significant overshoot
  (> 5 % of A_d) within +/-10 % of the reference's first overshoot amplitude; the number of
  significant overshoots within +/-1;
* critically damped / overdamped: time from 0.9 A_d to 0.1 A_d within +/-10 %, and the
  response must be critically damped or overdamped as well (no overshoot beyond 5 % of A_d).

Both timings are also reported from the release (the largest displacement), not judged: a
response that leaves 1.0 A_d later reads +12 % from the release where it passes from 0.9 A_d.

Measurement noise: a zero crossing is a passage through the residual band (+/-5 % of A_d, the
band an overshoot must leave to count), timed at the median of the sign changes inside it, so
the noise of a recorded response does not add crossings (0.25 % noise on an exact response
made 40 spurious ones).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ffstwin.errors import ScenarioError

__all__ = [
    "FreeResponse",
    "analyse_free_response",
    "compare_free_responses",
    "read_response_csv",
    "MIN_SAMPLES",
    "SIGNIFICANT",
]

MIN_SAMPLES = 20
SIGNIFICANT = 0.05  # an overshoot counts beyond 5 % of A_d; also the residual band


@dataclass
class FreeResponse:
    """Features of one free response (times in s, amplitudes in the position's unit)."""

    release_time: float
    initial_displacement: float  # A_d, signed
    trim: float
    t_90: float
    zero_crossings: list[float]
    overshoots: list[float]  # |amplitude| of each half cycle after the first zero crossing
    t_10: float | None
    peak_overshoot: float = 0.0  # the largest excursion past the trim, opposite to A_d

    @property
    def significant_overshoots(self) -> list[float]:
        return [a for a in self.overshoots if a > SIGNIFICANT * abs(self.initial_displacement)]

    @property
    def underdamped(self) -> bool:
        return len(self.significant_overshoots) > 0

    @property
    def time_to_first_zero(self) -> float | None:
        return self.zero_crossings[0] - self.t_90 if self.zero_crossings else None

    @property
    def periods(self) -> list[float]:
        z = self.zero_crossings
        return [z[k + 2] - z[k] for k in range(0, len(z) - 2, 2)]

    @property
    def time_90_to_10(self) -> float | None:
        return None if self.t_10 is None else self.t_10 - self.t_90

    @property
    def release_to_first_zero(self) -> float | None:
        return self.zero_crossings[0] - self.release_time if self.zero_crossings else None

    @property
    def release_to_10(self) -> float | None:
        return None if self.t_10 is None else self.t_10 - self.release_time

    @property
    def critically_damped(self) -> bool:
        """No overshoot beyond 5 % of A_d (critically damped or overdamped)."""
        return self.peak_overshoot <= SIGNIFICANT * abs(self.initial_displacement)


def read_response_csv(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read ``t,position`` columns of a UTF-8 CSV (header required, other columns ignored).

    Raises:
        ScenarioError: missing or unreadable file, not a regular file, not UTF-8 text (a BOM
            is allowed) or not CSV, missing columns, a non-numeric or non-finite value (row named),
            unsorted or repeated times, fewer than ``MIN_SAMPLES`` samples.
    """
    path = Path(path)
    name = repr(str(path))
    if not path.exists():
        raise ScenarioError(f"{name} does not exist")
    if not path.is_file():
        raise ScenarioError(
            f"{name} is a directory, not a CSV file"
            if path.is_dir()
            else f"{name} is not a regular file"
        )
    try:
        with path.open(newline="", encoding="utf-8-sig") as f:
            t, x = _read_columns(csv.reader(f), name)
    except UnicodeDecodeError as exc:
        raise ScenarioError(
            f"{name} is not UTF-8 text (it holds the byte 0x{exc.object[exc.start]:02x}): "
            f"expected a t,position CSV"
        ) from None
    except csv.Error as exc:
        raise ScenarioError(f"{name} is not a readable CSV: {exc}") from None
    except OSError as exc:
        raise ScenarioError(f"cannot read {name}: {exc.strerror or exc}") from None
    if len(t) < MIN_SAMPLES:
        raise ScenarioError(f"{name} has {len(t)} samples; a free response needs >= {MIN_SAMPLES}")
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        raise ScenarioError(
            f"{name}: time is not strictly increasing at row {bad[0] + 3} "
            f"(t={t[bad[0]]} then {t[bad[0] + 1]})"
        )
    return t, x


def _read_columns(reader, name: str) -> tuple[np.ndarray, np.ndarray]:
    """The t and position columns of a CSV reader's rows (``name`` for the messages)."""
    try:
        header = [h.strip() for h in next(reader)]
    except StopIteration:
        raise ScenarioError(f"{name} is empty") from None
    missing = [c for c in ("t", "position") if c not in header]
    if missing:
        shown = header if len(repr(header)) <= 120 else f"{repr(header)[:120]}..."
        raise ScenarioError(f"{name} lacks column(s) {missing}; header is {shown}")
    it, ip = header.index("t"), header.index("position")
    t, x = [], []
    for row_no, row in enumerate(reader, start=2):
        if not row or all(not c.strip() for c in row):
            continue
        try:
            tv, xv = float(row[it]), float(row[ip])
        except (ValueError, IndexError):
            shown = row if len(repr(row)) <= 120 else f"{repr(row)[:120]}..."
            raise ScenarioError(f"{name} row {row_no}: t/position not numeric: {shown}") from None
        if not (math.isfinite(tv) and math.isfinite(xv)):
            raise ScenarioError(f"{name} row {row_no}: non-finite value t={tv}, position={xv}")
        t.append(tv)
        x.append(xv)
    return np.array(t), np.array(x)


def _crossing(t, y, i):
    """Linear-interpolated time where y changes sign between samples i and i+1."""
    return float(t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i]))


def analyse_free_response(t: np.ndarray, x: np.ndarray) -> FreeResponse:
    """Extract the Attachment 2 features of a free response.

    Raises:
        ScenarioError: no usable displacement, or the response never reaches 0.9 A_d.
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    n = len(t)
    if n < MIN_SAMPLES:
        raise ScenarioError(f"a free response needs >= {MIN_SAMPLES} samples, got {n}")
    trim = float(np.mean(x[-max(2, n // 10) :]))
    y = x - trim
    k0 = int(np.argmax(np.abs(y[: max(2, n // 2)])))
    ad = float(y[k0])
    if abs(ad) <= 1e-12 * max(1.0, abs(trim)) or not np.isfinite(ad):
        raise ScenarioError("the record holds no initial displacement from its final (trim) value")
    s = y[k0:] / ad  # normalised, starts at 1
    ts = t[k0:]
    k90 = np.flatnonzero(s <= 0.9)
    if k90.size == 0:
        raise ScenarioError(
            "the response never comes back to 0.9 A_d: not a free response (record too short?)"
        )
    i = k90[0]
    t90 = (
        float(ts[i - 1] + (0.9 - s[i - 1]) * (ts[i] - ts[i - 1]) / (s[i] - s[i - 1]))
        if i > 0
        else float(ts[0])
    )
    k10 = np.flatnonzero(np.abs(s) <= 0.1)
    t10 = None
    if k10.size:
        j = k10[0]
        t10 = (
            float(
                ts[j - 1]
                + (0.1 - abs(s[j - 1])) * (ts[j] - ts[j - 1]) / (abs(s[j]) - abs(s[j - 1]))
            )
            if j > 0
            else float(ts[0])
        )
    zeros, bounds = _band_crossings(ts, s, SIGNIFICANT)
    overs = []
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        overs.append(float(np.max(np.abs(s[a + 1 : b + 1])) * abs(ad)))
    return FreeResponse(
        release_time=float(t[k0]),
        initial_displacement=ad,
        trim=trim,
        t_90=t90,
        zero_crossings=zeros,
        overshoots=overs,
        t_10=t10,
        peak_overshoot=float(max(0.0, -np.min(s)) * abs(ad)),
    )


def _band_crossings(t, s, band):
    """Zero crossings of the normalised response ``s`` (starting at +1) as passages through
    [-band, band]: each timed at the median of the sign changes inside the passage. Returns
    (times, sample indices bounding the half cycles: each passage's last sign change, then the
    record's end)."""
    times, bounds = [], []
    side = 1.0
    last_out = 0  # the last sample on the present side, beyond the band
    for i in range(len(s)):
        if side * s[i] >= band:
            last_out = i
        elif side * s[i] <= -band:
            w = slice(last_out, i + 1)
            changes = np.flatnonzero(np.sign(s[w][:-1]) * np.sign(s[w][1:]) <= 0) + last_out
            changes = [k for k in changes if s[k] != s[k + 1]]
            times.append(float(np.median([_crossing(t, s, k) for k in changes])))
            bounds.append(int(changes[-1]))
            side = -side
            last_out = i
    return times, bounds + [len(s) - 1]


@dataclass
class Criterion:
    name: str
    reference: float | None
    response: float | None
    tolerance: str
    passed: bool
    judged: bool = True  # False: reported only

    def as_dict(self) -> dict:
        return {
            "name": self.name,
            "reference": None if self.reference is None else float(self.reference),
            "response": None if self.response is None else float(self.response),
            "tolerance": self.tolerance,
            "passed": bool(self.passed),
            "judged": bool(self.judged),
        }


@dataclass
class ComparisonResult:
    kind: str
    criteria: list[Criterion] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        judged = [c for c in self.criteria if c.judged]
        return bool(judged) and all(c.passed for c in judged)

    def to_json(self) -> dict:
        return {
            "passed": self.passed,
            "kind": self.kind,
            "criteria": [c.as_dict() for c in self.criteria],
        }

    def table(self) -> str:
        lines = [
            f"{'criterion':34s} {'reference':>11s} {'response':>11s} {'tolerance':>22s}  result"
        ]
        for c in self.criteria:

            def fmt(v):
                return f"{v:11.4g}" if isinstance(v, float) else f"{str(v):>11s}"

            lines.append(
                f"{c.name:34s} {fmt(c.reference)} {fmt(c.response)} {c.tolerance:>22s}  "
                f"{('PASS' if c.passed else 'FAIL') if c.judged else 'info'}"
            )
        lines.append(f"overall ({self.kind}): {'PASS' if self.passed else 'FAIL'}")
        return "\n".join(lines)


def _relative(name, ref, resp, tol):
    ok = ref is not None and resp is not None and abs(resp - ref) <= tol * abs(ref)
    return Criterion(name, ref, resp, f"+/-{tol * 100:.0f} %", bool(ok))


def _info(name, ref, resp):
    """A timing reported beside the judged ones, with its deviation: not a verdict."""
    dev = "" if ref is None or resp is None or ref == 0 else f"{(resp - ref) / abs(ref):+.1%}"
    return Criterion(name, ref, resp, dev, True, judged=False)


def compare_free_responses(reference: FreeResponse, response: FreeResponse) -> ComparisonResult:
    """Apply the Attachment 2 tolerances to ``response`` against ``reference``."""
    if not reference.underdamped:
        res = ComparisonResult("critically damped / overdamped")
        res.criteria.append(
            _relative(
                "time 0.9 Ad -> 0.1 Ad [s]", reference.time_90_to_10, response.time_90_to_10, 0.10
            )
        )
        ad = abs(response.initial_displacement)
        res.criteria.append(
            Criterion(
                "response critically damped [% Ad]",
                100 * reference.peak_overshoot / abs(reference.initial_displacement),
                100 * response.peak_overshoot / ad if ad else None,
                "overshoot <= 5 % Ad",
                response.critically_damped,
            )
        )
        res.criteria.append(
            _info("time release -> 0.1 Ad [s]", reference.release_to_10, response.release_to_10)
        )
        return res
    res = ComparisonResult("underdamped")
    res.criteria.append(
        _relative(
            "time 0.9 Ad -> first zero [s]",
            reference.time_to_first_zero,
            response.time_to_first_zero,
            0.10,
        )
    )
    res.criteria.append(
        _info(
            "time release -> first zero [s]",
            reference.release_to_first_zero,
            response.release_to_first_zero,
        )
    )
    n_sig = len(reference.significant_overshoots)
    ref_p, resp_p = reference.periods, response.periods
    for n in range(1, max(1, (n_sig + 1) // 2) + 1):
        a = ref_p[n - 1] if n - 1 < len(ref_p) else None
        b = resp_p[n - 1] if n - 1 < len(resp_p) else None
        if a is None:
            break
        res.criteria.append(_relative(f"period P{n} [s]", a, b, 0.10 * (n + 1)))
    first = reference.significant_overshoots[0]
    for n, a in enumerate(reference.significant_overshoots, start=1):
        b = response.overshoots[n - 1] if n - 1 < len(response.overshoots) else None
        ok = b is not None and abs(b - a) <= 0.10 * first
        res.criteria.append(
            Criterion(
                f"overshoot {n} amplitude", a, b, f"+/-{0.1 * first:.3g} (10 % of 1st)", bool(ok)
            )
        )
    n_resp = len(response.significant_overshoots)
    res.criteria.append(
        Criterion(
            "significant overshoots (count)",
            float(n_sig),
            float(n_resp),
            "+/-1",
            abs(n_resp - n_sig) <= 1,
        )
    )
    return res
