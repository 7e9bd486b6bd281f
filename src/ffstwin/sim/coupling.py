"""MuJoCo <-> hydraulics coupling: the ONLY module that installs ``mjcb_*`` callbacks.

An EHV actuator in MJCF is a ``general`` actuator on the cylinder's slide joint with

* ``dyntype="user"``, ``actdim=6``: the hydraulic state (coil current, spool position
  and velocity, chamber pressures, piston force; see :mod:`ffstwin.sim.hydraulics.kernel`)
  lives in ``mjData.act``, so ``mj_getState``/``mj_setState`` save and restore it with
  qpos/qvel bit for bit;
* ``gaintype="fixed"`` with gain 1 and ``actearly="true"``: the applied force is the last
  state, the piston force A_p (p_A - p_B), taken at the end of the step (a symplectic
  coupling of piston velocity and pressures, stable at the oil-column frequency);
* ``ctrl`` = the valve command (coil current [A], or voltage [V] for a voltage drive).

``mjcb_act_dyn`` advances the hydraulics over the whole physics step with the compiled
kernel and writes ``act_dot = (new - old) / timestep``, so MuJoCo's explicit activation
update lands exactly on the kernel's sub-stepped implicit solution. The callback is a
native function pointer (see :mod:`ffstwin.sim._native`): no Python runs per step.

With a jack servo attached, ``mjcb_control`` runs the compiled servo of every jack each
step as well (:meth:`HydraulicCoupling.command` sets its targets).

Callbacks are process-global: :class:`HydraulicCoupling` installs it after the model is
compiled, removes it on close, and refuses a second coupling while one is active.
"""

from __future__ import annotations

from collections.abc import Mapping

import mujoco
import numpy as np

from ffstwin.controllers.jack_servo import N_SERVO_STATE, JackServo
from ffstwin.errors import FfstwinError, SimulationError
from ffstwin.sim import _native
from ffstwin.sim.hydraulics import N_STATE, STATE, EhvActuatorParams, initial_state, status_message

__all__ = ["make_ehv_actuator", "HydraulicCoupling", "CouplingError", "servo_userdata_size"]


def servo_userdata_size(count: int) -> int:
    """``nuserdata`` a model needs for a native servo on ``count`` EHV actuators."""
    return count * (_native.N_COMMAND + N_SERVO_STATE)


class CouplingError(FfstwinError):
    """The model or the process cannot host the hydraulic coupling as asked."""


_ACTIVE: HydraulicCoupling | None = None


def make_ehv_actuator(actuator: mujoco.MjsActuator, implicit_damping: float = 0.0) -> None:
    """Turn an ``MjsActuator`` (joint transmission) into an EHV actuator in place.

    The hydraulic parameters are not stored in the model; they are given to
    :class:`HydraulicCoupling` with the actuator name. ``implicit_damping`` must equal
    :attr:`EhvActuatorParams.implicit_damping` (an affine bias -D v that the force state
    cancels, so that ``implicitfast`` knows the force's velocity derivative).
    """
    actuator.dyntype = mujoco.mjtDyn.mjDYN_USER
    actuator.actdim = N_STATE
    actuator.gaintype = mujoco.mjtGain.mjGAIN_FIXED
    actuator.gainprm[:] = 0.0
    actuator.gainprm[0] = 1.0
    actuator.biasprm[:] = 0.0
    if implicit_damping > 0.0:
        actuator.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        actuator.biasprm[2] = -implicit_damping
    else:
        actuator.biastype = mujoco.mjtBias.mjBIAS_NONE
    actuator.actearly = True
    actuator.actlimited = mujoco.mjtLimited.mjLIMITED_FALSE
    actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
    actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE


