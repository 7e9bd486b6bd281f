"""The Appendix B constants of the elevator control-loading channel, SI (no heavy imports:
the native loop and the followers read them at start-up; :mod:`ffstwin.controllers.linear`
builds the state-space models from them)."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

from ffstwin.validation import check_range

__all__ = ["ColumnLinearParams"]


@dataclass(frozen=True)
class ColumnLinearParams:
    """Appendix B state-space parameters, SI (thesis values in cm, N, mA in the comments)."""

    piston_area: float = 15.22e-4  # m^2 (A = 15.22 cm^2, 2.36 in^2)
    model_damping: float = 154.3474  # N m s/rad (B = 15434.74 N cm s)
    linkage_damping: float = 2837.2  # N s/m (c = 28.372 N s/cm)
    valve_flow_gain: float = 89.309e-3  # m^3/(s A) (Ci = 89.309 cm^3/(s mA), 5.45 in^3/(s mA))
    valve_pressure_gain: float = 0.24243e-10  # m^5/(N s) (Cp = 0.24243 cm^5/(N s))
    pilot_force: float = 427.0  # N (Fp = 427 N, 96 lb), the step used in Figs 43-44
    max_spring_rate: float = 3253.96  # N m/rad (Gmax = 325396 N cm/rad, 28 800 lb in/rad)
    spring_rate: float = 1626.98  # N m/rad (G = Gmax/2)
    model_inertia: float = 6.7791  # N m s^2 (I = 677.91 N cm s^2, 60 lb in s^2)
    column_inertia: float = 4.2256  # N m s^2 (J = 422.56 N cm s^2, 37.4 lb in s^2)
    linkage_stiffness: float = 1.0695e6  # N/m (k = 10695 N/cm, 6107.86 lb/in)
    loadcell_gain: float = 0.0011240  # V/N (K1, 0.005 V/lb)
    valve_admittance: float = 1.56e-3  # A/V (K2 = 1.56 mA/V)
    position_gain: float = 300.47  # V/m (K3 = 3.0047 V/cm, 7.632 V/in)
    supply_pressure: float = 8.2728e6  # Pa (Ps = 827.28 N/cm^2, 1200 psi)
    rated_flow: float = 1.6387e-3  # m^3/s (qr = 1638.7 cm^3/s, 100 in^3/s)
    base_lever: float = 0.254  # m (Rb = 25.4 cm, 10 in)
    pilot_lever: float = 0.796925  # m (Rp = 79.6925 cm, 31.375 in)
    effective_volume: float = 1.9173e-4  # m^3 (VE = 191.73 cm^3, 11.7 in^3)
    gear_ratio: float = 0.59  # - (alpha, bell crank)
    bulk_modulus: float = 1.7235e9  # Pa (beta = 172350 N/cm^2, 250 000 psi)
    valve_damping_ratio: float = 0.2  # - (xi)
    valve_natural_frequency: float = 377.0  # rad/s (omega_n)
    loadcell_inertia_factor: float = 0.2  # - (K, Eq 35)

    def __post_init__(self) -> None:
        o = type(self).__name__
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "loadcell_inertia_factor":
                check_range(o, f.name, v, "-", 0.0, 1.0)
            else:
                check_range(o, f.name, v, "SI", 0.0, None, low_open=True)

    def with_spring_rate(self, g: float) -> ColumnLinearParams:
        return replace(self, spring_rate=g)
