import pathlib
import sys

import ffstwin  # noqa: F401  (sets MUJOCO_GL for headless rendering before mujoco loads)

sys.path.insert(0, str(pathlib.Path(__file__).parent))
