"""What the hydraulic power unit takes from the mains: supply flow, pump power, energy.

The power unit (HPU) is an electric motor driving a pressure-compensated variable pump that
holds the supply at P_S and delivers the flow the valves draw, no more.

**Supply flow.** Per valve, the flows through its two supply-side metering edges, P->A and
P->B (Eq 3-4 with the kernel's regularised orifice law and the areas of Eq 6-7,
:func:`~ffstwin.sim.actuators.hydraulic.flows.orifice_flows`). A critical-centre valve with radial
clearance c passes flow through all four edges, so at null the supply still feeds the
leakage to return. The cylinder's leakages (R_i across the piston, R_e from each chamber to
drain, Eq 8-9) are fed by the chambers, so they reach the supply through these two edges and
are counted there; the model has no path from supply to drain outside the metering edges (a
two-stage valve's pilot-stage flow is not modelled). The six valves share one supply line:
the pump delivers max(0, their summed net draw); a jack driven against its supply
(p_A > P_S) pushes oil back into the line for the others, and what the others do not draw is
not recovered (the pump has an outlet check valve and does not regenerate).

**Return side.** The pump draws from a tank at atmospheric pressure; the return flow at P_R
is throttled in the return line (filter, cooler) and not recovered, so the pump's hydraulic
power is P_S Q_S (gauge); P_R takes nothing off it (the thesis' P_R is 0 Pa anyway).

**Accumulator.** Not modelled for energy: while the pump runs the supply is P_S, constant
(the motion base's accumulator only feeds the jacks after a power loss,
:class:`~ffstwin.sim.motion.run.AccumulatorParams`); a sample whose supply pressure is
below the nominal P_S is one with the pump stopped (a power loss or a dump), which takes
nothing from the mains. An accumulator that buffered the flow peaks at about P_S would cut
the pump's peak flow, not the energy: that is P_S times the volume drawn either way.

**Mains.** P_in = P_S Q_S / (eta_v eta_hm eta_m) + P_standby while the pump runs: the
pump displaces Q_S / eta_v and its shaft takes P_S Q_S / (eta_v eta_hm), the motor that over
eta_m. The energy is P_in's time integral, a trapezoid over the samples: the motion base
records every motion tick (500 Hz, 2 ms; the physics step is 0.5 ms), which resolves the
flow up to 250 Hz (the valve spool's 60 Hz and the oil-column modes, 7-19 Hz, well inside):
a 1 Hz, 0.1 m heave sampled every 0.5 ms gives the same mean power within 0.03 %.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ffstwin.sim.actuators.hydraulic.flows import ORIFICES, orifice_flows
from ffstwin.sim.actuators.hydraulic.params import EhvActuatorParams
from ffstwin.validation import check_range

__all__ = [
    "HydraulicPowerUnit",
    "SupplyEnergy",
    "supply_flow",
    "pump_flow",
    "input_power",
    "supply_energy",
    "holding_flow",
    "holding_power",
    "PowerBalance",
    "power_balance",
]

_SA, _AT, _BT, _SB = (ORIFICES.index(n) for n in ("supply_a", "a_return", "b_return", "supply_b"))


@dataclass(frozen=True)
class HydraulicPowerUnit:
    """Electric motor + pressure-compensated variable pump at P_S.

    Attributes:
        pump_volumetric_efficiency: eta_v [-], delivered over displaced flow. Typical of an
            axial piston pump near its rated point: 0.92 (a typical value, not a given unit's).
        pump_hydromechanical_efficiency: eta_hm [-], hydraulic over shaft torque power at the
            displaced flow. Typical of an axial piston pump: 0.90 (typical, not a given unit's).
        motor_efficiency: eta_m [-], shaft over electric power. Typical of a 30-100 kW
            induction motor (IE3): 0.93 (typical, not a given unit's).
        standby_power: P_standby [W] the unit takes while running whatever the flow (a
            pressure-compensated pump at zero stroke still feeds its case leakage and
            friction, the motor its magnetising and iron losses: typically a few % of the
            rated power). Default 0: not modelled, the constant efficiencies stand for the
            losses (they understate them at small flows, holding included).
    """

    pump_volumetric_efficiency: float = 0.92  # - (typical axial piston pump)
    pump_hydromechanical_efficiency: float = 0.90  # - (typical axial piston pump)
    motor_efficiency: float = 0.93  # - (typical IE3 induction motor)
    standby_power: float = 0.0  # W (not modelled by default)

    def __post_init__(self) -> None:
        o = type(self).__name__
        for name in (
            "pump_volumetric_efficiency",
            "pump_hydromechanical_efficiency",
            "motor_efficiency",
        ):
            check_range(o, name, getattr(self, name), "-", 0.0, 1.0, low_open=True)
        check_range(o, "standby_power", self.standby_power, "W", 0.0, 1e7)

    @property
    def efficiency(self) -> float:
        """eta_v eta_hm eta_m [-]: hydraulic power delivered per electric power taken."""
        return (
            self.pump_volumetric_efficiency
            * self.pump_hydromechanical_efficiency
            * self.motor_efficiency
        )


@dataclass(frozen=True)
class SupplyEnergy:
    """What the power unit took over a run (SI).

    Attributes:
        energy_input_j: electric energy from the mains [J].
        hydraulic_energy_j: P_S Q_S delivered by the pump [J].
        mean_input_power_w: energy_input_j over the run's duration [W].
        supply_flow_peak_m3_s: the largest flow the pump delivered [m^3/s].
        duration_s: the run's span of samples [s].
        pump_stopped_s: time with the pump stopped (supply below nominal) [s].
    """

    energy_input_j: float
    hydraulic_energy_j: float
    mean_input_power_w: float
    supply_flow_peak_m3_s: float
    duration_s: float
    pump_stopped_s: float


@dataclass(frozen=True)
class PowerBalance:
    """Where one valve's hydraulic power goes, per sample [W] (:func:`power_balance`).

    Attributes:
        supplied: P_S (P->A + P->B) - P_R (A->T + B->T), the net power in at the ports.
        throttled: sum over the four metering edges of q dp (Eq 4), dissipated as heat.
        leaked: (p_A - p_B)^2 / R_i + (p_A^2 + p_B^2) / R_e, dissipated in the leakages.
        piston: A_p (p_A - p_B) dX_p/dt, the mechanical power out (Eq 10 times the velocity).

    supplied - throttled - leaked - piston is the rate the oil's compression stores energy
    (sum of p V / beta dp/dt over the chambers, Eq 8-9): over whole periods of a steady run
    it integrates to about nothing.
    """

    supplied: np.ndarray
    throttled: np.ndarray
    leaked: np.ndarray
    piston: np.ndarray


def supply_flow(spool_position, pressure_a, pressure_b, params_row, supply_pressure=None):
    """Net flow one valve draws from the supply, P->A + P->B (Eq 4) [m^3/s].

    Args:
        spool_position [m], pressure_a [Pa], pressure_b [Pa]: broadcastable arrays.
        params_row: the valve's packed row (:meth:`EhvActuatorParams.packed`).
        supply_pressure: P_S [Pa] per sample (broadcast); None: the row's.

    Returns:
        the broadcast shape; negative where the valve pushes oil back into the supply.
    """
    q = orifice_flows(spool_position, pressure_a, pressure_b, params_row, supply_pressure)
    return q[..., _SA] + q[..., _SB]


def pump_flow(valve_supply_flows, axis: int = -1) -> np.ndarray:
    """What the pump delivers to valves sharing its line: max(0, sum over ``axis``) [m^3/s]."""
    return np.maximum(np.sum(valve_supply_flows, axis=axis), 0.0)


def input_power(
    supply_pressure, flow, unit: HydraulicPowerUnit, nominal_supply_pressure: float
) -> tuple[np.ndarray, np.ndarray]:
    """(mains power [W], hydraulic power P_S Q [W]) per sample; zero where the pump is stopped.

    Args:
        supply_pressure: P_S per sample [Pa], shape (n,).
        flow: the valves' summed net draw per sample [m^3/s], shape (n,); the pump delivers
            max(0, flow) (:func:`pump_flow`).
        unit: the power unit.
        nominal_supply_pressure: the pump's compensator setting [Pa]; a sample below it (by
            more than 1e-9 of it) has the pump stopped.
    """
    ps = np.asarray(supply_pressure, dtype=float)
    running = _running(ps, nominal_supply_pressure)
    hydraulic = np.where(running, ps * np.maximum(np.asarray(flow, dtype=float), 0.0), 0.0)
    mains = np.where(running, hydraulic / unit.efficiency + unit.standby_power, 0.0)
    return mains, hydraulic


def _running(supply_pressure: np.ndarray, nominal: float) -> np.ndarray:
    """The samples with the pump running: the supply at its nominal P_S."""
    return supply_pressure >= nominal * (1.0 - 1e-9)


def supply_energy(
    t, supply_pressure, flow, unit: HydraulicPowerUnit, nominal_supply_pressure: float
) -> SupplyEnergy:
    """The run's energy from the mains: :func:`input_power` integrated over ``t`` (trapezoid).

    Args:
        t: sample times [s], shape (n,), increasing. supply_pressure [Pa], flow [m^3/s]: shape
            (n,) as :func:`input_power`'s. unit, nominal_supply_pressure: as there.
    """
    t = np.asarray(t, dtype=float)
    ps = np.asarray(supply_pressure, dtype=float)
    flow = np.asarray(flow, dtype=float)
    mains, hydraulic = input_power(ps, flow, unit, nominal_supply_pressure)
    running = _running(ps, nominal_supply_pressure)
    duration = float(t[-1] - t[0]) if t.size else 0.0
    energy = float(np.trapezoid(mains, t)) if t.size > 1 else 0.0
    return SupplyEnergy(
        energy_input_j=energy,
        hydraulic_energy_j=float(np.trapezoid(hydraulic, t)) if t.size > 1 else 0.0,
        mean_input_power_w=energy / duration if duration > 0 else 0.0,
        supply_flow_peak_m3_s=float(np.max(np.where(running, flow, 0.0), initial=0.0)),
        duration_s=duration,
        pump_stopped_s=float(np.sum(np.diff(t)[~running[1:]])),
    )


def power_balance(
    spool_position, pressure_a, pressure_b, piston_velocity, params: EhvActuatorParams
) -> PowerBalance:
    """The power balance of valves and cylinders at recorded states (broadcast arrays).

    Args:
        spool_position [m], pressure_a [Pa], pressure_b [Pa], piston_velocity dX_p/dt [m/s]:
            broadcastable arrays (e.g. (n, 6): n samples of six jacks).
        params: the valves and cylinders (alike), at their own P_S.
    """
    s, c = params.supply, params.cylinder
    pa, pb = np.asarray(pressure_a, dtype=float), np.asarray(pressure_b, dtype=float)
    q = orifice_flows(spool_position, pa, pb, params.packed())
    ps, pr = s.supply_pressure, s.return_pressure
    drops = {_SA: ps - pa, _AT: pa - pr, _BT: pb - pr, _SB: ps - pb}  # across each edge
    return PowerBalance(
        supplied=ps * (q[..., _SA] + q[..., _SB]) - pr * (q[..., _AT] + q[..., _BT]),
        throttled=sum(q[..., k] * dp for k, dp in drops.items()),
        leaked=(pa - pb) ** 2 / c.internal_leakage_resistance
        + (pa**2 + pb**2) / c.external_leakage_resistance,
        piston=c.piston_area * (pa - pb) * np.asarray(piston_velocity, dtype=float),
    )


def _law(k_area: float, dp: float, p_cr: float) -> float:
    """The kernel's regularised orifice law, k_area dp / (dp^2 + p_cr^2)^(1/4) [m^3/s]."""
    return k_area * dp / math.sqrt(math.sqrt(dp * dp + p_cr * p_cr))


def holding_flow(params: EhvActuatorParams, load_pressure: float) -> float:
    """Supply flow of one valve holding a still piston against ``load_pressure`` [m^3/s].

    Held still, each chamber's inflow equals its outflow with the spool off null by the
    offset that sustains the load: in the loaded chamber (A for a positive load) the opened
    meter-in edge passes what the closed meter-out edge and the leakage pass, in the other
    the opened meter-out edge what the closed meter-in edge passes. The two balances with one
    spool offset put p_A + p_B = P_S + P_R (Eq 4, 6-7: the ratio of opened to closed area is
    the same in both), so p_hi = (P_S + P_R + |p_L|)/2, p_lo = (P_S + P_R - |p_L|)/2, and the
    supply feeds the two closed edges and the leakage:

        Q_S = K w c [f(p_hi - P_R) + f(P_S - p_lo)] + |p_L| / R_i + p_hi / R_e

    with K = C_d sqrt(2/rho) and f the regularised sqrt of Eq 3 (laminar below p_cr). The
    leakage terms assume it small beside the null flow (the thesis' 1e20 Pa s/m^3: 2e-13
    m^3/s against 1.6e-5 of the motion base's valve).

    Args:
        params: the valve and cylinder.
        load_pressure: p_L = F / A_p the piston holds [Pa] (positive: extending).
    """
    v, s, c = params.valve, params.supply, params.cylinder
    ps, pr, pcr = s.supply_pressure, s.return_pressure, s.laminar_transition_pressure
    k_closed = v.discharge_coefficient * s.orifice_coefficient * v.port_width * v.radial_clearance
    p_load = abs(float(load_pressure))
    p_hi, p_lo = (ps + pr + p_load) / 2, (ps + pr - p_load) / 2
    leak = p_load / c.internal_leakage_resistance + p_hi / c.external_leakage_resistance
    return _law(k_closed, p_hi - pr, pcr) + _law(k_closed, ps - p_lo, pcr) + leak


def holding_power(
    params: EhvActuatorParams, load_pressures, unit: HydraulicPowerUnit | None = None
) -> float:
    """Mains power to hold still pistons against ``load_pressures`` [W], by hand.

    P_S sum_i :func:`holding_flow` (p_L,i) / (eta_v eta_hm eta_m) + P_standby: what a
    critical-centre valve leaks at null under load, the whole cost of holding with a
    pressure-compensated pump. For the motion base at neutral (six jacks at 2.54 MPa of
    static load, valves of 0.16 m port width and 0.5 um clearance at 20.7 MPa) it is
    9.6e-5 m^3/s (5.8 L/min): 1.99 kW of hydraulic power, 2.58 kW from the mains with the
    default unit (:func:`ffstwin.sim.motion.holding.holding_power_by_hand`). Evaluating the
    orifice law at spool null instead, with the chambers at the same pressures, gives 6 %
    less: at null the chambers would not hold the load (the meter-in edge of the loaded
    chamber passes less than its meter-out edge), so that is not the holding state.

    Args:
        params: the valves and cylinders (alike). load_pressures: p_L per valve [Pa].
        unit: the power unit (default :class:`HydraulicPowerUnit`).
    """
    unit = unit or HydraulicPowerUnit()
    flow = sum(holding_flow(params, p) for p in np.atleast_1d(load_pressures))
    return params.supply.supply_pressure * flow / unit.efficiency + unit.standby_power
