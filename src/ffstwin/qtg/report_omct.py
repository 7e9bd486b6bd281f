"""The QTG report's OMCT section (ICAO 9625 Attachment F, :mod:`ffstwin.qtg.omct`), judged.

ICAO's fidelity boundaries for the OMCT (Hosman & Advani) are not in our material, so the
report does not claim them. What it judges is that the chain is what it says it is:

* **the cueing algorithm alone equals its filters' analytic response**: every response at every
  frequency within 0.5 dB and 2 deg (the OMCT issue's tolerance; measured 0.2 dB, 1.0 deg);
* **the twin adds no more than the motion system's own dynamics**: its gain relative to the
  algorithm's within +/-1 dB up to 2 Hz and +/-3 dB above (the frequency-response targets:
  flat to 2 Hz, peak <= +3 dB), its phase within the lag budget of the frequency-response
  target (10 deg at 1 Hz, as a delay: 10 deg per Hz) or 2 deg, whichever is larger (2 deg: what
  the algorithm may differ from its filters by);
* every point settled.
"""

from __future__ import annotations

import math

import numpy as np

from ffstwin.qtg.report_config import ReportConfig, criterion, section_result

__all__ = ["omct_section", "ALGORITHM_DB", "ALGORITHM_DEG"]

ALGORITHM_DB, ALGORITHM_DEG = 0.5, 2.0  # the algorithm alone vs its filters (the OMCT issue)


def _count(n: int, one: str, many: str | None = None) -> str:
    return f"{n} {one if n == 1 else (many or one + 's')}"


def _span(values) -> str:
    lo, hi = min(values), max(values)
    return f"{lo:g}" if lo == hi else f"{lo:g}-{hi:g}"


def _wrap(deg: np.ndarray) -> np.ndarray:
    return (deg + 180.0) % 360.0 - 180.0


def _worst(values: np.ndarray, allowed: np.ndarray) -> int:
    """The index where |values| uses most of ``allowed``."""
    return int(np.argmax(np.abs(values) / allowed))


def omct_section(config: ReportConfig) -> dict:
    """The OMCT section (module doc) of ``config``'s washout preset and motion base, as JSON."""
    from ffstwin.qtg.motion_frequency_response import TARGETS
    from ffstwin.qtg.omct import omct
    from ffstwin.washout.classical import PRESETS

    r = omct(PRESETS[config.preset], None, config.motion(),
             frequencies=config.omct_frequencies_rad_s, inputs=config.omct_inputs)  # fmt: skip
    w = np.array(r["frequencies_rad_s"])
    hz = w / (2 * math.pi)
    names = list(r["mca"])
    criteria = []
    db_alg = {n: 20 * np.log10(np.divide(r["mca"][n]["gain"], r["analytic"][n]["gain"]))
              for n in names}  # fmt: skip
    deg_alg = {n: _wrap(np.subtract(r["mca"][n]["phase_deg"], r["analytic"][n]["phase_deg"]))
               for n in names}  # fmt: skip
    for what, values, tol, unit in (
        ("gain", db_alg, ALGORITHM_DB, "dB"),
        ("phase", deg_alg, ALGORITHM_DEG, "deg"),
    ):
        name, k = max(((n, int(np.argmax(np.abs(v)))) for n, v in values.items()),
                      key=lambda nk: abs(values[nk[0]][nk[1]]))  # fmt: skip
        worst = float(values[name][k])
        criteria.append(
            criterion(
                f"algorithm alone vs its filters, worst {what} difference [{unit}] "
                f"({name} at {w[k]:.3g} rad/s)",
                worst,
                abs(worst) <= tol,
                f"+/-{tol:g} {unit}",
                "the washout as run (discrete, 500 Hz) must be its configured filters' "
                "linear response (the OMCT issue's tolerance)",
            )
        )
    gain_allowed = np.where(hz <= TARGETS["flat_to_hz"] + 1e-9, TARGETS["flat_db"],
                            TARGETS["peak_gain_db"])  # fmt: skip
    phase_allowed = np.maximum(ALGORITHM_DEG, TARGETS["lag_at_1hz_deg"] * hz)
    for n in names:
        db = 20 * np.log10(np.divide(r["twin"][n]["gain"], r["mca"][n]["gain"]))
        deg = _wrap(np.subtract(r["twin"][n]["phase_deg"], r["mca"][n]["phase_deg"]))
        k = _worst(db, gain_allowed)
        criteria.append(
            criterion(
                f"{n}: twin vs algorithm, gain [dB] (worst at {w[k]:.3g} rad/s)",
                float(db[k]),
                bool(np.all(np.abs(db) <= gain_allowed)),
                f"+/-{gain_allowed[k]:g} dB there (1 dB to 2 Hz, 3 dB above)",
                "the motion system's frequency-response targets (flat to 2 Hz, peak <= +3 dB)",
            )
        )
        k = _worst(deg, phase_allowed)
        criteria.append(
            criterion(
                f"{n}: twin vs algorithm, phase [deg] (worst at {w[k]:.3g} rad/s)",
                float(deg[k]),
                bool(np.all(np.abs(deg) <= phase_allowed)),
                f"+/-{phase_allowed[k]:.3g} deg there (10 deg/Hz, at least 2)",
                "the motion system's lag target (10 deg at 1 Hz) as a delay, or the algorithm's "
                "own 2 deg",
            )
        )
    settled = [s for key in ("mca", "twin") for n in names for s in r[key][n]["settled"]]
    criteria.append(
        criterion("points settled (algorithm and twin)", f"{sum(settled)} of {len(settled)}",
                  all(settled), "all", "a gain is a steady-state figure only once settled")
    )  # fmt: skip
    basis = (
        f"The {config.preset} classical washout's {_count(len(names), 'response')} at the PRP "
        f"at {_count(len(w), 'frequency', 'frequencies')} ({_span(w)} rad/s), the "
        "algorithm alone and through the twin (jack servo KP "
        f"x{config.servo_gain_scale:g}). ICAO's fidelity boundaries are not in our material "
        "and are not claimed: the verdict is that the algorithm is its filters and the twin adds "
        "only the motion system's own dynamics, within its design targets."
    )
    data = {k: r[k] for k in ("frequencies_rad_s", "units", "analytic", "mca", "twin")}
    return section_result("omct", criteria, data, basis)
