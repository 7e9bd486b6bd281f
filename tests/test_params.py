"""Every invalid parameter raises a ParameterError naming field, value and unit."""

import math

import pytest

from ffstwin.controllers.pid import PidController, PidGains
from ffstwin.errors import ParameterError
from ffstwin.mjcf.rig import RigParams
from ffstwin.sim.actuators.hydraulic import (
    CylinderParams,
    EhvActuatorParams,
    HydraulicSupplyParams,
    ServoValveParams,
)

CASES = [
    (ServoValveParams, "spool_natural_frequency", -534.0, "rad/s"),
    (ServoValveParams, "spool_damping_ratio", 1.2, "-"),
    (ServoValveParams, "spool_damping_ratio", 0.0, "-"),
    (ServoValveParams, "saturation_current", 0.0, "A"),
    (ServoValveParams, "spool_travel_limit", math.nan, "m"),
    (ServoValveParams, "port_width", -2e-3, "m"),
    (ServoValveParams, "radial_clearance", -1e-6, "m"),
    (ServoValveParams, "discharge_coefficient", 1.5, "-"),
    (ServoValveParams, "coil_inductance", 0.0, "H"),
    (ServoValveParams, "coil_resistance", -100.0, "ohm"),
    (HydraulicSupplyParams, "supply_pressure", -2e7, "Pa"),
    (HydraulicSupplyParams, "return_pressure", 3e7, "Pa"),
    (HydraulicSupplyParams, "bulk_modulus", 0.0, "Pa"),
    (HydraulicSupplyParams, "density", math.inf, "kg/m^3"),
    (HydraulicSupplyParams, "laminar_transition_pressure", 0.0, "Pa"),
    (CylinderParams, "piston_area", 0.0, "m^2"),
    (CylinderParams, "chamber_volume", -1.0, "m^3"),
    (CylinderParams, "internal_leakage_resistance", -1.0, "Pa s/m^3"),
    (CylinderParams, "external_leakage_resistance", math.nan, "Pa s/m^3"),
    (CylinderParams, "half_stroke", 0.06, "m"),  # beyond the 50 mm oil column
    (RigParams, "moving_mass", 0.0, "kg"),
    (RigParams, "viscous_damping", -1.0, "N s/m"),
    (RigParams, "load_stiffness", -1.0, "N/m"),
    (RigParams, "timestep", 0.0, "s"),
    (RigParams, "end_stop_timeconst", 1e-5, "s"),  # below 2 * timestep
    (PidGains, "kp", -1.0, "A/m"),
    (PidGains, "output_limit", 0.0, "A"),
]


@pytest.mark.parametrize(
    "cls, field, value, unit", CASES, ids=[f"{c.__name__}.{f}" for c, f, *_ in CASES]
)
def test_invalid_parameter_names_field_value_unit(cls, field, value, unit):
    kwargs = {"kp": 1.0} if cls is PidGains and field != "kp" else {}
    with pytest.raises(ParameterError) as info:
        cls(**kwargs, **{field: value})
    msg = str(info.value)
    assert f"{cls.__name__}.{field}" in msg
    assert unit in msg
    assert "got" in msg


def test_error_is_a_value_error_with_readable_message():
    with pytest.raises(
        ValueError, match=r"HydraulicSupplyParams.supply_pressure must be > 0 Pa .*got -2e\+07"
    ):
        HydraulicSupplyParams(supply_pressure=-2e7)


def test_wrong_types_and_choices():
    with pytest.raises(ParameterError, match="drive must be one of"):
        ServoValveParams(drive="pwm")
    with pytest.raises(ParameterError, match="substeps must be an integer"):
        EhvActuatorParams(substeps=0)
    with pytest.raises(ParameterError, match="valve must be a ServoValveParams"):
        EhvActuatorParams(valve=HydraulicSupplyParams())
    with pytest.raises(ParameterError, match="must be a real number"):
        CylinderParams(piston_area="645 mm^2")
    with pytest.raises(ParameterError, match="period"):
        PidController(PidGains(kp=1.0), period=0.0)


def test_defaults_are_the_thesis_values():
    v, s, c = ServoValveParams(), HydraulicSupplyParams(), CylinderParams()
    assert (v.spool_natural_frequency, v.spool_damping_ratio) == (534.0, 0.48)
    assert v.saturation_current == pytest.approx(0.1332)
    assert (v.spool_travel_limit, v.port_width, v.radial_clearance) == (1e-3, 2e-3, 1e-6)
    assert (v.coil_inductance, v.coil_resistance, v.discharge_coefficient) == (0.59, 100.0, 0.611)
    assert (s.supply_pressure, s.bulk_modulus, s.density) == (2e7, 1.5e9, 867.0)
    assert (c.piston_area, c.chamber_volume) == (645e-6, 32.25e-6)
    r = RigParams()
    assert (r.moving_mass, r.viscous_damping, r.load_stiffness) == (9.0, 2000.0, 2000.0)
    # App B: Ko = Cd*sqrt(2/rho) = 0.0293
    # App B quotes 3 significant figures (0.611*sqrt(2/867) = 0.02935): half a unit is 1.7e-3
    assert EhvActuatorParams().packed()[3] == pytest.approx(0.0293, rel=2e-3)
