"""MuJoCo <-> actuator models: the ONLY module that installs ``mjcb_*`` callbacks.

An EHV actuator in MJCF is a ``general`` actuator on the cylinder's slide joint with
``dyntype="user"``, ``gaintype="fixed"`` gain 1 and ``actearly="true"``: the applied force
is its last activation, the piston force A_p (p_A - p_B), taken at the end of the step (a
symplectic coupling of piston velocity and pressures, stable at the oil-column frequency).
Its parameters (hydraulics and, optionally, a controller: the jack servo of Fig 29 or the
Part A PID) sit in its row of ``mjModel.actuator_user``; its states in its block of
``mjData.act`` (:mod:`ffstwin.sim.actuators.layout`). The one native callback
(:mod:`ffstwin.sim.native`) advances each such actuator over the whole physics step and
writes ``act_dot = (new - old) / timestep``, so MuJoCo's activation update lands on the
kernel's sub-stepped implicit solution.

Because everything the callback reads belongs to the ``mjModel``/``mjData`` it is called
with, the binding is per model and data, not per process: simulations of the same or
different models coexist in one process and in threads, and ``mujoco.rollout`` over
ffstwin models steps the hydraulics and controllers with no set-up (its FULLPHYSICS state
holds every hydraulic and controller state; ctrl is the input). The callback itself is
installed while any :class:`CallbackLease` lives (each :class:`~ffstwin.sim.Simulation`
holds one, released by ``close()`` or, if dropped, by ``weakref.finalize``), and only
when no foreign ``mjcb_act_dyn`` is there.
"""

from __future__ import annotations

import logging
import threading
import weakref
from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from ffstwin.controllers.column_loop import COLUMN_PARAM, COLUMN_STATE, ColumnLoop
from ffstwin.controllers.electric_servo import (
    ELECTRIC_SERVO_PARAM,
    ElectricServoParams,
    electric_servo_initial_state,
)
from ffstwin.controllers.jack_servo import (
    SERVO_PARAM,
    SERVO_STATE,
    JackServoParams,
    servo_initial_state,
)
from ffstwin.controllers.pid import PidGains
from ffstwin.errors import FfstwinError, SimulationError
from ffstwin.sim import native, struct_offsets
from ffstwin.sim.actuators import layout
from ffstwin.sim.actuators.electric import (
    ELECTRIC_PARAM,
    ELECTRIC_STATE,
    ElectricJackParams,
    electric_status_message,
)
from ffstwin.sim.actuators.hydraulic import N_STATE, PARAM, STATE, EhvActuatorParams, status_message

__all__ = [
    "make_ehv_actuator",
    "make_electric_actuator",
    "pack_row",
    "HydraulicCoupling",
    "CouplingError",
    "CallbackLease",
    "controller_kind",
    "ActuatorBlock",
    "actuator_block",
    "ffstwin_actuators",
    "parameter_column",
]


class CouplingError(FfstwinError):
    """The model cannot host the actuator coupling as asked (names actuator and field)."""


def controller_kind(controller) -> str:
    """``layout.CONTROLLERS`` key of a controller parameter object (None: "none")."""
    if controller is None:
        return "none"
    if isinstance(controller, JackServoParams):
        return "jack_servo"
    if isinstance(controller, PidGains):
        return "pid"
    if isinstance(controller, ColumnLoop):
        return "column"
    if isinstance(controller, ElectricServoParams):
        return "electric_servo"
    raise CouplingError(
        f"unknown controller {controller!r}: use JackServoParams, PidGains, ColumnLoop, "
        "ElectricServoParams or None"
    )


def _model_kind(params) -> str:
    """``layout.MODELS`` key of an actuator model's parameters."""
    if isinstance(params, EhvActuatorParams):
        return "ehv"
    if isinstance(params, ElectricJackParams):
        return "electric"
    raise CouplingError(f"unknown actuator model {params!r}: EhvActuatorParams or "
                        "ElectricJackParams")  # fmt: skip


_FITS = {"ehv": ("none", "jack_servo", "pid", "column"), "electric": ("none", "electric_servo")}


