"""The control-loading loop as one native controller: load cell -> feel model -> follower.

Every physics step (2 kHz), inside the MuJoCo step of the column's EHV actuator:

1. the **load cell** (thesis Eq 35), sampled at the step start: compliant linkage, the link
   element's force -k L - c L' in the present state less the inertia of the effective mass
   beyond the cell, m_lc alpha R_b theta''; rigid, the piston's inertial force less the
   cylinder force, m_p x_p'' - A (p_A - p_B), less the same term. The accelerations are those
   of the last step, (theta'_now - theta'_last) / dt, with theta'_last a state of the loop:
   the reading is a function of the MuJoCo state alone, so rollouts reproduce it;
2. its torque alpha R_b F about the pivot, through the compensation filter (a notch at the
   linkage resonance or a low-pass against the oil-column ring; a biquad, or none);
3. the **feel model**: Eq 24/25 (:class:`~ffstwin.controllers.feel.SecondOrderFeel`) or the
   forward/aft-mass model (:class:`~ffstwin.controllers.feel.ForwardAftFeel`), trim torque
   from the actuator's ctrl [N m];
4. the **follower** (Fig 46 position, Fig 50 velocity, Fig 56 digital, LQR) -> valve current,
   its piston reference shifted and its current biased by the static compensation
   (:mod:`~ffstwin.controllers.static_compensation`: the linkage stretch and the valve's
   leakage flow under a steady load);
5. the **oscillation monitor** (:mod:`~ffstwin.controllers.oscillation_monitor`) on p_A - p_B:
   a sustained oscillation trips the channel (valve to null, bypass open; latched); the
   **load-cell monitor** (:mod:`~ffstwin.controllers.loadcell_monitor`) on the reading of
   step 1: out of range (rejected, counted) or disagreeing with the cylinder's force trips it.

The arithmetic is that of the Python classes, operation for operation, so the native loop
and the Python objects agree to the last bit (``tests/test_column_loop.py``). Its states are
activations of the EHV actuator (``COLUMN_STATE``), its parameters the row ``COLUMN_PARAM``.
"""

from __future__ import annotations

import dataclasses
from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from ffstwin.controllers.feel import ForwardAftFeel, NonlinearForces, SecondOrderFeel
from ffstwin.controllers.followers import DigitalServo
from ffstwin.controllers.loadcell_monitor import LoadCellMonitorParams
from ffstwin.controllers.oscillation_monitor import OscillationMonitorParams
from ffstwin.controllers.static_compensation import StaticCompensation

__all__ = [
    "ColumnLoop",
    "COLUMN_STATE",
    "COLUMN_PARAM",
    "FEELS",
    "FOLLOWERS",
    "LOADCELLS",
]

FORCE_FIELDS = tuple(f.name for f in dataclasses.fields(NonlinearForces))

COLUMN_STATE = {
    name: i
    for i, name in enumerate(
        (
            "valve_command",  # the follower's output [A]
            "loadcell_force",  # the raw load-cell reading the step used [N]
            "feel_angle",
            "feel_rate",
            "feel_acceleration",  # the model (forward mass) [rad, rad/s, rad/s^2]
            "aft_angle",
            "aft_rate",  # the aft mass (forward/aft model) [rad, rad/s]
            "aft_count",  # forward steps since the last aft step [-]
            "feel_time",  # the model's clock (stick shaker) [s]
            "cable_torque",  # the last cable torque [N m]
            "filter_z1",
            "filter_z2",  # compensation filter memories (direct form II transposed)
            "last_column_rate",  # the column rate at the last step start [rad/s]
            "static_force",  # the load-cell force, low-passed (static compensation) [N]
            "static_pressure",  # p_A - p_B, low-passed (static compensation) [Pa]
            "static_error",  # column angle - model angle, low-passed (MRAC) [rad]
            "compliance_adjust",  # the adapted compliance less the assumed one (MRAC) [m/N]
            # oscillation monitor (ffstwin.controllers.oscillation_monitor)
            "monitor_highpass_out",  # high-passed p_A - p_B [Pa]
            "monitor_last_pressure",  # p_A - p_B of the last step [Pa]
            "monitor_peak",  # the present half cycle's largest |high-passed| [Pa]
            "monitor_last_peak",  # the last half cycle's [Pa]
            "monitor_count",  # half cycles in a row above the threshold, not decaying
            "monitor_clock",  # s since the loop started
            "tripped",  # 1 once the monitor tripped the channel (latched)
            "trip_time",  # monitor_clock when it tripped [s]
            "last_motion_rate",  # the cab's angular rate about the hinge, last step [rad/s]
            # load-cell monitor (ffstwin.controllers.loadcell_monitor)
            "loadcell_good",  # the last reading in range [N]
            "loadcell_rejects",  # the leaky count of rejected readings [-]
            "cell_disagreement",  # cell + cylinder torque about the pivot, low-passed [N m]
            "cell_disagreement_time",  # s it has been beyond the threshold
            "trip_cause",  # TRIP_CAUSES code of the latched trip (0: none)
        )
    )
}

