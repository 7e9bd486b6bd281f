"""The composed twin's model: the elevator column (:mod:`ffstwin.mjcf.column`) mounted in the
cab of the motion base (:mod:`ffstwin.mjcf.stewart`) with ``MjSpec.attach``, so the platform's
motion loads the column, its linkage and its load cell as in a real simulator.

The column's bodies (column, bell-crank bracket, cylinder barrel, end-stop blocks, the drawn
floor plate) become children of a frame on the platform body at ``ColumnMount.position`` (the
platform frame: x forward, y left, z up, from the platform's origin), its names prefixed
``column/``. Attaching keeps the base's options (gravity on: the column's own spec has none,
its balanced column has its centre of mass on the pivot, and its piston now feels g along its
axis when the cab pitches). The column's end-stop contacts collide only with each other
(contype/conaffinity ``STOP_CONTACT_BIT``), never with the cab; the parent-child contact
filter is off, since the blocks become part of the platform, the column's parent body. The
base's keyframes are completed with the column at neutral. The cab's walls become
see-through and a camera ``cab`` rides in the cab beside the column.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco

from ffstwin.mjcf.column import ColumnGeometry, build_column_spec
from ffstwin.mjcf.stewart import _look_at
from ffstwin.validation import check_range

__all__ = ["ColumnMount", "attach_column", "PREFIX", "STOP_CONTACT_BIT"]

PREFIX = "column/"
STOP_CONTACT_BIT = 8
CAB_ALPHA = 0.3  # the cab walls' opacity in the twin, so replays show the column


@dataclass(frozen=True)
class ColumnMount:
    """Where the column's pivot sits in the platform frame [m] (x forward, y left, z up): in
    front of the captain's seat (the PRP is at (1.2, -0.5, 1.4)), the grip 0.80 m above the
    pivot at about the pilot's hands."""

    position: tuple[float, float, float] = (1.75, -0.5, 0.45)

    def __post_init__(self) -> None:
        for k, v in enumerate(self.position):
            check_range("ColumnMount", f"position[{k}]", v, "m", -5.0, 5.0)


def attach_column(
    spec: mujoco.MjSpec,
    geometry: ColumnGeometry | None = None,
    linkage: str = "compliant",
    mount: ColumnMount | None = None,
) -> None:
    """Attach the column (``build_column_spec(geometry, linkage)``) to ``spec``'s ``platform``
    body at ``mount`` (module doc); in place, before ``spec`` is compiled."""
    mount = mount or ColumnMount()
    column = build_column_spec(geometry, linkage)
    column.option.gravity = spec.option.gravity  # the base's world: no attach conflict
    for geom in column.geoms:
        if geom.contype or geom.conaffinity:  # the end stops: only against each other
            geom.contype = geom.conaffinity = STOP_CONTACT_BIT
    # the stop blocks join the platform body, the column's parent: MuJoCo's parent-child filter
    # would drop their contact with the column's pad (the stops are the only colliding geoms)
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_FILTERPARENT
    for key in list(column.keys):
        column.delete(key)
    platform = spec.body("platform")
    frame = platform.add_frame(pos=list(mount.position))
    spec.attach(column, frame=frame, prefix=PREFIX)
    # see-through cab walls, and a camera riding in the cab beside the column (looking at its
    # side: the column, the bell crank, the link and the load cell)
    spec.material("cab").rgba = [0.92, 0.92, 0.88, CAB_ALPHA]
    x, y, z = mount.position
    eye = (x - 0.2, y + 2.2, z + 0.4)
    platform.add_camera(name="cab", pos=list(eye), xyaxes=_look_at(eye, (x, y, z + 0.1)),
                        fovy=50.0)  # fmt: skip
    extra = 2 if linkage == "compliant" else 1  # the column hinge (and the piston's slide)
    for key in spec.keys:
        key.qpos = list(key.qpos) + [0.0] * extra