def pack_row(params, controller=None, timestep: float = 0.0) -> np.ndarray:
    """The ``actuator_user`` row of an ffstwin actuator (``layout.ROW_SIZE`` numbers).

    Args:
        params: the model: :class:`EhvActuatorParams` (the valve, supply and cylinder) or
            :class:`~ffstwin.sim.actuators.electric.ElectricJackParams`.
        controller: None (ctrl is the valve command), :class:`JackServoParams` (ctrl is the
            jack extension command [m]), :class:`PidGains` (ctrl is the piston position
            reference [m]) or :class:`ColumnLoop` (ctrl is the trim torque [N m]); run
            natively every physics step.
        timestep: the physics step [s] the controller is discretised for.
    """
    kind = controller_kind(controller)
    model = _model_kind(params)
    if kind not in _FITS[model]:
        raise CouplingError(f"a {kind} controller does not drive an {model} actuator (one of "
                            f"{', '.join(_FITS[model])})")  # fmt: skip
    row = np.zeros(layout.ROW_SIZE)
    h = layout.HEADER
    row[h["magic"]] = layout.MAGIC
    row[h["version"]] = layout.VERSION
    row[h["model"]] = layout.MODELS[model]
    row[h["controller"]] = layout.CONTROLLERS[kind]
    row[h["n_controller_state"]] = layout.controller_state_count(kind)
    row[h["timestep"]] = timestep
    packed = params.packed(timestep) if model == "ehv" else params.packed()
    row[layout.MODEL_OFFSET : layout.MODEL_OFFSET + packed.size] = packed
    if controller is not None:
        if not timestep > 0:
            raise CouplingError(
                f"a {kind} controller needs the physics timestep > 0 s, got {timestep!r}"
            )
        c = controller.packed(timestep)
        row[layout.CONTROLLER_OFFSET : layout.CONTROLLER_OFFSET + c.size] = c
    return row


def parameter_column(controller: str, name: str) -> int:
    """The column of ``actuator_user`` holding parameter ``name`` of a ``controller`` kind
    ("jack_servo": ``SERVO_PARAM``, "column": ``COLUMN_PARAM``, "electric_servo":
    ``ELECTRIC_SERVO_PARAM``) or model ("ehv": the hydraulics' ``PARAM``, "electric":
    ``ELECTRIC_PARAM``)."""
    if controller == "ehv":
        return layout.MODEL_OFFSET + PARAM[name]
    if controller == "electric":
        return layout.MODEL_OFFSET + ELECTRIC_PARAM[name]
    names = {"jack_servo": SERVO_PARAM, "column": COLUMN_PARAM,
             "electric_servo": ELECTRIC_SERVO_PARAM}[controller]  # fmt: skip
    return layout.CONTROLLER_OFFSET + names[name]


def make_ehv_actuator(
    actuator: mujoco.MjsActuator,
    params: EhvActuatorParams | None = None,
    controller=None,
    timestep: float = 0.0,
) -> None:
    """Turn an ``MjsActuator`` (joint transmission) into an EHV actuator in place.

    Writes the parameter row (:func:`pack_row`) into the actuator's ``user`` data and sizes
    its activations for the controller. An ``implicit_damping`` D > 0 becomes the affine
    bias -D v that the force state cancels (``implicitfast`` then knows the force's velocity
    derivative).
    """
    params = params or EhvActuatorParams()
    _user_actuator(actuator, params, controller, timestep, params.implicit_damping)


def make_electric_actuator(
    actuator: mujoco.MjsActuator,
    params: ElectricJackParams | None = None,
    controller: ElectricServoParams | None = None,
    timestep: float = 0.0,
) -> None:
    """Turn an ``MjsActuator`` (joint transmission) into an electric jack in place: its row
    (:func:`pack_row`) in the actuator's ``user`` data, its activations sized for the
    controller (None: ctrl is the motor current command [A]; an
    :class:`~ffstwin.controllers.electric_servo.ElectricServoParams`: the extension [m])."""
    _user_actuator(actuator, params or ElectricJackParams(), controller, timestep, 0.0)


