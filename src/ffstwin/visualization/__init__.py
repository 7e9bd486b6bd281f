"""Display: matplotlib plots, rerun streaming, headless MP4 replay.

Nothing here computes physics.
"""

__all__ = ["plots", "rerun_stream", "video"]