COLUMN_PARAM = {
    name: i
    for i, name in enumerate(
        (
            "feel",
            "follower",
            "loadcell",
            "filter_on",
            # load cell
            "linkage_actuator",
            "linkage_bias0",
            "linkage_bias1",
            "linkage_bias2",
            "column_dof",
            "column_qpos",
            "piston_mass_gear",
            "loadcell_inertial",
            "lever",
            # feel: Eq 24/25 (the aft mass of the forward/aft model)
            "inertia",
            "damping",
            "spring_rate",
            # forward/aft model
            "forward_inertia",
            "cable_stiffness",
            "cable_damping",
            "backlash",
            "aft_every",
            *FORCE_FIELDS,  # NonlinearForces, field by field
            "shaker_on",
            # followers
            "piston_per_angle",
            "current_limit",
            "position_gain_only",
            "flow_gain",
            "position_gain",
            "rate_gain",
            "acceleration_gain",
            "force_gain",
            "model_inertia",
            "lqr_k0",
            "lqr_k1",
            "lqr_k2",
            "lqr_k3",
            "lqr_k4",
            "lqr_k5",
            "lqr_area",
            "base_lever",
            "gear_ratio",
            "flow_per_spool",
            # static compensation: piston reference shift -compliance * F, leakage current
            "static_compliance",
            "leakage_current_gain",
            "static_filter",
            "adaptation_rate",
            "adaptation_floor",
            "adjust_low",
            "adjust_high",
            # oscillation monitor
            "monitor_on",
            "monitor_highpass",
            "monitor_threshold",
            "monitor_persistence",
            "monitor_half_cycles",
            "bypass_decay",
            # compensation filter
            "filter_b0",
            "filter_b1",
            "filter_b2",
            "filter_a1",
            "filter_a2",
            # motion compensation: the cab's angular acceleration about the hinge (the qvel of
            # the platform's angular dof, differenced) times the inertia the load cell carries
            "motion_dof",
            "motion_inertia",
            # ... and the column's mass unbalance m r (forward, up) [kg m] under the specific
            # force the pivot's accelerometer (its sensordata address; -1: none) reads
            "pivot_accelerometer",
            "unbalance_x",
            "unbalance_z",
            # the load cell's reading = gain x its force + offset (1, 0: healthy; the faults of
            # ffstwin.sim.faults change them during a run) and its monitor
            "loadcell_gain",
            "loadcell_offset",
            "cell_monitor_on",
            "cell_range",
            "cell_reject_leak",
            "cell_reject_limit",
            "cell_filter",
            "cell_threshold",
            "cell_persistence",
        )
    )
}

FEELS = {"eq24": 0, "forward-aft": 1}
FOLLOWERS = {"position": 0, "velocity": 1, "digital": 2, "lqr": 3, "mrac": 2}
LOADCELLS = {"linkage": 1, "rigid": 2}

# index records for the compiled code (numba freezes namedtuple globals as constants)
_S = namedtuple("ColumnStateIndex", COLUMN_STATE)(**COLUMN_STATE)
_P = namedtuple("ColumnParamIndex", COLUMN_PARAM)(**COLUMN_PARAM)


