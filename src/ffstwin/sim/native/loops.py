"""The closed loops the native library runs: no Python between physics steps.

A compiled loop calls MuJoCo's own ``mj_step`` and ``mj_getState`` (through their C
addresses, passed in at run time) and, between them, sets the inputs and runs the host-rate
controllers (the motion control module), writes the lossless state log and checks health
after every step. It stops at the first step whose actuator status or a fatal MuJoCo warning
is set and returns how many steps it completed. Compiled into the native library
(:mod:`ffstwin.sim.native.build`); :mod:`ffstwin.sim.native_loop` is the Python side.
"""

from __future__ import annotations

import math

from numba import njit

from ffstwin.controllers.motion_kernels import motion_event, motion_tick
from ffstwin.controllers.motion_layout import MC_PARAM, MC_STATE
from ffstwin.sim.actuators.electric.bus import BUS
from ffstwin.sim.actuators.electric.bus_kernel import bus_tick
from ffstwin.sim.native.intrinsics import mj_get_state, mj_step
from ffstwin.washout.kernel import washout_run

__all__ = ["run_inputs", "run_motion"]

_RATE0 = MC_STATE["rate0"]
_EXT0, _MODE, _POWER_LOST, _DT = (
    MC_STATE["extension0"],
    MC_STATE["mode"],
    MC_STATE["power_lost"],
    MC_PARAM["dt"],
)
_MT = MC_STATE["mode_time"]
_BUS_V = BUS["voltage"]
# the accumulator vector of run_motion (ffstwin.sim.native_loop.ACCUMULATOR)
_PRE, _VOL, _LEAK, _GAS, _SUP = range(5)
# the tracking-error trip's vector (ffstwin.sim.native_loop.TRIP)
_T_LIMIT, _T_TICKS, _T_COUNT, _T_TICK, _T_XS, _T_XOFF, _T_DECAY, _T_LEG, _T_ACV = range(9)


@njit(inline="always")
def _healthy(act, status_adr, warnings, fatal):
    for a in status_adr:
        if act[a] != 0.0:
            return False
    for w in fatal:
        if warnings[w] != 0:
            return False
    return True


@njit
def run_inputs(fns, m, d, ctrl, ids, inputs, act, status_adr, warnings, fatal, states, spec):
    """Per physics step k: ``ctrl[ids] = inputs[k]``, ``mj_step``, the state into ``states[k]``.

    Returns:
        the number of steps completed before a failure (``inputs.shape[0]`` if none).
    """
    step, get_state = fns[0], fns[1]
    for k in range(inputs.shape[0]):
        for j in range(ids.shape[0]):
            ctrl[ids[j]] = inputs[k, j]
        mj_step(step, m, d)
        mj_get_state(get_state, m, d, states[k].ctypes.data, spec)
        if not _healthy(act, status_adr, warnings, fatal):
            return k + 1
    return inputs.shape[0]


