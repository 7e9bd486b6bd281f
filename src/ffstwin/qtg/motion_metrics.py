"""Figures of merit of motion-base runs (SI; angles in the JSON in rad unless named _deg)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ffstwin.mjcf.stewart_geometry import StewartGeometry
from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
from ffstwin.qtg.response_metrics import sine_fit
from ffstwin.sim.motion.run import MotionProfile, MotionRecord

__all__ = ["profile_metrics", "sine_tracking", "energy_metrics", "IMPACT_ZONE"]

IMPACT_ZONE = 0.01  # m above the parked extension in which a jack's speed counts as landing speed


def sine_tracking(record: MotionRecord, dof: str, frequency: float, fit_start: float) -> dict:
    """Gain, phase lag and tracking error of one DOF's sine (actual vs commanded pose)."""
    k = DOF_NAMES.index(dof)
    a_c, p_c = sine_fit(record.t, record.pose_cmd[:, k], frequency, fit_start)
    a, p = sine_fit(record.t, record.pose[:, k], frequency, fit_start)
    lag = math.degrees((p_c - p + math.pi) % (2 * math.pi) - math.pi)
    sel = record.t >= fit_start
    err = np.max(np.abs(record.pose[sel, k] - record.pose_cmd[sel, k]))
    others = np.delete(np.arange(6), k)
    return {
        "dof": dof,
        "frequency_hz": frequency,
        "amplitude_cmd": a_c,
        "amplitude": a,
        "gain_db": 20 * math.log10(a / a_c),
        "phase_lag_deg": lag,
        "tracking_error": float(err),
        "tracking_error_percent": float(100 * err / a_c),
        "crosstalk_max": {DOF_NAMES[j]: float(np.max(np.abs(record.pose[sel, j]))) for j in others},
    }


BLOCK = 1 << 16  # ticks per block of the cue-limitation measure


def cue_limitation(record: MotionRecord) -> dict:
    """How much the motion control's leg limits cut the cue: the share of the motion ticks in
    neutral (cueing) in which a commanded leg ran at its velocity or acceleration limit, or
    the legs' accelerations were scaled down to a leg's pressure budget (within 0.1 %);
    engaging and parking follow their own profiles."""
    t = record.t
    dt = t[1] - t[0] if t.size > 1 else math.inf
    legs = record.leg_length_cmd
    cueing = np.array([m == "neutral" for m in record.mode])
    # in blocks of ticks (two ticks of overlap for the differences): an hour's run holds a
    # block of rates and accelerations, not the run's
    vel, accel, pressure = [], [], []
    for k0 in range(0, max(1, len(legs) - 1), BLOCK):
        rate = np.diff(legs[k0 : k0 + BLOCK + 2], axis=0) / dt
        acc = np.diff(rate, axis=0) / dt
        rate = rate[: min(BLOCK, len(rate))]  # the rates of ticks k0 + 1 .. (once each)
        vel.append(np.any(np.abs(rate) >= 0.999 * record.leg_velocity_limit, axis=1)
                   [cueing[k0 + 1 : k0 + 1 + len(rate)]])  # fmt: skip
        accel.append(np.any(np.abs(acc) >= 0.999 * record.leg_acceleration_limit, axis=1)
                     [cueing[k0 + 2 : k0 + 2 + len(acc)]])  # fmt: skip
        if record.leg_pressure is not None and acc.size:
            need = np.abs(acc @ np.asarray(record.leg_pressure).T)
            pressure.append(np.any(need >= 0.999 * record.pressure_budget, axis=1)
                            [cueing[k0 + 2 : k0 + 2 + len(acc)]])  # fmt: skip
    vel = np.concatenate(vel) if vel else np.zeros(0, dtype=bool)
    accel = np.concatenate(accel) if accel else np.zeros(0, dtype=bool)
    pressure = np.concatenate(pressure) if pressure else np.zeros(0, dtype=bool)
    return {
        "leg_velocity_limit": record.leg_velocity_limit,
        "leg_acceleration_limit": record.leg_acceleration_limit,
        "leg_velocity_limited_fraction": float(vel.mean()) if vel.size else 0.0,
        "leg_acceleration_limited_fraction": float(accel.mean()) if accel.size else 0.0,
        "leg_pressure_limited_fraction": float(pressure.mean()) if pressure.size else 0.0,
    }


