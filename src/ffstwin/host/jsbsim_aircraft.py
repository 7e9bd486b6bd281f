"""JSBSim in process as the host's aircraft: a trimmed cruise start, stepped frame by frame,
read in SI.

Any aircraft of the jsbsim package loads (``aircraft_names()``), from a filtered copy that
opens no socket and writes no file (:mod:`~ffstwin.host.jsbsim_sandbox`). The start is a
full trim (``simulation/do_simple_trim`` = 1) in level flight, flaps and gear up, every engine
running (``propulsion/set-running`` = -1).

Default cruise per aircraft (:data:`CRUISE`; any other aircraft needs ``altitude`` and
``speed``): the jet transports at FL300 (9144 m) and 280 KCAS (M 0.74 in the standard
atmosphere), a 737 cruise in the middle of the band that trims (every 737 point of 5,000 to
35,000 ft by 200 to 320 KCAS trimmed and held pitch within 0.1 deg for 30 s); the light
singles at 5000 ft and 100 KCAS (the c172r and c182 do not trim at 8000 ft). Choose another
start with ``altitude`` [m above sea level] and ``speed`` [m/s], calibrated (the default, as
the pilot reads it) or true (``speed_kind="true"``); a start that does not trim is a
ScenarioError naming aircraft, altitude and speed.

Trimmed level flight reads |f| = the local normal gravity (WGS84: 9.780 m/s^2 at FL300 and
47 deg, not 9.81: altitude takes 0.29 %, the Earth's rotation 0.16 %), f_z = -|f| cos theta.
JSBSim's trim leaves out the Earth's curvature (v^2/r = 0.008 m/s^2 at 225 m/s): hands off,
the 737 climbs ~13 m a minute.

Controls: the FCS adds the elevator command ``fcs/elevator-cmd-norm`` and the pitch trim
``fcs/pitch-trim-cmd-norm`` (both -1 = nose up, the sum clipped to [-1, 1]); the trim sets the
pitch trim. :attr:`JsbsimAircraft.trim_elevator_norm` is the trimmed sum: a control loader that
flies the elevator command from its column moves the trim into its own trim with
``set_pitch_trim(0.0)`` and starts the column at ``trim_elevator_norm`` (one trim, not two).

Derivatives at the start: right after ``run_ic()`` the accelerations are those of the initial
condition (a-pilot reads ~0 on a ground start; in the air the lift of alpha 0, f_z = -4.4
m/s^2 for the 737 at 250 KCAS). After the trim one more ``run()`` with the integration
suspended (dt = 0: nothing moves) evaluates every model on the trimmed state, so the first
:meth:`JsbsimAircraft.read` is already the trimmed frame (tested).

Gotchas met: ``ic/lat-geod-deg`` set after ``ic/vc-kts`` re-derives the speed (280 KCAS became
437 and the trim failed), so the position is set first and the speed checked after
``run_ic()``; JSBSim reports gear contacts and landings from ``run()`` on stdout, so
:meth:`JsbsimAircraft.step` routes JSBSim's messages to :mod:`logging` too (two logger swaps,
~18 us a host frame).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import jsbsim
import numpy as np

from ffstwin.errors import ParameterError, ScenarioError, SimulationError
from ffstwin.host.jsbsim_sandbox import (
    FT,
    KT,
    PSF,
    check_aircraft,
    new_fdm,
    routed_log,
    sandbox,
    silence_outputs,
)
from ffstwin.validation import check_choice, check_range

__all__ = ["JsbsimAircraft", "AircraftFrame", "CRUISE"]

_JET = (9144.0, 280.0 * KT)  # FL300, 280 KCAS [m, m/s]
_SINGLE = (1524.0, 100.0 * KT)  # 5000 ft, 100 KCAS
CRUISE: dict[str, tuple[float, float]] = {
    "737": _JET, "787-8": _JET, "A320": _JET, "B747": _JET, "MD11": _JET,
    "c172p": _SINGLE, "c172r": _SINGLE, "c172x": _SINGLE, "c182": _SINGLE,
    "f16": (6096.0, 300.0 * KT),
}  # fmt: skip
"""Default trimmed start per aircraft: (altitude [m], calibrated airspeed [m/s])."""

# what read() returns, in this order: the property and its factor to SI
_READ = (
    ("time", "simulation/sim-time-sec", 1.0),
    ("f_x", "accelerations/a-pilot-x-ft_sec2", FT),
    ("f_y", "accelerations/a-pilot-y-ft_sec2", FT),
    ("f_z", "accelerations/a-pilot-z-ft_sec2", FT),
    ("p", "velocities/p-rad_sec", 1.0),
    ("q", "velocities/q-rad_sec", 1.0),
    ("r", "velocities/r-rad_sec", 1.0),
    ("phi", "attitude/phi-rad", 1.0),
    ("theta", "attitude/theta-rad", 1.0),
    ("psi", "attitude/psi-rad", 1.0),
    ("dynamic_pressure", "aero/qbar-psf", PSF),
    ("true_airspeed", "velocities/vt-fps", FT),
    ("calibrated_airspeed", "velocities/vc-kts", KT),
    ("altitude", "position/h-sl-ft", FT),
    ("alpha", "aero/alpha-rad", 1.0),
    ("elevator", "fcs/elevator-pos-rad", 1.0),
    ("elevator_cmd_norm", "fcs/elevator-cmd-norm", 1.0),
    ("pitch_trim_norm", "fcs/pitch-trim-cmd-norm", 1.0),
    ("load_factor", "accelerations/Nz", 1.0),
    ("weight_on_wheels", "gear/wow", 1.0),
)
_OWNER = "JsbsimAircraft"


def _frozen(values) -> np.ndarray:
    a = np.array(values, dtype=float)
    a.flags.writeable = False
    return a


@dataclass(frozen=True)
class AircraftFrame:
    """One read of the aircraft, SI.

    Attributes:
        time: JSBSim's simulation time [s] (0 at the trimmed start).
        specific_force: f = a - g at the pilot eye point, body axes (x forward, y right,
            z down), shape (3,) [m/s^2]: level flight reads f_z = -g cos(theta).
        rates: body rates p, q, r, shape (3,) [rad/s].
        euler: phi, theta, psi, shape (3,) [rad].
        dynamic_pressure: [Pa].
        true_airspeed, calibrated_airspeed: [m/s].
        altitude: above sea level [m].
        alpha: angle of attack [rad].
        elevator: the surface's position [rad], JSBSim's sign: + trailing edge down (nose
            down), as :class:`~ffstwin.host.flight_profile.FlightProfile`.
        elevator_cmd_norm, pitch_trim_norm: the two commands the FCS adds [-1, 1], -1 nose up.
        load_factor: Nz at the centre of gravity [g], positive up (level flight ~1).
        weight_on_wheels: any gear on the ground.
    """

    time: float
    specific_force: np.ndarray
    rates: np.ndarray
    euler: np.ndarray
    dynamic_pressure: float
    true_airspeed: float
    calibrated_airspeed: float
    altitude: float
    alpha: float
    elevator: float
    elevator_cmd_norm: float
    pitch_trim_norm: float
    load_factor: float
    weight_on_wheels: bool


class JsbsimAircraft:
    """A JSBSim aircraft trimmed in level flight (module doc), stepped by host frames.

    Args:
        aircraft: a folder of the jsbsim package's ``aircraft/`` (``"737"``, ``"B747"``,
            ``"c172x"``, ...).
        altitude: above sea level [m]; None: the aircraft's :data:`CRUISE` default.
        speed: airspeed [m/s] (``speed_kind``); None: the :data:`CRUISE` default (calibrated).
        speed_kind: ``"calibrated"`` or ``"true"``.
        heading: true heading [rad].
        latitude_deg: geodetic latitude [deg] (gravity: 9.807 m/s^2 at 47 deg, sea level).
        rate: JSBSim's own rate [Hz] (dt = 1/rate; JSBSim's default 120).

    Raises:
        ScenarioError: an unknown aircraft (naming some that exist), no default cruise for it,
            or a start that does not trim.
        ParameterError: a value out of its range.
    """

    def __init__(
        self,
        aircraft: str = "737",
        altitude: float | None = None,
        speed: float | None = None,
        *,
        speed_kind: str = "calibrated",
        heading: float = 0.0,
        latitude_deg: float = 47.0,
        rate: float = 120.0,
    ):
        self.aircraft = check_aircraft(aircraft)
        self.speed_kind = check_choice(_OWNER, "speed_kind", speed_kind, ("calibrated", "true"))
        if speed is None and speed_kind != "calibrated":
            raise ParameterError(
                f"{_OWNER}.speed_kind {speed_kind!r} needs a speed (the "
                "default cruise speeds are calibrated)"
            )
        if altitude is None or speed is None:
            if aircraft not in CRUISE:
                raise ScenarioError(
                    f"no default cruise for the JSBSim aircraft {aircraft!r} (there are for "
                    f"{', '.join(CRUISE)}): pass altitude [m] and speed [m/s]"
                )
            default_altitude, default_speed = CRUISE[aircraft]
            speed = default_speed if speed is None else speed
            altitude = default_altitude if altitude is None else altitude
        self.altitude = check_range(_OWNER, "altitude", altitude, "m", -400.0, 30_000.0)
        self.speed = check_range(_OWNER, "speed", speed, "m/s", 0.0, 1000.0, low_open=True)
        heading = check_range(_OWNER, "heading", heading, "rad", -2 * math.pi, 2 * math.pi)
        latitude_deg = check_range(_OWNER, "latitude_deg", latitude_deg, "deg", -90.0, 90.0)
        self.rate = check_range(_OWNER, "rate", rate, "Hz", 10.0, 10_000.0)
        self.dt = 1.0 / self.rate
        self._due = 0.0  # JSBSim steps the host frames have covered, not yet run
        self._previous_log = None  # the logging backend step() replaced (release_log)
        with routed_log() as log, sandbox() as tmp:
            self._log = log
            self.fdm = fdm = new_fdm(self.aircraft, tmp)
            fdm.set_dt(self.dt)
            if not fdm.load_model(self.aircraft):
                raise ScenarioError(f"JSBSim could not load {self.aircraft!r}: {log.said()}")
            silence_outputs(fdm)
            # position first: setting ic/lat-geod-deg after ic/vc-kts re-derives the speed
            # (280 KCAS became 437)
            for prop, value in (
                ("ic/lat-geod-deg", latitude_deg),
                ("ic/h-sl-ft", self.altitude / FT),
                ("ic/psi-true-rad", heading),
                ("ic/gamma-deg", 0.0),
                ("ic/phi-deg", 0.0),
                ("ic/beta-deg", 0.0),
            ):
                fdm[prop] = value
            if self.speed_kind == "calibrated":
                fdm["ic/vc-kts"] = self.speed / KT
            else:
                fdm["ic/vt-fps"] = self.speed / FT
            if not fdm.run_ic():
                raise ScenarioError(f"JSBSim could not initialise {self.aircraft!r}: {log.said()}")
            got = (
                fdm["velocities/vc-kts"] * KT
                if self.speed_kind == "calibrated"
                else (fdm["velocities/vt-fps"] * FT)
            )
            if abs(got - self.speed) > 1e-3 * self.speed:
                raise ScenarioError(
                    f"JSBSim started the {self.aircraft} at {got:g} m/s "
                    f"{self.speed_kind} airspeed, not {self.speed:g}"
                )
            self._set_if_there("propulsion/set-running", -1.0)  # -1: every engine
            self._set_if_there("fcs/flap-cmd-norm", 0.0)
            self._set_if_there("gear/gear-cmd-norm", 0.0)  # the trim moves the gear up at once
            try:
                fdm["simulation/do_simple_trim"] = 1.0  # full trim
            except jsbsim.TrimFailureError:
                raise ScenarioError(
                    f"JSBSim could not trim the {self.aircraft} at {self.altitude:g} m, "
                    f"{self.speed:g} m/s {self.speed_kind} airspeed ({log.said()}); try another "
                    f"altitude or speed (the CRUISE defaults trim)"
                ) from None
            fdm.suspend_integration()  # derivatives of the trimmed state (module doc)
            fdm.run()
            fdm.resume_integration()
        pm = fdm.get_property_manager()
        self._nodes = []
        for _, prop, _ in _READ:
            node = pm.get_node(prop)
            if node is None:
                raise ScenarioError(f"the JSBSim aircraft {self.aircraft!r} has no {prop}")
            self._nodes.append(node)
        self._scale_list = [float(s) for _, _, s in _READ]
        self.trim_elevator_norm = float(
            fdm["fcs/elevator-cmd-norm"] + fdm["fcs/pitch-trim-cmd-norm"]
        )
        """The trimmed command, elevator plus pitch trim [-1, 1], -1 nose up."""

    def _set_if_there(self, prop: str, value: float) -> None:
        if self.fdm.get_property_manager().hasNode(prop):
            self.fdm[prop] = value

    @property
    def time(self) -> float:
        """JSBSim's simulation time [s]."""
        return float(self.fdm.get_sim_time())

    def set_elevator_cmd(self, norm: float) -> None:
        """The elevator command ``fcs/elevator-cmd-norm`` in [-1, 1], -1 nose up (the control
        loader's column each frame)."""
        self.fdm["fcs/elevator-cmd-norm"] = check_range(
            _OWNER, "elevator_cmd_norm", norm, "1", -1.0, 1.0
        )

    def set_pitch_trim(self, norm: float) -> None:
        """The pitch trim ``fcs/pitch-trim-cmd-norm`` in [-1, 1], -1 nose up."""
        self.fdm["fcs/pitch-trim-cmd-norm"] = check_range(
            _OWNER, "pitch_trim_norm", norm, "1", -1.0, 1.0
        )

    def step(self, dt: float) -> int:
        """Advance one host frame of ``dt`` [s]: as many JSBSim steps (1/rate each) as the
        frames so far cover (a 100 Hz host on 120 Hz runs 1, 1, 1, 1, 2, ...). Returns the
        steps run.

        Raises:
            SimulationError: JSBSim stopped (``simulation/terminate``).
        """
        dt = check_range(_OWNER, "dt", dt, "s", 0.0, 10.0)
        self._due += dt * self.rate
        n = int(self._due + 1e-9)
        self._due -= n
        if n == 0:
            return 0
        if jsbsim.get_logger() is not self._log:  # GEAR_CONTACT, landing reports: not stdout
            # kept installed while it flies (:meth:`release_log` puts the previous back): a
            # swap each frame cost ~30 us of the ~20 us a 737 step takes
            previous = jsbsim.get_logger()
            jsbsim.set_logger(self._log)
            if self._previous_log is None:
                self._previous_log = previous
        run = self.fdm.run
        for _ in range(n):
            if not run():
                raise SimulationError(
                    f"JSBSim stopped the {self.aircraft} at t = {self.time:.3f} s",
                    time=self.time,
                )
        return n

    def release_log(self) -> None:
        """Put back the JSBSim logging backend :meth:`step` found (this thread's); idempotent."""
        if self._previous_log is not None and jsbsim.get_logger() is self._log:
            jsbsim.set_logger(self._previous_log)
        self._previous_log = None

    def read(self) -> AircraftFrame:
        """The aircraft now, SI (:class:`AircraftFrame`).

        Raises:
            SimulationError: a value is not finite (the model diverged).
        """
        v = [n.get_double_value() * s for n, s in zip(self._nodes, self._scale_list, strict=True)]
        if not math.isfinite(sum(v)):  # (one sum: a host frame reads every frame)
            bad = [name for (name, _, _), x in zip(_READ, v, strict=True) if not math.isfinite(x)]
            if bad:
                raise SimulationError(
                    f"the {self.aircraft} diverged at t = {v[0]:.3f} s: {', '.join(bad)} not "
                    "finite",
                    time=float(v[0]),
                )
        vectors = _frozen(v[1:10])  # read-only, and so are its views
        return AircraftFrame(
            time=float(v[0]),
            specific_force=vectors[0:3],
            rates=vectors[3:6],
            euler=vectors[6:9],
            dynamic_pressure=float(v[10]),
            true_airspeed=float(v[11]),
            calibrated_airspeed=float(v[12]),
            altitude=float(v[13]),
            alpha=float(v[14]),
            elevator=float(v[15]),
            elevator_cmd_norm=float(v[16]),
            pitch_trim_norm=float(v[17]),
            load_factor=float(v[18]),
            weight_on_wheels=bool(v[19] > 0.5),
        )
