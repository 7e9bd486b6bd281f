"""Part A reproduction: the EHV open-loop steps and the position servos (thesis Figs 12-16).

Open loop (current-source drive, current stepped at t=0, 0.05 s, 0.1 ms sampling, from rest:
spool at null, p_A = p_B = P_S/2, piston at mid-stroke): ``step_10mA``, ``step_200mA``,
``step_minus_50mA``. Closed loop (the servo of section 2.3 at 10 kHz, one sample per physics
step): ``position_step_simple``/``position_step_pid`` (Fig 14, 10 mm step),
``pulse_simple``/``pulse_pid`` (Fig 15, 10 mm for 100 ms), ``sine_simple``/``sine_pid``
(Fig 16, 5 mm at 5 Hz).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ffstwin.controllers.pid import SIMPLE_FEEDBACK, TUNED_PID, PidGains
from ffstwin.errors import SimulationError
from ffstwin.mjcf.rig import ACTUATOR, RigParams, build_rig_spec
from ffstwin.sim.actuators.hydraulic import EhvActuatorParams, valve_flows
from ffstwin.sim.coupling import actuator_block, make_ehv_actuator
from ffstwin.sim.recording import LoadedLog, StateLog
from ffstwin.sim.runner import reference_times, run_steps
from ffstwin.sim.simulation import Simulation

__all__ = [
    "Experiment",
    "EXPERIMENTS",
    "CSV_COLUMNS",
    "build_rig_model",
    "run_experiment",
    "experiment_table",
]

CSV_COLUMNS = (
    "t",
    "current",
    "spool_position",
    "flow_a",
    "flow_b",
    "pressure_a",
    "pressure_b",
    "piston_position",
    "piston_velocity",
)


@dataclass(frozen=True)
class Experiment:
    """One Part A run.

    Attributes:
        name: identifier (file stem).
        duration: simulated time [s].
        current: open-loop coil current from t=0 [A] (None for closed loop).
        reference: closed-loop piston position reference r(t) [m] (None for open loop).
        gains: closed-loop servo gains.
        kind: "step", "pulse" or "sine" (which metrics apply).
        amplitude: reference amplitude [m]; frequency: sine frequency [Hz].
        figure: the thesis figure it reproduces.
    """

    name: str
    duration: float
    current: float | None = None
    reference: Callable[[float], float] | None = None
    gains: PidGains | None = None
    kind: str = "step"
    amplitude: float = 0.0
    frequency: float = 0.0
    pulse_width: float = 0.0
    figure: str = ""
    meta: dict = field(default_factory=dict)


STEP_AMPLITUDE = 0.010  # m, 25 % of the half stroke
PULSE_WIDTH = 0.100  # s
SINE_AMPLITUDE = 0.005  # m
SINE_FREQUENCY = 5.0  # Hz


def _step(t: float) -> float:
    return STEP_AMPLITUDE if t >= 0.0 else 0.0


def _pulse(t: float) -> float:
    return STEP_AMPLITUDE if 0.0 <= t < PULSE_WIDTH else 0.0


def _sine(t: float) -> float:
    return SINE_AMPLITUDE * math.sin(2.0 * math.pi * SINE_FREQUENCY * t)


def _closed(name, ref, gains, kind, duration, figure, **kw):
    return Experiment(
        name=name, duration=duration, reference=ref, gains=gains, kind=kind, figure=figure, **kw
    )


EXPERIMENTS: dict[str, Experiment] = {
    e.name: e
    for e in (
        Experiment("step_10mA", 0.05, current=10e-3, kind="open_loop", figure="Figs 12-13"),
        Experiment("step_200mA", 0.05, current=200e-3, kind="open_loop", figure="Figs 12-13"),
        Experiment("step_minus_50mA", 0.05, current=-50e-3, kind="open_loop", figure="Figs 12-13"),
        _closed(
            "position_step_simple",
            _step,
            SIMPLE_FEEDBACK,
            "step",
            0.3,
            "Fig 14",
            amplitude=STEP_AMPLITUDE,
        ),
        _closed(
            "position_step_pid",
            _step,
            TUNED_PID,
            "step",
            0.3,
            "Figs 12-14",
            amplitude=STEP_AMPLITUDE,
        ),
        _closed(
            "pulse_simple",
            _pulse,
            SIMPLE_FEEDBACK,
            "pulse",
            0.3,
            "Fig 15",
            amplitude=STEP_AMPLITUDE,
            pulse_width=PULSE_WIDTH,
        ),
        _closed(
            "pulse_pid",
            _pulse,
            TUNED_PID,
            "pulse",
            0.3,
            "Fig 15",
            amplitude=STEP_AMPLITUDE,
            pulse_width=PULSE_WIDTH,
        ),
        _closed(
            "sine_simple",
            _sine,
            SIMPLE_FEEDBACK,
            "sine",
            1.0,
            "Fig 16",
            amplitude=SINE_AMPLITUDE,
            frequency=SINE_FREQUENCY,
        ),
        _closed(
            "sine_pid",
            _sine,
            TUNED_PID,
            "sine",
            1.0,
            "Fig 16",
            amplitude=SINE_AMPLITUDE,
            frequency=SINE_FREQUENCY,
        ),
    )
}


def build_rig_model(
    rig: RigParams | None = None,
    ehv: EhvActuatorParams | None = None,
    servo: PidGains | None = None,
):
    """The Part A rig with its cylinder made an EHV actuator: (spec, model).

    Without ``servo`` the cylinder's ctrl is the coil current [A]; with PID gains the servo
    runs natively every physics step and ctrl is the piston position reference [m].
    """
    spec = build_rig_spec(rig)
    make_ehv_actuator(spec.actuator(ACTUATOR), ehv, controller=servo, timestep=spec.option.timestep)
    return spec, spec.compile()


def run_experiment(
    exp: Experiment,
    ehv: EhvActuatorParams | None = None,
    rig: RigParams | None = None,
    log_path: str | Path | None = None,
) -> LoadedLog:
    """Run one experiment; every physics step is logged (lossless).

    Closed loop, the PID servo runs natively in each physics step (ctrl is its position
    reference); open loop, ctrl is the coil current.

    Raises:
        SimulationError: if the run leaves the model's domain; the log up to the failure is
            saved to ``log_path`` first (``error.recording``).
    """
    ehv = ehv or EhvActuatorParams()
    rig = rig or RigParams()
    spec, model = build_rig_model(rig, ehv, servo=exp.gains)
    xml = spec.to_xml()
    meta = {
        "experiment": exp.name,
        "ehv_actuators": [ACTUATOR],
        "ehv_params": ehv.packed().tolist(),
        "figure": exp.figure,
    }
    n_steps = int(round(exp.duration / model.opt.timestep))
    if exp.reference is not None:
        t = reference_times(n_steps, model.opt.timestep)
        controls = np.array([exp.reference(tk) for tk in t[:-1]])
    else:
        controls = np.full(n_steps, exp.current)
    log = StateLog(model, xml, meta, capacity=n_steps + 1)
    try:
        with Simulation(model, keyframe="mid_stroke") as sim:
            run_steps(sim, controls[:, None], log=log)
    except SimulationError as err:
        if log_path is not None:
            err.recording = str(log.save(log_path))
        raise
    if log_path is not None:
        log.save(log_path)
    return LoadedLog(model=model, model_xml=xml, states=log.states.copy(), meta=meta)


def experiment_table(log: LoadedLog) -> dict[str, np.ndarray]:
    """The CSV columns (``CSV_COLUMNS``, SI) of a Part A log."""
    block = actuator_block(log.model, ACTUATOR)
    act = log.act
    params = np.asarray(log.meta["ehv_params"])

    def state(name):
        return block.hydraulic(act, name)

    flow_a, flow_b = valve_flows(
        state("spool_position"), state("pressure_a"), state("pressure_b"), params
    )
    return {
        "t": log.time,
        "current": state("coil_current"),
        "spool_position": state("spool_position"),
        "flow_a": flow_a,
        "flow_b": flow_b,
        "pressure_a": state("pressure_a"),
        "pressure_b": state("pressure_b"),
        "piston_position": log.qpos[:, 0],
        "piston_velocity": log.qvel[:, 0],
    }
