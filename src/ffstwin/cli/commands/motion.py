"""``ffstwin motion``: the hydraulic motion base on a profile, its parser and its job; the run is
:mod:`ffstwin.cli.motion`'s.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ffstwin.cli import args as check
from ffstwin.cli.args import ArgumentError
from ffstwin.cli.options import add_output_options, check_outputs, check_preset

__all__ = ["add_parser", "motion"]


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``motion`` to ``sub``."""
    mo = sub.add_parser("motion", help="run the motion base on a profile")
    mo.add_argument(
        "--profile",
        required=True,
        help="engage, sine-<dof> (surge/sway/heave/roll/pitch/yaw), envelope, combined, "
        "power-loss; or a flight profile through the washout: takeoff, engine-failure, turn, "
        "go-around, landing (a 747 flown by the built-in aircraft model), FILE.csv "
        "(t,f_x,f_y,f_z,omega_x,omega_y,omega_z, body axes, specific force at the PRP) or "
        "jsbsim:SCRIPT (a script of the jsbsim package, e.g. jsbsim:737_cruise_steady_turn, or "
        "a script file's path, flown open loop)",
    )
    mo.add_argument("--out", required=True)
    mo.add_argument(
        "--washout",
        choices=("classical", "adaptive"),
        help="flight profiles only (default classical)",
    )
    mo.add_argument(
        "--preset",
        help="flight profiles only: simona, jaxa or a tuned.json of ffstwin tune (default simona)",
    )
    mo.add_argument(
        "--effects",
        help="flight profiles only: comma-separated special effects added to the cue "
        "(rumble, buffet, turbulence, touchdown)",
    )
    mo.add_argument(
        "--amplitude",
        type=float,
        help="sine-<dof> only: amplitude [m or rad] (default 10 %% of the excursion)",
    )
    mo.add_argument(
        "--frequency", type=float, help="sine-<dof> only: frequency in [0.05, 50] Hz (default 0.5)"
    )
    mo.add_argument(
        "--duration",
        type=float,
        help="sine-<dof> only: seconds of sine after the fade-in (default: the ramp and 4 "
        "periods, or 2 s of periods above 2 Hz); the fit is over the last whole periods",
    )
    mo.add_argument(
        "--actuators",
        choices=("hydraulic", "electric"),
        default="hydraulic",
        help="the jacks: EHV cylinders (default) or ball-screw electric jacks (thesis section 11; "
        "no power-loss profile on them yet)",
    )
    add_output_options(mo)
    mo.set_defaults(func=motion)


def motion(args: argparse.Namespace) -> int:
    from ffstwin.cli.motion import run_motion
    from ffstwin.sim.scenarios.motion_profiles import check_profile_args, is_flight_profile

    check_profile_args(args.profile, args.amplitude, args.frequency, args.duration)
    csv_profile = is_flight_profile(args.profile)
    from ffstwin.washout.effects import EFFECTS

    effects = (
        None if args.effects is None else tuple(check.names("--effects", args.effects, EFFECTS,
                                                            "effect"))
    )  # fmt: skip
    check_preset(args.preset)
    for opt, value in (("--washout", args.washout), ("--preset", args.preset),
                       ("--effects", args.effects)):  # fmt: skip
        if value is not None and not csv_profile:
            raise ArgumentError(
                f"{opt}: only for a flight profile (takeoff, engine-failure, turn, go-around, "
                "landing, FILE.csv or jsbsim:SCRIPT)"
            )
    check_outputs(args)
    from ffstwin.sim.motion.run import MotionBaseConfig

    result = run_motion(
        args.profile,
        args.out,
        amplitude=args.amplitude,
        frequency=args.frequency,
        duration=args.duration,
        washout=args.washout,
        preset=args.preset,
        effects=effects,
        rerun_path=args.rerun,
        video_path=args.video,
        plots=not args.no_plots,
        config=MotionBaseConfig(actuators=args.actuators),
    )
    m = result["metrics"]
    print(f"motion base, profile {args.profile} -> {Path(args.out).resolve()}")
    loads = (
        f"chamber pressures {m['pressure_min_pa'] / 1e6:.2f}..{m['pressure_max_pa'] / 1e6:.2f} MPa"
        if "pressure_min_pa" in m
        else f"jack force max {m['jack_force_max_n'] / 1e3:.1f} kN, motor current max "
        f"{m['current_max_a']:.0f} A"
    )
    print(
        f"  {args.actuators} jacks: loop-closure gap max {m['loop_gap_max_m'] * 1e3:.3f} mm, "
        f"{loads}, final mode {m['final_mode']}"
    )
    if "gain_db" in m:
        print(
            f"  {m['dof']} {m['frequency_hz']:g} Hz: gain {m['gain_db']:+.2f} dB, "
            f"phase lag {m['phase_lag_deg']:.2f} deg, "
            f"tracking error {m['tracking_error_percent']:.2f} % of amplitude"
        )
    if "hydraulic_energy_j" in m:
        print(
            f"  from the mains {m['energy_input_j'] / 1e3:.1f} kJ (mean "
            f"{m['mean_input_power_w'] / 1e3:.2f} kW; the pump's P_S Q "
            f"{m['hydraulic_energy_j'] / 1e3:.1f} kJ, supply flow peak "
            f"{m['supply_flow_peak_m3_s'] * 6e4:.0f} L/min)"
        )
    elif "energy_input_j" in m:
        print(
            f"  from the mains {m['energy_input_j'] / 1e3:.1f} kJ (mean "
            f"{m['mean_input_power_w'] / 1e3:.2f} kW; the windings returned "
            f"{m['regenerated_j'] / 1e3:.1f} kJ to the bus, the brake chopper burned "
            f"{m['chopper_j'] / 1e3:.1f} kJ)"
        )
    v, a, p = (
        m.get("leg_velocity_limited_fraction", 0.0),
        m.get("leg_acceleration_limited_fraction", 0.0),
        m.get("leg_pressure_limited_fraction", 0.0),
    )
    if v > 0 or a > 0 or p > 0:
        print(
            f"  warning: the cue was limited: a leg at its velocity limit "
            f"{m['leg_velocity_limit']:.2f} m/s in {v:.0%} of the ticks, at its acceleration "
            f"limit {m['leg_acceleration_limit']:.1f} m/s^2 in {a:.0%}, at a jack's pressure "
            f"budget in {p:.0%} (beyond what the jacks can do; see metrics.json)"
        )
    if "park_time" in m and m["park_time"] is not None:
        landing = (f"landing speed {m['landing_speed_max']:.3f} m/s, supply >= "
                   f"{m['supply_pressure_min_pa'] / 1e6:.2f} MPa"
                   if "supply_pressure_min_pa" in m  # (the electric base lands on its servos)
                   else f"stopped on its servos {m['cushion_clearance_min_m'] * 1e3:.0f} mm "
                   f"above its cushions, DC bus {m['bus_voltage_min_v']:.0f}-"
                   f"{m['bus_voltage_max_v']:.0f} V")  # fmt: skip
        print(f"  parked {m['park_time']:.2f} s after the power loss, {landing}")
    for key, path in result["files"].items():
        print(f"  {key:8s} {Path(path).resolve()}")
    return 0
