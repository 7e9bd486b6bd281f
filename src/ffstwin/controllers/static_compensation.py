"""Static accuracy of the model followers under load (issue 9).

Every follower closes on the *piston*, so with a steady pilot force two things put the column
beyond the feel model's angle: the compliant linkage stretches by F / k between piston and
column (+6.8 % of the angle), and the valve must pass the cross-port leakage C_p dp to hold the
load, a current the follower only makes from a position error (+3.2 %: together the column sat
10 % beyond the model, a force gradient 9 % soft). The compensation removes both from the
*static* part of the load, the load-cell force F and the pressure difference dp low-passed
at ``filter_hz`` (2 Hz):

* the piston reference moves by ``shift = -compliance * F_static`` (compliance 1/k; 0 for the
  rigid linkage), so the stretched link puts the column on the model;
* the valve current gets ``bias = leakage_current_gain * dp_static``, with the gain C_p / C_i
  (leakage conductance over the valve's flow per ampere): the flow the leakage takes.

Unfiltered, the leakage feed is a positive pressure feedback that cancels the damping C_p
gives the oil column: the rigid linkage then cavitated within 0.1 s; at 2 Hz it is a static
correction only. Measured with it, every scheme on both linkages settles within 0.6 % of the
model under a steady pilot force (it was 0.7-10 %).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ffstwin.validation import check_range

__all__ = ["StaticCompensation"]


@dataclass
class StaticCompensation:
    """The compensation of one loop (module doc): call once per step with the raw load-cell
    force [N] and p_A - p_B [Pa]; returns (shift [m], bias [A]). Its state is the two
    low-passed signals, as the native loop's (``static_force``, ``static_pressure``)."""

    compliance: float  # m/N, 1 / k of the linkage (0: rigid)
    leakage_current_gain: float  # A/Pa, C_p / C_i
    filter_hz: float  # the low-pass on both signals [Hz]; 0: none
    dt: float  # the step it is called at [s]
    force: float = 0.0
    pressure: float = 0.0
    # MRAC (the ``mrac`` follower): the compliance adapted from the model-following error
    adaptation_rate: float = 0.0  # 1/s; 0: the compliance is the assumed one
    adaptation_floor: float = 50.0  # N: the normalisation's floor (no adaptation unloaded)
    error: float = 0.0  # column - model angle, low-passed [rad]
    adjust: float = 0.0  # adapted compliance less the assumed [m/N]

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "compliance", self.compliance, "m/N", 0.0, 1.0)
        check_range(o, "leakage_current_gain", self.leakage_current_gain, "A/Pa", 0.0, 1.0)
        check_range(o, "filter_hz", self.filter_hz, "Hz", 0.0, 1e4)
        check_range(o, "dt", self.dt, "s", 0.0, 1.0, low_open=True)
        check_range(o, "adaptation_rate", self.adaptation_rate, "1/s", 0.0, 1e3)
        check_range(o, "adaptation_floor", self.adaptation_floor, "N", 0.0, 1e6, low_open=True)

    @property
    def adjust_bounds(self) -> tuple[float, float]:
        """The adapted compliance stays in [0, 4] x the assumed one (at least 1e-6 m/N of
        room: a rigid linkage's residual)."""
        return -self.compliance, max(3.0 * self.compliance, 1e-6)

    def adapt(self, column_angle: float, model_angle: float, piston_per_angle: float) -> None:
        """One MRAC step: the column's static lead over the model, F (c - c^) / (alpha R_b),
        drives c^ by the normalised gradient c^' = rate e alpha R_b F / (F^2 + floor^2): c^
        converges to the linkage's compliance at ``adaptation_rate`` while loaded."""
        a = self.smoothing
        self.error += a * (column_angle - model_angle - self.error)
        f = self.force
        step = self.adaptation_rate * self.dt * self.error * piston_per_angle * f
        low, high = self.adjust_bounds
        self.adjust = min(max(self.adjust + step / (f * f + self.adaptation_floor**2), low), high)

    @property
    def smoothing(self) -> float:
        """The first-order low-pass's step weight (backward Euler), 1 when unfiltered."""
        w = 2 * math.pi * self.filter_hz
        return self.dt * w / (1 + self.dt * w) if w > 0 else 1.0

    def __call__(
        self,
        force: float,
        pressure_difference: float,
        column_angle: float = 0.0,
        model_angle: float = 0.0,
        piston_per_angle: float = 0.0,
    ) -> tuple[float, float]:
        """One step; the angles (the measured column's and the model's before this step) and
        alpha R_b feed the MRAC adaptation when it is on."""
        a = self.smoothing
        self.force += a * (force - self.force)
        self.pressure += a * (pressure_difference - self.pressure)
        if self.adaptation_rate > 0.0:
            self.adapt(column_angle, model_angle, piston_per_angle)
        shift = -(self.compliance + self.adjust) * self.force
        return shift, self.leakage_current_gain * self.pressure
