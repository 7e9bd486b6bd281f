"""One shared checker for parameter values, so error messages never drift.

Every frozen parameter dataclass calls these from ``__post_init__``; a failure raises
:class:`ffstwin.errors.ParameterError` naming the field, the value, its unit and the
allowed range, e.g. ``"ServoValveParams.supply_pressure must be > 0 Pa, got -2e+07"``.
"""

from __future__ import annotations

import math

from ffstwin.errors import ParameterError

__all__ = ["check_range", "check_positive", "check_int_range", "check_choice"]


def _fmt(value: object) -> str:
    return f"{value:.6g}" if isinstance(value, float) else repr(value)


def check_range(
    owner: str,
    field: str,
    value: float,
    unit: str,
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """Check that a real ``value`` is finite and inside [low, high] (open ends optional).

    Returns:
        ``value`` as float.

    Raises:
        ParameterError: naming ``owner.field``, the allowed range with ``unit`` and the value.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"{owner}.{field} must be a real number [{unit}], got {value!r}")
    v = float(value)
    # the passing value returns before any message is formatted (host frames check per frame)
    if (
        math.isfinite(v)
        and (low is None or (v > low if low_open else v >= low))
        and (high is None or (v < high if high_open else v <= high))
    ):
        return v
    name = f"{owner}.{field}"
    lo_txt = "" if low is None else f"{'>' if low_open else '>='} {low:g} {unit}"
    hi_txt = "" if high is None else f"{'<' if high_open else '<='} {high:g} {unit}"
    rng = " and ".join(t for t in (lo_txt, hi_txt) if t) or f"finite [{unit}]"
    if not math.isfinite(v):
        raise ParameterError(f"{name} must be {rng}, got {_fmt(v)}")
    if low is not None and (v < low or (low_open and v == low)):
        raise ParameterError(f"{name} must be {rng}, got {_fmt(v)}")
    if high is not None and (v > high or (high_open and v == high)):
        raise ParameterError(f"{name} must be {rng}, got {_fmt(v)}")
    return v


def check_positive(owner: str, field: str, value: float, unit: str) -> float:
    """Check ``value > 0`` (finite)."""
    return check_range(owner, field, value, unit, 0.0, None, low_open=True)


def check_int_range(owner: str, field: str, value: int, low: int, high: int) -> int:
    """Check an integer count inside [low, high]."""
    name = f"{owner}.{field}"
    if isinstance(value, bool) or not isinstance(value, int):
        raise ParameterError(f"{name} must be an integer in [{low}, {high}], got {value!r}")
    if not low <= value <= high:
        raise ParameterError(f"{name} must be an integer in [{low}, {high}], got {value}")
    return value


def check_choice(owner: str, field: str, value: str, choices: tuple[str, ...]) -> str:
    """Check that ``value`` is one of ``choices``."""
    if value not in choices:
        raise ParameterError(f"{owner}.{field} must be one of {list(choices)}, got {value!r}")
    return value