def _user_actuator(actuator, params, controller, timestep: float, damping: float) -> None:
    """The ffstwin actuator: user dynamics sized for model and controller, the force its last
    activation (gain 1, ``actearly``), an affine bias -D v for ``damping`` D > 0, the row."""
    row = pack_row(params, controller, timestep)
    actuator.dyntype = mujoco.mjtDyn.mjDYN_USER
    actuator.actdim = layout.block_size(controller_kind(controller), _model_kind(params))
    actuator.gaintype = mujoco.mjtGain.mjGAIN_FIXED
    actuator.gainprm[:] = 0.0
    actuator.gainprm[0] = 1.0
    actuator.biasprm[:] = 0.0
    if damping > 0.0:
        actuator.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        actuator.biasprm[2] = -damping
    else:
        actuator.biastype = mujoco.mjtBias.mjBIAS_NONE
    actuator.actearly = True
    actuator.actlimited = mujoco.mjtLimited.mjLIMITED_FALSE
    actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
    actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
    actuator.userdata = row.tolist()


# -- the process-wide callbacks ------------------------------------------------------------------
_LOCK = threading.Lock()
_LEASES = 0
_LOG = logging.getLogger("ffstwin.mujoco")


# the text of MuJoCo's fatal warnings (mjWARN_BADQPOS/QVEL/QACC/CTRL): a diverged state
_DIVERGED = "Nan, Inf or huge value in"


def _mujoco_warning(message: str) -> None:
    """MuJoCo's warnings go to the ``ffstwin.mujoco`` logger, not into ./MUJOCO_LOG.TXT; the
    fatal ones at debug level only, as a Simulation turns them into errors with time and
    actuator (the CLI's one error line, not a second line before it)."""
    _LOG.log(logging.DEBUG if _DIVERGED in message else logging.WARNING, "MuJoCo: %s", message)


if mujoco.get_mju_user_warning() is None:
    mujoco.set_mju_user_warning(_mujoco_warning)


def _acquire() -> None:
    global _LEASES
    with _LOCK:
        if _LEASES == 0:
            if mujoco.get_mjcb_act_dyn() is not None:
                raise CouplingError(
                    "an mjcb_act_dyn callback is already installed by someone else; "
                    "ffstwin's actuators need theirs (MuJoCo callbacks are process-global)"
                )
            mujoco.set_mjcb_act_dyn(native.callback_pointer())
        _LEASES += 1


def _release() -> None:
    global _LEASES
    with _LOCK:
        _LEASES -= 1
        if _LEASES == 0:
            mujoco.set_mjcb_act_dyn(None)


class CallbackLease:
    """Keeps the native callback installed while it lives (``release()`` or drop it).

    Use one around ``mujoco.rollout`` or raw ``mj_step`` calls on ffstwin models outside a
    :class:`~ffstwin.sim.Simulation`; a context manager.
    """

    def __init__(self, owner: object | None = None):
        _acquire()
        self._finalizer = weakref.finalize(self if owner is None else owner, _release)

    def release(self) -> None:
        self._finalizer()

    @property
    def active(self) -> bool:
        return self._finalizer.alive

    def __enter__(self) -> CallbackLease:
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def _rows(model: mujoco.MjModel) -> np.ndarray:
    return (
        model.actuator_user[:, : layout.ROW_SIZE]
        if model.nuser_actuator >= layout.ROW_SIZE
        else np.zeros((0, 0))
    )


def ffstwin_actuators(model: mujoco.MjModel) -> list[int]:
    """Ids of the actuators whose rows ffstwin wrote."""
    rows = _rows(model)
    return [i for i in range(rows.shape[0]) if rows[i, layout.HEADER["magic"]] == layout.MAGIC]


@dataclass(frozen=True)
class ActuatorBlock:
    """Where one ffstwin actuator's activations sit in ``mjData.act`` (and in logged act columns).

    Attributes:
        actuator_id: MuJoCo actuator id. controller: ``layout.CONTROLLERS`` key.
        controller_adr: first controller state. status_adr: status code (failure time next).
        hydraulic_adr: first model state: the EHV's kernel ``STATE`` layout (piston force
            last), or the electric jack's ``ELECTRIC_STATE`` (rod force last).
        model: ``layout.MODELS`` key.
    """

    actuator_id: int
    controller: str
    controller_adr: int
    status_adr: int
    hydraulic_adr: int
    model: str = "ehv"

    @property
    def model_adr(self) -> int:
        """The first model state (``hydraulic_adr``, whichever the model)."""
        return self.hydraulic_adr

    @property
    def states(self) -> dict:
        """The model's state layout (name -> index)."""
        return STATE if self.model == "ehv" else ELECTRIC_STATE

    def hydraulic(self, act: np.ndarray, name: str) -> np.ndarray:
        """One model state (``STATE`` or ``ELECTRIC_STATE`` name) from act of shape (..., na)."""
        return act[..., self.hydraulic_adr + self.states[name]]


