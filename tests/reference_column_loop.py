"""The control-loading loop in Python, step by step, around an open-loop column twin.

The independent reference of the native loop (``ffstwin.controllers.column_loop``): the feel
model and follower objects of ``ffstwin.controllers`` run here in Python every physics step,
reading what the native loop reads at the moment it runs (inside ``mj_fwdActuation``): the
present state's positions and rates (``mj_fwdPosition``/``mj_fwdVelocity``): the link
element's force -k L - c L' (compliant) or the force MuJoCo applied with the cylinder over
the last step (rigid), the column acceleration over the last step, the piston position and
rate; and driving the valve current.
"""

import math

import mujoco
import numpy as np

from ffstwin.controllers.feel import SecondOrderFeel
from ffstwin.controllers.followers import Biquad
from ffstwin.sim.actuators.hydraulic import STATE
from ffstwin.sim.column.run import ColumnSimulation, loadcell_filter


def python_loop(config, pilot, trim, duration, feel=None):
    """Run the loop in Python; returns (t, model_angle, column_angle, valve_current) arrays."""
    with ColumnSimulation(config, native_loop=False) as cs:
        m, d, sim = cs.model, cs.sim.data, cs.sim
        sim.reset()
        follower = cs.follower
        coefficients = loadcell_filter(config, follower, m.opt.timestep)
        filt = Biquad(coefficients) if coefficients is not None else None
        feel = SecondOrderFeel(cs.loop_feel_params) if feel is None else feel
        inertia = feel.params.inertia if hasattr(feel, "params") else feel.forward_inertia
        lever = config.geometry.gear_ratio * config.geometry.base_lever
        valve = cs.params.valve
        flow_per_spool = valve.saturation_current / valve.spool_travel_limit * 89.309e-3
        adr = int(sim.coupling.act_adr[0])
        dt = m.opt.timestep
        n = int(round(duration / dt))
        out = np.zeros((n + 1, 4))
        out[0] = (d.time, 0.0, d.qpos[cs._col_q], 0.0)
        g = config.geometry
        link = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "linkage_spring")
        last_rate = d.qvel[cs._col_v]
        compensation = cs.loop(feel).static_compensation(dt)
        feel_angle = 0.0  # the model's angle before the present step (the MRAC's reference)
        for k in range(1, n + 1):
            t = d.time
            d.ctrl[cs._pilot] = pilot(t)
            feel.trim = trim(t)
            applied = d.actuator_force[cs._cyl]  # MuJoCo's, over the last step
            mujoco.mj_fwdPosition(m, d)
            mujoco.mj_fwdVelocity(m, d)
            acceleration = (d.qvel[cs._col_v] - last_rate) / dt
            last_rate = d.qvel[cs._col_v]
            inertia_term = g.loadcell_mass * g.gear_ratio * g.base_lever * acceleration
            if link >= 0:
                b = m.actuator_biasprm[link]
                force = (
                    b[0]
                    + b[1] * d.actuator_length[link]
                    + b[2] * d.actuator_velocity[link]
                    - inertia_term
                )
            else:
                force = (
                    g.piston_mass * m.actuator_gear[cs._cyl, 0] * acceleration
                    - applied
                    - inertia_term
                )
            dp = d.act[adr + STATE["pressure_a"]] - d.act[adr + STATE["pressure_b"]]
            shift, bias = compensation(
                force,
                dp,
                d.qpos[cs._col_q],
                feel_angle,
                config.geometry.gear_ratio * config.geometry.base_lever,
            )
            loadcell_torque = lever * force
            if filt is not None:
                loadcell_torque = filt(loadcell_torque)
            angle, rate, acc = feel.step(loadcell_torque, dt)
            feel_angle = angle
            extra = {}
            if getattr(follower, "needs_state", False):
                extra["state"] = (
                    d.act[adr + STATE["pressure_a"]] - d.act[adr + STATE["pressure_b"]],
                    flow_per_spool * d.act[adr + STATE["spool_position"]],
                    flow_per_spool * d.act[adr + STATE["spool_velocity"]],
                    d.qpos[cs._col_q],
                    d.qvel[cs._col_v],
                )
            current = follower.current(
                angle,
                rate,
                acc,
                d.actuator_length[cs._cyl],
                d.actuator_velocity[cs._cyl],
                loadcell_torque,
                inertia * acc,
                dt,
                shift,
                bias,
                **extra,
            )
            d.ctrl[cs._cyl] = current
            mujoco.mj_step(m, d)
            out[k] = (d.time, angle, d.qpos[cs._col_q], current)
        sim.check()
    assert all(math.isfinite(v) for v in out[-1])
    return out.T
