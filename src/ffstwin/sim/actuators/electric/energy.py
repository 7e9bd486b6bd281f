"""What the electric jacks' drives take from the mains over a run (thesis section 11's energy
claim; the hydraulic side is :mod:`ffstwin.sim.actuators.hydraulic.supply_energy`).

The kernel integrates each winding's v i exactly (its ``electrical_energy`` state: copper loss,
the inductance's store and the back-EMF's work, the last negative while the load drives the
motor). Per record interval (a motion tick) each drive's bus power is its winding's energy over
the interval through the drive's efficiency - divided by it while motoring, times it while
regenerating - plus its standby power. The six drives share one DC bus, so one drive's
regeneration feeds the others'; what the bus still needs comes from the mains through the
rectifier (a diode front end: nothing returns to the mains), and what the drives return beyond
the others' draw is burned in the brake chopper (the bus capacitor's own swing, a few kJ at
600 V, is left out: its voltage is held). The resolution is the record's (500 Hz ticks); a
drive that both motors and regenerates inside one tick nets the two there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ffstwin.sim.actuators.electric.params import ElectricJackParams
from ffstwin.validation import check_range

__all__ = ["DriveEnergy", "drive_energy", "mains_on", "RECTIFIER_EFFICIENCY", "holding_power"]

RECTIFIER_EFFICIENCY = 0.98  # a six-pulse diode rectifier with its line choke (typical)


@dataclass(frozen=True)
class DriveEnergy:
    """A run's electric energy account [J], and its mean power from the mains [W]."""

    energy_input_j: float  # from the mains
    winding_energy_j: float  # int v i over the six windings, net
    regenerated_j: float  # what the windings returned to the bus
    chopper_j: float  # burned in the brake chopper
    drive_loss_j: float  # the drives' conversion losses and standby
    mean_input_power_w: float
    peak_input_power_w: float


def mains_on(bus_voltage: np.ndarray, jack: ElectricJackParams) -> np.ndarray:
    """Per record interval (n - 1,), whether the mains fed the bus: up to the first sample off
    the nominal voltage (a power loss or a trip: the bus on its own from then on, the run
    never gets its supply back)."""
    v = np.asarray(bus_voltage, dtype=float)
    off = np.flatnonzero(np.abs(v - jack.nominal_bus_voltage) > 1e-9)
    on = np.ones(max(len(v) - 1, 0), dtype=bool)
    if off.size:
        on[max(off[0] - 1, 0) :] = False
    return on


def drive_energy(t: np.ndarray, energy: np.ndarray, jack: ElectricJackParams,
                 rectifier_efficiency: float = RECTIFIER_EFFICIENCY,
                 mains: np.ndarray | None = None) -> DriveEnergy:  # fmt: skip
    """The account of a run from its record: times ``t`` (n,) [s] and each drive's winding
    energy so far ``energy`` (n, drives) [J] (the record's ``drive_energy``); ``mains`` (n - 1,)
    whether the mains fed each interval (:func:`mains_on`; None: all of them): the rest is
    the bus's own (nothing from the mains, the chopper as the loop counted it, not here)."""
    check_range("drive_energy", "rectifier_efficiency", rectifier_efficiency, "-", 0.0, 1.0,
                low_open=True)  # fmt: skip
    t = np.asarray(t, dtype=float)
    e = np.asarray(energy, dtype=float)
    if t.size < 2:
        return DriveEnergy(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    dt = np.diff(t)
    de = np.diff(e, axis=0)  # (n - 1, drives)
    eta = jack.drive.efficiency
    bus = np.where(de > 0.0, de / eta, de * eta) + jack.drive.standby_power * dt[:, None]
    if mains is not None:
        bus = bus[np.asarray(mains, dtype=bool)]
        de = de[np.asarray(mains, dtype=bool)]
        dt = dt[np.asarray(mains, dtype=bool)]
    net = bus.sum(axis=1)
    drawn = np.maximum(net, 0.0)
    mains = drawn / rectifier_efficiency
    duration = float(t[-1] - t[0])
    return DriveEnergy(
        energy_input_j=float(mains.sum()),
        winding_energy_j=float(de.sum()),
        regenerated_j=max(0.0, float(-de[de < 0.0].sum())),  # (no -0.0)
        chopper_j=max(0.0, float(-np.minimum(net, 0.0).sum())),
        drive_loss_j=float((bus - de).sum()),
        mean_input_power_w=float(mains.sum() / duration) if duration > 0 else 0.0,
        peak_input_power_w=float(np.max(mains / dt)) if dt.size else 0.0,
    )


def holding_power(jack: ElectricJackParams, static_forces,
                  rectifier_efficiency: float = RECTIFIER_EFFICIENCY) -> float:  # fmt: skip
    """The mains power [W] that holds the payload still, by hand: each drive's copper loss
    R i^2 at the current that holds its static force (K_t' i = F (1/eta_f + eta_b) / 2, the
    screw at rest between its two efficiencies) through the drive, plus its standby."""
    s = jack.screw
    forces = np.abs(np.asarray(static_forces, dtype=float))
    current = forces * 0.5 * (1.0 / s.forward_efficiency + s.backdrive_efficiency)
    current = current / jack.force_per_current
    copper = jack.motor.winding_resistance * current * current
    per_drive = copper / jack.drive.efficiency + jack.drive.standby_power
    return float(per_drive.sum() / rectifier_efficiency)
