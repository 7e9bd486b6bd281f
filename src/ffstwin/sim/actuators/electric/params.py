"""Parameters of the electric jack (thesis section 11): brushless servo motor, servo drive,
ball screw, end-of-stroke cushions and holding brake.

Section 11 names the parts (brushless motors, high-power servo drives, ball screws, "special
cushions" at the ends of stroke, a brake to hold the platform) but gives no numbers; the
defaults here are sized for the default motion base (10 t payload, 1.2 m stroke; the sizing is
:mod:`ffstwin.sim.studies.electric_sizing`, which shows the margins) from catalogue-class
values for 100 kW-class servo axes, each said where it is set. Each class validates itself on
construction and raises :class:`ffstwin.errors.ParameterError` naming field, value and unit.

Conventions: the jack's extension x [m] (+ extending) and the force on the rod F [N]
(+ extending), as the EHV's; the motor is seen through the screw as a linear drive:
rotor angle theta = 2 pi x_m / lead, motor torque T = K_t i -> force 2 pi T / lead, rotor
inertia J -> mass J (2 pi / lead)^2 (the REFERENCES' "apparent leg mass").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ffstwin.errors import ParameterError
from ffstwin.validation import check_int_range, check_range

__all__ = [
    "BrushlessMotorParams",
    "ServoDriveParams",
    "BallScrewParams",
    "CushionParams",
    "HoldingBrakeParams",
    "DcBusParams",
    "ElectricJackParams",
    "ELECTRIC_PARAM",
]


@dataclass(frozen=True)
class BrushlessMotorParams:
    """A brushless (permanent-magnet synchronous) servo motor as its DC equivalent: the
    q-axis current i is the torque current, P_copper = R i^2, v = R i + L di/dt + K_e omega
    (MuJoCo's dcmotor note, section 1; the d-q model reduces to it under field-oriented
    control with i_d = 0).

    Attributes:
        torque_constant: K_t [N m/A] = K_e [V s/rad] (SI: the same flux). 2.2 N m/A: a
            large 400 V-class servo motor (600 V DC bus).
        winding_resistance: R [ohm], DC equivalent (P_cu = R i^2): 0.1 ohm, K_m = K_t /
            sqrt(R) = 7.0 N m/sqrt(W), inside the REFERENCES' 3-10 for motors of this size.
        winding_inductance: L [H]: 2 mH (L/R = 20 ms, the electrical time constant the
            current loop hides).
        rotor_inertia: J [kg m^2] of rotor, coupling and screw: 0.025 kg m^2.
        viscous_damping: bearing and iron-loss drag [N m s/rad].
        cogging_torque: amplitude of the detent torque [N m] (about 1 % of the continuous
            torque: the residual felt on a control loader near centre).
        cogging_cycles: its periods per revolution, the least common multiple of slots and
            poles (36: 12 poles in 36 slots).
        cogging_phase: its phase at rotor angle 0 [rad].
    """

    torque_constant: float = 2.2  # N m/A
    winding_resistance: float = 0.1  # ohm
    winding_inductance: float = 2e-3  # H
    rotor_inertia: float = 0.025  # kg m^2
    viscous_damping: float = 0.01  # N m s/rad
    cogging_torque: float = 3.0  # N m
    cogging_cycles: int = 36
    cogging_phase: float = 0.0  # rad

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "torque_constant", self.torque_constant, "N m/A", 0.0, 100.0,
                    low_open=True)  # fmt: skip
        check_range(o, "winding_resistance", self.winding_resistance, "ohm", 0.0, 100.0,
                    low_open=True)  # fmt: skip
        check_range(o, "winding_inductance", self.winding_inductance, "H", 0.0, 10.0,
                    low_open=True)  # fmt: skip
        check_range(o, "rotor_inertia", self.rotor_inertia, "kg m^2", 0.0, 100.0, low_open=True)
        check_range(o, "viscous_damping", self.viscous_damping, "N m s/rad", 0.0, 1e3)
        check_range(o, "cogging_torque", self.cogging_torque, "N m", 0.0, 1e3)
        check_int_range(o, "cogging_cycles", self.cogging_cycles, 1, 10_000)
        check_range(o, "cogging_phase", self.cogging_phase, "rad", -2 * math.pi, 2 * math.pi)

    @property
    def motor_constant(self) -> float:
        """K_m = K_t / sqrt(R) [N m/sqrt(W)]: torque per root watt of copper loss."""
        return self.torque_constant / math.sqrt(self.winding_resistance)


@dataclass(frozen=True)
class ServoDriveParams:
    """The servo drive: a closed current loop with its current and voltage limits, and its
    losses.

    Attributes:
        current_bandwidth: the closed current loop's bandwidth [Hz], a first-order lag
            (industrial drives: 1-3 kHz at 8-16 kHz PWM): 1 kHz. Integrated exactly, so a
            bandwidth above the physics rate is no stability problem.
        current_limit: the drive's peak current [A] (its torque limit): 420 A, 924 N m. The
            rated envelope's hardest corner (pitch at its rated acceleration) peaks at 332 A
            in the run, where the quasi-static sizing says 278 A (the servo's transients and
            the screw's 1/eta_f at the peak): 20 % to spare.
        voltage_limit: the most the drive can put across the winding [V] (DC equivalent,
            600 V bus less the drive's drop): 560 V. With back-EMF K_e omega it bounds
            di/dt, so a fast rotor cannot be given its current (the speed-torque corner).
        efficiency: the drive's conversion efficiency [-] for power either way (0.97).
        standby_power: what a powered drive draws doing nothing [W] (fans, logic): 40 W.
        short_circuit_braking: a disabled drive shorts the winding (dynamic braking: the
            back-EMF drives a current against the motion, K_t' K_e' / R = 1.2 MN s/m at the
            rod, ~25 mm/s under a leg's static load) rather than leaving it open.
    """

    current_bandwidth: float = 1000.0  # Hz
    current_limit: float = 420.0  # A
    voltage_limit: float = 560.0  # V
    efficiency: float = 0.97
    standby_power: float = 40.0  # W
    short_circuit_braking: bool = True

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "current_bandwidth", self.current_bandwidth, "Hz", 0.0, 1e5,
                    low_open=True)  # fmt: skip
        check_range(o, "current_limit", self.current_limit, "A", 0.0, 1e4, low_open=True)
        check_range(o, "voltage_limit", self.voltage_limit, "V", 0.0, 1e4, low_open=True)
        check_range(o, "efficiency", self.efficiency, "-", 0.0, 1.0, low_open=True)
        check_range(o, "standby_power", self.standby_power, "W", 0.0, 1e5)
        if not isinstance(self.short_circuit_braking, bool):
            raise ParameterError(f"{o}.short_circuit_braking must be True or False, got "
                                 f"{self.short_circuit_braking!r}")  # fmt: skip


@dataclass(frozen=True)
class BallScrewParams:
    """The ball screw and nut, with the jack's friction.

    Attributes:
        lead: the screw's lead L [m per revolution]: 40 mm (a 63 x 40 screw).
        forward_efficiency: eta_f [-], motor driving the load (ball screws 0.90-0.95).
        backdrive_efficiency: eta_b [-], the load driving the motor (~0.85-0.9).
        axial_stiffness: k_s [N/m], screw shaft, nut and support bearing in series: 270
            N/um (the REFERENCES' figure for this class; constant over the stroke here).
        axial_damping: c_s [N s/m] across it: 4e4 N s/m, about 5 % of critical on the rotor's
            side (2 zeta sqrt(k_s J (2 pi / L)^2)).
        nominal_diameter, root_diameter: [m] (sizing: critical speed and stress).
        coulomb_friction: F_C [N] of nut, seals and guides, at the rod.
        breakaway_friction: F_brk >= F_C [N], the Stribeck peak at rest.
        stribeck_velocity: v_s [m/s], where the breakaway decays to F_C.
        viscous_friction: f_v [N s/m].

    The dry friction is set-valued (the kernel solves it implicitly each sub-step: the rotor
    sticks while the force on it is within the breakaway, and slips against the Stribeck
    level otherwise), so a jack at rest neither creeps nor chatters.
    """

    lead: float = 0.040  # m
    forward_efficiency: float = 0.90
    backdrive_efficiency: float = 0.85
    axial_stiffness: float = 2.7e8  # N/m
    axial_damping: float = 4.0e4  # N s/m
    nominal_diameter: float = 0.063  # m
    root_diameter: float = 0.055  # m
    coulomb_friction: float = 300.0  # N
    breakaway_friction: float = 450.0  # N
    stribeck_velocity: float = 0.01  # m/s
    viscous_friction: float = 200.0  # N s/m

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "lead", self.lead, "m", 0.0, 1.0, low_open=True)
        check_range(o, "forward_efficiency", self.forward_efficiency, "-", 0.0, 1.0,
                    low_open=True)  # fmt: skip
        check_range(o, "backdrive_efficiency", self.backdrive_efficiency, "-", 0.0, 1.0,
                    low_open=True)  # fmt: skip
        check_range(o, "axial_stiffness", self.axial_stiffness, "N/m", 0.0, 1e11, low_open=True)
        check_range(o, "axial_damping", self.axial_damping, "N s/m", 0.0, 1e8)
        check_range(o, "nominal_diameter", self.nominal_diameter, "m", 0.0, 1.0, low_open=True)
        check_range(o, "root_diameter", self.root_diameter, "m", 0.0, self.nominal_diameter,
                    low_open=True)  # fmt: skip
        check_range(o, "coulomb_friction", self.coulomb_friction, "N", 0.0, 1e6)
        check_range(o, "breakaway_friction", self.breakaway_friction, "N",
                    self.coulomb_friction, 1e6)  # fmt: skip
        check_range(o, "stribeck_velocity", self.stribeck_velocity, "m/s", 0.0, 10.0,
                    low_open=True)  # fmt: skip
        check_range(o, "viscous_friction", self.viscous_friction, "N s/m", 0.0, 1e7)

    @property
    def force_per_torque(self) -> float:
        """2 pi / L [N per N m, rad per m]: the screw's ratio."""
        return 2.0 * math.pi / self.lead


@dataclass(frozen=True)
class CushionParams:
    """The end-of-stroke cushions (section 11's "special cushion"): elastomer buffers that
    take a jack arriving at its end at speed, F = k delta^1.5 (1 + 1.5 alpha delta') for a
    penetration delta beyond ``start`` (Hunt-Crossley: no force jump at contact, no pull on
    rebound).

    Attributes:
        start: extension from mid-stroke where each cushion is met [m]: the jack's stops are
            at +/- half the stroke (0.6 m), the rated envelope uses 0.46 m and the motion
            control's soft limit begins at 0.48 m, so 50 mm of buffer from 0.55 m (the motion
            control's commands end 10 mm before it:
            :func:`~ffstwin.sim.motion.electric_base.electric_control`).
        stiffness: k [N/m^1.5]: 8e7 stores 0.4 k 0.05^2.5 = 17.9 kJ over the 50 mm, 1.8x the
            10 kJ of one leg's effective mass (9.8 t: the platform a single leg moves with the
            others held) arriving at the 1.43 m/s leg limit, a runaway the cushion must stop
            (:func:`~ffstwin.sim.studies.electric_sizing.jack_sizing`); it takes 10 kJ in
            40 mm at a peak of 0.63 MN (6.4 g on that mass: a runaway's last resort, not a
            cue).
        damping: alpha [s/m], the Hunt-Crossley coefficient (restitution ~ 1 - 0.67 alpha v).
    """

    start: float = 0.55  # m
    stiffness: float = 8.0e7  # N/m^1.5
    damping: float = 0.5  # s/m

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "start", self.start, "m", 0.0, 10.0, low_open=True)
        check_range(o, "stiffness", self.stiffness, "N/m^1.5", 0.0, 1e12)
        check_range(o, "damping", self.damping, "s/m", 0.0, 100.0)


@dataclass(frozen=True)
class HoldingBrakeParams:
    """The spring-applied holding brake on the motor shaft: released while powered, applied
    on a park, a trip or a power loss.

    Attributes:
        holding_torque: the brake's slip torque [N m]: 500 N m holds 78 kN at the rod through
            the 40 mm lead, 2.5x the worst static load of the rated envelope.
        time_constant: its engagement/release, a first-order lag [s] (30 ms).
    """

    holding_torque: float = 500.0  # N m
    time_constant: float = 0.03  # s

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "holding_torque", self.holding_torque, "N m", 0.0, 1e5)
        check_range(o, "time_constant", self.time_constant, "s", 0.0, 10.0, low_open=True)


@dataclass(frozen=True)
class DcBusParams:
    """The DC bus the six drives share (section 11: no accumulator to park on), its brake
    chopper and the drives' undervoltage trip.

    Attributes:
        capacitance: the bus capacitors, all six drives' DC links together [F]: 12 mF, 2 mF
            a drive (400 V-class drives of this power carry 25-40 uF/kW): 2.2 kJ at 600 V, of
            which 1.2 kJ above the undervoltage trip. No other energy store: a power-loss
            park runs on that and on what the descending payload regenerates.
        chopper_voltage: the brake chopper switches the braking resistor in above it and holds
            the bus there [V] (760 V; 400 V-class drives brake at 760-800 V): an ideal chopper,
            what it burns is counted.
        undervoltage: below it the drives trip off [V] (400 V): their windings shorted
            (``ServoDriveParams.short_circuit_braking``) and the brakes applied.
        brake_delay: the drive holds its torque this long after the brake is commanded on
            before it switches off, and builds its holding torque this long before the brake
            is released on an engage [s] (0.1 s: 3.3 brake time constants, 96 % engaged).
    """

    capacitance: float = 0.012  # F
    chopper_voltage: float = 760.0  # V
    undervoltage: float = 400.0  # V
    brake_delay: float = 0.1  # s

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "capacitance", self.capacitance, "F", 0.0, 100.0, low_open=True)
        check_range(o, "chopper_voltage", self.chopper_voltage, "V", 0.0, 1e4, low_open=True)
        check_range(o, "undervoltage", self.undervoltage, "V", 0.0, self.chopper_voltage,
                    high_open=True)  # fmt: skip
        check_range(o, "brake_delay", self.brake_delay, "s", 0.0, 10.0)


# Layout of the packed parameter vector the compiled kernel reads (the model-parameter slots
# of the actuator's row, ffstwin.sim.actuators.layout.MODEL_PARAM_SIZE at most).
ELECTRIC_PARAM = {
    name: i
    for i, name in enumerate(
        (
            "force_per_current",  # K_t 2 pi / L [N/A]
            "back_emf_per_velocity",  # K_e 2 pi / L [V s/m]
            "resistance",
            "inductance",
            "current_bandwidth",  # rad/s
            "current_limit",
            "voltage_limit",
            "rotor_mass",  # J (2 pi / L)^2 [kg]
            "rotor_damping",  # b (2 pi / L)^2 [N s/m]
            "cogging_force",  # T_cog 2 pi / L [N]
            "cogging_wavenumber",  # cycles 2 pi / L [rad/m]
            "cogging_phase",
            "forward_efficiency",
            "backdrive_efficiency",
            "axial_stiffness",
            "axial_damping",
            "coulomb_friction",
            "breakaway_friction",
            "stribeck_velocity",
            "viscous_friction",
            "cushion_start",
            "cushion_stiffness",
            "cushion_damping",
            "brake_force",  # holding torque 2 pi / L [N]
            "brake_rate",  # 1 / time constant [1/s]
            "brake_command",  # 1: apply (written by the motion control), 0: release
            "drive_enabled",  # 1: the drive powers the winding, 0: off (no current)
            "short_circuit",  # 1: a disabled drive shorts the winding, 0: leaves it open
            "substeps",
            "bus_voltage",  # the DC bus now [V] (the voltage limit scales with it)
            "nominal_bus_voltage",
        )
    )
}


@dataclass(frozen=True)
class ElectricJackParams:
    """One electric jack: motor, drive, screw, cushions, brake and integration settings.

    Attributes:
        motor, drive, screw, cushion, brake: see their classes.
        bus: the DC bus the drive shares with the base's other five (:class:`DcBusParams`).
        substeps: kernel sub-steps per physics step (the rotor against the 270 N/um screw
            rings at ~100 Hz; 4 sub-steps of 0.125 ms resolve it 80 times a period).
        nominal_bus_voltage: the DC bus the drives run from [V] (600 V: a 400 V AC supply
            rectified); ``voltage_limit`` is at it.
    """

    motor: BrushlessMotorParams = field(default_factory=BrushlessMotorParams)
    drive: ServoDriveParams = field(default_factory=ServoDriveParams)
    screw: BallScrewParams = field(default_factory=BallScrewParams)
    cushion: CushionParams = field(default_factory=CushionParams)
    brake: HoldingBrakeParams = field(default_factory=HoldingBrakeParams)
    bus: DcBusParams = field(default_factory=DcBusParams)
    substeps: int = 4
    nominal_bus_voltage: float = 600.0  # V

    def __post_init__(self) -> None:
        o = type(self).__name__
        for name, cls in (("motor", BrushlessMotorParams), ("drive", ServoDriveParams),
                          ("screw", BallScrewParams), ("cushion", CushionParams),
                          ("brake", HoldingBrakeParams), ("bus", DcBusParams)):  # fmt: skip
            if not isinstance(getattr(self, name), cls):
                raise ParameterError(
                    f"{o}.{name} must be a {cls.__name__}, got {getattr(self, name)!r}"
                )
        check_int_range(o, "substeps", self.substeps, 1, 1000)
        check_range(o, "nominal_bus_voltage", self.nominal_bus_voltage, "V",
                    self.drive.voltage_limit, 1e4)  # fmt: skip
        check_range(o, "bus.chopper_voltage", self.bus.chopper_voltage, "V",
                    self.nominal_bus_voltage, 1e4, low_open=True)  # fmt: skip
        check_range(o, "bus.undervoltage", self.bus.undervoltage, "V", 0.0,
                    self.nominal_bus_voltage, high_open=True)  # fmt: skip

    @property
    def rotor_mass(self) -> float:
        """J (2 pi / L)^2 [kg]: the rotor's inertia as mass at the rod."""
        return self.motor.rotor_inertia * self.screw.force_per_torque**2

    @property
    def force_per_current(self) -> float:
        """K_t 2 pi / L [N/A]: the motor's force at the rod per ampere (losses aside)."""
        return self.motor.torque_constant * self.screw.force_per_torque

    def packed(self) -> np.ndarray:
        """The parameter row the compiled kernel reads, shape (len(ELECTRIC_PARAM),), SI."""
        m, d, s, c, b = self.motor, self.drive, self.screw, self.cushion, self.brake
        n = s.force_per_torque
        values = {
            "force_per_current": m.torque_constant * n,
            "back_emf_per_velocity": m.torque_constant * n,
            "resistance": m.winding_resistance,
            "inductance": m.winding_inductance,
            "current_bandwidth": 2.0 * math.pi * d.current_bandwidth,
            "current_limit": d.current_limit,
            "voltage_limit": d.voltage_limit,
            "rotor_mass": m.rotor_inertia * n * n,
            "rotor_damping": m.viscous_damping * n * n,
            "cogging_force": m.cogging_torque * n,
            "cogging_wavenumber": m.cogging_cycles * n,
            "cogging_phase": m.cogging_phase,
            "forward_efficiency": s.forward_efficiency,
            "backdrive_efficiency": s.backdrive_efficiency,
            "axial_stiffness": s.axial_stiffness,
            "axial_damping": s.axial_damping,
            "coulomb_friction": s.coulomb_friction,
            "breakaway_friction": s.breakaway_friction,
            "stribeck_velocity": s.stribeck_velocity,
            "viscous_friction": s.viscous_friction,
            "cushion_start": c.start,
            "cushion_stiffness": c.stiffness,
            "cushion_damping": c.damping,
            "brake_force": b.holding_torque * n,
            "brake_rate": 1.0 / b.time_constant,
            "brake_command": 0.0,
            "drive_enabled": 1.0,
            "short_circuit": float(d.short_circuit_braking),
            "substeps": float(self.substeps),
            "bus_voltage": self.nominal_bus_voltage,
            "nominal_bus_voltage": self.nominal_bus_voltage,
        }
        row = np.zeros(len(ELECTRIC_PARAM))
        for name, value in values.items():
            row[ELECTRIC_PARAM[name]] = value
        return row
