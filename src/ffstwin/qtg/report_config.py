"""What the QTG report runs (:class:`ReportConfig`) and the record of one judged criterion.

The report judges one configuration of the twin: the elevator column with its follower
(``scheme``, its position gain times ``follower_gain_scale``) and the motion base with its jack
servos (the position gain KP times ``servo_gain_scale``). Everything else is the twin's
default. A scale other than 1 is a deliberately mistuned loop, the way an engineer shows
that the report catches a bad configuration.

The measurement grids (the frequency response's DOFs, frequencies and amplitudes, the OMCT's
inputs and frequencies) default to the full tests; a shorter grid (the tests') measures the
same things at fewer points.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from ffstwin.errors import ParameterError
from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
from ffstwin.qtg.motion_frequency_response import AMPLITUDES, GRID
from ffstwin.qtg.omct import FREQUENCIES, INPUTS
from ffstwin.validation import check_range

__all__ = [
    "SECTIONS",
    "TITLES",
    "MIN_GAIN_SCALE",
    "MAX_GAIN_SCALE",
    "ReportConfig",
    "criterion",
    "section_result",
]

SECTIONS = (
    "control-dynamics",
    "control-statics",
    "motion-frequency-response",
    "turn-around",
    "repeatability",
    "transport-delay",
    "omct",
)
TITLES = {
    "control-dynamics": "Control dynamics: free response (Part 60 Table A2A 2.b, Attachment 2)",
    "control-statics": "Control statics: force vs position, pitch (Part 60 Table A2A 2.a.1.a)",
    "motion-frequency-response": "Motion system frequency response (Part 60 3.a)",
    "turn-around": "Motion system turn-around check (Part 60 3.b)",
    "repeatability": "Motion system repeatability (Part 60 3.c)",
    "transport-delay": "Motion system transport delay (Part 60 4.a)",
    "omct": "Objective Motion Cueing Test (ICAO 9625 Attachment F)",
}
# Two decades either way: below 1/100 the feedback is as good as removed, above 100x the
# loop is far past its stability limit (the rigid follower trips at 5x, the jacks cavitate at
# 4x); neither is a tuning error to demonstrate, and KP x 100 is still inside JackServoParams
MIN_GAIN_SCALE = 0.01
MAX_GAIN_SCALE = 100.0


@dataclass(frozen=True)
class ReportConfig:
    """The configuration the report runs and the grids it measures on (module doc).

    Attributes:
        follower_gain_scale: the column follower's position gain times this [-].
        servo_gain_scale: the motion jack servos' position gain KP times this [-].
        sections: which of ``SECTIONS`` run, in that order.
        scheme: the column follower (``ffstwin.sim.column.run.SCHEMES``).
        motion_dofs: the DOFs of the frequency response and the transport delay.
        frequencies_hz: the frequency response's grid [Hz] (refined if ``refine``).
        amplitudes: labels of ``AMPLITUDES`` measured (the targets judge ``qtg``).
        omct_inputs: the OMCT's tests (``INPUTS``); omct_frequencies_rad_s [rad/s].
        preset: the classical washout preset the OMCT runs.
        actuators: the motion base's jacks, "hydraulic" or "electric" (the motion sections and
            the OMCT run on them; the control sections on the column's hydraulic loader).
    """

    follower_gain_scale: float = 1.0
    servo_gain_scale: float = 1.0
    sections: tuple[str, ...] = SECTIONS
    scheme: str = "velocity"
    motion_dofs: tuple[str, ...] = DOF_NAMES
    frequencies_hz: tuple[float, ...] = GRID
    amplitudes: tuple[str, ...] = tuple(AMPLITUDES)
    refine: bool = True
    omct_inputs: tuple[str, ...] = tuple(INPUTS)
    omct_frequencies_rad_s: tuple[float, ...] = FREQUENCIES
    preset: str = "simona"
    actuators: str = "hydraulic"

    def __post_init__(self) -> None:
        from ffstwin.sim.column.run import SCHEMES
        from ffstwin.washout.classical import PRESETS

        o = type(self).__name__
        for name in ("follower_gain_scale", "servo_gain_scale"):
            check_range(o, name, getattr(self, name), "-", MIN_GAIN_SCALE, MAX_GAIN_SCALE)
        _subset(o, "sections", self.sections, SECTIONS)
        _subset(o, "motion_dofs", self.motion_dofs, DOF_NAMES)
        _subset(o, "amplitudes", self.amplitudes, AMPLITUDES)
        _subset(o, "omct_inputs", self.omct_inputs, INPUTS)
        if "qtg" not in self.amplitudes:
            raise ParameterError(
                f"{o}.amplitudes must hold 'qtg' (the one judged), got {self.amplitudes!r}"
            )
        for name in ("frequencies_hz", "omct_frequencies_rad_s"):
            values = getattr(self, name)
            if not values:
                raise ParameterError(f"{o}.{name} must hold at least one frequency, got ()")
            for v in values:
                check_range(o, name, v, "Hz" if name == "frequencies_hz" else "rad/s", 0.0,
                            1e3, low_open=True)  # fmt: skip
        if self.scheme not in SCHEMES:
            raise ParameterError(
                f"{o}.scheme must be one of {', '.join(SCHEMES)}, got {self.scheme!r}"
            )
        from ffstwin.sim.motion.electric_base import ACTUATORS

        if self.actuators not in ACTUATORS:
            raise ParameterError(
                f"{o}.actuators must be one of {', '.join(ACTUATORS)}, got {self.actuators!r}"
            )
        if self.preset not in PRESETS:
            raise ParameterError(
                f"{o}.preset must be one of {', '.join(PRESETS)}, got {self.preset!r}"
            )

    def column(self, linkage: str, direction: float = 1.0):
        """The column twin's ``ColumnConfig`` on ``linkage``; ``direction`` -1 deflects the
        release the other way (aft instead of forward)."""
        from ffstwin.sim.column.run import ColumnConfig

        cfg = ColumnConfig(
            scheme=self.scheme, linkage=linkage, position_gain_scale=self.follower_gain_scale
        )
        return dataclasses.replace(cfg, deflection_fraction=direction * cfg.deflection_fraction)

    def motion(self):
        """The motion base's ``MotionBaseConfig`` on ``actuators``, its jack servos' position
        gain times the scale (the hydraulic servo's KP, or the electric one's position loop)."""
        from ffstwin.sim.motion.run import MotionBaseConfig

        base = MotionBaseConfig(actuators=self.actuators)
        name = "electric_servo" if base.electric else "servo"
        servo = getattr(base, name)
        servo = dataclasses.replace(
            servo, position_gain=servo.position_gain * self.servo_gain_scale
        )
        return dataclasses.replace(base, **{name: servo})

    def to_json(self) -> dict:
        motion = self.motion()
        gain = ({"electric_servo_position_gain_1_per_s": motion.electric_servo.position_gain}
                if motion.electric
                else {"servo_position_gain_a_per_m": motion.servo.position_gain})  # fmt: skip
        return {**{k: _plain(v) for k, v in dataclasses.asdict(self).items()}, **gain}


def _subset(owner: str, field: str, values, known) -> None:
    known = tuple(known)
    if not values or any(v not in known for v in values) or len(set(values)) != len(values):
        raise ParameterError(
            f"{owner}.{field} must be distinct names of {', '.join(known)}, got {values!r}"
        )


def _plain(value):
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


def _number(value):
    """A JSON number: a finite float, or None (not measured, or not finite)."""
    if value is None or isinstance(value, bool):
        return value
    v = float(value)
    return v if math.isfinite(v) else None


def criterion(
    name: str,
    measured,
    passed: bool,
    tolerance: str,
    why: str,
    *,
    reference=None,
    unit: str = "",
    judged: bool = True,
) -> dict:
    """One row of a section's table, as JSON: ``measured`` (a number, True/False, text or
    None: not measured, which fails a judged row), ``reference`` (the value it is compared
    with, if any), ``tolerance`` and ``why`` (the criterion's source or reason) as text,
    ``passed`` and ``judged`` (False: reported only)."""
    if not isinstance(measured, str):
        measured = _number(measured)
    if not isinstance(reference, str):
        reference = _number(reference)
    return {
        "name": name,
        "measured": measured,
        "reference": reference,
        "unit": unit,
        "tolerance": tolerance,
        "why": why,
        "passed": bool(passed) and (measured is not None or not judged),
        "judged": bool(judged),
    }


def section_result(
    name: str, criteria: list[dict], data: dict, basis: str, errors: list[str] = ()
) -> dict:
    """A section as JSON: ``passed`` when no run failed (``errors``), at least one criterion is
    judged and every judged one passed; ``basis`` says what it measures and on what grounds."""
    judged = [c for c in criteria if c["judged"]]
    return {
        "name": name,
        "title": TITLES[name],
        "passed": not errors and bool(judged) and all(c["passed"] for c in judged),
        "basis": basis,
        "criteria": criteria,
        "errors": list(errors),
        "data": data,
    }
