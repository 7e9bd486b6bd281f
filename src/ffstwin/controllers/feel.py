"""Control feel models (thesis 10.2-10.3, Eq 24/25, Figs 53-54), column-referred SI units:
angles [rad] of the column, torques [N m] about its pivot.

* :class:`SecondOrderFeel`: I delta'' + B delta' + G delta = T + tau (Eq 24/25), with the
  spring rate and damping scheduled by dynamic pressure (Q-feel): G = G0 + G_q q,
  B = B0 + B_q q; T the trim torque from the host.
* :class:`ForwardAftFeel`: the digital forward/aft-mass model: the forward mass (what the
  pilot holds) with the nonlinear forces - breakout, Coulomb friction, viscous damping,
  detent, soft and hard end stops, stick shaker - integrated every call (2 kHz); the aft mass
  (the surface, Eq 24 with Q-feel and trim) at the host rate; a cable spring with free play
  (backlash) between them.

Both are driven by the measured load-cell torque and return the model angle, rate and
acceleration that the followers track.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ffstwin.validation import check_int_range, check_range

__all__ = ["FeelParams", "NonlinearForces", "SecondOrderFeel", "ForwardAftFeel", "nonlinear_torque"]


@dataclass(frozen=True)
class FeelParams:
    """Eq 24/25 aircraft control dynamics referred to the column (Appendix B values)."""

    inertia: float = 6.7791  # N m s^2 (I = 677.91 N cm s^2)
    damping: float = 154.3474  # N m s/rad (B = 15434.74 N cm s)
    spring_rate: float = 1626.98  # N m/rad (G = Gmax/2)
    damping_per_q: float = 0.0  # N m s/rad per Pa of dynamic pressure
    spring_rate_per_q: float = 0.0  # N m/rad per Pa
    dynamic_pressure: float = 0.0  # Pa

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "inertia", self.inertia, "N m s^2", 0.0, None, low_open=True)
        check_range(o, "damping", self.damping, "N m s/rad", 0.0, None)
        check_range(o, "spring_rate", self.spring_rate, "N m/rad", 0.0, None)
        check_range(o, "damping_per_q", self.damping_per_q, "N m s/rad/Pa", 0.0, None)
        check_range(o, "spring_rate_per_q", self.spring_rate_per_q, "N m/rad/Pa", 0.0, None)
        check_range(o, "dynamic_pressure", self.dynamic_pressure, "Pa", 0.0, 1e6)

    @property
    def scheduled_spring_rate(self) -> float:
        return self.spring_rate + self.spring_rate_per_q * self.dynamic_pressure

    @property
    def scheduled_damping(self) -> float:
        return self.damping + self.damping_per_q * self.dynamic_pressure


@dataclass(frozen=True)
class NonlinearForces:
    """Forward-mass nonlinear forces (torques about the column pivot; 0 disables a term)."""

    breakout: float = 0.0  # N m held before the column moves (a deadband on the applied torque)
    coulomb: float = 0.0  # N m, opposing motion (smoothed over coulomb_velocity)
    coulomb_velocity: float = 0.01  # rad/s
    viscous: float = 0.0  # N m s/rad
    detent_angle: float = 0.0  # rad
    detent_width: float = 0.0  # rad (0: no detent)
    detent_torque: float = 0.0  # N m peak
    soft_stop_angle: float = math.radians(12.0)  # rad
    soft_stop_stiffness: float = 0.0  # N m/rad beyond the soft stop
    hard_stop_angle: float = math.radians(14.0)  # rad
    hard_stop_stiffness: float = 0.0  # N m/rad beyond the hard stop
    hard_stop_damping: float = 0.0  # N m s/rad inside the hard stop
    shaker_torque: float = 0.0  # N m amplitude of the stick shaker
    shaker_frequency: float = 2 * math.pi * 20.0  # rad/s

    def __post_init__(self) -> None:
        o = type(self).__name__
        for name in (
            "breakout",
            "coulomb",
            "viscous",
            "detent_width",
            "detent_torque",
            "soft_stop_stiffness",
            "hard_stop_stiffness",
            "hard_stop_damping",
            "shaker_torque",
        ):
            check_range(o, name, getattr(self, name), "SI", 0.0, None)
        check_range(o, "coulomb_velocity", self.coulomb_velocity, "rad/s", 0.0, None, low_open=True)
        check_range(
            o, "soft_stop_angle", self.soft_stop_angle, "rad", 0.0, math.pi / 2, low_open=True
        )
        check_range(
            o, "hard_stop_angle", self.hard_stop_angle, "rad", self.soft_stop_angle, math.pi / 2
        )
        check_range(o, "shaker_frequency", self.shaker_frequency, "rad/s", 0.0, None, low_open=True)


def nonlinear_torque(
    f: NonlinearForces, angle: float, rate: float, time: float, shaker_on: bool
) -> float:
    """Sum of the forward-mass nonlinear torques opposing the pilot [N m] (breakout excluded)."""
    tau = f.viscous * rate + f.coulomb * math.tanh(rate / f.coulomb_velocity)
    if f.detent_width > 0.0:
        u = (angle - f.detent_angle) / f.detent_width
        if abs(u) < 1.0:
            tau += f.detent_torque * math.sin(math.pi * u)  # pulls toward the detent centre
    a = abs(angle)
    if a > f.soft_stop_angle:
        tau += math.copysign(f.soft_stop_stiffness * (a - f.soft_stop_angle), angle)
    if a > f.hard_stop_angle:
        tau += (
            math.copysign(f.hard_stop_stiffness * (a - f.hard_stop_angle), angle)
            + f.hard_stop_damping * rate
        )
    if shaker_on and f.shaker_torque > 0.0:
        tau += f.shaker_torque * math.sin(f.shaker_frequency * time)
    return tau


class SecondOrderFeel:
    """Eq 24/25 integrated by semi-implicit Euler at the caller's rate."""

    def __init__(self, params: FeelParams | None = None):
        self.params = params or FeelParams()
        self.reset()

    def reset(self, angle: float = 0.0) -> None:
        self.angle, self.rate, self.acceleration = angle, 0.0, 0.0
        self.trim = 0.0

    def step(self, applied_torque: float, dt: float) -> tuple[float, float, float]:
        p = self.params
        g, b = p.scheduled_spring_rate, p.scheduled_damping
        acc = (self.trim + applied_torque - g * self.angle - b * self.rate) / p.inertia
        # implicit in damping and spring for stability at any rate
        self.rate = (self.rate + dt * (self.trim + applied_torque - g * self.angle) / p.inertia) / (
            1.0 + dt * b / p.inertia + dt * dt * g / p.inertia
        )
        self.angle += dt * self.rate
        self.acceleration = acc
        return self.angle, self.rate, self.acceleration


