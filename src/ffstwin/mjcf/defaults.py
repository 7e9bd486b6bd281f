"""Defaults classes shared by every ffstwin model (menagerie style: visual geoms in group 2,
no contacts, no mass; collision geoms in their own classes per model)."""

from __future__ import annotations

import mujoco

__all__ = ["add_visual_default"]


def add_visual_default(spec: mujoco.MjSpec) -> mujoco.MjsDefault:
    """Add the ``visual`` class: group 2, contype/conaffinity 0, density 0 (drawn only)."""
    visual = spec.add_default("visual", spec.default)
    visual.geom.contype = 0
    visual.geom.conaffinity = 0
    visual.geom.group = 2
    visual.geom.density = 0
    return visual
