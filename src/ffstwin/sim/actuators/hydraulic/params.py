"""Parameters of the electro-hydraulic servo valve (EHV) and double-rod cylinder.

Defaults are the thesis Part A parameter table (section 5) and Appendix B code, converted
once to SI here. Each class validates itself on construction and raises
:class:`ffstwin.errors.ParameterError` naming field, value and unit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ffstwin.errors import ParameterError
from ffstwin.validation import check_choice, check_int_range, check_positive, check_range

__all__ = [
    "ServoValveParams",
    "HydraulicSupplyParams",
    "CylinderParams",
    "EhvActuatorParams",
    "DRIVES",
    "PARAM",
    "N_PARAM",
]

DRIVES = ("current", "voltage")


@dataclass(frozen=True)
class ServoValveParams:
    """Moog-760-like two-stage servo valve: torque motor, 2nd-order spool, 4 metering edges.

    Attributes:
        spool_natural_frequency: spool omega_n [rad/s] (thesis table: 534 rad/s, Eq 2).
        spool_damping_ratio: spool zeta [-] (thesis table: 0.48, Eq 2); must be in (0, 1).
        saturation_current: torque-motor current I_sat that drives the spool to full travel [A]
            (App B: Isat = k_tune*Ivsat = 6.66 * 20 mA = 133.2 mA).
        spool_travel_limit: spool mechanical stop X_lim [m] (App B: Xlim = 0.001 m).
        port_width: metering-port width w [m] (thesis table: 0.002 m, Eq 6-7).
        radial_clearance: spool radial clearance c [m] (thesis table: 1e-6 m, Eq 6-7).
        discharge_coefficient: orifice C_d [-] (thesis table: 0.611, Eq 3-4).
        coil_inductance: torque-motor coil L_C [H] (thesis table: 0.59 H, Eq 1).
        coil_resistance: torque-motor coil R_C [ohm] (thesis table: 100 ohm, Eq 1).
        drive: "current" (current-source amplifier, Eq 1 bypassed; the command is the coil
            current [A]) or "voltage" (the command is the coil voltage [V], Eq 1 integrated).
    """

    spool_natural_frequency: float = 534.0  # rad/s (thesis: 534 rad/s)
    spool_damping_ratio: float = 0.48  # - (thesis: 0.48)
    saturation_current: float = 6.66 * 20e-3  # A (App B: 6.66 * 20 mA)
    spool_travel_limit: float = 1e-3  # m (App B: Xlim = 0.001 m)
    port_width: float = 2e-3  # m (thesis: 0.002 m)
    radial_clearance: float = 1e-6  # m (thesis: 1e-6 m)
    discharge_coefficient: float = 0.611  # - (thesis: 0.611)
    coil_inductance: float = 0.59  # H (thesis: 0.59 H)
    coil_resistance: float = 100.0  # ohm (thesis: 100 ohm)
    drive: str = "current"

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(
            o,
            "spool_natural_frequency",
            self.spool_natural_frequency,
            "rad/s",
            0.0,
            1e5,
            low_open=True,
        )
        check_range(
            o,
            "spool_damping_ratio",
            self.spool_damping_ratio,
            "-",
            0.0,
            1.0,
            low_open=True,
            high_open=True,
        )
        check_positive(o, "saturation_current", self.saturation_current, "A")
        check_range(o, "spool_travel_limit", self.spool_travel_limit, "m", 0.0, 0.05, low_open=True)
        check_range(o, "port_width", self.port_width, "m", 0.0, 1.0, low_open=True)
        check_range(o, "radial_clearance", self.radial_clearance, "m", 0.0, 1e-3)
        check_range(
            o, "discharge_coefficient", self.discharge_coefficient, "-", 0.0, 1.0, low_open=True
        )
        check_positive(o, "coil_inductance", self.coil_inductance, "H")
        check_positive(o, "coil_resistance", self.coil_resistance, "ohm")
        check_choice(o, "drive", self.drive, DRIVES)

    @property
    def spool_gain(self) -> float:
        """Steady spool displacement per coil current X_lim / I_sat [m/A] (Eq 2)."""
        return self.spool_travel_limit / self.saturation_current


@dataclass(frozen=True)
class HydraulicSupplyParams:
    """Oil and power supply.

    Attributes:
        supply_pressure: P_S [Pa] (thesis table: 2e7 Pa).
        return_pressure: P_r [Pa] (thesis table: 0 Pa); must be < supply_pressure.
        bulk_modulus: effective oil bulk modulus beta [Pa] (thesis table: 1.5e9 Pa).
        density: oil density rho [kg/m^3] (thesis table: 867 kg/m^3).
        laminar_transition_pressure: p_cr [Pa] of the regularised orifice law
            q = C_d A sqrt(2/rho) dp / (dp^2 + p_cr^2)^(1/4) (as Simscape does); below about
            p_cr the flow is laminar (linear in dp), far above it the law is Eq 3. Not in
            the thesis; 1e5 Pa (0.5 % of P_S) changes the flow by < 0.3 % for dp > 1 MPa.
    """

    supply_pressure: float = 2e7  # Pa (thesis: 2e7 Pa)
    return_pressure: float = 0.0  # Pa (thesis: 0 Pa)
    bulk_modulus: float = 1.5e9  # Pa (thesis: 1.5e9 Pa)
    density: float = 867.0  # kg/m^3 (thesis: 867 kg/m^3)
    laminar_transition_pressure: float = 1e5  # Pa (regularisation, not in the thesis)

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "supply_pressure", self.supply_pressure, "Pa", 0.0, 1e9, low_open=True)
        check_range(
            o,
            "return_pressure",
            self.return_pressure,
            "Pa",
            0.0,
            self.supply_pressure,
            high_open=True,
        )
        check_range(o, "bulk_modulus", self.bulk_modulus, "Pa", 0.0, 1e11, low_open=True)
        check_range(o, "density", self.density, "kg/m^3", 0.0, 1e4, low_open=True)
        check_range(
            o,
            "laminar_transition_pressure",
            self.laminar_transition_pressure,
            "Pa",
            0.0,
            0.1 * self.supply_pressure,
            low_open=True,
        )

    @property
    def orifice_coefficient(self) -> float:
        """C_d-free orifice factor sqrt(2/rho) [m^3/2 kg^-1/2]; App B: Ko = Cd*sqrt(2/rho)."""
        return math.sqrt(2.0 / self.density)


@dataclass(frozen=True)
class CylinderParams:
    """Double-rod (symmetric) hydraulic cylinder.

    Attributes:
        piston_area: annulus area A_p on each side [m^2] (thesis table: 645e-6 m^2).
        chamber_volume: oil volume V_c of each chamber at mid-stroke [m^3]
            (thesis table: 32.25e-6 m^3).
        internal_leakage_resistance: R_i, cross-piston leakage dp/q [Pa s/m^3]
            (thesis table: 1e20 Pa s/m^3); ``math.inf`` for none.
        external_leakage_resistance: R_e, each chamber to drain, p/q [Pa s/m^3]
            (thesis table: 1e20 Pa s/m^3); ``math.inf`` for none.
        half_stroke: travel from mid-stroke to each end stop [m]. Not in the thesis:
            V_c/A_p = 50 mm of oil column; 40 mm leaves 10 mm (6.45 cm^3) of dead volume
            at each end.
    """

    piston_area: float = 645e-6  # m^2 (thesis: 645e-6 m^2)
    chamber_volume: float = 32.25e-6  # m^3 (thesis: 32.25e-6 m^3)
    internal_leakage_resistance: float = 1e20  # Pa s/m^3 (thesis: 1e20)
    external_leakage_resistance: float = 1e20  # Pa s/m^3 (thesis: 1e20)
    half_stroke: float = 0.040  # m (V_c/A_p = 50 mm, minus 10 mm dead volume)

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "piston_area", self.piston_area, "m^2", 0.0, 1.0, low_open=True)
        check_range(o, "chamber_volume", self.chamber_volume, "m^3", 0.0, 1.0, low_open=True)
        for name in ("internal_leakage_resistance", "external_leakage_resistance"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and value == math.inf):
                check_positive(o, name, value, "Pa s/m^3")
        max_half = self.chamber_volume / self.piston_area
        check_range(
            o, "half_stroke", self.half_stroke, "m", 0.0, max_half, low_open=True, high_open=True
        )

    @property
    def oil_column_length(self) -> float:
        """V_c / A_p [m]: piston travel that would empty a chamber."""
        return self.chamber_volume / self.piston_area


# Layout of the packed parameter vector the compiled kernel reads (one row per actuator).
PARAM = {
    name: i
    for i, name in enumerate(
        (
            "supply_pressure",
            "return_pressure",
            "bulk_modulus",
            "flow_coefficient",
            "transition_pressure",
            "port_width",
            "radial_clearance",
            "spool_travel_limit",
            "spool_gain",
            "piston_area",
            "chamber_volume",
            "internal_conductance",
            "external_conductance",
            "coil_inductance",
            "coil_resistance",
            "voltage_drive",
            "spool_natural_frequency",
            "spool_damping_ratio",
            "substeps",
            "pressure_low",
            "pressure_high",
            "implicit_damping",
            "anti_cavitation",
            # the coil and spool propagators over one sub-step h (constants of h): the kernel
            # uses them when called with h == propagator_step, else computes its own
            "propagator_step",
            "spool_exp",
            "spool_cos",
            "spool_sin",
            "coil_decay",
        )
    )
}
N_PARAM = len(PARAM)


@dataclass(frozen=True)
class EhvActuatorParams:
    """One EHV-driven double-rod cylinder: valve, supply, cylinder and integration settings.

    Attributes:
        valve, supply, cylinder: see their classes.
        substeps: hydraulic sub-steps per physics step (the pressures are advanced by
            linearly implicit Euler in each, the spool and coil exactly).
        pressure_limit_factor: a chamber pressure above this times P_S, or below 0 Pa,
            is reported as a modelling error (cavitation / relief not modelled).
        implicit_damping: D [N s/m] handed to MuJoCo as the force's velocity derivative (an
            affine bias -D v, cancelled inside the force state, so the force is unchanged):
            ``implicitfast`` then treats the oil-column stiffness, seen over one step as
            dF/dv = -k_h dt, implicitly. Use D = k_h dt when a light piston on a stiff oil
            column is not resolved by the physics step (k_h/m > (2/dt)^2); it damps only that
            unresolved mode. 0 (default) keeps the plain explicit coupling.
        anti_cavitation: check valves from the return line into each chamber (a motion
            jack's manifold has them): a chamber drawn below the return pressure is refilled
            from the return line at once (an ideal check valve: its pressure held at P_r), as
            when a leg descends with its supply dumped. Off (default): such a chamber is the
            cavitation error above. A run that never draws a chamber below P_r is the same
            either way.
    """

    valve: ServoValveParams = field(default_factory=ServoValveParams)
    supply: HydraulicSupplyParams = field(default_factory=HydraulicSupplyParams)
    cylinder: CylinderParams = field(default_factory=CylinderParams)
    substeps: int = 4
    pressure_limit_factor: float = 1.5
    implicit_damping: float = 0.0
    anti_cavitation: bool = False

    def __post_init__(self) -> None:
        o = type(self).__name__
        for name, cls in (
            ("valve", ServoValveParams),
            ("supply", HydraulicSupplyParams),
            ("cylinder", CylinderParams),
        ):
            if not isinstance(getattr(self, name), cls):
                raise ParameterError(
                    f"{o}.{name} must be a {cls.__name__}, got {getattr(self, name)!r}"
                )
        check_int_range(o, "substeps", self.substeps, 1, 1000)
        check_range(
            o, "pressure_limit_factor", self.pressure_limit_factor, "-", 1.0, 10.0, low_open=True
        )
        check_range(o, "implicit_damping", self.implicit_damping, "N s/m", 0.0, 1e9)

    def packed(self, timestep: float = 0.0) -> np.ndarray:
        """The parameter row the compiled kernel reads, shape (N_PARAM,), SI units.

        With the physics ``timestep`` [s] the row also carries the sub-step propagators
        (their exp/cos/sin), so the kernel does not evaluate them every step.
        """
        v, s, c = self.valve, self.supply, self.cylinder
        row = np.zeros(N_PARAM)
        row[PARAM["supply_pressure"]] = s.supply_pressure
        row[PARAM["return_pressure"]] = s.return_pressure
        row[PARAM["bulk_modulus"]] = s.bulk_modulus
        row[PARAM["flow_coefficient"]] = v.discharge_coefficient * s.orifice_coefficient
        row[PARAM["transition_pressure"]] = s.laminar_transition_pressure
        row[PARAM["port_width"]] = v.port_width
        row[PARAM["radial_clearance"]] = v.radial_clearance
        row[PARAM["spool_travel_limit"]] = v.spool_travel_limit
        row[PARAM["spool_gain"]] = v.spool_gain
        row[PARAM["piston_area"]] = c.piston_area
        row[PARAM["chamber_volume"]] = c.chamber_volume
        row[PARAM["internal_conductance"]] = 1.0 / c.internal_leakage_resistance
        row[PARAM["external_conductance"]] = 1.0 / c.external_leakage_resistance
        row[PARAM["coil_inductance"]] = v.coil_inductance
        row[PARAM["coil_resistance"]] = v.coil_resistance
        row[PARAM["voltage_drive"]] = 1.0 if v.drive == "voltage" else 0.0
        row[PARAM["spool_natural_frequency"]] = v.spool_natural_frequency
        row[PARAM["spool_damping_ratio"]] = v.spool_damping_ratio
        row[PARAM["substeps"]] = float(self.substeps)
        row[PARAM["pressure_low"]] = 0.0
        row[PARAM["pressure_high"]] = self.pressure_limit_factor * s.supply_pressure
        row[PARAM["implicit_damping"]] = self.implicit_damping
        row[PARAM["anti_cavitation"]] = 1.0 if self.anti_cavitation else 0.0
        if timestep > 0.0:
            h = timestep / self.substeps
            wn, zeta = v.spool_natural_frequency, v.spool_damping_ratio
            wd = wn * math.sqrt(1.0 - zeta * zeta)
            row[PARAM["propagator_step"]] = h
            row[PARAM["spool_exp"]] = math.exp(-(zeta * wn) * h)
            row[PARAM["spool_cos"]] = math.cos(wd * h)
            row[PARAM["spool_sin"]] = math.sin(wd * h)
            row[PARAM["coil_decay"]] = math.exp(-v.coil_resistance * h / v.coil_inductance)
        return row