class ForwardAftFeel:
    """Digital forward/aft-mass feel (Figs 53-54); call :meth:`step` at the forward rate.

    Args:
        aft: the surface dynamics (Eq 24/25, Q-feel); forward_inertia: the forward mass
        [N m s^2]; cable_stiffness/cable_damping: the link between them [N m/rad, N m s/rad];
        backlash: total free play in the cable [rad]; forces: the forward nonlinear forces;
        aft_every: the aft mass is advanced every ``aft_every`` forward steps (host rate).
    """

    def __init__(
        self,
        aft: FeelParams | None = None,
        forward_inertia: float = 1.0,
        cable_stiffness: float = 2.0e4,
        cable_damping: float = 200.0,
        backlash: float = 0.0,
        forces: NonlinearForces | None = None,
        aft_every: int = 40,
    ):
        self.aft = SecondOrderFeel(aft)
        self.forward_inertia = check_range(
            "ForwardAftFeel",
            "forward_inertia",
            forward_inertia,
            "N m s^2",
            0.0,
            None,
            low_open=True,
        )
        o = "ForwardAftFeel"
        self.cable_stiffness = check_range(o, "cable_stiffness", cable_stiffness, "N m/rad", 0.0)
        self.cable_damping = check_range(o, "cable_damping", cable_damping, "N m s/rad", 0.0)
        self.backlash = check_range(o, "backlash", backlash, "rad", 0.0, 0.5)
        self.forces = forces or NonlinearForces()
        self.aft_every = check_int_range(o, "aft_every", aft_every, 1, 100000)
        self.shaker_on = False
        self.reset()

    def reset(self, angle: float = 0.0) -> None:
        self.angle, self.rate, self.acceleration = angle, 0.0, 0.0
        self.aft.reset(angle)
        self.time = 0.0
        self._count = 0
        self._cable = 0.0

    @property
    def trim(self) -> float:
        return self.aft.trim

    @trim.setter
    def trim(self, value: float) -> None:
        self.aft.trim = value

    def _cable_torque(self) -> float:
        stretch = self.angle - self.aft.angle
        half = self.backlash / 2.0
        if abs(stretch) <= half:
            return 0.0
        stretch -= math.copysign(half, stretch)
        return self.cable_stiffness * stretch + self.cable_damping * (self.rate - self.aft.rate)

    def step(self, applied_torque: float, dt: float) -> tuple[float, float, float]:
        f = self.forces
        tau_in = applied_torque
        if f.breakout > 0.0 and abs(self.rate) < 1e-6:
            tau_in = (
                0.0
                if abs(applied_torque) <= f.breakout
                else applied_torque - math.copysign(f.breakout, applied_torque)
            )
        cable = self._cable_torque()
        self._cable = cable
        other = tau_in - nonlinear_torque(f, self.angle, self.rate, self.time, self.shaker_on)
        acc = (other - cable) / self.forward_inertia
        # linearly implicit in the cable spring and damper (stiff cables, any rate)
        engaged = abs(self.angle - self.aft.angle) > self.backlash / 2.0
        k = self.cable_stiffness if engaged else 0.0
        c = self.cable_damping if engaged else 0.0
        i_f = self.forward_inertia
        # w' (1 + dt c/I + dt^2 k/I) = w (1 + dt c/I) + dt (tau - cable)/I
        self.rate = (self.rate * (1.0 + dt * c / i_f) + dt * (other - cable) / i_f) / (
            1.0 + dt * c / i_f + dt * dt * k / i_f
        )
        self.angle += dt * self.rate
        self.acceleration = acc
        self.time += dt
        self._count += 1
        if self._count >= self.aft_every:  # the surface (aft mass) at the host rate
            self._count = 0
            self.aft.step(self._cable, dt * self.aft_every)
        return self.angle, self.rate, self.acceleration


def forward_aft_default(aft: FeelParams | None = None) -> ForwardAftFeel:
    """The forward/aft model ``ffstwin column --feel forward-aft`` and ``qtg control-static
    --feel forward-aft`` fly: ``aft`` (default Eq 24/25) behind a 1 N m s^2 forward mass with
    3 N m of breakout, 2 N m of Coulomb and 5 N m s/rad of viscous friction, a soft stop of
    5e3 N m/rad from 12 deg and a hard stop of 5e4 N m/rad from 14 deg."""
    return ForwardAftFeel(
        aft,
        forces=NonlinearForces(
            coulomb=2.0,
            viscous=5.0,
            breakout=3.0,
            soft_stop_stiffness=5e3,
            hard_stop_stiffness=5e4,
        ),
    )
