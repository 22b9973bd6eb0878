"""Worlds: loaded from files or text, or built from numpy arrays."""

from __future__ import annotations

import dataclasses
import os
from typing import Any, List, Optional, Sequence, Tuple, Union, cast

import numpy as np

from . import _arrays as A
from ._errors import InvalidArgumentError, check
from ._handle import Handle, from_struct
from ._native import ffi, lib

PathLike = Union[str, "os.PathLike[str]"]


@dataclasses.dataclass(frozen=True)
class WorldInfo:
    """Counts and sizes of a world (``vp4d_world_info``)."""

    actors: int
    """Number of actors."""
    faces: int
    """Coverage faces over all actors (the columns of ``Coverage.query_batch``)."""
    drones: int
    """Number of drones."""
    steps: int
    """Horizon in steps."""
    map_nx: int
    """Height-map cells along x."""
    map_ny: int
    """Height-map cells along y."""
    set_triangles: int
    """Set triangles over all set meshes (0 on height-map worlds)."""
    cell_size: float
    """Cell side, metres."""
    step_seconds: float
    """Step duration, seconds."""


@dataclasses.dataclass(frozen=True)
class DroneDesc:
    """A drone of a world (``vp4d_drone_desc``, from :meth:`World.drone`), in
    the terms of :meth:`WorldBuilder.add_drone`, which takes its fields as
    keywords: ``builder.add_drone(**dataclasses.asdict(world.drone(0)))``."""

    start: Tuple[float, float, float, float]
    """Pose at t = 0: x, y, z (metres), yaw (radians)."""
    focal_px: float
    """Focal length, pixels."""
    width: int
    """Image width, pixels."""
    height: int
    """Image height, pixels."""
    tilt: float
    """Mount tilt from straight down, radians (pi/2: the horizon)."""
    principal_point: Tuple[float, float]
    """Principal point, pixels from the image's top-left corner."""
    max_speed: float
    """Speed limit, m/s."""
    max_yaw_rate: float
    """Yaw-rate limit, rad/s."""
    safety_radius: float
    """Radius kept clear of the set, actors and other drones, metres."""
    max_acceleration: float
    """Acceleration limit, m/s^2."""
    max_yaw_acceleration: float
    """Yaw-acceleration limit, rad/s^2."""