class HydraulicCoupling:
    """Installs the EHV callback for one (model, data) pair; a context manager.

    Args:
        model, data: the compiled model and its data (kept alive by this object).
        actuators: actuator name -> :class:`EhvActuatorParams`; each must have been made
            with :func:`make_ehv_actuator` (user dynamics, actdim 6, actearly).
        servo: optional :class:`~ffstwin.controllers.jack_servo.JackServo` with one loop per
            EHV actuator (in ``actuators`` order). It then runs natively every physics step
            (``mjcb_control``), writing the valve currents into ``ctrl`` from the commands
            given with :meth:`command` and the measured extension and p_A - p_B.

    Raises:
        CouplingError: unknown actuator, wrong actuator type, RK4 integrator, or another
            coupling already active in this process.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData,
                 actuators: Mapping[str, EhvActuatorParams], servo: JackServo | None = None):
        if not actuators:
            raise CouplingError("HydraulicCoupling needs at least one EHV actuator")
        if model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4:
            raise CouplingError("the EHV coupling needs the Euler or implicit(fast) integrator: RK4 "
                                "calls the activation callback at intermediate stages")
        self.model = model
        self.data = data
        self.names = tuple(actuators)
        self.params = tuple(actuators[n] for n in self.names)
        ids = []
        for name, par in zip(self.names, self.params):
            if not isinstance(par, EhvActuatorParams):
                raise CouplingError(f"actuator {name!r}: parameters must be EhvActuatorParams, got {par!r}")
            i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
            if i < 0:
                raise CouplingError(f"model has no actuator named {name!r}")
            if (model.actuator_dyntype[i] != mujoco.mjtDyn.mjDYN_USER or model.actuator_actnum[i] != N_STATE
                    or not model.actuator_actearly[i] or model.actuator_gaintype[i] != mujoco.mjtGain.mjGAIN_FIXED
                    or model.actuator_gainprm[i, 0] != 1.0):
                raise CouplingError(f"actuator {name!r} is not an EHV actuator (use make_ehv_actuator)")
            bias_d = -model.actuator_biasprm[i, 2] if model.actuator_biastype[i] == mujoco.mjtBias.mjBIAS_AFFINE else 0.0
            if (int(model.actuator_biastype[i]) not in (int(mujoco.mjtBias.mjBIAS_NONE), int(mujoco.mjtBias.mjBIAS_AFFINE))
                    or abs(bias_d - par.implicit_damping) > 1e-9 * max(1.0, par.implicit_damping)
                    or np.any(model.actuator_biasprm[i, :2] != 0.0)):
                raise CouplingError(f"actuator {name!r}: its affine bias (-D v, D = {bias_d:g} N s/m) must match "
                                    f"implicit_damping = {par.implicit_damping:g} N s/m")
            if model.actuator_trntype[i] != mujoco.mjtTrn.mjTRN_JOINT:
                raise CouplingError(f"actuator {name!r} must act on a joint (the cylinder's slide joint)")
            ids.append(i)
        self.actuator_ids = np.array(ids, dtype=np.int64)
        self.act_adr = np.ascontiguousarray(model.actuator_actadr[self.actuator_ids], dtype=np.int64)
        self._slot_of = np.full(model.nu, -1, dtype=np.int64)
        self._slot_of[self.actuator_ids] = np.arange(len(ids))
        self._packed = np.ascontiguousarray(np.stack([p.packed() for p in self.params]))
        self._status = np.zeros(len(_native.STATUS_FIELDS))
        # Views into mjData kept alive for the callback's addresses.
        self._views = (data.act, data.act_dot, data.ctrl, data.actuator_length, data.actuator_velocity)
        self.servo = servo
        self.servo_commands = np.zeros((len(ids), _native.N_COMMAND))
        if servo is not None:
            n = len(ids)
            if servo.states.shape[0] != n:
                raise CouplingError(f"the servo has {servo.states.shape[0]} loops for {n} EHV actuators")
            need = n * (_native.N_COMMAND + N_SERVO_STATE)
            if model.nuserdata < need:
                raise CouplingError(f"a servo on {n} actuators keeps its commands and filter states in "
                                    f"mjData.userdata: the model needs nuserdata >= {need}, has {model.nuserdata}")
            # Commands and servo states live in mjData.userdata, so they are part of MuJoCo's
            # state (mj_getState/mj_setState, logs) like the hydraulics in act.
            u = data.userdata
            self.servo_commands = u[: n * _native.N_COMMAND].reshape(n, _native.N_COMMAND)
            states = u[n * _native.N_COMMAND: need].reshape(n, N_SERVO_STATE)
            states[:] = servo.states
            servo.states = states
        self._installed = False

    def command(self, lengths, velocities=None) -> None:
        """Set the servo commands: jack extensions [m] and their rates [m/s], from now on.

        Between calls the native servo extrapolates length + rate * (t - t_now).
        """
        if self.servo is None:
            raise CouplingError("command() needs a servo attached to the coupling")
        c = self.servo_commands
        c[:, 0] = lengths
        c[:, 1] = 0.0 if velocities is None else velocities
        c[:, 2] = self.data.time

    def set_supply_pressure(self, pressure) -> None:
        """Change the supply pressure P_S of every EHV actuator (scalar or shape (n,)) [Pa].

        Takes effect at the next physics step (the accumulator of a power loss). The
        pressure limits stay those of the parameters.
        """
        from ffstwin.sim.hydraulics import PARAM

        p = np.broadcast_to(np.asarray(pressure, dtype=float), (len(self.names),))
        if not np.all(np.isfinite(p)) or np.any(p < 0):
            raise CouplingError(f"supply pressure must be finite and >= 0 Pa, got {p.tolist()}")
        self._packed[:, PARAM["supply_pressure"]] = p

    # -- state -----------------------------------------------------------------------------
    def state(self) -> np.ndarray:
        """Hydraulic states, shape (n_actuators, 6), a copy (see kernel ``STATE``)."""
        idx = self.act_adr[:, None] + np.arange(N_STATE)[None, :]
        return self.data.act[idx].copy()

    def set_state(self, states: np.ndarray) -> None:
        """Write hydraulic states, shape (n_actuators, 6); the force state is recomputed."""
        s = np.array(states, dtype=float).reshape(len(self.names), N_STATE)
        area = np.array([p.cylinder.piston_area for p in self.params])
        damping = np.array([p.implicit_damping for p in self.params])
        velocity = self.data.actuator_velocity[self.actuator_ids]
        s[:, STATE["piston_force"]] = area * (s[:, STATE["pressure_a"]] - s[:, STATE["pressure_b"]]) + damping * velocity
        for k, adr in enumerate(self.act_adr):
            self.data.act[adr:adr + N_STATE] = s[k]

    def reset_hydraulics(self) -> None:
        """Put every actuator at rest: null spool, both chambers at P_S/2."""
        self.set_state(np.stack([initial_state(p) for p in self.params]))

    # -- install / remove -------------------------------------------------------------------
    def install(self) -> None:
        global _ACTIVE
        if self._installed:
            return
        if _ACTIVE is not None:
            raise CouplingError("another HydraulicCoupling is active in this process; close it first "
                                "(MuJoCo callbacks are process-global)")
        current = mujoco.get_mjcb_act_dyn() if hasattr(mujoco, "get_mjcb_act_dyn") else None
        if current is not None:
            raise CouplingError("an mjcb_act_dyn callback is already installed by someone else")
        pointer = _native.callback_pointer()
        t = _native.TABLE
        s = _native.SLOT
        t[s["time_offset"]] = _time_offset(self.data)
        t[s["timestep_offset"]] = _timestep_offset(self.model)
        t[s["count"]] = len(self.names)
        t[s["nu"]] = self.model.nu
        t[s["slot_of_actuator"]] = self._slot_of.ctypes.data
        t[s["act_adr"]] = self.act_adr.ctypes.data
        for key, view in zip(("act", "act_dot", "ctrl", "actuator_length", "actuator_velocity"), self._views):
            t[s[key]] = view.ctypes.data
        t[s["params"]] = self._packed.ctypes.data
        t[s["status"]] = self._status.ctypes.data
        if self.servo is not None:
            if mujoco.get_mjcb_control() is not None:
                raise CouplingError("an mjcb_control callback is already installed by someone else")
            t[s["servo_commands"]] = self.servo_commands.ctypes.data
            t[s["servo_states"]] = self.servo.states.ctypes.data
            t[s["servo_params"]] = self.servo.packed.ctypes.data
            t[s["servo_on"]] = 1
            mujoco.set_mjcb_control(_native.control_pointer())
        t[s["data"]] = self.data._address
        mujoco.set_mjcb_act_dyn(pointer)
        _ACTIVE = self
        self._installed = True

    def close(self) -> None:
        global _ACTIVE
        if not self._installed:
            return
        mujoco.set_mjcb_act_dyn(None)
        if self.servo is not None:
            mujoco.set_mjcb_control(None)
        _native.TABLE[:] = 0
        _ACTIVE = None
        self._installed = False

    def __enter__(self) -> HydraulicCoupling:
        self.install()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- health -----------------------------------------------------------------------------
    @property
    def failed(self) -> bool:
        return self._status[0] != 0.0

    def check(self) -> None:
        """Raise :class:`SimulationError` if the kernel reported a failure since the last clear.

        The message names time, actuator, the kernel's reason and the offending state.
        """
        code = self._status[0]
        if code == 0.0:
            return
        st = dict(zip(_native.STATUS_FIELDS, self._status))
        if code < 0:
            raise SimulationError("a foreign mjData was stepped while the EHV callback was installed")
        name = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, int(st["actuator"]))
        state = ", ".join(f"{k}={st[f'state_{j}']:.6g}" for k, j in STATE.items())
        raise SimulationError(
            f"hydraulics of actuator {name!r} failed at t={st['time']:.6f} s: "
            f"{status_message(int(code))}; command={st['command']:.6g}, "
            f"piston position={st['position']:.6g} m, velocity={st['velocity']:.6g} m/s; {state}",
            time=float(st["time"]))

    def clear_status(self) -> None:
        self._status[:] = 0.0


_OFFSETS: dict[str, int] = {}


def _time_offset(data: mujoco.MjData) -> int:
    if "time" not in _OFFSETS:
        def write(v):
            data.time = v
        _OFFSETS["time"] = _native.field_offset(data._address, lambda: data.time, write)
    return _OFFSETS["time"]


def _timestep_offset(model: mujoco.MjModel) -> int:
    if "timestep" not in _OFFSETS:
        def write(v):
            model.opt.timestep = v
        _OFFSETS["timestep"] = _native.field_offset(model._address, lambda: model.opt.timestep, write)
    return _OFFSETS["timestep"]
