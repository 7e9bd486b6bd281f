"""The motion-base run plot; numpy and matplotlib only, so the plot worker loads it fast."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ffstwin.visualization.plots import decimate, pyplot, save_figure

__all__ = ["plot_motion"]


def plot_motion(
    name: str, dof_names, t, pose, pose_cmd, leg_length, pressure_difference, path: Path,
    load_axis: tuple[str, float] = ("p_A - p_B [MPa]", 1e-6),
) -> Path:  # fmt: skip
    """Pose (translations, attitudes), leg lengths and pressure differences of a run, as PNG.

    Args:
        name: the profile. dof_names: the six DOF labels. t: times [s], shape (n,).
        pose, pose_cmd: actual and commanded poses [m, rad], shape (n, 6).
        leg_length: [m], shape (n, 6). pressure_difference: p_A - p_B per jack [Pa], (n, 6)
            (or the load ``load_axis`` names).
        load_axis: the load's label and its scale from SI (electric jacks: their force, kN).
    """
    fig, ax = pyplot().subplots(4, 1, figsize=(10, 11), sharex=True)
    t, pose, cmd, legs, dp = decimate(t, pose, pose_cmd, leg_length, pressure_difference)
    DOF_NAMES = tuple(dof_names)
    for k, d in enumerate(DOF_NAMES[:3]):
        ax[0].plot(t, pose[:, k], label=d)
        ax[0].plot(t, cmd[:, k], "k:", lw=0.8)
    for k, d in enumerate(DOF_NAMES[3:]):
        ax[1].plot(t, np.degrees(pose[:, 3 + k]), label=d)
        ax[1].plot(t, np.degrees(cmd[:, 3 + k]), "k:", lw=0.8)
    for k in range(6):
        ax[2].plot(t, legs[:, k], label=f"leg {k + 1}")
        ax[3].plot(t, dp[:, k] * load_axis[1], label=f"leg {k + 1}")
    ax[0].set_ylabel("position [m]")
    ax[1].set_ylabel("attitude [deg]")
    ax[2].set_ylabel("leg length [m]")
    ax[3].set_ylabel(load_axis[0])
    ax[3].set_xlabel("t [s]")
    ax[0].set_title(f"motion base: {name} (dotted: commanded)")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(
            fontsize=7, ncol=6, loc="upper right"
        )  # a fixed place: 'best' searches every point
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.05, top=0.97, hspace=0.12)
    return save_figure(fig, path, dpi=100, tight=False)
