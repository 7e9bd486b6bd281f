"""Geometry of the six-jack synergistic motion base (thesis section 9.4, Fig 23).

Frames: the **base frame** has its origin at the centre of the base-joint circle, z up.
The **platform frame** has its origin at the centre of the platform-joint circle; at
neutral it sits ``neutral_height`` above the base origin with axes parallel to the base
frame (x forward = surge, y left = sway, z up = heave).

Joints come in three pairs: base pairs centred at 0, 120, 240 deg, platform pairs at
60, 180, 300 deg, each pair split by +/- the pair half-angle. Leg i joins base joint i to
the platform joint of the neighbouring pair, the classic 6-6 "synergistic" layout.

The default is sized like a Level-D-class hydraulic base for a 10 t payload: 2.0 m base
radius, 1.4 m platform radius, 1.2 m jack stroke; it reaches heave +/-0.5 m, surge/sway
+/-0.8 m, roll/pitch +/-20 deg and yaw +/-25 deg single-axis with >= 0.14 m of stroke
to spare at each end (checked in tests/test_stewart_kinematics.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ffstwin.errors import ParameterError
from ffstwin.validation import check_range

__all__ = ["StewartGeometry", "JACK_DEAD_LENGTH"]

JACK_DEAD_LENGTH = 0.2  # m: joint-to-joint length of a fully retracted jack beyond its stroke


@dataclass(frozen=True)
class StewartGeometry:
    """Validated geometry, masses and jack sizes of the motion base (SI units).

    Attributes:
        base_radius: radius of the base-joint circle [m].
        base_pair_half_angle: half the angular spacing of a base joint pair [rad].
        platform_radius: radius of the platform-joint circle [m].
        platform_pair_half_angle: half the angular spacing of a platform joint pair [rad].
        neutral_height: platform origin above base origin at neutral [m]; the jacks are at
            mid-stroke there.
        jack_stroke: full piston stroke of each jack, end stop to end stop [m].
        bore_diameter: cylinder bore [m]. rod_diameter: piston-rod diameter [m] (double rod:
            both annuli equal).
        platform_mass: platform structure mass [kg]. payload_mass: cab and equipment [kg].
        payload_inertia: principal moments of the payload about its CG (x, y, z) [kg m^2].
        payload_cg: payload CG in the platform frame [m].
        cab_size: cab box length, width, height (x, y, z) [m] (drawn; the CG is payload_cg).
        cylinder_mass: moving-with-the-base cylinder body mass [kg]; rod_mass: piston and
            rod mass [kg].
        max_base_joint_angle: base universal-joint deflection limit from neutral [rad].
        max_platform_joint_angle: platform joint deflection limit from neutral [rad].
        pilot_reference_point: the captain's eye point in the platform frame [m], where the
            cues are measured (site ``pilot_reference_point``).
    """

    base_radius: float = 2.0
    base_pair_half_angle: float = math.radians(10.0)
    platform_radius: float = 1.4
    platform_pair_half_angle: float = math.radians(10.0)
    neutral_height: float = 2.4
    jack_stroke: float = 1.2
    bore_diameter: float = 0.125
    rod_diameter: float = 0.070
    platform_mass: float = 1500.0
    payload_mass: float = 10000.0
    payload_inertia: tuple[float, float, float] = (
        12708.0,
        15417.0,
        17708.0,
    )  # box 3.5 x 3.0 x 2.5 m
    payload_cg: tuple[float, float, float] = (0.0, 0.0, 1.2)
    cab_size: tuple[float, float, float] = (3.5, 3.0, 2.5)
    cylinder_mass: float = 150.0
    rod_mass: float = 50.0
    max_base_joint_angle: float = math.radians(40.0)
    max_platform_joint_angle: float = math.radians(40.0)
    pilot_reference_point: tuple[float, float, float] = (1.2, -0.5, 1.4)

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "base_radius", self.base_radius, "m", 0.0, 20.0, low_open=True)
        check_range(
            o,
            "base_pair_half_angle",
            self.base_pair_half_angle,
            "rad",
            0.0,
            math.pi / 6,
            high_open=True,
        )
        check_range(o, "platform_radius", self.platform_radius, "m", 0.0, 20.0, low_open=True)
        check_range(
            o,
            "platform_pair_half_angle",
            self.platform_pair_half_angle,
            "rad",
            0.0,
            math.pi / 6,
            high_open=True,
        )
        check_range(o, "neutral_height", self.neutral_height, "m", 0.0, 20.0, low_open=True)
        check_range(o, "jack_stroke", self.jack_stroke, "m", 0.0, 10.0, low_open=True)
        check_range(o, "bore_diameter", self.bore_diameter, "m", 0.0, 1.0, low_open=True)
        check_range(
            o,
            "rod_diameter",
            self.rod_diameter,
            "m",
            0.0,
            self.bore_diameter,
            low_open=True,
            high_open=True,
        )
        for name in ("platform_mass", "payload_mass", "cylinder_mass", "rod_mass"):
            check_range(o, name, getattr(self, name), "kg", 0.0, 1e6, low_open=True)
        for k, v in enumerate(self.payload_inertia):
            check_range(o, f"payload_inertia[{k}]", v, "kg m^2", 0.0, 1e8, low_open=True)
        i = self.payload_inertia
        if i[0] + i[1] < i[2] or i[1] + i[2] < i[0] or i[0] + i[2] < i[1]:
            raise ParameterError(
                f"{o}.payload_inertia must satisfy the triangle inequality, got {i}"
            )
        for k, v in enumerate(self.payload_cg):
            check_range(o, f"payload_cg[{k}]", v, "m", -10.0, 10.0)
        for k, v in enumerate(self.pilot_reference_point):
            check_range(o, f"pilot_reference_point[{k}]", v, "m", -10.0, 10.0)
        for k, v in enumerate(self.cab_size):
            check_range(o, f"cab_size[{k}]", v, "m", 0.0, 20.0, low_open=True)
        check_range(
            o,
            "max_base_joint_angle",
            self.max_base_joint_angle,
            "rad",
            0.0,
            math.pi / 2,
            low_open=True,
        )
        check_range(
            o,
            "max_platform_joint_angle",
            self.max_platform_joint_angle,
            "rad",
            0.0,
            math.pi / 2,
            low_open=True,
        )
        retracted = float(np.min(self.neutral_leg_length)) - self.jack_stroke / 2
        if retracted < self.jack_stroke + JACK_DEAD_LENGTH:
            raise ParameterError(
                f"{o}: the retracted joint-to-joint length {retracted:.3f} m cannot hold a jack "
                f"of stroke {self.jack_stroke:g} m (needs >= stroke + {JACK_DEAD_LENGTH:g} m); "
                f"raise neutral_height or shorten jack_stroke"
            )

    # -- anchors --------------------------------------------------------------------------
    @cached_property
    def base_anchors(self) -> np.ndarray:
        """Base joint centres b_i in the base frame, shape (6, 3) [m] (read-only)."""
        return _frozen(_ring(self.base_radius, (0.0, 120.0, 240.0), self.base_pair_half_angle, 0))

    @cached_property
    def platform_anchors(self) -> np.ndarray:
        """Platform joint centres a_i in the platform frame, shape (6, 3) [m]; a_i pairs with
        b_i."""
        return _frozen(
            _ring(self.platform_radius, (60.0, 180.0, 300.0), self.platform_pair_half_angle, 1)
        )

    @cached_property
    def neutral_leg_vectors(self) -> np.ndarray:
        """b_i -> platform joint at neutral, shape (6, 3) [m]."""
        return _frozen(
            self.platform_anchors + np.array([0.0, 0.0, self.neutral_height]) - self.base_anchors
        )

    @cached_property
    def neutral_leg_length(self) -> np.ndarray:
        """Joint-to-joint leg lengths at neutral (mid-stroke), shape (6,) [m]."""
        return _frozen(np.linalg.norm(self.neutral_leg_vectors, axis=1))

    @property
    def piston_area(self) -> float:
        """Annulus area of the double-rod jack pi/4 (D^2 - d^2) [m^2]."""
        return math.pi / 4.0 * (self.bore_diameter**2 - self.rod_diameter**2)

    @property
    def moving_mass(self) -> float:
        """Platform + payload [kg]."""
        return self.platform_mass + self.payload_mass


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def _ring(
    radius: float, centres_deg: tuple[float, ...], half_angle: float, shift: int
) -> np.ndarray:
    """Joint pairs on a circle; ``shift`` rotates the order so that a_i sits next to b_i."""
    pts = []
    for c in centres_deg:
        for s in (-1.0, 1.0):
            a = math.radians(c) + s * half_angle
            pts.append((radius * math.cos(a), radius * math.sin(a), 0.0))
    pts = np.array(pts)
    # base order: (0-), (0+), (120-), (120+), (240-), (240+); leg i's platform joint is
    # the nearer joint of the adjacent platform pair: (300+), (60-), (60+), (180-), (180+), (300-)
    return np.roll(pts, shift, axis=0) if shift else pts