class World(Handle):
    """An immutable world: set, actors and their trajectories, drones, time.

    Make one with :meth:`load`, :meth:`from_yaml_text` (and the JSON/TOML
    variants) or a :class:`WorldBuilder`. Safe to share between threads.
    Engines and plans made from it stay valid after it is closed.
    """

    def __init__(self, _ptr: Any) -> None:
        """Internal: use the class methods or :class:`WorldBuilder`."""
        self._own(_ptr, lib.vp4d_world_free)
        self._info: Optional[WorldInfo] = None

    @classmethod
    def load(cls, path: PathLike) -> "World":
        """Loads a scenario file: native YAML/JSON/TOML, a GreedyPerspectives
        YAML, or a glTF scene (``.gltf``/``.glb``); the kind is detected.

        Raises :class:`IoError` for a missing file, :class:`ParseError` for
        bad content (the message names the file, field and value).
        """
        c_path = A.c_string(os.fspath(path), "path")
        out = ffi.new("vp4d_world **")
        check(lib.vp4d_world_load(c_path, out))
        return cls(out[0])

    def start_configurations(self, starts_csv: PathLike) -> int:
        """How many start configurations a GreedyPerspectives ``starts.csv``
        (rows ``x,y,z,theta``, one per drone, configuration after
        configuration) holds for this world's drones. :class:`IoError` or
        :class:`ParseError` for an unreadable or malformed file,
        :class:`InvalidArgumentError` for rows that are not whole
        configurations, each naming the file."""
        c_path = A.c_string(os.fspath(starts_csv), "starts_csv")
        n = ffi.new("uint32_t *")
        with self._use() as w:
            check(lib.vp4d_world_start_configurations(w, c_path, n))
        return int(n[0])

    def with_starts(self, starts_csv: PathLike, k: int) -> "World":
        """A new world: this one with its drones at start configuration
        ``k`` (from 0) of ``starts_csv`` (see :meth:`start_configurations`),
        as ``vp4d reproduce table-3.2`` plans it. This world is unchanged.
        :class:`OutOfRangeError` for a ``k`` the file does not have,
        :class:`InvalidArgumentError` for a start the world cannot take
        (naming the set, the drone and the CSV row)."""
        c_path = A.c_string(os.fspath(starts_csv), "starts_csv")
        index = A.index(k, "k")
        out = ffi.new("vp4d_world **")
        with self._use() as w:
            check(lib.vp4d_world_with_starts(w, c_path, index, out))
        return type(self)(out[0])

    @classmethod
    def from_text(cls, text: str, format: str = "yaml") -> "World":
        """Loads a native scenario from text; ``format`` is ``"yaml"``,
        ``"json"`` or ``"toml"``. Relative file references (height maps)
        resolve against the current directory."""
        formats = {"yaml": lib.VP4D_FORMAT_YAML, "json": lib.VP4D_FORMAT_JSON, "toml": lib.VP4D_FORMAT_TOML}
        if format not in formats:
            raise InvalidArgumentError(f"format = {format!r}: expected one of {sorted(formats)}")
        if not isinstance(text, str):
            raise InvalidArgumentError(f"text = {type(text).__name__}: expected a str")
        data = text.encode("utf-8")
        buf = ffi.new("char[]", data)
        out = ffi.new("vp4d_world **")
        check(lib.vp4d_world_load_from_memory(buf, len(data), formats[format], out))
        return cls(out[0])

    @classmethod
    def from_yaml_text(cls, text: str) -> "World":
        """:meth:`from_text` with YAML."""
        return cls.from_text(text, "yaml")

    @classmethod
    def from_json_text(cls, text: str) -> "World":
        """:meth:`from_text` with JSON."""
        return cls.from_text(text, "json")

    @classmethod
    def from_toml_text(cls, text: str) -> "World":
        """:meth:`from_text` with TOML."""
        return cls.from_text(text, "toml")

    @property
    def info(self) -> WorldInfo:
        """The world's counts (:class:`WorldInfo`)."""
        with self._use() as ptr:
            if self._info is None:
                info = A.sized("vp4d_world_info")
                check(lib.vp4d_world_get_info(ptr, info))
                self._info = from_struct(WorldInfo, info)
            return self._info

    def drone(self, index: int) -> DroneDesc:
        """Drone ``index`` as the world holds it (:class:`DroneDesc`): its
        start, camera (image size, focal length, principal point, mount
        tilt), limits and safety radius. :class:`OutOfRangeError` for a
        drone the world lacks."""
        with self._use() as ptr:
            d = A.sized("vp4d_drone_desc")
            check(lib.vp4d_world_get_drone(ptr, A.index(index, "drone"), d))
            c = d.camera
            return DroneDesc(
                start=(d.start.x, d.start.y, d.start.z, d.start.yaw),
                focal_px=c.focal_px,
                width=c.width,
                height=c.height,
                tilt=d.tilt,
                principal_point=(c.cx, c.cy),
                max_speed=d.max_speed,
                max_yaw_rate=d.max_yaw_rate,
                safety_radius=d.safety_radius,
                max_acceleration=d.max_acceleration,
                max_yaw_acceleration=d.max_yaw_acceleration,
            )

    def __repr__(self) -> str:
        if self.closed:
            return "<vp4d.World closed>"
        i = self.info
        return f"<vp4d.World {i.actors} actors, {i.drones} drones, {i.steps} steps>"


_SHAPES = {"box": lib.VP4D_SHAPE_BOX, "cylinder": lib.VP4D_SHAPE_CYLINDER}


