"""Linkage identification scenario (``ffstwin analyze linkage``): a valve chirp on the column
twin, then k and c of the compliant linkage by spectrum analysis
(:mod:`ffstwin.sim.column.identification`), compared with the model's values (thesis 10.4: k and c
"chosen to fit the experimental result").

The chirp sweeps 2-40 Hz over the record; the spectra are Welch estimates on 2 s segments.
Under 2 s of record too few frequency points are coherent to fit (1 s gives 5, 8 are needed);
beyond 120 s the longer sweep adds averaging but no resolution, so the duration is bounded to
[``MIN_DURATION``, ``MAX_DURATION``].
"""

from __future__ import annotations

import json
from pathlib import Path

from ffstwin.sim.column.identification import identify_linkage
from ffstwin.sim.column.run import ColumnConfig, linkage_chirp_run
from ffstwin.sim.tables import write_csv
from ffstwin.validation import check_range

__all__ = ["MIN_DURATION", "MAX_DURATION", "DEFAULT_DURATION", "identify_linkage_from_chirp"]

MIN_DURATION = 2.0  # s
MAX_DURATION = 120.0  # s
DEFAULT_DURATION = 8.0  # s


def identify_linkage_from_chirp(
    out: str | Path, duration: float = DEFAULT_DURATION, config: ColumnConfig | None = None
) -> dict:
    """Run the chirp, identify the linkage and write ``linkage_identification.json`` and
    ``chirp.csv``.

    Args:
        out: output directory (created).
        duration: chirp length [s], in [``MIN_DURATION``, ``MAX_DURATION``].
        config: the column twin (default ``ColumnConfig()``); its geometry holds the model's k
            and c.

    Returns:
        The identification (``stiffness`` [N/m], ``damping`` [N s/m], ``resonance_hz``,
        ``damping_ratio``, ``points``, ``band_hz``, ``fit_cost``), the model's values
        (``model_stiffness``, ``model_damping``), the errors against them
        (``stiffness_error_percent``, ``damping_error_percent``), ``duration`` [s] and
        ``files`` (name -> written path).

    Raises:
        ParameterError: ``duration`` out of range.
        FfstwinError: too little coherent excitation to fit (from :func:`identify_linkage`).
    """
    duration = check_range("linkage chirp", "duration", duration, "s", MIN_DURATION, MAX_DURATION)
    cfg = config or ColumnConfig()
    g = cfg.geometry
    rec = linkage_chirp_run(cfg, duration=duration)
    r = identify_linkage(
        rec.t, rec.piston_position, rec.loadcell_force, g.column_inertia, g.gear_ratio, g.base_lever
    )
    r["model_stiffness"], r["model_damping"] = g.linkage_stiffness, g.linkage_damping
    r["stiffness_error_percent"] = 100 * (r["stiffness"] / g.linkage_stiffness - 1)
    r["damping_error_percent"] = 100 * (r["damping"] / g.linkage_damping - 1)
    r["duration"] = duration
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    files = {"json": out / "linkage_identification.json", "csv": out / "chirp.csv"}
    files["json"].write_text(json.dumps(r, indent=2))
    write_csv(files["csv"], rec.columns())
    return {**r, "files": {k: str(p) for k, p in files.items()}}
