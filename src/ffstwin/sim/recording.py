"""Lossless state log of a MuJoCo run, saved as ``.npz``, replayable without re-simulating.

Each sample is the full ``mjSTATE_INTEGRATION`` state (time, qpos, qvel, act - which
holds the hydraulic states - ctrl, warm-start, applied forces, ...), so a sample can be
restored with ``mj_setState`` and stepped on bit for bit. The file also carries the compiled
model (MJB, lossless: it holds the actuators' parameter rows exactly) and its XML for
reading, so ``ffstwin replay`` needs nothing else.
"""

from __future__ import annotations

import json
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from ffstwin.errors import ScenarioError

__all__ = ["StateLog", "LoadedLog", "load_log", "STATE_SPEC", "model_to_mjb", "model_from_mjb"]

STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION


class StateLog:
    """Collects states of one (model, data) pair.

    Args:
        model: compiled model. model_xml: its XML (``spec.to_xml()``), stored for replay.
        meta: JSON-serialisable run description (experiment, EHV actuator names, ...).
        capacity: rows to allocate up front (it grows by doubling beyond).
    """

    def __init__(
        self, model: mujoco.MjModel, model_xml: str, meta: dict | None = None, capacity: int = 1024
    ):
        self.model = model
        self.model_xml = model_xml
        self.meta = dict(meta or {})
        self.size = mujoco.mj_stateSize(model, STATE_SPEC)
        self._rows = np.empty((max(1, int(capacity)), self.size))
        self.count = 0

    def append(self, data: mujoco.MjData) -> None:
        self.reserve(1)
        mujoco.mj_getState(self.model, data, self._rows[self.count], STATE_SPEC)
        self.count += 1

    def reserve(self, n: int, with_last: bool = False) -> np.ndarray:
        """Room for ``n`` more samples: the rows ``count .. count + n`` (a view to fill, then
        advance ``count`` by the rows written); ``with_last`` starts the view one row earlier,
        at the last sample taken (a loop that reads its start state from the log)."""
        need = self.count + n
        if need > self._rows.shape[0]:
            grown = np.empty((max(need, 2 * self._rows.shape[0]), self.size))
            grown[: self.count] = self._rows[: self.count]
            self._rows = grown
        return self._rows[max(0, self.count - int(with_last)) : need]

    @property
    def states(self) -> np.ndarray:
        """shape (count, state size), a view."""
        return self._rows[: self.count]

    def truncate_after(self, time: float) -> None:
        """Drop the samples later than ``time`` [s] (what a failed run stepped on with)."""
        times = self._rows[: self.count, 0]  # mjSTATE_TIME comes first
        self.count = int(np.searchsorted(times, time, side="right"))

    def save(self, path: str | Path) -> Path:
        """Write the log (states, the compiled model as MJB, its XML, meta) to ``path``."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        save_npz(
            path,
            states=self.states,
            state_spec=np.array(int(STATE_SPEC)),
            model_mjb=model_to_mjb(self.model),
            model_xml=np.array(self.model_xml),
            meta=np.array(json.dumps(self.meta)),
        )
        return path


def save_npz(path: Path, compresslevel: int = 1, **arrays: np.ndarray) -> None:
    """``numpy.savez_compressed`` at a chosen zlib level; ``numpy.load`` reads it as usual.

    Level 1 on the 7 s motion-base log (8.3 MB of states): 0.116 s and 3.13 MB, against 0.145 s
    and 3.08 MB at numpy's default."""
    with zipfile.ZipFile(
        path, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=compresslevel
    ) as z:
        for name, value in arrays.items():
            with z.open(f"{name}.npy", "w", force_zip64=True) as f:
                np.lib.format.write_array(f, np.asanyarray(value), allow_pickle=False)


def model_to_mjb(model: mujoco.MjModel) -> np.ndarray:
    """The compiled model as MJB bytes: lossless, unlike the XML writer (which prints 6 digits)."""
    buffer = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    return buffer


def model_from_mjb(buffer: np.ndarray) -> mujoco.MjModel:
    """Inverse of :func:`model_to_mjb`."""
    with tempfile.TemporaryDirectory(prefix="ffstwin-mjb-") as folder:
        path = Path(folder) / "model.mjb"
        path.write_bytes(np.asarray(buffer, dtype=np.uint8).tobytes())
        return mujoco.MjModel.from_binary_path(str(path))


@dataclass
class LoadedLog:
    """A log read back: model, states and named views of them."""

    model: mujoco.MjModel
    model_xml: str
    states: np.ndarray
    meta: dict = field(default_factory=dict)

    def _slice(self, element: int) -> slice:
        start = 0
        for bit in range(mujoco.mjtState.mjNSTATE.value):
            e = 1 << bit
            if not (STATE_SPEC & e):
                continue
            n = mujoco.mj_stateSize(self.model, e)
            if e == element:
                return slice(start, start + n)
            start += n
        raise KeyError(element)

    def column(self, element: mujoco.mjtState) -> np.ndarray:
        """The part of every state for one ``mjtState`` element, shape (count, n)."""
        return self.states[:, self._slice(int(element))]

    @property
    def time(self) -> np.ndarray:
        return self.column(mujoco.mjtState.mjSTATE_TIME)[:, 0]

    @property
    def qpos(self) -> np.ndarray:
        return self.column(mujoco.mjtState.mjSTATE_QPOS)

    @property
    def qvel(self) -> np.ndarray:
        return self.column(mujoco.mjtState.mjSTATE_QVEL)

    @property
    def act(self) -> np.ndarray:
        return self.column(mujoco.mjtState.mjSTATE_ACT)

    @property
    def ctrl(self) -> np.ndarray:
        return self.column(mujoco.mjtState.mjSTATE_CTRL)

    def restore(self, data: mujoco.MjData, index: int) -> None:
        """Write sample ``index`` into ``data`` (no forward computation)."""
        mujoco.mj_setState(self.model, data, self.states[index], STATE_SPEC)


def load_log(path: str | Path) -> LoadedLog:
    """Read a ``.npz`` written by :meth:`StateLog.save`.

    Raises:
        ScenarioError: the file is missing, not a state log, or its states do not fit its model.
    """
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"state log {str(path)!r} does not exist")
    try:
        with np.load(path, allow_pickle=False) as z:
            states = z["states"]
            spec = int(z["state_spec"])
            xml = str(z["model_xml"])
            mjb = z["model_mjb"]
            meta = json.loads(str(z["meta"]))
    except (KeyError, ValueError, OSError) as exc:
        raise ScenarioError(f"{str(path)!r} is not an ffstwin state log: {exc}") from exc
    if spec != int(STATE_SPEC):
        raise ScenarioError(f"{str(path)!r}: state spec {spec} is not {int(STATE_SPEC)}")
    try:
        model = model_from_mjb(mjb)
    except Exception as exc:  # MuJoCo raises a bare Exception for a corrupt MJB
        raise ScenarioError(f"{str(path)!r}: the stored model does not load: {exc}") from exc
    if states.ndim != 2 or states.shape[1] != mujoco.mj_stateSize(model, STATE_SPEC):
        raise ScenarioError(
            f"{str(path)!r}: states of shape {states.shape} do not fit the stored model"
        )
    return LoadedLog(model=model, model_xml=xml, states=states, meta=meta)
