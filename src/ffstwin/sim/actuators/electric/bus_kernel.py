"""The compiled tick of the electric base's DC bus and drive sequence (the equations and
states: :mod:`ffstwin.sim.actuators.electric.bus`), run by the native motion loop."""

from __future__ import annotations

import math

from numba import njit

from ffstwin.sim.actuators.electric.bus import BUS, DRIVE_STATES

__all__ = ["bus_tick", "OPEN"]

_C, _VCH, _VUV, _V0, _ETA, _STBY, _DELAY = (
    BUS[n] for n in ("capacitance", "chopper_voltage", "undervoltage", "nominal_voltage",
                     "efficiency", "standby_power", "brake_delay")
)  # fmt: skip
_V, _CHOP, _ST, _CLK = BUS["voltage"], BUS["chopper_energy"], BUS["drive_state"], BUS["clock"]
_MAINS = BUS["mains_before"]
_COL_V, _COL_B, _COL_E = BUS["bus_column"], BUS["brake_column"], BUS["enable_column"]
_LAST, _EADR, _IADR, _HOLD, _BADR = (BUS[n] for n in ("energy_last", "energy_adr",
                                                      "integral_adr", "hold_current",
                                                      "brake_adr"))  # fmt: skip
_RUN, _BRK, _PARK, _TORQ, _OFF, _REL = (DRIVE_STATES[n] for n in ("running", "braking",
                                                                  "parked", "torquing", "off",
                                                                  "releasing"))  # fmt: skip
OPEN = 0.01  # a brake's engagement under which it is open


@njit(inline="always")
def _switch(user, jack_ids, column, value):
    for i in range(jack_ids.shape[0]):
        user[jack_ids[i], column] = value


@njit(inline="always")
def _hold(act, bus, jack_ids):
    """Each servo's velocity integral at its leg's holding current: against a closed brake
    the motor-encoder loop would wind it off (the rotor sits F / k_s ahead of the rod its
    command is), so until the brakes are open the drives hold the torque they took up."""
    for i in range(jack_ids.shape[0]):
        act[int(bus[_IADR + i])] = bus[_HOLD + i]


@njit
def bus_tick(bus, act, user, jack_ids, settled, mains, tripped, dt):
    """One motion tick of the bus and the drives (module doc of
    :mod:`~ffstwin.sim.actuators.electric.bus`), at the tick's start: the bus over the last
    tick (its drives' draw), then the switches for this one. ``bus`` (``BUS``) and those in
    ``user`` (``actuator_user``) updated; ``act`` the jacks' states (each servo's integral
    written on an engage). ``settled``: the motion control rests (mode settled); ``mains``: the
    supply is on; ``tripped``: the motion computer tripped; ``dt`` the tick [s].

    Returns:
        whether an engage must wait: the drives taking up the load, the brakes opening.
    """
    eta = bus[_ETA]
    draw = bus[_STBY] * dt if bus[_ST] != _OFF else 0.0  # (tripped off: nothing draws)
    for i in range(jack_ids.shape[0]):
        adr = int(bus[_EADR + i])
        de = act[adr] - bus[_LAST + i]
        bus[_LAST + i] = act[adr]
        draw += de / eta if de > 0.0 else de * eta
    on = bus[_MAINS] != 0.0  # the last tick's draw came from where the mains were then
    bus[_MAINS] = 1.0 if mains and not tripped else 0.0
    if on:
        bus[_V] = bus[_V0]
    else:
        c = bus[_C]
        energy = 0.5 * c * bus[_V] * bus[_V] - draw
        v = math.sqrt(max(2.0 * energy / c, 0.0))
        if v > bus[_VCH]:
            bus[_CHOP] += 0.5 * c * (v * v - bus[_VCH] * bus[_VCH])
            v = bus[_VCH]
        bus[_V] = v
    _switch(user, jack_ids, int(bus[_COL_V]), bus[_V])
    state = bus[_ST]
    bus[_CLK] += dt
    if state == _PARK or state == _OFF:  # a drive switched off resets its servo's integral
        for i in range(jack_ids.shape[0]):
            act[int(bus[_IADR + i])] = 0.0
    if state != _OFF and (tripped or bus[_V] < bus[_VUV]):
        bus[_ST] = _OFF
        _switch(user, jack_ids, int(bus[_COL_E]), 0.0)  # the windings shorted
        _switch(user, jack_ids, int(bus[_COL_B]), 1.0)
    elif settled and (state == _RUN or state == _TORQ or state == _REL):
        bus[_ST], bus[_CLK] = _BRK, 0.0
        _switch(user, jack_ids, int(bus[_COL_B]), 1.0)
        for i in range(jack_ids.shape[0]):  # the torque that holds the leg now, for the engage
            bus[_HOLD + i] = act[int(bus[_IADR + i])]
    elif settled and state == _BRK and bus[_CLK] >= bus[_DELAY]:
        bus[_ST], bus[_CLK] = _PARK, 0.0
        _switch(user, jack_ids, int(bus[_COL_E]), 0.0)
    elif not settled and (state == _PARK or state == _BRK):
        bus[_ST], bus[_CLK] = _TORQ, 0.0
        _switch(user, jack_ids, int(bus[_COL_E]), 1.0)
        _hold(act, bus, jack_ids)  # each servo takes up its leg's load at once
    elif state == _TORQ:
        _hold(act, bus, jack_ids)
        if bus[_CLK] >= bus[_DELAY]:
            bus[_ST], bus[_CLK] = _REL, 0.0
            _switch(user, jack_ids, int(bus[_COL_B]), 0.0)
    elif state == _REL:
        _hold(act, bus, jack_ids)
        most = 0.0
        for i in range(jack_ids.shape[0]):
            most = max(most, act[int(bus[_BADR + i])])
        if most < OPEN:
            bus[_ST], bus[_CLK] = _RUN, 0.0
    return bus[_ST] == _TORQ or bus[_ST] == _REL
