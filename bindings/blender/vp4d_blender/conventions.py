"""Blender's camera conventions as vp4d's, and back.

Blender and vp4d share their world frame (metres, right-handed, z up), so a
point (x, y, z) in Blender is the same point in vp4d and no axis swap is
needed. Cameras differ: a Blender camera with zero rotation looks along its
local -Z with its image's top along local +Y; a vp4d camera is a pose
(x, y, z, yaw) with yaw 0 along +x, counter-clockwise, and a pitch (the
optical axis' angle below the horizon; the mount tilt from straight down is
pi/2 - pitch). Rotating a Blender camera by Rx(pi/2 - pitch) makes it look
along +y, pitched down by `pitch`; then Rz(yaw - pi/2) turns +y to the
heading `yaw`. So

    rotation_euler (XYZ) = (pi/2 - pitch, 0, yaw - pi/2)

This module uses only `math` (and `mathutils` duck-typed matrices), so it
can be tested and used without vp4d.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Sequence

HALF_PI = math.pi / 2


class Intrinsics(NamedTuple):
    """A pinhole camera in pixels, as vp4d's drones take it."""

    focal_px: float
    width: int
    height: int
    principal_point: tuple[float, float]  # pixels from the image's top-left corner


def euler_from_pose(yaw: float, pitch: float) -> tuple[float, float, float]:
    """Blender `rotation_euler` (XYZ order) of a camera at vp4d heading
    `yaw` pitched `pitch` below the horizon (no roll)."""
    return (HALF_PI - pitch, 0.0, yaw - HALF_PI)


def wrap_angle(a: float) -> float:
    """`a` in [-pi, pi)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def unwrap_near(a: float, previous: float) -> float:
    """The angle equal to `a` modulo 2 pi that is closest to `previous`:
    keyed yaws are unwrapped so that interpolating between two keys turns
    the short way instead of spinning through a full turn."""
    return previous + wrap_angle(a - previous)


def pose_from_matrix(m: Sequence[Sequence[float]]) -> tuple[float, float, float, float, float]:
    """(x, y, z, yaw, pitch) of a Blender camera from its world matrix (4x4,
    rows indexable as m[r][c], e.g. `obj.matrix_world`). Roll is dropped
    (vp4d cameras have none); a camera looking straight down takes its
    heading from the image's top (local +Y)."""
    # View direction: the matrix's rotation applied to local -Z; image up: local +Y.
    d = (-m[0][2], -m[1][2], -m[2][2])
    up = (m[0][1], m[1][1], m[2][1])
    n = math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
    d = (d[0] / n, d[1] / n, d[2] / n)
    pitch = math.asin(max(-1.0, min(1.0, -d[2])))
    horizontal = math.hypot(d[0], d[1])
    if horizontal > 1e-9:
        yaw = math.atan2(d[1], d[0])
    else:
        # Straight down (or up): the heading is where the image's top points.
        yaw = math.atan2(up[1], up[0]) if d[2] < 0 else math.atan2(-up[1], -up[0])
    return (m[0][3], m[1][3], m[2][3], yaw, pitch)


def roll_of_matrix(m: Sequence[Sequence[float]]) -> float:
    """How far the camera is rolled about its optical axis (radians; 0 when
    the image's horizontal edge, local +X, is level). vp4d cameras cannot
    roll, so the scene reader warns when this is not ~0."""
    right = (m[0][0], m[1][0], m[2][0])
    n = math.sqrt(sum(c * c for c in right)) or 1.0
    return math.asin(max(-1.0, min(1.0, right[2] / n)))


def sensor_fit_size(sensor_fit: str, sensor_width: float, sensor_height: float, width_px: float, height_px: float) -> tuple[float, float]:
    """(sensor size in mm, the image side in pixels it spans), as Blender
    fits the sensor: AUTO spans the larger image side with `sensor_width`,
    HORIZONTAL the width with `sensor_width`, VERTICAL the height with
    `sensor_height`."""
    if sensor_fit == "VERTICAL":
        return sensor_height, height_px
    if sensor_fit == "HORIZONTAL":
        return sensor_width, width_px
    return sensor_width, max(width_px, height_px)


def intrinsics(
    lens_mm: float,
    sensor_fit: str,
    sensor_width: float,
    sensor_height: float,
    width_px: int,
    height_px: int,
    shift_x: float = 0.0,
    shift_y: float = 0.0,
) -> Intrinsics:
    """A Blender perspective camera's pinhole in pixels (square pixels).

    Blender's lens shift is in units of the fitted image side and moves the
    frame: a positive `shift_x` moves the frame right, so the principal
    point moves left in the image; a positive `shift_y` moves the frame up,
    so the principal point moves down (pixels count from the top)."""
    sensor_mm, side_px = sensor_fit_size(sensor_fit, sensor_width, sensor_height, width_px, height_px)
    focal_px = lens_mm / sensor_mm * side_px
    cx = width_px / 2 - shift_x * side_px
    cy = height_px / 2 + shift_y * side_px
    return Intrinsics(focal_px, int(width_px), int(height_px), (cx, cy))


class Lens(NamedTuple):
    """A Blender perspective camera's lens settings (`Camera.lens`,
    `shift_x`, `shift_y`) for a given sensor fit and size."""

    lens_mm: float
    shift_x: float
    shift_y: float


def lens_from_intrinsics(intr: Intrinsics, sensor_fit: str, sensor_width: float, sensor_height: float) -> Lens:
    """The lens and shift that give a Blender camera with this sensor fit
    and size, rendering `intr.width` x `intr.height` pixels, the pinhole
    `intr`: the inverse of `intrinsics` (its docstring has the shift's
    signs), so the keyed camera has the field of view vp4d planned with."""
    sensor_mm, side_px = sensor_fit_size(sensor_fit, sensor_width, sensor_height, intr.width, intr.height)
    cx, cy = intr.principal_point
    return Lens(
        intr.focal_px * sensor_mm / side_px,
        (intr.width / 2 - cx) / side_px,
        (cy - intr.height / 2) / side_px,
    )

