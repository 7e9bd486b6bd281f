"""Checks of ``ffstwin``'s command-line arguments, run before anything simulates.

Each check raises :class:`ArgumentError` naming the option, the value and what is allowed;
``ffstwin`` prints it as one ``ffstwin: error: ...`` line and exits 2. The number and name
checks touch nothing; the path checks create the output directories (the run would) and
write and delete a probe file in them, so an unwritable place fails before the run and not
after it.
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from collections.abc import Iterable
from contextlib import contextmanager
from pathlib import Path

from ffstwin.errors import FfstwinError

__all__ = [
    "ArgumentError",
    "Parser",
    "number",
    "number_list",
    "names",
    "output_dir",
    "output_file",
    "input_file",
    "only_with",
]


class ArgumentError(FfstwinError):
    """A command-line argument is malformed or out of range (names option, value, allowed)."""


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose usage errors raise :class:`ArgumentError` (one line, exit 2)
    instead of printing the usage and exiting; its subparsers are of this class too."""

    def error(self, message: str):
        command = self.prog.partition(" ")[2]
        where = f"{command}: " if command else ""
        raise ArgumentError(f"{where}{message} (see {self.prog} --help)")


def _range_text(low: float | None, high: float | None, unit: str, low_open: bool) -> str:
    u = f" {unit}" if unit else ""
    if high is None:
        return f"{'>' if low_open else '>='} {low:g}{u}"
    if low is None:
        return f"<= {high:g}{u}"
    return f"in {'(' if low_open else '['}{low:g}, {high:g}]{u}"


def number(
    option: str,
    value: float,
    unit: str,
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
    why: str = "",
) -> float:
    """Check that ``value`` is finite and in [low, high] (``(low, high]`` with ``low_open``).

    Args:
        option: the option's name for the message (``--duration``).
        unit: SI unit for the message ("" if none). why: the reason for the range, appended in
            parentheses.

    Returns:
        ``value`` as float.
    """
    v = float(value)
    if (
        math.isfinite(v)
        and (low is None or v > low or (v == low and not low_open))
        and (high is None or v <= high)
    ):
        return v
    reason = f" ({why})" if why else ""
    raise ArgumentError(
        f"{option} must be a finite number {_range_text(low, high, unit, low_open)}{reason}, "
        f"got {v:g}"
    )


def number_list(
    option: str, text: str, unit: str, low: float, high: float, max_count: int, *, why: str = ""
) -> list[float]:
    """Comma-separated numbers, each checked as by :func:`number`, at most ``max_count`` of them."""
    if not text.strip():
        raise ArgumentError(
            f"{option}: give one or more comma-separated numbers [{unit}], got {text!r}"
        )
    items = text.split(",")
    if len(items) > max_count:
        raise ArgumentError(f"{option}: at most {max_count} values, got {len(items)}")
    values = []
    for item in items:
        try:
            v = float(item)
        except ValueError:
            raise ArgumentError(
                f"{option} must be comma-separated numbers [{unit}], got {item!r} in {text!r}"
            ) from None
        values.append(number(option, v, unit, low, high, why=why))
    return values


def names(option: str, text: str, known: Iterable[str], what: str) -> list[str]:
    """Comma-separated names, each one of ``known``, none twice (``what``: "experiment", "DOF")."""
    known = tuple(known)
    if not text.strip():
        raise ArgumentError(
            f"{option}: give one or more comma-separated names ({', '.join(known)}), got {text!r}"
        )
    out = []
    for n in text.split(","):
        if n not in known:
            raise ArgumentError(f"{option}: unknown {what} {n!r}; known: {', '.join(known)}")
        if n in out:
            raise ArgumentError(f"{option}: {what} {n!r} is given twice")
        out.append(n)
    return out


def only_with(option: str, value: object, needed: str, given: object) -> None:
    """Reject ``option`` (given as ``value``, not None) when ``needed`` was not ``given``."""
    if value is not None and given is None:
        raise ArgumentError(
            f"{option} is used only with {needed}; give {needed} too or leave {option} out"
        )


@contextmanager
def _path_errors(option: str, path: str):
    """Turn an OSError of a path check (a name too long, a directory that may not be searched)
    into an :class:`ArgumentError`."""
    try:
        yield
    except OSError as exc:
        raise ArgumentError(f"{option} {path!r}: {exc.strerror or exc}") from None


def _path_text(option: str, path: str) -> str:
    if not path:
        raise ArgumentError(f"{option}: give a path, got ''")
    if "\0" in path:
        raise ArgumentError(f"{option}: the path {path!r} holds a NUL character")
    return path


def _probe(option: str, directory: Path, path: str) -> None:
    """Create ``directory`` (with its parents) and write and delete a file in it."""
    for parent in (directory, *directory.parents):
        if parent.exists():
            if not parent.is_dir():
                raise ArgumentError(
                    f"{option} {path!r}: {str(parent)!r} is a file, not a directory"
                )
            break
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ArgumentError(
            f"{option} {path!r}: cannot create the directory {str(directory)!r} "
            f"({exc.strerror or exc})"
        ) from None
    try:
        with tempfile.TemporaryFile(dir=directory):
            pass
    except OSError as exc:
        raise ArgumentError(
            f"{option} {path!r}: cannot write in {str(directory)!r} ({exc.strerror or exc})"
        ) from None


def output_dir(option: str, path: str) -> Path:
    """An output directory: not an existing file; created (with its parents) and writable."""
    p = Path(_path_text(option, path))
    with _path_errors(option, path):
        if p.exists() and not p.is_dir():
            raise ArgumentError(f"{option} {path!r} is an existing file; give a directory")
        _probe(option, p, path)
    return p


def output_file(option: str, path: str, suffixes: tuple[str, ...] = ()) -> Path:
    """An output file: not a directory, one of ``suffixes`` (if given, any case), its directory
    created and writable, an existing file writable (it is replaced)."""
    p = Path(_path_text(option, path))
    if suffixes and p.suffix.lower() not in suffixes:
        raise ArgumentError(f"{option} {path!r}: the file name must end in {' or '.join(suffixes)}")
    with _path_errors(option, path):
        if p.is_dir():
            raise ArgumentError(f"{option} {path!r} is a directory; give a file name")
        if p.exists() and not os.access(p, os.W_OK):
            raise ArgumentError(f"{option} {path!r}: the existing file is not writable")
        _probe(option, p.parent, path)
    return p


def input_file(option: str, path: str) -> Path:
    """An input file: exists, a regular file, readable."""
    p = Path(_path_text(option, path))
    with _path_errors(option, path):
        if not p.exists():
            raise ArgumentError(f"{option} {path!r} does not exist")
        if p.is_dir():
            raise ArgumentError(f"{option} {path!r} is a directory, not a file")
        if not p.is_file():
            raise ArgumentError(f"{option} {path!r} is not a regular file")
        if not os.access(p, os.R_OK):
            raise ArgumentError(f"{option} {path!r} is not readable")
    return p
