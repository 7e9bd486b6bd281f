"""Valve port flows of recorded states, with the step kernel's own orifice law."""

from __future__ import annotations

import numpy as np

__all__ = ["valve_flows"]


def valve_flows(spool_position, pressure_a, pressure_b, params_row):
    """Valve port flows QA (into chamber A) and QB (out of chamber B), Eq 4-7 [m^3/s].

    Broadcasts over arrays; computed by the compiled
    :func:`~ffstwin.sim.hydraulics.kernel.valve_flows_kernel` (the same orifice law as the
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
