"""Tables of signals (name -> equal-length 1-D arrays, SI) written as CSV."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

__all__ = ["write_csv", "CsvStream"]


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


class CsvStream:
    """A CSV table written as a run goes, chunk by chunk, as :func:`write_csv` writes it whole
    (the same bytes: header, ``%.17g``, CRLF); a context manager.

    Args:
        path: file to write; its directory is created if missing.
        columns: the column names, in order (the header).
    """

    def __init__(self, path: str | Path, columns: Sequence[str]):
        self.path = Path(path)
        self.columns = tuple(columns)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "w", newline="")  # noqa: SIM115 (closed by close())
        self._file.write(",".join(self.columns) + "\r\n")

    def add(self, table: Mapping[str, np.ndarray]) -> None:
        """Append the rows of ``table`` (its ``columns``)."""
        data = np.column_stack([np.asarray(table[c], dtype=float) for c in self.columns])
        np.savetxt(self._file, data, fmt="%.17g", delimiter=",", newline="\r\n")

    def close(self) -> Path:
        if not self._file.closed:
            self._file.close()
        return self.path

    def __enter__(self) -> CsvStream:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