def actuator_block(model: mujoco.MjModel, actuator: str | int) -> ActuatorBlock:
    """The activation layout of an ffstwin actuator, by name or id (model only: also for logs).

    Raises:
        CouplingError: no such actuator, or not an ffstwin actuator.
    """
    i = (
        actuator
        if isinstance(actuator, (int, np.integer))
        else mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, actuator)
    )
    if i < 0 or i >= model.nu or i not in ffstwin_actuators(model):
        raise CouplingError(f"{actuator!r} is not an ffstwin actuator of this model")
    row = model.actuator_user[i]
    h = layout.HEADER
    kind = {v: k for k, v in layout.CONTROLLERS.items()}[int(row[h["controller"]])]
    model_kind = {v: k for k, v in layout.MODELS.items()}.get(int(row[h["model"]]), "ehv")
    adr = int(model.actuator_actadr[i])
    status = adr + int(row[h["n_controller_state"]])
    return ActuatorBlock(int(i), kind, adr, status, status + layout.STATUS_COUNT, model_kind)


class HydraulicCoupling:
    """The EHV actuators of one (model, data) pair: binding checks, state access, health.

    Args:
        model, data: the compiled model and its data.
        actuators: actuator name -> :class:`EhvActuatorParams` to write into the model's rows
            (their controllers are kept); None binds the EHV actuators the model already has.

    Raises:
        CouplingError: unknown actuator, one not made by :func:`make_ehv_actuator`, a row of
            another layout version, activations not laid out as the row says, the RK4
            integrator, a controller discretised for another timestep, or a MuJoCo build
            whose struct layout the native callback does not know.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        actuators: Mapping[str, EhvActuatorParams] | None = None,
    ):
        if model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4:
            raise CouplingError(
                "the EHV coupling needs the Euler or implicit(fast) integrator: RK4 "
                "calls the activation callback at intermediate stages"
            )
        try:
            struct_offsets.verify(model, data)
        except struct_offsets.LayoutError as exc:
            raise CouplingError(str(exc)) from exc
        self.model = model
        self.data = data
        if actuators is not None:
            ids = [self._id(name) for name in actuators]
            for i, (name, par) in zip(ids, actuators.items(), strict=True):
                if not isinstance(par, (EhvActuatorParams, ElectricJackParams)):
                    raise CouplingError(
                        f"actuator {name!r}: parameters must be EhvActuatorParams or "
                        f"ElectricJackParams, got {par!r}"
                    )
                if (
                    model.nuser_actuator < layout.ROW_SIZE
                    or model.actuator_user[i, 0] != layout.MAGIC
                ):
                    raise CouplingError(
                        f"actuator {name!r} is not an EHV actuator: its parameter row is missing "
                        f"or was rounded (use make_ehv_actuator; MuJoCo's XML writer keeps 6 "
                        f"digits, so save compiled models as MJB)"
                    )
                kind = _model_kind(par)
                if model.actuator_user[i, layout.HEADER["model"]] != layout.MODELS[kind]:
                    raise CouplingError(f"actuator {name!r} is not laid out as an {kind} "
                                        "actuator (rebuild the model)")  # fmt: skip
                packed = par.packed(model.opt.timestep) if kind == "ehv" else par.packed()
                model.actuator_user[i, layout.MODEL_OFFSET : layout.MODEL_OFFSET + packed.size] = (
                    packed
                )
        else:
            ids = ffstwin_actuators(model)
            if not ids:
                raise CouplingError("the model has no EHV actuator (make_ehv_actuator)")
        for i in ids:
            self._check(i)
        self.actuator_ids = np.array(ids, dtype=np.int64)
        self.names = tuple(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in ids)
        self.blocks = tuple(actuator_block(model, i) for i in ids)
        self.controllers = tuple(b.controller for b in self.blocks)
        self.block_adr = np.array([b.controller_adr for b in self.blocks], dtype=np.int64)
        self.status_adr = np.array([b.status_adr for b in self.blocks], dtype=np.int64)
        self.act_adr = np.array(
            [b.hydraulic_adr for b in self.blocks], dtype=np.int64
        )  # kernel STATE layout
        self.models = tuple(b.model for b in self.blocks)
        self._ehv = np.array([k for k, m in enumerate(self.models) if m == "ehv"], dtype=np.int64)
        self._ps_col = layout.MODEL_OFFSET + PARAM["supply_pressure"]

    def _id(self, name: str) -> int:
        i = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        if i < 0:
            raise CouplingError(f"model has no actuator named {name!r}")
        return i

    def _check(self, i: int) -> None:
        m = self.model
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i)
        h = layout.HEADER
        row = m.actuator_user[i]
        if row[h["version"]] != layout.VERSION:
            raise CouplingError(
                f"actuator {name!r}: parameter row of layout version {row[h['version']]:g}, "
                f"this ffstwin reads version {layout.VERSION:g} (rebuild the model)"
            )
        kinds = {v: k for k, v in layout.CONTROLLERS.items()}
        kind = kinds.get(int(row[h["controller"]]))
        model = {v: k for k, v in layout.MODELS.items()}.get(int(row[h["model"]]))
        if kind is None or model is None or kind not in _FITS[model]:
            raise CouplingError(
                f"actuator {name!r}: unknown model/controller code in its parameter row"
            )
        if (
            m.actuator_dyntype[i] != mujoco.mjtDyn.mjDYN_USER
            or m.actuator_actnum[i] != layout.block_size(kind, model)
            or int(row[h["n_controller_state"]]) != layout.controller_state_count(kind)
            or not m.actuator_actearly[i]
            or m.actuator_gaintype[i] != mujoco.mjtGain.mjGAIN_FIXED
            or m.actuator_gainprm[i, 0] != 1.0
        ):
            raise CouplingError(
                f"actuator {name!r} is not an {model} actuator laid out for a {kind} "
                f"controller (user dynamics, actdim {layout.block_size(kind, model)}, actearly, "
                f"gain 1: use make_{model}_actuator)"
            )
        if m.actuator_trntype[i] != mujoco.mjtTrn.mjTRN_JOINT:
            raise CouplingError(
                f"actuator {name!r} must act on a joint (the cylinder's slide joint)"
            )
        damping = row[layout.MODEL_OFFSET + PARAM["implicit_damping"]] if model == "ehv" else 0.0
        bias_d = (
            -m.actuator_biasprm[i, 2]
            if m.actuator_biastype[i] == mujoco.mjtBias.mjBIAS_AFFINE
            else 0.0
        )
        if (
            int(m.actuator_biastype[i])
            not in (int(mujoco.mjtBias.mjBIAS_NONE), int(mujoco.mjtBias.mjBIAS_AFFINE))
            or abs(bias_d - damping) > 1e-9 * max(1.0, damping)
            or np.any(m.actuator_biasprm[i, :2] != 0.0)
        ):
            raise CouplingError(
                f"actuator {name!r}: its affine bias (-D v, D = {bias_d:g} N s/m) must match "
                f"implicit_damping = {damping:g} N s/m"
            )
        if kind != "none" and row[h["timestep"]] != m.opt.timestep:
            raise CouplingError(
                f"actuator {name!r}: its {kind} controller was discretised for a "
                f"{row[h['timestep']]:g} s step, the model steps {m.opt.timestep:g} s (rebuild)"
            )

    # -- parameters ----------------------------------------------------------------------------
    def set_supply_pressure(self, pressure) -> None:
        """Change the supply pressure P_S of every EHV actuator (scalar or shape (n,)) [Pa].

        A model parameter (the row of each actuator), effective from the next physics step
        (the accumulator of a power loss); the pressure limits stay those of the parameters.
        """
        p = np.broadcast_to(np.asarray(pressure, dtype=float), (len(self.names),))
        if not np.all(np.isfinite(p)) or np.any(p < 0):
            raise CouplingError(f"supply pressure must be finite and >= 0 Pa, got {p.tolist()}")
        # (the EHVs' only: an electric jack's row has no supply pressure)
        self.model.actuator_user[self.actuator_ids[self._ehv], self._ps_col] = p[self._ehv]

    def set_controller(self, name: str, controller) -> None:
        """Replace the parameters of ``name``'s controller by those of ``controller`` (same
        kind: the activations are laid out for it), discretised for the model's timestep."""
        k = self.names.index(name) if name in self.names else -1
        if k < 0:
            raise CouplingError(f"no EHV actuator named {name!r} in this binding")
        kind = controller_kind(controller)
        if kind != self.controllers[k]:
            raise CouplingError(
                f"actuator {name!r} is laid out for a {self.controllers[k]} controller, "
                f"not a {kind} one (rebuild the model)"
            )
        row = controller.packed(self.model.opt.timestep)
        i = self.actuator_ids[k]
        start = layout.CONTROLLER_OFFSET
        self.model.actuator_user[i, start : start + layout.CONTROLLER_PARAM_SIZE] = 0.0
        self.model.actuator_user[i, start : start + row.size] = row

    @property
    def supply_column(self) -> int:
        """Column of ``actuator_user`` that holds the supply pressure P_S [Pa]."""
        return self._ps_col

    def params_row(self, k: int) -> np.ndarray:
        """Packed hydraulic parameters of actuator ``k`` (kernel ``PARAM`` layout), a copy."""
        i = self.actuator_ids[k]
        return self.model.actuator_user[
            i, layout.MODEL_OFFSET : layout.MODEL_OFFSET + len(PARAM)
        ].copy()

    # -- state -----------------------------------------------------------------------------
    def _all_ehv(self, what: str) -> None:
        if len(self._ehv) != len(self.names):
            raise CouplingError(f"HydraulicCoupling.{what}: the binding has electric actuators "
                                "(use model_state / set_model_state)")  # fmt: skip

    def model_state(self, k) -> np.ndarray:
        """The model states of the actuators ``k`` (indices into ``names``, all of one model),
        shape (len(k), its state count), a copy."""
        k = np.atleast_1d(np.asarray(k, dtype=np.int64))
        count = self._count(k)
        return self.data.act[self.act_adr[k][:, None] + np.arange(count)[None, :]].copy()

    def set_model_state(self, k, states: np.ndarray) -> None:
        """Write the model states of the actuators ``k`` (of one model), as they are (an EHV's
        force state is not recomputed: :meth:`set_state` does that)."""
        k = np.atleast_1d(np.asarray(k, dtype=np.int64))
        count = self._count(k)
        s = np.array(states, dtype=float).reshape(len(k), count)
        self.data.act[self.act_adr[k][:, None] + np.arange(count)[None, :]] = s

    def _count(self, k: np.ndarray) -> int:
        models = {self.models[j] for j in k}
        if len(models) != 1:
            raise CouplingError(f"actuators {[self.names[j] for j in k]} are not of one model")
        return layout.model_state_count(models.pop())

    def state(self) -> np.ndarray:
        """Hydraulic states, shape (n_actuators, 6), a copy (see kernel ``STATE``)."""
        self._all_ehv("state")
        idx = self.act_adr[:, None] + np.arange(N_STATE)[None, :]
        return self.data.act[idx].copy()

    def set_state(self, states: np.ndarray) -> None:
        """Write hydraulic states, shape (n_actuators, 6); the force state is recomputed."""
        self._all_ehv("set_state")
        self._set_ehv(np.arange(len(self.names)), states)

    def _set_ehv(self, k: np.ndarray, states: np.ndarray) -> None:
        ids = self.actuator_ids[k]
        s = np.array(states, dtype=float).reshape(len(k), N_STATE)
        rows = self.model.actuator_user[ids]
        area = rows[:, layout.MODEL_OFFSET + PARAM["piston_area"]]
        damping = rows[:, layout.MODEL_OFFSET + PARAM["implicit_damping"]]
        velocity = self.data.actuator_velocity[ids]
        s[:, STATE["piston_force"]] = (
            area * (s[:, STATE["pressure_a"]] - s[:, STATE["pressure_b"]]) + damping * velocity
        )
        self.data.act[self.act_adr[k][:, None] + np.arange(N_STATE)[None, :]] = s

    def reset_hydraulics(self) -> None:
        """Put every actuator at rest, status clear: an EHV's spool at null and both chambers
        at P_S/2; an electric jack's current 0, its rotor where the rod is (no screw force),
        its brake released."""
        d, m = self.data, self.model
        d.act[self.status_adr] = 0.0
        d.act[self.status_adr + 1] = 0.0
        if self._ehv.size:
            ps = m.actuator_user[self.actuator_ids[self._ehv], self._ps_col]
            states = np.zeros((self._ehv.size, N_STATE))
            states[:, STATE["pressure_a"]] = states[:, STATE["pressure_b"]] = 0.5 * ps
            self._set_ehv(self._ehv, states)
        for k, model in enumerate(self.models):
            if model != "electric":
                continue
            i = self.actuator_ids[k]
            joint = int(m.actuator_trnid[i, 0])
            gear = float(m.actuator_gear[i, 0])
            s = np.zeros(len(ELECTRIC_STATE))
            s[ELECTRIC_STATE["rotor_position"]] = gear * d.qpos[m.jnt_qposadr[joint]]
            s[ELECTRIC_STATE["rotor_velocity"]] = gear * d.qvel[m.jnt_dofadr[joint]]
            d.act[self.act_adr[k] : self.act_adr[k] + s.size] = s

    def reset_controllers(self) -> None:
        """Controllers at rest, holding the present position (needs ``mj_forward`` before:
        it reads ``actuator_length``); sets each controlled actuator's ctrl to hold it."""
        d, m = self.data, self.model
        for k, i in enumerate(self.actuator_ids):
            kind = self.controllers[k]
            if kind == "none":
                continue
            if kind == "column":  # the loop starts at rest; ctrl (the trim torque) is the host's
                s = np.zeros(self.status_adr[k] - self.block_adr[k])
                row = m.actuator_user[i, layout.CONTROLLER_OFFSET :]
                s[COLUMN_STATE["last_column_rate"]] = d.qvel[int(row[COLUMN_PARAM["column_dof"]])]
                motion = int(row[COLUMN_PARAM["motion_dof"]])
                s[COLUMN_STATE["last_motion_rate"]] = d.qvel[motion] if motion >= 0 else 0.0
                d.act[self.block_adr[k] : self.status_adr[k]] = s
                continue
            n = self.status_adr[k] - self.block_adr[k]
            row = m.actuator_user[
                i,
                layout.CONTROLLER_OFFSET : layout.CONTROLLER_OFFSET + layout.CONTROLLER_PARAM_SIZE,
            ]
            length = d.actuator_length[i]
            if kind == "electric_servo":
                current = d.act[self.act_adr[k] + ELECTRIC_STATE["motor_current"]]
                s = electric_servo_initial_state(row[: len(ELECTRIC_SERVO_PARAM)], length, current)
                d.ctrl[i] = length
            elif kind == "jack_servo":
                dp = (
                    d.act[self.act_adr[k] + STATE["pressure_a"]]
                    - d.act[self.act_adr[k] + STATE["pressure_b"]]
                )
                s = servo_initial_state(row[: len(SERVO_PARAM)], length, dp)
                d.ctrl[i] = s[SERVO_STATE["interpolated_command"]]
            else:
                s = np.zeros(n)
                d.ctrl[i] = length
            d.act[self.block_adr[k] : self.block_adr[k] + n] = s

    # -- health -----------------------------------------------------------------------------
    @property
    def failed(self) -> bool:
        return bool(np.any(self.data.act[self.status_adr] != 0.0))

    def check(self) -> None:
        """Raise :class:`SimulationError` if an actuator's status records a failure.

        The message names time, actuator, the kernel's reason and the frozen state.
        """
        status = self.data.act[self.status_adr]
        bad = np.flatnonzero(status != 0.0)
        if bad.size == 0:
            return
        k = int(bad[0])
        i = int(self.actuator_ids[k])
        code = int(round(status[k]))
        d = self.data
        when = float(d.act[self.status_adr[k] + 1])
        layout_of = self.blocks[k].states
        s = d.act[self.act_adr[k] : self.act_adr[k] + len(layout_of)]
        state = ", ".join(f"{n}={s[j]:.6g}" for n, j in layout_of.items())
        ehv = self.models[k] == "ehv"
        reason = status_message(code) if ehv else electric_status_message(code)
        raise SimulationError(
            f"actuator {self.names[k]!r} failed at t={when:.6f} s: {reason}; now "
            f"ctrl={d.ctrl[i]:.6g}, {'piston' if ehv else 'rod'} position="
            f"{d.actuator_length[i]:.6g} m, velocity={d.actuator_velocity[i]:.6g} m/s; "
            f"{'hydraulic' if ehv else 'electric'} state (frozen at the failure): {state}",
            time=when,
        )
