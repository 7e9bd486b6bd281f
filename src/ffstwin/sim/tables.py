"""Tables of signals (name -> equal-length 1-D arrays, SI) written as CSV."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

__all__ = ["write_csv"]


def write_csv(
    path: str | Path, table: Mapping[str, np.ndarray], columns: Sequence[str] | None = None
) -> Path:
    """Write ``columns`` of ``table`` (default: all, in table order) as CSV with a header line.

    Every value is written with 17 significant digits (``%.17g``), which reads back as the
    identical float64; lines end in CRLF, as Python's ``csv`` module writes them.

    Args:
        path: file to write; its directory is created if missing.
        table: column name -> 1-D array, all of one length.
        columns: which columns, in which order.

    Returns:
        ``path`` as a :class:`~pathlib.Path`.
    """
    path = Path(path)
    columns = tuple(table) if columns is None else tuple(columns)
    path.parent.mkdir(parents=True, exist_ok=True)
    data = np.column_stack([np.asarray(table[c], dtype=float) for c in columns])
    np.savetxt(
        path,
        data,
        fmt="%.17g",
        delimiter=",",
        newline="\r\n",
        header=",".join(columns),
        comments="",
    )
    return path
