"""Valve port flows of recorded states, with the step kernel's own orifice law."""

from __future__ import annotations

import numpy as np

__all__ = ["valve_flows", "orifice_flows", "ORIFICES"]

# the columns of :func:`orifice_flows`: the four metering edges of Eq 4
ORIFICES = ("supply_a", "a_return", "b_return", "supply_b")


def valve_flows(spool_position, pressure_a, pressure_b, params_row):
    """Valve port flows QA (into chamber A) and QB (out of chamber B), Eq 4-7 [m^3/s].

    Broadcasts over arrays; computed by the compiled
    :func:`~ffstwin.sim.actuators.hydraulic.kernel.valve_flows_kernel` (the same orifice law as the
    step kernel) from the native library.
    """
    from ffstwin.sim import native

    xs, pa, pb = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (spool_position, pressure_a, pressure_b))
    )
    shape = xs.shape
    flat = [np.ascontiguousarray(v).reshape(-1) for v in (xs, pa, pb)]
    flow_a, flow_b = np.empty(flat[0].size), np.empty(flat[0].size)
    native.call("valve_flows", *flat, params_row, flow_a, flow_b)
    return flow_a.reshape(shape), flow_b.reshape(shape)


def orifice_flows(spool_position, pressure_a, pressure_b, params_row, supply_pressure=None):
    """The flows through the valve's four metering edges, Eq 3-7 [m^3/s], shape (..., 4).

    Columns as :data:`ORIFICES`: P->A, A->T, B->T, P->B, each positive in that direction
    (Q_A = P->A - A->T, Q_B = B->T - P->B, :func:`valve_flows`). A critical-centre valve with
    radial clearance c passes flow through all four edges (area w sqrt(x^2 + c^2) opened,
    w c closed), so at null the supply still feeds the leakage to return. Broadcasts over
    arrays; computed by the compiled
    :func:`~ffstwin.sim.actuators.hydraulic.kernel.orifice_flows_kernel` (the step kernel's
    regularised orifice law) from the native library.

    Args:
        spool_position [m], pressure_a [Pa], pressure_b [Pa]: any broadcastable shapes.
        params_row: the packed row (:meth:`EhvActuatorParams.packed`).
        supply_pressure: P_S [Pa] per sample (broadcast); None: the row's.
    """
    from ffstwin.sim import native
    from ffstwin.sim.actuators.hydraulic.params import PARAM

    ps = params_row[PARAM["supply_pressure"]] if supply_pressure is None else supply_pressure
    xs, pa, pb, ps = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (spool_position, pressure_a, pressure_b, ps))
    )
    shape = xs.shape
    flat = [np.ascontiguousarray(v).reshape(-1) for v in (xs, pa, pb, ps)]
    flows = np.empty((flat[0].size, 4))
    native.call("orifice_flows", *flat, np.asarray(params_row, dtype=float), flows)
    return flows.reshape(*shape, 4)
