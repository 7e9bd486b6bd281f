"""Model builders (``mujoco.MjSpec``); no hydraulics here."""

from ffstwin.mjcf.rig import RigParams, build_rig_spec

__all__ = ["RigParams", "build_rig_spec"]