def profile_metrics(
    profile: MotionProfile, record: MotionRecord, geometry: StewartGeometry, bottom_extension: float
) -> dict:
    """Metrics for a built-in profile run; common ones for any run. (Each signal is read once
    where it is used: a stored record reads it from its log, and an hour's run holds a few.)"""
    pa = record.pressure_a
    pressures = not np.all(np.isnan(pa))  # (electric jacks have no chambers: NaN)
    pressure_min, pressure_max = pa.min(), pa.max()
    pa = record.pressure_b
    pressure_min, pressure_max = min(pressure_min, pa.min()), max(pressure_max, pa.max())
    del pa
    ext = record.leg_length - geometry.neutral_leg_length
    out = {
        "profile": profile.name,
        "duration": float(record.t[-1]),
        "loop_gap_max_m": float(record.loop_gap.max()),
        **(
            {"pressure_min_pa": float(pressure_min), "pressure_max_pa": float(pressure_max)}
            if pressures
            else {}
        ),  # fmt: skip
        "current_max_a": float(np.abs(record.current).max()),
        **(
            {"jack_force_max_n": float(np.abs(record.jack_force).max())}
            if record.jack_force is not None
            else {}
        ),  # fmt: skip
        "leg_velocity_max": float(np.abs(record.leg_velocity).max()),
        "extension_range": [float(ext.min()), float(ext.max())],
        "final_mode": record.mode[-1],
        "final_pose": record.pose[-1].tolist(),
        **cue_limitation(record),
    }
    name = profile.name
    if name.startswith("sine-"):
        out.update(
            sine_tracking(
                record, profile.meta["dof"], profile.meta["frequency"], profile.meta["fit_start"]
            )
        )
    elif name == "envelope":
        reached = np.max(record.pose, axis=0), np.min(record.pose, axis=0)
        out["reached_max"] = dict(zip(DOF_NAMES, reached[0].tolist(), strict=True))
        out["reached_min"] = dict(zip(DOF_NAMES, reached[1].tolist(), strict=True))
        out["excursions_required"] = dict(profile.meta["excursions"])
        out["tracking_error_max"] = dict(
            zip(
                DOF_NAMES,
                np.max(np.abs(record.pose - record.pose_cmd), axis=0).tolist(),
                strict=True,
            )
        )
    elif name == "engage":
        t0 = profile.meta["engage_start"]
        neutral = np.flatnonzero(np.array([m == "neutral" for m in record.mode]))
        out["engage_time"] = float(record.t[neutral[0]] - t0) if neutral.size else None
        out["final_pose_error"] = float(np.max(np.abs(record.pose[-1, :3])))
        out["heave_overshoot_m"] = float(max(0.0, record.pose[:, 2].max()))
    elif name == "power-loss":
        t_loss = profile.meta["power_loss_time"]
        settled = np.flatnonzero(np.array([m == "settled" for m in record.mode]))
        out["power_loss_time"] = t_loss
        out["park_time"] = float(record.t[settled[0]] - t_loss) if settled.size else None
        near = ext < bottom_extension + IMPACT_ZONE
        out["landing_speed_max"] = (
            float(np.abs(record.leg_velocity[near]).max()) if near.any() else None
        )
        out["impact_zone_m"] = IMPACT_ZONE
        out["hard_stop_clearance_min_m"] = float(ext.min() + geometry.jack_stroke / 2)
        out["supply_pressure_min_pa"] = float(record.supply_pressure.min())
    if "flight" in profile.meta:
        out.update(cueing_metrics(profile.meta["flight"], record, geometry))
        out.update(effect_metrics(profile.meta.get("effects", ()), record))
        wo = profile.meta.get("washout_output")
        if wo is not None:
            out["washout"] = {
                "type": profile.meta["washout"],
                "preset": profile.meta["preset"],
                "leg_use_commanded_max": float(wo.leg_use.max()),
                "adaptation_max": float(wo.adaptation.max()),
                "tilt_rate_limited_fraction": float(np.mean(wo.tilt_rate_limited)),
            }
            if name in ("takeoff", "engine-failure"):
                from ffstwin.qtg.takeoff_rotation import takeoff_rotation

                dt = float(record.t[1] - record.t[0])
                rotation = takeoff_rotation(
                    profile.meta["flight"], wo.pose[:, 4], dt, profile.meta["preset"],
                    profile.meta["washout"], params=profile.meta.get("washout_params"),
                )  # fmt: skip
                if rotation is not None:
                    k0, k1 = (int(round(t / dt)) for t in rotation["rotation_s"])
                    k1 = min(k1, record.pose.shape[0] - 1)
                    rotation["twin_cab_pitch_change_deg"] = float(
                        np.degrees(record.pose[k1, 4] - record.pose[k0, 4])
                    )
                    out["takeoff_rotation"] = rotation
    return out


