"""The control-loading channel inside a model spec: the follower, the column's EHV actuator with
its native loop (load cell, feel model, follower), and what a run records - for the column on
its own (:class:`~ffstwin.sim.column.run.ColumnSimulation`) and for the column in the cab of
the composed twin (:mod:`ffstwin.sim.twin.run`), where its names carry a prefix."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from ffstwin.controllers.appendix_b import ColumnLinearParams
from ffstwin.controllers.column_loop import COLUMN_STATE, ColumnLoop
from ffstwin.controllers.feel import FeelParams, SecondOrderFeel
from ffstwin.controllers.followers import DigitalServo, FollowerGeometry, LqrFollower
from ffstwin.errors import FfstwinError
from ffstwin.mjcf.column import LinkageForce
from ffstwin.sim.coupling import actuator_block, make_ehv_actuator
from ffstwin.sim.recording import LoadedLog, StateLog

__all__ = ["ColumnChannel"]


class ColumnChannel:
    """The column's follower and EHV actuator configured in ``spec`` (before it is compiled).

    Args:
        spec: a spec holding the column (``build_column_spec``'s bodies, names ``prefix`` +).
        config: a :class:`~ffstwin.sim.column.run.ColumnConfig`.
        prefix: the column's name prefix ("" alone, "column/" in the twin).
        native_loop: the cylinder's controller is the native loop (else its ctrl is the valve
            current [A]).
    """

    def __init__(self, spec: mujoco.MjSpec, config, prefix: str = "", native_loop: bool = True):
        from ffstwin.sim.column.run import SCHEMES, _scale_position_gain, column_actuator_params

        self.config = cfg = config
        self.prefix = prefix
        self.params = column_actuator_params(cfg.geometry.timestep)
        self.follower = SCHEMES[cfg.scheme](
            FollowerGeometry(
                cfg.geometry.gear_ratio,
                cfg.geometry.base_lever,
                self.params.valve.saturation_current,
            ),
            **(
                {"rigid": cfg.linkage == "rigid"}
                if issubclass(SCHEMES[cfg.scheme], (DigitalServo, LqrFollower))
                else {}
            ),
        )
        if cfg.position_gain_scale != 1.0:
            _scale_position_gain(self.follower, cfg.position_gain_scale)
        # the addresses the loop reads are those of this spec once compiled
        probe = spec.compile()
        self._loadcell = self._linkage_force(probe)
        self.column_qpos = int(probe.jnt_qposadr[probe.joint(prefix + "column").id])
        self._probe = probe
        self.motion_dof = self._motion_dof(probe) if cfg.motion_compensation else -1
        # the pivot's accelerometer, read by the compensation of an unbalanced column
        sensor = mujoco.mj_name2id(
            probe, mujoco.mjtObj.mjOBJ_SENSOR, prefix + "pivot_accelerometer"
        )
        unbalanced = any(d != 0.0 for d in cfg.geometry.mass_offset)
        self.pivot_accelerometer = (
            int(probe.sensor_adr[sensor])
            if self.motion_dof >= 0 and sensor >= 0 and unbalanced
            else -1
        )  # a balanced column takes no moment from it: no work for it in every step
        self.native_loop = native_loop
        controller = self.loop(SecondOrderFeel(self.loop_feel_params)) if native_loop else None
        make_ehv_actuator(
            spec.actuator(prefix + "cylinder"),
            self.params,
            controller=controller,
            timestep=cfg.geometry.timestep,
        )

    def _motion_dof(self, model: mujoco.MjModel) -> int:
        """The cab's angular dof about the column's hinge: the ``platform`` free joint's local
        angular velocity component along the hinge axis (-1: no moving platform here)."""
        free = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "platform")
        if free < 0:
            return -1
        hinge = model.joint(self.prefix + "column")
        axis = np.abs(np.asarray(hinge.axis))  # in the column's body frame, aligned with the cab
        k = int(np.argmax(axis))
        if axis[k] < 1.0 - 1e-9:
            raise FfstwinError(f"the column hinge axis {hinge.axis} is not a cab axis")
        return int(model.jnt_dofadr[free]) + 3 + k

    def _linkage_force(self, model: mujoco.MjModel) -> LinkageForce:
        g = self.config.geometry
        return LinkageForce(
            model, g.piston_mass, g.loadcell_mass, g.gear_ratio, g.base_lever, prefix=self.prefix
        )

    def bind(self, model: mujoco.MjModel) -> None:
        """Resolve the compiled model's ids: ``pilot``, ``cylinder``, the column's qpos/dof."""
        p = self.prefix
        self.model = model
        self.pilot = model.actuator(p + "pilot").id
        self.cylinder = model.actuator(p + "cylinder").id
        self.column_q = int(model.jnt_qposadr[model.joint(p + "column").id])
        self.column_v = int(model.jnt_dofadr[model.joint(p + "column").id])
        self.loadcell = self._linkage_force(model)

    @property
    def loop_feel_params(self) -> FeelParams:
        """The Eq 24/25 parameters the loop's model runs with: ``config.feel``, its inertia less
        the column's J when ``inertia_compensation`` is on. The load cell sits in the linkage,
        so the column's own inertia is outside what it measures: a model of inertia I driven by
        it leaves the pilot (and a free response) with I + J, a damping ratio of 0.58 instead
        of the model's 0.73 and an 11 % overshoot instead of 3.3 %."""
        f, j = self.config.feel, self.config.geometry.column_inertia
        if not self.config.inertia_compensation:
            return f
        if f.inertia <= j:
            raise FfstwinError(
                f"ColumnConfig.feel.inertia {f.inertia:g} N m s^2 must exceed the column's own "
                f"inertia {j:g} N m s^2 for the inertia compensation (or set "
                "inertia_compensation=False)"
            )
        return dataclasses.replace(f, inertia=f.inertia - j)

    def loop(self, feel) -> ColumnLoop:
        """The native loop's parameters with ``feel`` (a SecondOrderFeel or ForwardAftFeel)."""
        from ffstwin.sim.column.run import loadcell_filter

        cfg, lc = self.config, self._loadcell
        valve = self.params.valve
        m = self._probe
        link = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, self.prefix + "linkage_spring")
        bias = (
            tuple(float(b) for b in m.actuator_biasprm[link, :3]) if link >= 0 else (0.0, 0.0, 0.0)
        )
        # C_p / C_i: the current that passes the cross-port leakage per pascal held
        leakage = 1.0 / (
            self.params.cylinder.internal_leakage_resistance * ColumnLinearParams().valve_flow_gain
        )
        on = cfg.static_compensation
        assumed = (
            -bias[1] if cfg.controller_linkage_stiffness is None
            else cfg.controller_linkage_stiffness
        )  # fmt: skip
        return ColumnLoop(
            feel=feel,
            follower=self.follower,
            loadcell="linkage" if link >= 0 else "rigid",
            linkage_actuator=max(link, 0),
            linkage_bias=bias,
            column_dof=lc.dof,
            column_qpos=self.column_qpos,
            piston_mass_gear=lc.piston_mass * lc.gear,
            loadcell_inertial=lc.inertial,
            lever=cfg.geometry.gear_ratio * cfg.geometry.base_lever,
            loadcell_filter=loadcell_filter(cfg, self.follower, cfg.geometry.timestep),
            # the valve flow from the spool: q_i = C_i (I_sat / X_lim) x_v
            flow_per_spool=valve.saturation_current
            / valve.spool_travel_limit
            * ColumnLinearParams().valve_flow_gain,
            static_compliance=1.0 / assumed if link >= 0 and on else 0.0,
            leakage_current_gain=leakage if on else 0.0,
            static_filter_hz=cfg.static_filter_hz,
            compliance_adaptation=(
                getattr(self.follower, "compliance_adaptation", 0.0) if on else 0.0
            ),
            monitor=cfg.monitor,
            loadcell_monitor=cfg.loadcell_monitor,
            piston_area=self.params.cylinder.piston_area,
            supply_pressure=self.params.supply.supply_pressure,
            motion_dof=self.motion_dof,
            motion_inertia=cfg.geometry.column_inertia,
            pivot_accelerometer=self.pivot_accelerometer,
            unbalance=tuple(cfg.geometry.column_mass * d for d in cfg.geometry.mass_offset),
        )

    def record(self, log: StateLog):
        """The column's signals of a run, derived from its state log (``ColumnRecord``, SI)."""
        return self.record_states(log.states)

    def record_states(self, states: np.ndarray):
        """The column's signals of state rows ``states`` (``ColumnRecord``, SI; copies)."""
        from ffstwin.sim.column.run import ColumnRecord

        m = self.model
        loaded = LoadedLog(model=m, model_xml="", states=states)
        act, qpos, ctrl = loaded.act, loaded.qpos, loaded.ctrl
        block = actuator_block(m, self.cylinder)
        joint = int(m.actuator_trnid[self.cylinder, 0])
        piston = m.actuator_gear[self.cylinder, 0] * qpos[:, m.jnt_qposadr[joint]]
        adr = block.controller_adr
        return ColumnRecord(
            t=loaded.time.copy(),
            model_angle=act[:, adr + COLUMN_STATE["feel_angle"]].copy(),
            column_position=qpos[:, self.column_q].copy(),
            piston_position=piston,
            pressure_difference=block.hydraulic(act, "pressure_a")
            - block.hydraulic(act, "pressure_b"),
            loadcell_force=act[:, adr + COLUMN_STATE["loadcell_force"]].copy(),
            pilot_force=ctrl[:, self.pilot].copy(),
            valve_current=act[:, adr + COLUMN_STATE["valve_command"]].copy(),
            tripped=act[:, adr + COLUMN_STATE["tripped"]].copy(),
            trip_cause=act[:, adr + COLUMN_STATE["trip_cause"]].copy(),
        )
