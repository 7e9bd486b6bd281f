"""Scenarios of the composed twin: a TOML file (``ffstwin run SCENARIO.toml``) or the built-in
default (a bare ``ffstwin run``, ``make demo``).

Every key is optional; the defaults are the default scenario - the built-in ``circuit``
(take-off, climb, level-off, a 25 deg turn, approach, flare, touchdown, roll-out) through the
adaptive washout on the SIMONA preset (the classical one drives take-off into the cushions),
the velocity follower on the compliant linkage, the pilot flying the column (his force on the
grip follows the elevator the flight was flown with):

.. code-block:: toml

    name = "circuit"            # names the outputs' run
    duration = 0.0              # s; 0: the flight's duration + 2 s

    [flight]
    profile = "circuit"         # a built-in flight profile, a CSV path (relative to the file),
                                # or jsbsim:SCRIPT (a JSBSim script flown ahead, open loop)
    frames = ""                 # a frames.h5 a run wrote: its host frames again (the run bit
                                # for bit, the twin configured as it was)
    aircraft = ""               # "jsbsim:737" (any aircraft of the jsbsim package): that
                                # aircraft flies the twin in closed loop instead of a profile,
                                # from a trimmed cruise (duration 0: 120 s)
    altitude = 9144.0           # m: its start (default: the aircraft's cruise, FL300 for jets)
    speed = 144.0               # m/s calibrated (default: its cruise, 280 KCAS for jets)
    washout = "adaptive"        # or "classical"
    preset = "simona"           # "jaxa", or a tuned.json of ffstwin tune
    effects = []                # "rumble", "buffet", "turbulence", "touchdown"

    [motion]
    actuators = "hydraulic"     # or "electric": the base's jacks (ball screws, drives, a DC
                                # bus; the valve faults are the hydraulic jacks' only)

    [column]
    scheme = "velocity"         # "position", "digital", "lqr", "mrac"
    linkage = "compliant"       # or "rigid"
    motion_compensation = true

    [pilot]
    fly_column = true           # the grip force follows the flight's elevator; with an aircraft
                                # a model pilot (crossover model) flies the pitch targets
    pitch = []                  # [[t, deg], ...]: the model pilot's target pitch attitudes
                                # (an aircraft's; none: hold the trimmed attitude)
    force = []                  # [[t, N], ...]: more grip force, piecewise linear (+ push)
    trim = []                   # [[t, N m], ...]: the host's trim torque

    [outputs]
    video = true                # twin.mp4
    rerun = true                # twin.rrd

    [[faults]]                  # any number (:mod:`ffstwin.sim.faults`); none by default
    kind = "host-freeze"        # supply-loss, valve-null-bias, valve-stuck, leg-sensor-failure,
                                # loadcell-dropout, loadcell-spikes
    time = 60.0                 # s
    jack = 0                    # the jack faults' jack (0-5)
    value = 0.2                 # the fault's size (its default if left out; see faults.py)
    duration = 0.0              # s, the load-cell faults' (0: to the end)
    period = 0.05               # s between load-cell spikes

A malformed file is one :class:`~ffstwin.errors.ScenarioError` naming the key (or, for a file
that is not TOML, the line).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ffstwin.errors import ScenarioError

__all__ = ["Scenario", "load_scenario", "DEFAULT", "pilot_functions", "ELEVATOR_PER_COLUMN"]

ELEVATOR_PER_COLUMN = 2.0  # rad of elevator per rad of column (the column's gearing)
MAX_DURATION = 900.0  # s
MAX_PILOT_FORCE = 2000.0  # N on the grip: beyond any pilot (and the column's stops)
MAX_TRIM_TORQUE = 2000.0  # N m
MAX_PITCH = 30.0  # deg of target pitch attitude
AIRCRAFT_DURATION = 120.0  # s an aircraft flies when the scenario gives no duration


@dataclass(frozen=True)
class Scenario:
    name: str = "circuit"
    duration: float = 0.0
    profile: str = "circuit"
    aircraft: str = ""  # "jsbsim:NAME": closed loop on that aircraft ("": the profile)
    frames: str = ""  # a frame log's path: its frames replayed ("": the profile)
    altitude: float | None = None  # m, the aircraft's start (None: its cruise)
    speed: float | None = None  # m/s calibrated (None: its cruise)
    washout: str = "adaptive"
    preset: str = "simona"
    effects: tuple[str, ...] = ()
    actuators: str = "hydraulic"  # the motion base's jacks
    scheme: str = "velocity"
    linkage: str = "compliant"
    motion_compensation: bool = True
    fly_column: bool = True
    force: tuple[tuple[float, float], ...] = ()
    trim: tuple[tuple[float, float], ...] = ()
    pitch: tuple[tuple[float, float], ...] = ()  # (t [s], target pitch [rad])
    video: bool = True
    rerun: bool = True
    faults: tuple = ()  # ffstwin.sim.faults.Fault
    source: str = field(default="the default scenario", compare=False)


DEFAULT = Scenario()

# table -> key -> (field, type check, description)
_KEYS = {
    "": {"name": str, "duration": float, "faults": list},
    "flight": {
        "profile": str,
        "frames": str,
        "aircraft": str,
        "altitude": float,
        "speed": float,
        "washout": str,
        "preset": str,
        "effects": list,
    },
    "motion": {"actuators": str},
    "column": {"scheme": str, "linkage": str, "motion_compensation": bool},
    "pilot": {"fly_column": bool, "force": list, "trim": list, "pitch": list},
    "outputs": {"video": bool, "rerun": bool},
}


def _type_ok(value, kind) -> bool:
    if kind is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    return isinstance(value, kind)


def _breakpoints(where: str, value, limit: float, unit: str) -> tuple[tuple[float, float], ...]:
    rows = []
    for i, row in enumerate(value):
        if (not isinstance(row, list) or len(row) != 2
                or not all(_type_ok(v, float) for v in row)):  # fmt: skip
            raise ScenarioError(f"{where}[{i}] must be [t, value] (two numbers), got {row!r}")
        t, v = float(row[0]), float(row[1])
        if not (math.isfinite(t) and math.isfinite(v)):
            raise ScenarioError(f"{where}[{i}] must be finite, got {row!r}")
        if rows and t <= rows[-1][0]:
            raise ScenarioError(f"{where}[{i}]: time {t:g} s must follow {rows[-1][0]:g} s")
        if t < 0:
            raise ScenarioError(f"{where}[{i}]: time {t:g} s must be >= 0")
        if abs(v) > limit:
            raise ScenarioError(f"{where}[{i}]: {v:g} {unit} is beyond +/-{limit:g} {unit}")
        rows.append((t, v))
    return tuple(rows)


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file (module doc).

    Raises:
        ScenarioError: naming the file and the key, or the line of a TOML syntax error.
    """
    path = Path(path)
    name = repr(str(path))
    try:
        text = path.read_bytes().decode("utf-8")
    except (OSError, IsADirectoryError) as exc:
        raise ScenarioError(f"scenario {name}: cannot read it ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise ScenarioError(f"scenario {name} is not UTF-8 text: expected a TOML file") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"scenario {name} is not TOML: {exc}") from None
    values: dict = {}
    for table, content in data.items():
        if isinstance(content, dict):
            if table not in _KEYS or table == "":
                raise ScenarioError(
                    f"scenario {name}: unknown table [{table}]; known: "
                    f"{', '.join(f'[{t}]' for t in _KEYS if t)}"
                )
            items = [(f"{table}.{k}", k, v, _KEYS[table]) for k, v in content.items()]
        else:
            items = [(table, table, content, _KEYS[""])]
        for where, key, value, known in items:
            if key not in known:
                raise ScenarioError(
                    f"scenario {name}: unknown key {where!r}; known here: {', '.join(known)}"
                )
            kind = known[key]
            if not _type_ok(value, kind):
                raise ScenarioError(
                    f"scenario {name}: {where} must be a {kind.__name__}, got {value!r}"
                )
            values[key] = value
    s = _validated(values, name, path.parent)
    return s


def _validated(values: dict, name: str, folder: Path) -> Scenario:
    from ffstwin.host.maneuvers import FLIGHT_PROFILES
    from ffstwin.sim.column.run import SCHEMES
    from ffstwin.sim.motion.cueing import WASHOUTS
    from ffstwin.washout.classical import PRESETS
    from ffstwin.washout.effects import EFFECTS

    def bad(where: str, value, allowed: str) -> ScenarioError:
        return ScenarioError(f"scenario {name}: {where} = {value!r}: {allowed}")

    duration = float(values.get("duration", 0.0))
    if not (math.isfinite(duration) and 0.0 <= duration <= MAX_DURATION):
        raise bad("duration", duration, f"must be in [0, {MAX_DURATION:g}] s (0: the flight's)")
    profile = values.get("profile", DEFAULT.profile)
    aircraft = values.get("aircraft", "")
    frames = values.get("frames", "")
    if frames:
        if "profile" in values or aircraft:
            raise bad("flight.frames", frames, "replays instead of flight.profile or "
                      "flight.aircraft: give one")  # fmt: skip
        log = Path(frames) if Path(frames).is_absolute() else folder / frames
        frames = str(log)
        from ffstwin.host.frames import RecordedFrames

        try:
            recorded = RecordedFrames(log)
        except ScenarioError as err:
            raise ScenarioError(f"scenario {name}: flight.frames: {err}") from None
        if not any(f is not None for f in recorded):  # (nothing a run could fly or judge)
            raise bad("flight.frames", frames, f"the log's {len(recorded)} frames hold none "
                      "that came (every one missing, or none at all)")  # fmt: skip
    start = {}
    if aircraft:
        if "profile" in values:
            raise bad("flight.aircraft", aircraft, "flies instead of flight.profile: give one")
        if not aircraft.startswith("jsbsim:"):
            raise bad("flight.aircraft", aircraft, "must be jsbsim:NAME (an aircraft of the "
                      "jsbsim package, e.g. jsbsim:737)")  # fmt: skip
        from ffstwin.host.jsbsim_sandbox import check_aircraft

        try:
            check_aircraft(aircraft.removeprefix("jsbsim:"))
        except ScenarioError as err:
            raise ScenarioError(f"scenario {name}: flight.aircraft: {err}") from None
        for key, low, high in (("altitude", -400.0, 30_000.0), ("speed", 1.0, 1000.0)):
            if key in values:
                v = float(values[key])
                if not (math.isfinite(v) and low <= v <= high):
                    raise bad(f"flight.{key}", values[key], f"must be in [{low:g}, {high:g}] "
                              + ("m" if key == "altitude" else "m/s"))  # fmt: skip
                start[key] = v
    elif "altitude" in values or "speed" in values or "pitch" in values:
        key = next(k for k in ("altitude", "speed", "pitch") if k in values)
        raise bad(f"{'pilot' if key == 'pitch' else 'flight'}.{key}", values[key],
                  "only with flight.aircraft")  # fmt: skip
    if profile.startswith("jsbsim:"):
        from ffstwin.host.jsbsim_script import check_script

        try:
            check_script(profile.removeprefix("jsbsim:"))
        except ScenarioError as err:
            raise ScenarioError(f"scenario {name}: flight.profile: {err}") from None
    elif profile not in FLIGHT_PROFILES:
        if not profile.lower().endswith(".csv"):
            raise bad("flight.profile", profile, f"one of {', '.join(FLIGHT_PROFILES)}, a .csv "
                      "or jsbsim:SCRIPT")  # fmt: skip
        csv = Path(profile) if Path(profile).is_absolute() else folder / profile
        profile = str(csv)
        from ffstwin.host.flight_profile import read_flight_profile

        try:
            read_flight_profile(csv)
        except ScenarioError as err:
            raise ScenarioError(f"scenario {name}: flight.profile: {err}") from None
    washout = values.get("washout", DEFAULT.washout)
    if washout not in WASHOUTS:
        raise bad("flight.washout", washout, f"one of {', '.join(WASHOUTS)}")
    preset = values.get("preset", DEFAULT.preset)
    if preset not in PRESETS:
        if not preset.lower().endswith(".json"):
            raise bad("flight.preset", preset, f"one of {', '.join(PRESETS)} or a tuned.json")
        preset = str(Path(preset) if Path(preset).is_absolute() else folder / preset)
        from ffstwin.errors import FfstwinError
        from ffstwin.sim.motion.washout_tuning import load_preset

        try:
            load_preset(preset)
        except FfstwinError as err:
            why = str(err).removeprefix("--preset ")
            raise ScenarioError(f"scenario {name}: flight.preset {why}") from None
    effects = values.get("effects", [])
    for e in effects:
        if e not in EFFECTS:
            raise bad("flight.effects", e, f"each one of {', '.join(EFFECTS)}")
    scheme = values.get("scheme", DEFAULT.scheme)
    if scheme not in SCHEMES:
        raise bad("column.scheme", scheme, f"one of {', '.join(SCHEMES)}")
    linkage = values.get("linkage", DEFAULT.linkage)
    if linkage not in ("compliant", "rigid"):
        raise bad("column.linkage", linkage, "one of compliant, rigid")
    from ffstwin.sim.motion.electric_base import ACTUATORS

    actuators = values.get("actuators", DEFAULT.actuators)
    if actuators not in ACTUATORS:
        raise bad("motion.actuators", actuators, f"one of {', '.join(ACTUATORS)}")
    faults = _faults(name, values.get("faults", []))
    for i, f in enumerate(faults):
        if actuators == "electric" and f.kind.startswith("valve-"):
            raise bad(f"faults[{i}].kind", f.kind, "a servo valve's fault: the electric "
                      "jacks have none (motion.actuators = \"electric\")")  # fmt: skip
    return Scenario(
        name=values.get("name", DEFAULT.name) or "scenario",
        duration=duration,
        profile=profile,
        aircraft=aircraft,
        frames=frames,
        altitude=start.get("altitude"),
        speed=start.get("speed"),
        washout=washout,
        preset=preset,
        effects=tuple(effects),
        actuators=actuators,
        scheme=scheme,
        linkage=linkage,
        motion_compensation=values.get("motion_compensation", True),
        fly_column=values.get("fly_column", True),
        force=_breakpoints(
            f"scenario {name}: pilot.force", values.get("force", []), MAX_PILOT_FORCE, "N"
        ),  # fmt: skip
        trim=_breakpoints(
            f"scenario {name}: pilot.trim", values.get("trim", []), MAX_TRIM_TORQUE, "N m"
        ),  # fmt: skip
        pitch=tuple(
            (t, math.radians(v))
            for t, v in _breakpoints(
                f"scenario {name}: pilot.pitch", values.get("pitch", []), MAX_PITCH, "deg"
            )
        ),  # fmt: skip
        video=values.get("video", True),
        rerun=values.get("rerun", True),
        faults=faults,
        source=name,
    )


def _faults(name: str, entries: list) -> tuple:
    from ffstwin.sim.faults import Fault

    keys = ("kind", "time", "jack", "value", "duration", "period")
    out = []
    for i, entry in enumerate(entries):
        where = f"scenario {name}: faults[{i}]"
        if not isinstance(entry, dict):
            raise ScenarioError(f"{where} must be a table (kind, time, ...), got {entry!r}")
        unknown = sorted(set(entry) - set(keys))
        if unknown:
            raise ScenarioError(
                f"{where}: unknown key {unknown[0]!r}; known here: {', '.join(keys)}"
            )
        if "kind" not in entry or "time" not in entry:
            raise ScenarioError(f"{where} needs both kind and time")
        try:
            out.append(Fault(**entry))
        except ScenarioError as err:
            raise ScenarioError(f"{where}: {err}") from None
    return tuple(out)


def pilot_functions(scenario: Scenario, flight, feel_spring_rate: float, pilot_lever: float):
    """(grip force [N], trim torque [N m]) as functions of time: the flight's elevator taken
    to the column through ``ELEVATOR_PER_COLUMN`` and held against the feel spring (force =
    G theta / R_p, + push: + elevator is trailing edge down), plus the scenario's breakpoints."""

    def table(rows):
        if not rows:
            return lambda t: 0.0
        ts, vs = np.array([r[0] for r in rows]), np.array([r[1] for r in rows])
        return lambda t: float(np.interp(t, ts, vs))

    extra, trim = table(scenario.force), table(scenario.trim)
    if not scenario.fly_column or flight.elevator is None:
        return extra, trim
    gain = feel_spring_rate / (ELEVATOR_PER_COLUMN * pilot_lever)
    t_el, el = flight.t, flight.elevator

    def force(t: float) -> float:
        return gain * float(np.interp(t, t_el, el)) + extra(t)

    return force, trim
