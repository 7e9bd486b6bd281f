"""The electric base's DC bus and its drives' sequence, as the native motion loop keeps them
(the vector ``BUS``; the tick is :func:`ffstwin.sim.actuators.electric.bus_kernel.bus_tick`).

Once a motion tick, after the motion control's mode is known:

* **the bus** (thesis section 11: a power cut with no accumulator to park on). With the mains
  on, the rectifier holds it at its nominal voltage (what the drives return beyond the
  others' draw goes to the chopper: the run's account,
  :func:`~ffstwin.sim.actuators.electric.energy.drive_energy`). After a power loss or a trip
  it is its capacitors alone: (C / 2) V^2 less each drive's draw over the tick - its winding's
  energy (the kernel's ``electrical_energy``) through the drive's efficiency, divided by it
  while motoring and times it while regenerating - and the six drives' standby; above
  ``chopper_voltage`` the chopper burns the excess (counted), below ``undervoltage`` the
  drives trip off.
* **the drives and brakes** (``DRIVE_STATES``): ``running`` (brakes released) -> the base
  settles (a park's end) -> ``braking`` (brakes commanded on, the drives still holding) ->
  after ``brake_delay`` ``parked`` (the drives off: nothing drawn but standby) -> an engage ->
  ``torquing`` (the drives on, each servo's velocity integral set to the current that held
  its leg when its brake went on - the drives' torque memory; for a base started parked, the
  current of its legs' forces then - the brake still on) -> after ``brake_delay``
  ``releasing`` (the brakes commanded off) -> once every brake is open (engagement under
  1 %) ``running``; the engage's lift waits for it
  (:func:`~ffstwin.sim.actuators.electric.bus_kernel.bus_tick` says so). A trip or an
  undervoltage: ``off`` (the drives off, windings shorted, brakes on) for good.

The drives' enable and brake switches are columns of ``actuator_user`` (the jacks' parameter
rows), the bus voltage too (the kernel's voltage limit scales with it).
"""

from __future__ import annotations

import numpy as np

from ffstwin.controllers.electric_servo import ELECTRIC_SERVO_STATE
from ffstwin.sim.actuators.electric.params import ELECTRIC_PARAM, ElectricJackParams
from ffstwin.sim.actuators.electric.states import ELECTRIC_STATE
from ffstwin.sim.actuators.layout import MODEL_OFFSET

__all__ = ["BUS", "BUS_SIZE", "DRIVE_STATES", "bus_vector"]

DRIVE_STATES = {"running": 0, "braking": 1, "parked": 2, "torquing": 3, "off": 4, "releasing": 5}
_SCALARS = (
    "electric",  # 1: the loop runs the bus (0: a hydraulic base, the vector unread)
    "capacitance",  # F
    "chopper_voltage",  # V
    "undervoltage",  # V
    "nominal_voltage",  # V
    "efficiency",  # the drives' conversion efficiency
    "standby_power",  # W, the six drives together
    "brake_delay",  # s
    "voltage",  # V, now (written)
    "chopper_energy",  # J burned since the mains went (written)
    "drive_state",  # DRIVE_STATES (written)
    "clock",  # s in the state (written)
    "mains_before",  # 1: the mains were on over the last tick (written)
    "bus_column",  # actuator_user's columns: the bus voltage, the brake, the enable
    "brake_column",
    "enable_column",
)
_ARRAYS = ("energy_last", "energy_adr", "integral_adr", "hold_current", "brake_adr")  # 6 each
BUS = {name: i for i, name in enumerate(_SCALARS)}
for _k, _name in enumerate(_ARRAYS):
    BUS[_name] = len(_SCALARS) + 6 * _k
BUS_SIZE = len(_SCALARS) + 6 * len(_ARRAYS)


def bus_vector(jack: ElectricJackParams, model_adr: np.ndarray, servo_adr: np.ndarray,
               hold_current: np.ndarray, act: np.ndarray, state: str) -> np.ndarray:  # fmt: skip
    """The loop's ``BUS`` for a base of ``jack`` s: ``model_adr``, ``servo_adr`` (6,) each
    jack's model and servo states in ``act`` (the energy read from it now), ``hold_current``
    (6,) [A] the integral an engage starts each servo with, ``state`` its ``DRIVE_STATES``
    name."""
    b = np.zeros(BUS_SIZE)
    bus = jack.bus
    b[BUS["electric"]] = 1.0
    b[BUS["capacitance"]] = bus.capacitance
    b[BUS["chopper_voltage"]] = bus.chopper_voltage
    b[BUS["undervoltage"]] = bus.undervoltage
    b[BUS["nominal_voltage"]] = jack.nominal_bus_voltage
    b[BUS["efficiency"]] = jack.drive.efficiency
    b[BUS["standby_power"]] = 6 * jack.drive.standby_power
    b[BUS["brake_delay"]] = bus.brake_delay
    b[BUS["voltage"]] = jack.nominal_bus_voltage
    b[BUS["drive_state"]] = DRIVE_STATES[state]
    b[BUS["mains_before"]] = 1.0
    b[BUS["bus_column"]] = MODEL_OFFSET + ELECTRIC_PARAM["bus_voltage"]
    b[BUS["brake_column"]] = MODEL_OFFSET + ELECTRIC_PARAM["brake_command"]
    b[BUS["enable_column"]] = MODEL_OFFSET + ELECTRIC_PARAM["drive_enabled"]
    energy = np.asarray(model_adr, dtype=np.int64) + ELECTRIC_STATE["electrical_energy"]
    brake = np.asarray(model_adr, dtype=np.int64) + ELECTRIC_STATE["brake"]
    integral = np.asarray(servo_adr, dtype=np.int64) + ELECTRIC_SERVO_STATE["velocity_integral"]
    for name, values in (("energy_last", act[energy]), ("energy_adr", energy),
                         ("integral_adr", integral), ("hold_current", hold_current),
                         ("brake_adr", brake)):  # fmt: skip
        b[BUS[name] : BUS[name] + 6] = values
    return b
