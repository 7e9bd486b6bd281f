"""Body poses of a recorded run, recomputed from the lossless log by forward kinematics."""

from __future__ import annotations

import mujoco
import numpy as np

from ffstwin.sim.recording import LoadedLog

__all__ = ["body_poses"]


def body_poses(log: LoadedLog, indices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World positions and wxyz quaternions of every body at the given samples.

    Returns:
        xpos shape (len(indices), nbody, 3), xquat shape (len(indices), nbody, 4).
    """
    m = log.model
    d = mujoco.MjData(m)
    xpos = np.empty((len(indices), m.nbody, 3))
    xquat = np.empty((len(indices), m.nbody, 4))
    for k, i in enumerate(indices):
        log.restore(d, int(i))
        mujoco.mj_kinematics(m, d)
        xpos[k] = d.xpos
        xquat[k] = d.xquat
    return xpos, xquat