class WorldBuilder(Handle):
    """Builds a :class:`World` from arrays, as the C builder does.

    ``heights`` has shape ``(nx, ny)``: ``heights[i, j]`` is the ground
    height (metres) of cell x = i, y = j; the corner of cell (0, 0) is at
    ``origin``. ``horizon`` steps of ``step`` seconds. Everything given is
    copied. One thread at a time (the C builder needs exclusive access).
    """

    def __init__(
        self,
        heights: A.ArrayLike,
        cell_size: float,
        origin: Tuple[float, float] = (0.0, 0.0),
        horizon: int = 1,
        step: float = 1.0,
    ) -> None:
        self._ptr = ffi.NULL
        h = A.float_array(heights, "heights", (None, None))
        if h.size == 0:
            raise InvalidArgumentError(f"heights: expected at least one cell, got shape {h.shape}")
        ox, oy = A.float_array(origin, "origin", (2,))
        d = A.sized("vp4d_world_builder_desc")
        check(lib.vp4d_world_builder_desc_init(d))
        d.map_nx, d.map_ny = h.shape
        d.steps = A.index(horizon, "horizon")
        d.heights = A.doubles(h)
        d.cell_size = A.number(cell_size, "cell_size")
        d.origin_x, d.origin_y = float(ox), float(oy)
        d.step_seconds = A.number(step, "step")
        out = ffi.new("vp4d_world_builder **")
        check(lib.vp4d_world_builder_new(d, out))  # the heights are copied
        self._own(out[0], lib.vp4d_world_builder_free)

    def add_actor(
        self,
        trajectory: A.ArrayLike,
        shape: str = "box",
        length: float = 1.0,
        width: float = 1.0,
        radius: float = 0.5,
        height: float = 2.0,
        faces_per_triangle: bool = False,
        sides: int = 8,
        safety_radius: float = 0.0,
        name: Optional[str] = None,
    ) -> "WorldBuilder":
        """Adds a box or cylinder actor with one ground pose per step:
        ``trajectory`` has shape ``(steps, 3)``, rows (x, y, yaw).

        A box has ``length`` along its heading, ``width`` and ``height``;
        ``faces_per_triangle`` gives 12 coverage faces instead of 6. A
        cylinder has ``sides`` sides of circumradius ``radius``. ``name`` is
        its display name (None: ``actor<index>``).
        """
        with self._use() as ptr:
            if shape not in _SHAPES:
                raise InvalidArgumentError(f"shape = {shape!r}: expected 'box' or 'cylinder'")
            tr = A.float_array(trajectory, "trajectory", (None, 3))
            d = A.sized("vp4d_actor_desc")
            check(lib.vp4d_actor_desc_init(d))
            d.shape = _SHAPES[shape]
            if shape == "box":
                d.box_faces = lib.VP4D_BOX_FACES_TRIANGLES if faces_per_triangle else lib.VP4D_BOX_FACES_SIDES
            else:
                d.sides = A.index(sides, "sides")
            d.length = A.number(length, "length")
            d.width = A.number(width, "width")
            d.radius = A.number(radius, "radius")
            d.height = A.number(height, "height")
            d.safety_radius = A.number(safety_radius, "safety_radius")
            d.poses = ffi.from_buffer("vp4d_pose2[]", tr) if len(tr) else ffi.NULL
            d.steps = len(tr)
            c_name = A.c_string(name, "name")
            d.name = c_name
            check(lib.vp4d_world_builder_add_actor(ptr, d))  # tr and c_name live until here; vp4d copies them
            return self

    def add_drone(
        self,
        start: A.ArrayLike,
        focal_px: float,
        width: int,
        height: int,
        tilt: float = 1.2,
        principal_point: Optional[Tuple[float, float]] = None,
        max_speed: float = 2.0,
        max_yaw_rate: float = 0.8,
        safety_radius: float = 0.5,
        max_acceleration: float = 3.0,
        max_yaw_acceleration: float = 2.0,
    ) -> "WorldBuilder":
        """Adds a drone starting at ``start`` = (x, y, z, yaw); its camera has
        a focal length of ``focal_px`` pixels, a ``width`` x ``height`` image,
        the principal point at the image centre unless given (pixels from
        the top-left corner; (0, 0) also means the centre, as in the C
        ABI), and a mount ``tilt`` (radians from straight down; the default
        1.2 is the GreedyPerspectives mount). Limits: ``max_speed`` m/s,
        ``max_yaw_rate`` rad/s, ``max_acceleration`` m/s^2,
        ``max_yaw_acceleration`` rad/s^2; ``safety_radius`` in metres."""
        with self._use() as ptr:
            s = A.float_array(start, "start", (4,))
            d = A.sized("vp4d_drone_desc")
            check(lib.vp4d_drone_desc_init(d))
            d.start.x, d.start.y, d.start.z, d.start.yaw = (float(v) for v in s)
            d.camera.width = A.index(width, "width")
            d.camera.height = A.index(height, "height")
            d.camera.focal_px = A.number(focal_px, "focal_px")
            if principal_point is not None:
                cx, cy = A.float_array(principal_point, "principal_point", (2,))
                d.camera.cx, d.camera.cy = float(cx), float(cy)
            d.tilt = A.number(tilt, "tilt")
            d.max_speed = A.number(max_speed, "max_speed")
            d.max_yaw_rate = A.number(max_yaw_rate, "max_yaw_rate")
            d.max_acceleration = A.number(max_acceleration, "max_acceleration")
            d.max_yaw_acceleration = A.number(max_yaw_acceleration, "max_yaw_acceleration")
            d.safety_radius = A.number(safety_radius, "safety_radius")
            check(lib.vp4d_world_builder_add_drone(ptr, d))
            return self

    def add_mesh(self, vertices: A.ArrayLike, triangles: A.ArrayLike, name: Optional[str] = None) -> "WorldBuilder":
        """Adds a static set mesh (an occluder and an obstacle, two-sided):
        ``vertices`` (V, 3) in the world frame, ``triangles`` (F, 3) vertex
        indices."""
        with self._use() as ptr:
            v = A.float_array(vertices, "vertices", (None, 3))
            t = A.index_array(triangles, "triangles", (None, 3))
            c_name = A.c_string(name, "name")
            check(lib.vp4d_world_builder_add_mesh(ptr, c_name, A.doubles(v), len(v), A.uint32s(t), len(t)))
            return self

    def add_mesh_actor(
        self,
        vertices: Optional[A.ArrayLike],
        triangles: A.ArrayLike,
        poses: Optional[A.ArrayLike] = None,
        placements: Optional[A.ArrayLike] = None,
        face_ids: Optional[A.ArrayLike] = None,
        safety_radius: float = 0.0,
        name: Optional[str] = None,
        frames: Optional[A.ArrayLike] = None,
        face_names: Optional[Sequence[str]] = None,
    ) -> "WorldBuilder":
        """Adds a mesh actor: ``vertices`` (V, 3) in its local frame (x
        forward, y left, z up, base on z = 0), ``triangles`` (F, 3), and per
        step either ``poses`` (steps, 3) ground poses (x, y, yaw) or
        ``placements`` (steps, 7) rigid placements (x, y, z, qx, qy, qz, qw;
        a unit quaternion, scalar last). ``face_ids`` (F,) groups triangles
        into coverage faces 0 .. F'-1 (default: one face per triangle).

        A mesh that deforms (a skinned or morphing character, deformed by
        the caller) gives ``frames`` (steps, V, 3) instead of ``vertices``
        (pass ``None``): its vertices in the local frame at every step,
        placed by that step's pose or placement; ``face_names`` names its
        faces (one per face id), e.g. after the body parts."""
        with self._use() as ptr:
            if (poses is None) == (placements is None):
                raise InvalidArgumentError("give exactly one of poses and placements")
            if (vertices is None) == (frames is None):
                raise InvalidArgumentError("give exactly one of vertices and frames")
            t = A.index_array(triangles, "triangles", (None, 3))
            d = A.sized("vp4d_mesh_actor_desc")
            check(lib.vp4d_mesh_actor_desc_init(d))
            if frames is not None:
                fr = A.float_array(frames, "frames", (None, None, 3))
                v = np.ascontiguousarray(fr.reshape(-1, 3))
                d.frames, d.vertex_count = A.doubles(v), fr.shape[1]
            else:
                # Not None: exactly one of vertices and frames was given.
                v = A.float_array(cast(A.ArrayLike, vertices), "vertices", (None, 3))
                d.vertices, d.vertex_count = A.doubles(v), len(v)
            d.indices, d.triangle_count = A.uint32s(t), len(t)
            keep: List[Any] = [v, t]
            if face_names is not None:
                names = [A.c_string(str(n), f"face_names[{k}]") for k, n in enumerate(face_names)]
                arr = ffi.new("const char *[]", names) if names else ffi.NULL
                keep += [names, arr]
                d.face_names, d.face_count = arr, len(names)
            if face_ids is not None:
                f = A.index_array(face_ids, "face_ids", (len(t),))
                keep.append(f)
                d.face_ids = A.uint32s(f)
            if poses is not None:
                p = A.float_array(poses, "poses", (None, 3))
                keep.append(p)
                d.poses = ffi.from_buffer("vp4d_pose2[]", p) if len(p) else ffi.NULL
                d.steps = len(p)
            else:
                assert placements is not None
                p = A.float_array(placements, "placements", (None, 7))
                keep.append(p)
                d.placements = A.doubles(p)
                d.steps = len(p)
            if frames is not None and fr.shape[0] != d.steps:
                # C reads steps frames: a shorter array must not reach it.
                raise InvalidArgumentError(f"frames: expected one frame per step ({d.steps}), got {fr.shape[0]}")
            d.safety_radius = A.number(safety_radius, "safety_radius")
            c_name = A.c_string(name, "name")
            d.name = c_name
            check(lib.vp4d_world_builder_add_mesh_actor(ptr, d))
            del keep
            return self

    def build(self) -> World:
        """Validates everything and returns the :class:`World`. The builder
        is used up (closed) either way; errors name the bad field."""
        with self._use() as ptr:
            out = ffi.new("vp4d_world **")
            try:
                check(lib.vp4d_world_builder_build(ptr, out))
            finally:
                self.close()
            return World(out[0])
