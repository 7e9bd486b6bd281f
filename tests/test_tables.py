"""The CSV writer round-trips float64 exactly; the report modules import no matplotlib or
scipy.signal."""

import csv
import subprocess
import sys

import numpy as np

from ffstwin.sim.tables import write_csv


def test_csv_round_trips_float64_exactly(tmp_path):
    rng = np.random.default_rng(7)
    a = rng.standard_normal(500) * 10.0 ** rng.integers(-300, 300, 500)
    b = np.array(
        [0.0, -0.0, 1e-320, 5e-324, np.finfo(float).max, np.nan, np.inf, -np.inf, 1 / 3, 0.1] * 50
    )
    table = {"t": np.arange(500) * 1e-4, "b": b, "a": a}
    path = write_csv(tmp_path / "sub" / "x.csv", table, ("t", "a", "b"))
    raw = path.read_bytes()
    assert raw.startswith(b"t,a,b\r\n") and raw.count(b"\r\n") == 501
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["t", "a", "b"]
    back = np.array(rows[1:], dtype=float)
    for k, name in enumerate(("t", "a", "b")):
        np.testing.assert_array_equal(back[:, k], table[name])  # bit for bit (nan == nan here)
    assert (
        write_csv(tmp_path / "all.csv", table).read_text().splitlines()[0] == "t,b,a"
    )  # default: table order


def test_report_modules_import_no_matplotlib_or_scipy_signal():
    code = (
        "import sys, ffstwin.cli, ffstwin.cli.part_a, ffstwin.cli.motion, "
        "ffstwin.cli.column, ffstwin.cli.feel_study, "
        "ffstwin.cli.qtg_motion, ffstwin.qtg.column_metrics; "
        "print(sorted(m for m in ('matplotlib', 'scipy.signal') if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip() == "[]"
