"""ffstwin: a MuJoCo digital twin of a full flight simulator's hydraulic motion base
and control-loading column (after W. Shi, "Electro-hydraulic servo-valve and motion and
control loading of full flight simulator", Ryerson University, 2010)."""

import os as _os

# Headless rendering: without a display, MuJoCo's renderer uses EGL (must be set before
# mujoco is first imported). A user's own MUJOCO_GL wins.
if "MUJOCO_GL" not in _os.environ and not _os.environ.get("DISPLAY"):
    _os.environ["MUJOCO_GL"] = "egl"

from ffstwin.errors import FfstwinError, ParameterError, SimulationError

__all__ = ["FfstwinError", "ParameterError", "SimulationError", "__version__"]

__version__ = "0.1.0"
