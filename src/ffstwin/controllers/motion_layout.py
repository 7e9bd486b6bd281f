"""The motion control module's state and parameter vectors and its mode and event codes:
the layout its compiled tick (:mod:`ffstwin.controllers.motion_kernels`) and the native
motion-base loop share with the Python side (no numba here)."""

from __future__ import annotations

__all__ = ["MC_STATE", "MC_PARAM", "MODE_CODES", "EVENT_CODES"]

MODE_CODES = {"settled": 0, "engaging": 1, "neutral": 2, "parking": 3}
EVENT_CODES = {"engage": 0, "fade_in": 1, "fade_out": 2, "park": 3, "power_loss": 4}

# State vector of the module (MotionControl keeps one; the native loop another).
MC_STATE = {
    name: i
    for i, name in enumerate(
        ("mode", "mode_time", "fade", "fade_target", "power_lost")
        + tuple(f"lowpass_x{k}" for k in range(6))
        + tuple(f"lowpass_v{k}" for k in range(6))
        + tuple(f"extension{k}" for k in range(6))
        + tuple(f"rate{k}" for k in range(6))
        + tuple(f"engage_from{k}" for k in range(6))
        + tuple(f"target{k}" for k in range(6))
        + tuple(f"target_previous{k}" for k in range(6))
        + tuple(f"acceleration{k}" for k in range(6))  # the legs' commanded [m/s^2]
    )
}
# Parameter vector: the limits (MotionControlParams), the tick, the stroke.
MC_PARAM = {
    name: i
    for i, name in enumerate(
        (
            "engage_time",
            "fade_time",
            "park_speed",
            "lowpass_frequency",
            "lowpass_damping",
            "leg_velocity_limit",
            "leg_acceleration_limit",
            "cushion_length",
            "stop_margin",
            "dt",
            "half_stroke",
            "neutral_height",
            "leg_braking_acceleration",
            "park_margin",
            "park_acceleration",
        )
        # the legs' inertia over the piston area [Pa per m/s^2], row-major, and each leg's
        # dynamic pressure available [Pa] (0: no pressure check)
        + tuple(f"leg_pressure{i}{j}" for i in range(6) for j in range(6))
        + tuple(f"pressure_available{i}" for i in range(6))
    )
}