@dataclass(frozen=True)
class ColumnLoop:
    """The controller parameters of the column's EHV actuator (``make_ehv_actuator``).

    Args:
        feel: a :class:`SecondOrderFeel` or :class:`ForwardAftFeel` (its parameters; its
            present state is not used: the loop starts at rest).
        follower: one of the followers of :mod:`ffstwin.controllers.followers`.
        loadcell: "linkage" (the compliant link element) or "rigid".
        linkage_actuator: id of the link element (an affine passive actuator), and its
            ``linkage_bias`` (b0, b1, b2): force b0 + b1 L + b2 L' [N].
        column_dof, column_qpos: the column hinge's addresses in qvel and qpos.
        piston_mass_gear: m_p times the cylinder's gear [kg or kg m] (rigid load cell).
        loadcell_inertial: m_lc alpha R_b [kg m/rad] (Eq 35). lever: alpha R_b [m].
        loadcell_filter: biquad (b0, b1, b2, a1, a2) on the load-cell torque, or None.
        flow_per_spool: valve flow per spool displacement [m^2/s] (LQR's flow measurement).
        static_compliance, leakage_current_gain, static_filter_hz: the static compensation
            (:mod:`ffstwin.controllers.static_compensation`): 1/k [m/N], C_p / C_i [A/Pa],
            the low-pass [Hz] (0, 0: off).
        monitor: the oscillation monitor (None: off); supply_pressure [Pa] scales it.
        loadcell_monitor: the load-cell monitor (None: off); with ``piston_area`` and
            ``supply_pressure`` it sizes the cell's range.
    """

    feel: SecondOrderFeel | ForwardAftFeel
    follower: object
    loadcell: str
    linkage_actuator: int
    linkage_bias: tuple[float, float, float]
    column_dof: int
    column_qpos: int
    piston_mass_gear: float
    loadcell_inertial: float
    lever: float
    loadcell_filter: tuple[float, float, float, float, float] | None
    flow_per_spool: float
    static_compliance: float = 0.0
    leakage_current_gain: float = 0.0
    static_filter_hz: float = 0.0
    compliance_adaptation: float = 0.0  # 1/s, the MRAC follower's (0: none)
    monitor: OscillationMonitorParams | None = None
    supply_pressure: float = 0.0  # Pa, scales the monitor's threshold
    motion_dof: int = -1  # the cab's angular dof about the hinge axis (-1: a fixed column)
    motion_inertia: float = 0.0  # kg m^2 the load cell carries when the cab turns
    pivot_accelerometer: int = -1  # sensordata address of the pivot's accelerometer (-1: none)
    unbalance: tuple[float, float] = (0.0, 0.0)  # m r (forward, up) [kg m]
    loadcell_monitor: LoadCellMonitorParams | None = None
    piston_area: float = 0.0  # m^2, sizes the load-cell monitor's range (the stall force)

    def static_compensation(self, dt: float) -> StaticCompensation:
        """The loop's static compensation (its Python object, at rest) at step ``dt``."""
        return StaticCompensation(
            self.static_compliance,
            self.leakage_current_gain,
            self.static_filter_hz,
            dt,
            adaptation_rate=self.compliance_adaptation,
        )

    def packed(self, dt: float) -> np.ndarray:
        """The parameter row (``COLUMN_PARAM``); ``dt`` is the step the loop runs at [s]."""
        row = np.zeros(len(COLUMN_PARAM))

        def put(name, value):
            row[COLUMN_PARAM[name]] = float(value)

        fo = self.follower
        g = fo.geometry
        put("follower", FOLLOWERS[fo.name])
        put("motion_dof", self.motion_dof)
        put("motion_inertia", self.motion_inertia)
        put("pivot_accelerometer", self.pivot_accelerometer)
        put("unbalance_x", self.unbalance[0])
        put("unbalance_z", self.unbalance[1])
        put("loadcell", LOADCELLS[self.loadcell])
        for name in (
            "linkage_actuator",
            "column_dof",
            "column_qpos",
            "piston_mass_gear",
            "loadcell_inertial",
            "lever",
            "flow_per_spool",
            "static_compliance",
            "leakage_current_gain",
        ):
            put(name, getattr(self, name))
        comp = self.static_compensation(dt)
        put("static_filter", comp.smoothing)
        put("adaptation_rate", comp.adaptation_rate)
        put("adaptation_floor", comp.adaptation_floor)
        low, high = comp.adjust_bounds
        put("adjust_low", low)
        put("adjust_high", high)
        if self.monitor is not None:
            for name, value in self.monitor.coefficients(dt, self.supply_pressure).items():
                put(name, value)
        put("loadcell_gain", 1.0)
        if self.loadcell_monitor is not None:
            stall = g.piston_per_angle * self.piston_area * self.supply_pressure / self.lever
            for name, value in self.loadcell_monitor.coefficients(dt, stall).items():
                put(name, value)
        for j in range(3):
            put(f"linkage_bias{j}", self.linkage_bias[j])
        feel = self.feel
        aft = feel.aft.params if isinstance(feel, ForwardAftFeel) else feel.params
        put("inertia", aft.inertia)
        put("damping", aft.scheduled_damping)
        put("spring_rate", aft.scheduled_spring_rate)
        if isinstance(feel, ForwardAftFeel):
            put("feel", FEELS["forward-aft"])
            for name in (
                "forward_inertia",
                "cable_stiffness",
                "cable_damping",
                "backlash",
                "aft_every",
            ):
                put(name, getattr(feel, name))
            f = feel.forces
            for name in FORCE_FIELDS:
                put(name, getattr(f, name))
            put("shaker_on", feel.shaker_on)
            put("model_inertia", feel.forward_inertia)
        else:
            put("feel", FEELS["eq24"])
            put("model_inertia", aft.inertia)
        put("piston_per_angle", g.piston_per_angle)
        put("current_limit", g.current_limit)
        put("base_lever", g.base_lever)
        put("gear_ratio", g.gear_ratio)
        if fo.name == "position":
            put("position_gain_only", fo.gain)
        else:
            put("flow_gain", fo.flow_gain)
            put("position_gain", fo.position_gain)
            put("rate_gain", fo.rate_gain)
        if isinstance(fo, DigitalServo):  # and the MRAC follower built on it
            put("acceleration_gain", fo.acceleration_gain)
            put("force_gain", fo.force_gain)
        if fo.name == "lqr":
            for j in range(6):
                put(f"lqr_k{j}", fo.gain[j])
            put("lqr_area", fo.area)
        if self.loadcell_filter is not None:
            put("filter_on", 1.0)
            for name, v in zip(
                ("filter_b0", "filter_b1", "filter_b2", "filter_a1", "filter_a2"),
                self.loadcell_filter,
                strict=True,
            ):
                put(name, v)
        return row
