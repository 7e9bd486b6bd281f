"""``python -m ffstwin.sim.native``: build (if need be) and load the native library, print its
path. ``make setup`` runs it, so that the first simulation starts from the cache."""

import sys
import time

from ffstwin.sim.native import library

t0 = time.perf_counter()
path = library().path
print(f"ffstwin native library: {path} ({time.perf_counter() - t0:.2f} s)")
sys.exit(0)