@njit
def run_motion(
    fns,
    m,
    d,
    ctrl,
    jack_ids,
    act,
    status_adr,
    warnings,
    fatal,
    states,
    spec,
    mc_params,
    platform_anchors,
    base_anchors,
    neutral_length,
    mc_state,
    cues,
    event_times,
    event_codes,
    steps_per_tick,
    qvel,
    jack_dofs,
    piston_area,
    accumulator,
    actuator_user,
    supply_column,
    sensordata,
    sensor_adr,
    site_xpos,
    gap_sites,
    weights,
    extensions,
    modes,
    supplies,
    sensors,
    gaps,
    load_ids,
    leg_inertia,
    rates,
    load_limit,
    input_ids,
    inputs,
    qpos,
    jack_qpos,
    schedule_ticks,
    schedule_cells,
    schedule_values,
    trip,
    leg_errors,
    bus,
    online,
    wo_params,
    wo_state,
    wo_cache,
    wo_work,
    wo_f,
    wo_w,
    wo_platform,
    wo_base,
    wo_neutral,
    wo_out,
    effects,
):
    """The motion base's closed loop: per tick the events due, the accumulator after a power
    loss, the motion control module on ``cues[k]``, its extension commands into the jack
    servos' ctrl, ``steps_per_tick`` physics steps, the state into ``states[k]``.

    ``online`` 1: a host frame's ticks, the washout first
    (:func:`ffstwin.washout.kernel.washout_run` on ``wo_params``, ``wo_state``, ... over the
    ticks' inputs ``wo_f``, ``wo_w``, one row a tick as ``cues``), its poses plus the frame's
    ``effects`` (6,) written into ``cues``; 0: ``cues`` computed ahead (the ``wo_*`` unread).

    Args:
        accumulator: ``ACCUMULATOR`` (precharge pressure [Pa], shell volume [m^3], leakage
            [m^3/s], gas volume now [m^3], supply now [Pa]); the last two are updated.
        sensordata, sensor_adr: MuJoCo's sensordata and the addresses to sample per tick.
        site_xpos, gap_sites: MuJoCo's site positions and the (n, 2) site pairs a loop-closure
            joint should hold together; ``gaps[k]`` is the largest separation [m] after tick k
            (positions of the last step's forward pass).
        weights, extensions, modes, supplies, sensors, gaps: per tick outputs (cue weight,
            jack commands, mode code, supply pressure, sampled sensors, loop-closure gap).
        load_ids, leg_inertia: the servos' load-pressure reference actuators and the legs'
            inertia over the piston area [Pa per m/s^2], (6, 6): each tick they get
            ``leg_inertia @ (rate change of the commanded legs) / dt``, the inertial load
            pressure of the commanded motion (empty ``load_ids``: none); ``rates`` (6,) is
            scratch for the commanded leg rates (compiled code allocates nothing); each
            reference is clipped to +/- ``load_limit`` [Pa] (per-leg rate limits can ask for
            accelerations no rigid motion has).
        input_ids, inputs: other actuators' ctrl set at each tick start, ``inputs[k]`` (the
            twin's pilot force and trim torque; an empty ``input_ids``: none).
        qpos, jack_qpos: MuJoCo's qpos and the jacks' addresses in it.
        schedule_ticks, schedule_cells, schedule_values: parameter changes, sorted by tick:
            at the start of tick ``schedule_ticks[j]``, ``actuator_user[schedule_cells[j, 0],
            schedule_cells[j, 1]] = schedule_values[j]`` (the faults of ffstwin.sim.faults).
        trip: the tracking-error trip (``TRIP``): after each tick with the power on and the
            base off its cushions, each jack's error = its command less its position as its
            servo measures it (``qpos`` x the servo's position scale + offset, columns of
            ``actuator_user``); beyond the limit for the persistence (ticks in a row) the
            motion computer trips: the power-loss park with the accumulator dumped (the
            supply decays by the decay factor every tick) and the jacks' anti-cavitation
            check valves in (the column of ``actuator_user`` set to 1); the tick and leg are
            written.
        leg_errors: (n, 6) per tick output, those errors [m].
        bus: an electric base's DC bus and drive sequence
            (:data:`~ffstwin.sim.actuators.electric.bus.BUS`: its first entry 1; then it
            replaces the accumulator, whose supply it writes as the bus voltage; 0: a
            hydraulic base, unread), each tick's start
            (:func:`~ffstwin.sim.actuators.electric.bus_kernel.bus_tick`).

    Returns:
        the number of ticks completed before a failure, or -(k + 1) if the online washout's
        input at tick k was not finite (nothing stepped).
    """
    if online != 0:
        done = washout_run(wo_params, wo_state, wo_cache, wo_work, wo_f, wo_w, wo_platform,
                           wo_base, wo_neutral, wo_out)  # fmt: skip
        if done < 0:
            return done
        for k in range(cues.shape[0]):
            for i in range(6):
                cues[k, i] = wo_out[k, i] + effects[i]
    step, get_state = fns[0], fns[1]
    dt = mc_params[_DT]
    next_event = 0
    next_change = 0
    for k in range(cues.shape[0]):
        now = states[k, 0]  # mjSTATE_TIME comes first
        while next_event < event_times.shape[0] and event_times[next_event] <= now + 1e-12:
            motion_event(mc_state, event_codes[next_event])
            next_event += 1
        while next_change < schedule_ticks.shape[0] and schedule_ticks[next_change] <= k:
            actuator_user[schedule_cells[next_change, 0], schedule_cells[next_change, 1]] = (
                schedule_values[next_change]
            )
            next_change += 1
        if bus[0] != 0.0:  # electric: the DC bus, the drives and their brakes
            held = bus_tick(bus, act, actuator_user, jack_ids, mc_state[_MODE] == 0.0,
                            mc_state[_POWER_LOST] == 0.0, trip[_T_TICK] >= 0.0, dt)  # fmt: skip
            accumulator[_SUP] = bus[_BUS_V]
            if held and mc_state[_MODE] == 1.0:  # the lift waits for the brakes to open
                mc_state[_MT] = 0.0
        elif trip[_T_TICK] >= 0.0:  # tripped: the accumulator dumped, the supply decays
            accumulator[_SUP] *= trip[_T_DECAY]
            for i in range(jack_ids.shape[0]):
                actuator_user[jack_ids[i], supply_column] = accumulator[_SUP]
        elif mc_state[_POWER_LOST] != 0.0:  # power lost: the accumulator feeds the jacks
            speed = 0.0
            for i in range(jack_dofs.shape[0]):
                speed += abs(qvel[jack_dofs[i]])
            drawn = piston_area * speed + accumulator[_LEAK]
            accumulator[_GAS] = min(accumulator[_VOL], accumulator[_GAS] + drawn * dt)
            accumulator[_SUP] = (
                accumulator[_PRE] * accumulator[_VOL] / accumulator[_GAS]
                if accumulator[_GAS] < accumulator[_VOL]
                else 0.0
            )
            for i in range(jack_ids.shape[0]):
                actuator_user[jack_ids[i], supply_column] = accumulator[_SUP]
        for i in range(6):
            rates[i] = mc_state[_RATE0 + i]
        weights[k] = motion_tick(
            mc_params, platform_anchors, base_anchors, neutral_length, mc_state, cues[k]
        )
        for i in range(load_ids.shape[0]):
            pressure = 0.0
            for j in range(6):
                pressure += leg_inertia[i, j] * (mc_state[_RATE0 + j] - rates[j]) / dt
            ctrl[load_ids[i]] = min(max(pressure, -load_limit), load_limit)
        for i in range(jack_ids.shape[0]):
            ctrl[jack_ids[i]] = mc_state[_EXT0 + i]
            extensions[k, i] = mc_state[_EXT0 + i]
        modes[k] = mc_state[_MODE]
        supplies[k] = accumulator[_SUP]
        for i in range(input_ids.shape[0]):
            ctrl[input_ids[i]] = inputs[k, i]
        for _ in range(steps_per_tick):
            mj_step(step, m, d)
        mj_get_state(get_state, m, d, states[k + 1].ctypes.data, spec)
        for j in range(sensor_adr.shape[0]):
            sensors[k, j] = sensordata[sensor_adr[j]]
        widest = 0.0
        for j in range(gap_sites.shape[0]):
            a, b = gap_sites[j, 0], gap_sites[j, 1]
            dx = site_xpos[a, 0] - site_xpos[b, 0]
            dy = site_xpos[a, 1] - site_xpos[b, 1]
            dz = site_xpos[a, 2] - site_xpos[b, 2]
            widest = max(widest, dx * dx + dy * dy + dz * dz)
        gaps[k] = math.sqrt(widest)
        worst, leg = 0.0, -1
        for i in range(jack_ids.shape[0]):
            row = jack_ids[i]
            measured = (
                qpos[jack_qpos[i]] * actuator_user[row, int(trip[_T_XS])]
                + actuator_user[row, int(trip[_T_XOFF])]
            )
            leg_errors[k, i] = extensions[k, i] - measured
            if abs(leg_errors[k, i]) > worst:
                worst, leg = abs(leg_errors[k, i]), i
        if trip[_T_TICK] < 0.0 and mc_state[_POWER_LOST] == 0.0 and mc_state[_MODE] != 0.0:
            trip[_T_COUNT] = trip[_T_COUNT] + 1.0 if worst > trip[_T_LIMIT] else 0.0
            if trip[_T_COUNT] >= trip[_T_TICKS]:
                trip[_T_TICK] = float(k)
                trip[_T_LEG] = float(leg)
                motion_event(mc_state, 4)  # the power-loss park ...
                for i in range(jack_ids.shape[0]):  # ... the settle circuit's check valves
                    actuator_user[jack_ids[i], int(trip[_T_ACV])] = 1.0
        if not _healthy(act, status_adr, warnings, fatal):
            return k + 1
    return cues.shape[0]
