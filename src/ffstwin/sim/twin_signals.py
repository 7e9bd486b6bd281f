"""The composed twin's signals read back from its state log (nothing is simulated): what its
video shows per logged sample."""

from __future__ import annotations

import numpy as np

from ffstwin.sim.coupling import actuator_block
from ffstwin.sim.recording import LoadedLog

__all__ = ["twin_log_signals"]


def twin_log_signals(log: LoadedLog) -> dict[str, np.ndarray]:
    """Per logged sample of a twin log (:mod:`ffstwin.sim.twin.run`):

    Returns:
        ``time`` [s] shape (n,); ``load_pressure_ratio`` (p_A - p_B) / P_S of jacks 0-5,
        shape (n, 6) [-]; ``loadcell_force`` the column's load cell [N] and ``column_angle``
        [rad], shape (n,).
    """
    from ffstwin.controllers.column_loop import COLUMN_STATE
    from ffstwin.mjcf.twin import PREFIX
    from ffstwin.sim.actuators import layout
    from ffstwin.sim.actuators.hydraulic.params import PARAM

    m, act = log.model, log.act
    ratio = np.empty((act.shape[0], 6))
    for i in range(6):
        block = actuator_block(m, f"jack{i}")
        row = m.actuator_user[m.actuator(f"jack{i}").id]
        supply = float(row[layout.MODEL_OFFSET + PARAM["supply_pressure"]])
        load = block.hydraulic(act, "pressure_a") - block.hydraulic(act, "pressure_b")
        ratio[:, i] = load / supply
    column = actuator_block(m, PREFIX + "cylinder")
    return {
        "time": log.time,
        "load_pressure_ratio": ratio,
        "loadcell_force": act[:, column.controller_adr + COLUMN_STATE["loadcell_force"]],
        "column_angle": log.qpos[:, m.jnt_qposadr[m.joint(PREFIX + "column").id]],
    }
