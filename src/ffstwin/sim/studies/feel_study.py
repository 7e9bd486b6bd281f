"""End-stop feel study: the pilot pushes the column into its stop and lets go.

Two stops can be studied: the **contact** end stop (the column's stop pad meeting the
fixed block: MuJoCo contact with ``stop_timeconst``, ``stop_dampratio``, ``stop_width``
(solimp width)) and the **model** end stop (the forward/aft-mass feel model's hard stop:
``hard_stop_stiffness``, ``hard_stop_damping``, ``hard_stop_angle``). The pilot force ramps to
``push_force`` over 0.6 s, holds 0.4 s and is released; per setting the study reports the
peak load-cell and pilot forces, the penetration beyond the stop angle, the rebound after
release, and keeps the force-position loop.

The contact stop is measured where the feel is made: MuJoCo's own contact between the stop pad
and its block, recomputed from every logged state (``mj_setState`` + ``mj_forward``,
``mj_contactForce``): the peak normal force, its impulse, the contact time and the deepest
penetration. The load cell does not see the stop (3353 N for stop time constants of 0.002,
0.01 and 0.03 s alike: the stop acts on the column, on its side of the cell) while the contact
force scales with the stop's stiffness (6708/1286/428 N; penetration 0.12/0.77/2.37 mm). Each
setting keeps the contact's force and penetration per physics step around the contact (from
``CONTACT_MARGIN`` before its first step to as long after its last: the impact lasts a few
ms), for the plots of the stop itself. Two loop parameters sweep with the contact stop too:
the ``linkage_stiffness`` [N/m] and the follower's ``position_gain_scale``. Without a sweep
the study runs ``DEFAULT_SWEEP``: the stop's time constants 0.002, 0.01 and 0.03 s (stiffer
and softer than the column's default 0.005 s), the figures above.

On the composed twin (``platform``): the column in the cab of the motion base
(:mod:`ffstwin.sim.twin.run`), the base held at neutral ("still") or riding a rough cue
("moving": heave 0.05 m at 1.5 Hz, 0.45 g, and pitch 0.03 rad at 1 Hz, faded in over the
run's first ``TWIN_LEAD`` seconds before the pilot pushes); "none" is the column alone (its
2 kHz log; the twin logs at the motion rate, 500 Hz). The pilot's push and the measures are
the same, taken from the push on.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ffstwin.controllers.feel import FeelParams, ForwardAftFeel, NonlinearForces
from ffstwin.errors import FfstwinError, ParameterError, SimulationError
from ffstwin.mjcf.column import ColumnGeometry
from ffstwin.sim.column.run import ColumnConfig, ColumnSimulation
from ffstwin.sim.recording import StateLog

__all__ = [
    "SWEEPABLE",
    "DEFAULT_SWEEP",
    "MAX_SETTINGS",
    "PLATFORMS",
    "parse_sweep",
    "end_stop_study",
    "end_stop_setting",
]

CONTACT = {"stop_timeconst": "s", "stop_dampratio": "-", "stop_width": "m"}
MODEL = {
    "hard_stop_stiffness": "N m/rad",
    "hard_stop_damping": "N m s/rad",
    "hard_stop_angle": "rad",
}
LOOP = {"linkage_stiffness": "N/m", "position_gain_scale": "-"}
SWEEPABLE = {**CONTACT, **MODEL, **LOOP}
PUSH_FORCE = 700.0  # N at the grip: 1.3x the spring torque at the 15 deg stop
MAX_SETTINGS = 20  # values per sweep: each is a 2 s run of the column twin
FORWARD_INERTIA = 1.0  # N m s^2, the forward mass of the model-stop runs
# where the column is: alone, or in the twin's cab with the base still or moving ("both": a
# sweep runs each setting still and moving)
PLATFORMS = ("none", "still", "moving")
TWIN_LEAD = 2.5  # s of a twin run before the push: the cue faded in (2 s) and at full amplitude
# the sweep run when none is given: the stop's solref time constant [s], stiff / soft around
# the column's default 0.005 s (the contact peak forces 6708 / 1286 / 428 N)
DEFAULT_SWEEP = "stop_timeconst=0.002,0.01,0.03"
CONTACT_MARGIN = 0.02  # s of the contact series kept either side of the contact


def parse_sweep(text: str) -> tuple[str, list[float]]:
    """``NAME=v1,v2,...`` -> (name, values), every value checked as the run will use it.

    Raises:
        FfstwinError: naming what is wrong: the form, the name, a value that is not a positive
            number, more than ``MAX_SETTINGS`` values, or a value the stop's parameters reject
            (the :class:`~ffstwin.errors.ParameterError` of ``ColumnGeometry`` or
            ``NonlinearForces``, with its allowed range).
    """
    if "=" not in text:
        raise FfstwinError(
            f"--sweep must be NAME=v1,v2,... with NAME in {sorted(SWEEPABLE)}, got {text!r}"
        )
    name, _, values = text.partition("=")
    name = name.strip()
    if name not in SWEEPABLE:
        raise FfstwinError(f"--sweep: {name!r} is not sweepable; use one of {sorted(SWEEPABLE)}")
    try:
        vals = [float(v) for v in values.split(",") if v.strip()]
    except ValueError:
        raise FfstwinError(
            f"--sweep {name}: values must be numbers [{SWEEPABLE[name]}], got {values!r}"
        ) from None
    if not vals or any(not math.isfinite(v) or v <= 0 for v in vals):
        raise FfstwinError(
            f"--sweep {name}: give positive values [{SWEEPABLE[name]}], got {values!r}"
        )
    if len(vals) > MAX_SETTINGS:
        raise FfstwinError(
            f"--sweep {name}: at most {MAX_SETTINGS} values (one column run each), got {len(vals)}"
        )
    for v in vals:
        try:
            _setting(name, v)
        except ParameterError as err:
            raise FfstwinError(f"--sweep {name}={v:g}: {err}") from None
    return name, vals


def _model_stop_limit(name: str, geometry: ColumnGeometry) -> tuple[float, str]:
    """Upper bound of a model-stop parameter and why.

    The forward mass (``FORWARD_INERTIA`` I, stepped every physics step dt) is integrated
    implicitly in its cable only: the stop's spring and damper are explicit, stable for
    k < 4 I / dt^2 (1.6e7 N m/rad at 0.5 ms) and c < 2 I / dt (4000 N m s/rad); half of each
    is allowed. Measured on the default column: the peak angle converges (14.00 deg) up to
    1e7 N m/rad, grows again at 1.5e7 and the run fails (cavitation) at 5e7; with 1e4
    N m s/rad it fails too. A model stop beyond the contact stop is never reached.
    """
    i, dt = FORWARD_INERTIA, geometry.timestep
    if name == "hard_stop_stiffness":
        return (
            2 * i / dt**2,
            f"half the explicit stability limit 4 I/dt^2 of the {i:g} N m s^2 forward mass",
        )
    if name == "hard_stop_damping":
        return i / dt, f"half the explicit stability limit 2 I/dt of the {i:g} N m s^2 forward mass"
    return geometry.stop_angle, "beyond the contact stop the model stop is never reached"


def _setting(name: str, value: float) -> tuple[ColumnGeometry, NonlinearForces | None]:
    """The column geometry and (for a model stop) the feel model's forces with ``name`` = ``value``.

    Raises:
        ParameterError: ``value`` out of the parameter's range.
    """
    geometry = ColumnGeometry()
    if name == "position_gain_scale":
        ColumnConfig(position_gain_scale=value)  # its range check
        return geometry, None
    if name == "linkage_stiffness":
        return dataclasses.replace(geometry, linkage_stiffness=value), None
    if name == "stop_width":
        return dataclasses.replace(geometry, stop_solimp=(*geometry.stop_solimp[:2], value)), None
    if name in CONTACT:
        return dataclasses.replace(geometry, **{name: value}), None
    high, why = _model_stop_limit(name, geometry)
    if not value <= high:
        raise ParameterError(f"{name} must be <= {high:g} {MODEL[name]} ({why}), got {value:g}")
    kw = {
        "hard_stop_stiffness": 2e4,
        "hard_stop_damping": 50.0,
        "hard_stop_angle": math.radians(12.0),
        "soft_stop_angle": math.radians(11.0),
        name: value,
    }
    return geometry, NonlinearForces(**kw)


def stop_contact(model, states: np.ndarray, pad: str = "stop_pad", substeps: int = 1) -> dict:
    """The stop pad's contact over a run's logged ``states`` (module doc): peak normal force
    [N], impulse [N s], time in contact [s], deepest penetration [m], and under ``"series"``
    the contact per physics step around the contact (:func:`contact_series`).

    ``substeps`` > 1: the states were logged every ``substeps`` physics steps (the twin's
    motion ticks); each is stepped on through them (``mj_step`` from the logged integration
    state: the run's own steps, the callbacks live) so every physics step's contact counts.
    Physics step k is at k dt [s] from the first state.
    """
    import mujoco

    from ffstwin.sim.recording import STATE_SPEC

    pad_id = model.geom(pad).id
    d = mujoco.MjData(model)
    wrench = np.zeros(6)
    n = len(states) if substeps == 1 else (len(states) - 1) * substeps
    force = np.zeros(n)
    depth = np.zeros(n)

    def measure(k):
        for j in range(d.ncon):
            c = d.contact[j]
            if pad_id in (c.geom1, c.geom2):
                mujoco.mj_contactForce(model, d, j, wrench)
                force[k] += wrench[0]
                depth[k] = max(depth[k], -c.dist)

    for i, row in enumerate(states if substeps == 1 else states[:-1]):
        mujoco.mj_setState(model, d, row, STATE_SPEC)
        if substeps == 1:
            mujoco.mj_forward(model, d)
            measure(i)
            continue
        if i == 0:
            mujoco.mj_forward(model, d)  # the sensors the first step's controllers read
        for s in range(substeps):  # each step's contacts are those of the state it left
            mujoco.mj_step(model, d)
            measure(i * substeps + s)
    dt = model.opt.timestep
    touching = force > 0.0
    return {
        "stop_contact_force_peak_n": float(force.max()),
        "stop_contact_impulse_n_s": float(force.sum() * dt),
        "stop_contact_time_s": float(touching.sum() * dt),
        "stop_penetration_m": float(depth.max()),
        "series": contact_series(force, depth, dt),
    }


def contact_series(force: np.ndarray, depth: np.ndarray, dt: float,
                   margin: float = CONTACT_MARGIN) -> dict:  # fmt: skip
    """The contact per physics step from ``margin`` [s] before its first step in contact to
    ``margin`` after its last (clipped to the run), as JSON-ready lists.

    Args:
        force: normal force per physics step [N], shape (n,); step k at k ``dt``.
        depth: penetration per physics step [m], shape (n,).
        dt: physics time step [s].

    Returns:
        {"t0_s": time of the first kept step [s] (None without contact), "dt_s",
        "contact_force_n": [N], "penetration_m": [m]} (empty lists without contact).
    """
    touching = np.flatnonzero(force > 0.0)
    if touching.size == 0:
        return {"t0_s": None, "dt_s": dt, "contact_force_n": [], "penetration_m": []}
    pad = int(round(margin / dt))
    first, last = max(0, int(touching[0]) - pad), min(len(force), int(touching[-1]) + pad + 1)
    return {
        "t0_s": first * dt,
        "dt_s": dt,
        "contact_force_n": force[first:last].tolist(),
        "penetration_m": depth[first:last].tolist(),
    }


def _pilot(push: float, start: float = 0.0):
    def force(t: float) -> float:
        tau = t - start
        return 0.0 if tau < 0.0 or tau >= 1.0 else push * min(1.0, tau / 0.6)

    return force


def _ride(t: float) -> np.ndarray:
    """The "moving" platform's cue: heave 0.05 m at 1.5 Hz and pitch 0.03 rad at 1 Hz."""
    return np.array([0.0, 0.0, 0.05 * math.sin(3 * math.pi * t), 0.0,
                     0.03 * math.sin(2 * math.pi * t), 0.0])  # fmt: skip


def _run_alone(cfg: ColumnConfig, feel, push_force: float):
    with ColumnSimulation(cfg) as cs:
        log = StateLog(cs.model, "", capacity=4100)
        rec = cs.run_custom(_pilot(push_force), lambda t: 0.0, 2.0, feel=feel, log=log)
        return rec, stop_contact(cs.model, log.states)


def _run_twin(cfg: ColumnConfig, feel, push_force: float, moving: bool):
    """The setting in the twin's cab; the record and contact from the push on (t from 0)."""
    from ffstwin.mjcf.twin import PREFIX
    from ffstwin.sim.motion.run import MotionProfile
    from ffstwin.sim.twin.run import TwinConfig, TwinSimulation

    with TwinSimulation(TwinConfig(column=cfg)) as tw:
        if feel is not None:
            tw.sim.coupling.set_controller(PREFIX + "cylinder", tw.channel.loop(feel))
        cue = _ride if moving else (lambda t: np.zeros(6))
        profile = MotionProfile("feel-study", TWIN_LEAD + 2.0, cue, events=((0.0, "fade_in"),))
        log = StateLog(tw.model, "")
        rec = tw.run(profile, _pilot(push_force, TWIN_LEAD), 0.0, log=log)
        keep = rec.column.t >= TWIN_LEAD - 1e-9
        contact = stop_contact(tw.model, log.states[: log.count][keep], pad=PREFIX + "stop_pad",
                               substeps=tw.motion.steps_per_tick)  # fmt: skip
    fields = {f.name: getattr(rec.column, f.name) for f in dataclasses.fields(rec.column)}
    window = {k: (v[keep] if isinstance(v, np.ndarray) else v) for k, v in fields.items()}
    window["t"] = window["t"] - TWIN_LEAD
    return type(rec.column)(**window), contact


def end_stop_setting(name: str, v: float, scheme: str = "velocity",
                     push_force: float = PUSH_FORCE, platform: str = "none") -> dict:  # fmt: skip
    """One setting's run and result: a pure function of its arguments, so any process - or a
    Dask worker - computes the same numbers. ``platform``: one of ``PLATFORMS`` (module doc).

    Returns:
        the scalar measures (``peak_*``, ``penetration_rad``, ``stop_contact_*`` ...), the
        force-position ``"loop"`` at 500 Hz ({"t" [s from the push], "angle" [rad],
        "pilot_force", "loadcell_force" [N]}) and the stop's ``"contact"`` per physics step
        (:func:`contact_series`; empty for a model stop).
    """
    if platform not in PLATFORMS:
        raise FfstwinError(f"platform {platform!r}: one of {', '.join(PLATFORMS)}")
    geometry, forces = _setting(name, v)
    if forces is None:
        feel, stop_angle, kind = None, geometry.stop_angle, "contact"
    else:
        feel = ForwardAftFeel(
            FeelParams(), forward_inertia=FORWARD_INERTIA, forces=forces, aft_every=40
        )
        stop_angle, kind = forces.hard_stop_angle, "model"
    scale = v if name == "position_gain_scale" else 1.0
    cfg = ColumnConfig(geometry=geometry, scheme=scheme, position_gain_scale=scale)
    try:
        if platform == "none":
            rec, contact = _run_alone(cfg, feel, push_force)
            every = 4  # the loop at 500 Hz, as the twin logs it
        else:
            rec, contact = _run_twin(cfg, feel, push_force, moving=platform == "moving")
            every = 1
    except SimulationError as err:  # name the setting that left the model's domain
        where = "" if platform == "none" else f", platform {platform}"
        # (the same kind of stop: a Ctrl-C stays an interrupt)
        raise type(err)(f"setting {name}={v:g}{where}: {err}", err.time) from None
    series = contact.pop("series")
    theta = rec.column_position
    k_peak = int(np.argmax(theta))
    release = int(np.flatnonzero(rec.t >= 1.0 - 1e-9)[0])
    rate = round(1.0 / (rec.t[1] - rec.t[0]))
    # rebound: how far the column bounces back off the stop while the pilot still pushes
    hit = np.flatnonzero(theta[:release] >= stop_angle - 1e-4)
    rebound = 0.0
    if hit.size:
        k_hit = int(hit[0])
        first = k_hit + int(np.argmax(theta[k_hit : min(release, k_hit + rate // 10)]))
        rebound = float(theta[first] - theta[first:release].min())
    return {
        "setting": {name: v},
        "platform": platform,
        "stop": kind,
        "stop_angle_rad": stop_angle,
        "peak_loadcell_n": float(np.abs(rec.loadcell_force).max()),
        "peak_pilot_n": float(np.abs(rec.pilot_force).max()),
        "peak_angle_rad": float(theta[k_peak]),
        "penetration_rad": float(max(0.0, theta[k_peak] - stop_angle)),
        "rebound_rad": rebound,
        "tripped": bool(rec.tripped is not None and rec.tripped.any()),
        **contact,
        "loop": {
            "t": rec.t.tolist()[::every],
            "angle": theta.tolist()[::every],
            "pilot_force": rec.pilot_force.tolist()[::every],
            "loadcell_force": rec.loadcell_force.tolist()[::every],
        },
        "contact": series,
    }


def end_stop_study(
    name: str, values: list[float], scheme: str = "velocity", push_force: float = PUSH_FORCE,
    workers: int = 1, cluster: str | None = None, platform: str = "none",
) -> list[dict]:  # fmt: skip
    """One run per value of ``name`` (and per platform: one of ``PLATFORMS``, or "both" for
    still and moving); returns per-setting results (with the loop arrays), in the values'
    order. ``workers`` > 1: that many local processes; ``cluster``: the address of a running
    Dask distributed scheduler (``tcp://host:8786``), its workers run the settings
    (:mod:`ffstwin.sim.studies.sweep`). Every way gives the same numbers."""
    from ffstwin.sim.studies.sweep import sweep

    platforms = ("still", "moving") if platform == "both" else (platform,)
    for p in platforms:
        if p not in PLATFORMS:
            raise FfstwinError(f"--platform {platform!r}: one of {', '.join(PLATFORMS)}, both")
    args = [(name, v, scheme, push_force, p) for v in values for p in platforms]
    return sweep(end_stop_setting, args, workers=workers, cluster=cluster)