def electric_energy_metrics(record: MotionRecord, jack) -> dict:
    """What the electric base's drives took from the mains over the run
    (:func:`~ffstwin.sim.actuators.electric.energy.drive_energy` on the record's
    ``drive_energy``; ``jack`` the :class:`~ffstwin.sim.actuators.electric.ElectricJackParams`)."""
    from ffstwin.sim.actuators.electric.energy import RECTIFIER_EFFICIENCY, drive_energy, mains_on

    e = drive_energy(record.t, record.drive_energy, jack,
                     mains=mains_on(record.supply_pressure, jack))  # fmt: skip
    return {
        **dataclasses.asdict(e),
        "drives": {
            "efficiency": jack.drive.efficiency,
            "standby_power_w": jack.drive.standby_power,
            "rectifier_efficiency": RECTIFIER_EFFICIENCY,
        },  # fmt: skip
    }


def electric_bus_metrics(record: MotionRecord, jack, neutral_leg_length) -> dict:
    """The electric base's DC bus and cushions over the run: the bus voltage's range (the
    record's supply column on electric jacks), the time its mains fed it, and the legs' least
    clearance to their cushions [m] (negative: in them)."""
    from ffstwin.sim.actuators.electric.energy import mains_on

    v = np.asarray(record.supply_pressure, dtype=float)
    on = mains_on(v, jack)
    ext = np.abs(np.asarray(record.leg_length) - np.asarray(neutral_leg_length))
    return {
        "bus_voltage_min_v": float(v.min()),
        "bus_voltage_max_v": float(v.max()),
        "mains_time_s": float(np.diff(record.t)[on].sum()),
        "cushion_clearance_min_m": float(jack.cushion.start - ext.max()),
    }


def energy_metrics(record: MotionRecord, unit, nominal_supply_pressure: float) -> dict:
    """What the hydraulic power unit ``unit`` (a
    :class:`~ffstwin.sim.actuators.hydraulic.HydraulicPowerUnit` at
    ``nominal_supply_pressure`` [Pa]) took from the mains over the run, from the record's
    supply flow and pressure (:func:`ffstwin.sim.actuators.hydraulic.supply_energy`; the pump
    stopped after a power loss); {}
    for a record without the supply flow."""
    from ffstwin.sim.actuators.hydraulic import supply_energy

    flow = record.supply_flow
    if flow is None:
        return {}
    e = supply_energy(record.t, record.supply_pressure, flow, unit, nominal_supply_pressure)
    return {
        "energy_input_j": e.energy_input_j,
        "hydraulic_energy_j": e.hydraulic_energy_j,
        "mean_input_power_w": e.mean_input_power_w,
        "supply_flow_peak_m3_s": e.supply_flow_peak_m3_s,
        "pump_stopped_s": e.pump_stopped_s,
        "power_unit": {**dataclasses.asdict(unit), "supply_pressure_pa": nominal_supply_pressure},
    }


def effect_metrics(effects, record: MotionRecord) -> dict:
    """Each random effect's band: the PSD its spec asks for and the one the cab's PRP
    accelerometer shows there (heave, g^2/Hz, Welch)."""
    from ffstwin.washout.effects import EFFECTS, RandomEffect, psd

    out = {}
    f_cab = record.cab_specific_force()
    if f_cab is None:
        return out
    dt = float(record.t[1] - record.t[0])
    for name in effects:
        e = EFFECTS[name]
        if isinstance(e, RandomEffect):
            axis = DOF_NAMES.index(e.axis)
            out.setdefault("effects", {})[name] = {
                "band_hz": list(e.band),
                "target_psd_g2_hz": e.level,
                "prp_psd_g2_hz": psd(f_cab[:, axis], dt, e.band),
            }
    return out


def cueing_metrics(flight, record: MotionRecord, geometry: StewartGeometry) -> dict:
    """A flight profile's run: the perception scores of the cab against the aircraft (Telban &
    Cardullo; the cab's specific force and rates from its PRP accelerometer and gyro, cab
    axes) and each leg's use of its stroke (the largest |extension| over half the stroke)."""
    from ffstwin.washout.perception import MODELS, score

    f_ac, w_ac = flight.sample(record.t)
    f_cab, w_cab = record.cab_specific_force(), record.cab_angular_velocity()
    out = {}
    if f_cab is not None and w_cab is not None:
        out["perception"] = score(MODELS["telban"], record.t, w_ac, f_ac, w_cab, f_cab)
    ext = record.leg_length - geometry.neutral_leg_length
    out["leg_use"] = (np.abs(ext).max(axis=0) / (geometry.jack_stroke / 2)).tolist()
    from ffstwin.sim.motion.washout_engine import usable_extension

    # the same measure the adaptive washout uses: 1 = a leg at its end cushion
    out["leg_use_of_usable_max"] = float(np.abs(ext).max() / usable_extension(geometry))
    return out
