"""Studies over many runs: the end-stop feel study (:mod:`~ffstwin.sim.studies.feel_study`) and
the sweep that runs its settings in processes or on a Dask cluster
(:mod:`~ffstwin.sim.studies.sweep`)."""

__all__: list[str] = []
