"""The actuator interface: where an ffstwin actuator keeps its parameters and its state.

An ffstwin actuator is a MuJoCo ``general`` actuator with ``dyntype="user"`` whose
parameters live in the model and whose state lives in the data, so that the one native
callback is a pure function of ``(mjModel, mjData)``: any number of models and data
coexist in a process and in threads, ``mujoco.rollout`` carries every state, and
``mj_getState``/``mj_setState`` save and restore a run bit for bit.

**Parameters: the actuator's row of ``mjModel.actuator_user``** (``ROW_SIZE`` numbers,
so the model needs ``nuser_actuator >= ROW_SIZE``; the row is written into the MJCF's
``user`` attribute and travels with the model XML):

=====================  =====================================================================
 ``ROW`` slice          content
=====================  =====================================================================
 header                ``magic``, ``version``, ``model`` (``MODELS``), ``controller``
                       (``CONTROLLERS``), ``n_controller_state``, ``timestep`` [s] the
                       controller coefficients were discretised for
 model parameters      ``MODEL_PARAM_SIZE`` slots: the model's packed parameters, the EHV's
                       (:data:`ffstwin.sim.actuators.hydraulic.PARAM`) or the electric jack's
                       (:data:`ffstwin.sim.actuators.electric.ELECTRIC_PARAM`)
 controller params     ``CONTROLLER_PARAM_SIZE`` slots, the controller's packed row
=====================  =====================================================================

**State: the actuator's block of ``mjData.act``** (``actdim`` numbers):

``[controller states (n_controller_state)] [status] [failure time] [model states]``

The model states of an EHV are the 6 of :data:`ffstwin.sim.actuators.hydraulic.STATE`, piston force
last (MuJoCo takes the force from the last activation); an electric jack's the 7 of
:data:`ffstwin.sim.actuators.electric.ELECTRIC_STATE`, rod force last. ``status`` is 0 while
the actuator is healthy; at the first failure the callback sets it to the kernel's status code and
``failure time`` to the start time [s] of the failing step, and then freezes the block, so
a failure is visible, with its time, in every saved state (rollouts included).

**Input: ``mjData.ctrl``**: the valve command [A or V] without a controller, the
controller's reference with one (jack extension [m] for the jack servo, piston position
[m] for the PID servo, the trim torque [N m] for the control-loading loop); an electric jack's
motor current command [A] without a controller, its extension command [m] under the electric
jack servo.

Controllers advance in ``mj_step`` only: their states are activations, integrated by
MuJoCo from the ``act_dot`` the callback writes; ``mj_forward`` leaves them unchanged.
"""

from __future__ import annotations

__all__ = [
    "MAGIC",
    "VERSION",
    "HEADER",
    "MODELS",
    "CONTROLLERS",
    "MODEL_PARAM_SIZE",
    "CONTROLLER_PARAM_SIZE",
    "ROW_SIZE",
    "MODEL_OFFSET",
    "CONTROLLER_OFFSET",
    "EHV_STATE_COUNT",
    "ELECTRIC_STATE_COUNT",
    "STATUS_COUNT",
    "model_state_count",
    "controller_state_count",
    "block_size",
]

MAGIC = 731_022.6180339887  # marks a row written by ffstwin (an unlikely number)
VERSION = 4.0  # layout version; a row of another version is refused

HEADER = {
    name: i
    for i, name in enumerate(
        ("magic", "version", "model", "controller", "n_controller_state", "timestep")
    )
}

MODELS = {"ehv": 1, "electric": 2}
CONTROLLERS = {"none": 0, "jack_servo": 1, "pid": 2, "column": 3, "electric_servo": 4}

MODEL_PARAM_SIZE = 32
CONTROLLER_PARAM_SIZE = 96
MODEL_OFFSET = len(HEADER)
CONTROLLER_OFFSET = MODEL_OFFSET + MODEL_PARAM_SIZE
ROW_SIZE = CONTROLLER_OFFSET + CONTROLLER_PARAM_SIZE

EHV_STATE_COUNT = 6  # ffstwin.sim.actuators.hydraulic.N_STATE
ELECTRIC_STATE_COUNT = 7  # ffstwin.sim.actuators.electric.N_ELECTRIC_STATE
STATUS_COUNT = 2  # status code, failure time


def controller_state_count(controller: str) -> int:
    """Activations a controller kind keeps ahead of the status slot."""
    from ffstwin.controllers.column_loop import COLUMN_STATE
    from ffstwin.controllers.electric_servo import ELECTRIC_SERVO_STATE
    from ffstwin.controllers.jack_servo import SERVO_STATE
    from ffstwin.controllers.pid import PID_STATE

    return {
        "none": 0,
        "jack_servo": len(SERVO_STATE),
        "pid": len(PID_STATE),
        "column": len(COLUMN_STATE),
        "electric_servo": len(ELECTRIC_SERVO_STATE),
    }[controller]


def model_state_count(model: str) -> int:
    """The model states an actuator of ``model`` (``MODELS``) keeps after its status."""
    return {"ehv": EHV_STATE_COUNT, "electric": ELECTRIC_STATE_COUNT}[model]


def block_size(controller: str, model: str = "ehv") -> int:
    """``actdim`` of an actuator: controller states, status and failure time, model states."""
    return controller_state_count(controller) + STATUS_COUNT + model_state_count(model)
