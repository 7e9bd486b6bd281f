"""Video layers: what a video draws over the model from its log alone, by name, so that a
render worker computes them itself from the log it loads (the run and the replay make the
same pixels). ``LAYERS`` maps the name a log's ``meta["video"]["layers"]`` holds to a function
``log -> (tint, caption)`` for :func:`ffstwin.visualization.video.render_mp4`.

``twin``: the composed twin's - each jack's barrel coloured by its load pressure (blue pulling,
grey none, red pushing: (p_A - p_B) / P_S), and a caption of time, load cell and column angle.
"""

from __future__ import annotations

import math

import numpy as np

from ffstwin.sim.twin_signals import twin_log_signals

__all__ = ["LAYERS", "twin_layers"]


def twin_layers(log):
    """(tint, caption) of a twin log: tint = (geom ids shape (6,), rgba shape (n, 6, 4)) of
    the six barrels per logged sample; caption = logged sample index -> a line of text."""
    signals = twin_log_signals(log)
    m = log.model
    geoms = np.array([m.geom(f"leg{i}_barrel").id for i in range(6)])
    s = np.clip(signals["load_pressure_ratio"], -1.0, 1.0)
    grey = 0.6
    rgba = np.empty((*s.shape, 4))
    rgba[..., 0] = grey + (1 - grey) * np.clip(s, 0, 1) - grey * np.clip(-s, 0, 1)
    rgba[..., 1] = grey * (1 - np.abs(s))
    rgba[..., 2] = grey + (1 - grey) * np.clip(-s, 0, 1) - grey * np.clip(s, 0, 1)
    rgba[..., 3] = 1.0
    t, loadcell, angle = signals["time"], signals["loadcell_force"], signals["column_angle"]

    def caption(i: int) -> str:
        return (f"t = {t[i]:6.2f} s    load cell {loadcell[i]:+7.0f} N    column "
                f"{math.degrees(angle[i]):+5.1f} deg    jacks: blue pull, red push")  # fmt: skip

    return (geoms, rgba), caption


LAYERS = {"twin": twin_layers}
