"""Defaults classes shared by every ffstwin model (menagerie style: visual geoms in group 2,
no contacts, no mass; collision geoms in their own classes per model)."""

from __future__ import annotations

import mujoco

__all__ = ["add_visual_default", "add_floor_material"]


def add_visual_default(spec: mujoco.MjSpec) -> mujoco.MjsDefault:
    """Add the ``visual`` class: group 2, contype/conaffinity 0, density 0 (drawn only)."""
    visual = spec.add_default("visual", spec.default)
    visual.geom.contype = 0
    visual.geom.conaffinity = 0
    visual.geom.group = 2
    visual.geom.density = 0
    return visual


def add_floor_material(spec: mujoco.MjSpec, repeat: float) -> None:
    """Add the ``grid`` checker texture and the ``floor`` material using it (``repeat`` tiles)."""
    spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.25, 0.27, 0.3],
        rgb2=[0.3, 0.32, 0.36],
        width=256,
        height=256,
    )
    floor = spec.add_material(name="floor", texrepeat=[repeat, repeat])
    floor.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
