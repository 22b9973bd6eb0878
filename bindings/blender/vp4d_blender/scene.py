"""Reads the open Blender scene as vp4d's world.

Which object is what (first rule that applies):

1. a custom property `vp4d_role` on the object: "set", "actor", "drone" or
   "ignore";
2. objects of the add-on's own output collection ("vp4d plan") are ignored;
3. mesh objects in a collection named "Actors" (or nested in it) are actors;
4. camera objects in a collection named "Drones" (or nested in it) are drones;
5. every other mesh object that is rendered (`hide_render` off) is the set,
   and so are instanced meshes (collection instances, particles, geometry
   nodes instances), at their instances' places.

The set is evaluated at the first frame with its modifiers applied and handed
to vp4d in world space (triangles occlude and keep drones away). An actor is
a rigid mesh (its evaluated mesh at the first frame with the object's scale
baked in, placed at every step frame by the object's world translation and
rotation), or, when it deforms (an Armature modifier, shape keys), its
evaluated mesh at every step frame in world space, in body parts: each
triangle belongs to the vertex group with the largest summed weight over
its three vertices, one face per group, named after it. A drone starts where its camera is at the first frame, with the
camera's intrinsics and its pitch at that frame as the mount tilt.

Reading touches bpy data, so it runs on Blender's main thread; the result
(`SceneInput`) is plain numbers and numpy arrays that a planning thread may
use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from . import conventions

ACTORS_COLLECTION = "Actors"
DRONES_COLLECTION = "Drones"
OUTPUT_COLLECTION = "vp4d plan"
ROLE_PROPERTY = "vp4d_role"
ROLES = ("set", "actor", "drone", "ignore")

# A height map larger than this many cells is refused before vp4d allocates
# it: it almost always means a huge ground plane or a stray object far away.
MAX_CELLS = 16_000_000
# Triangles with less area than this (m^2) are dropped: vp4d refuses
# degenerate triangles, and Blender meshes often have a few.
MIN_TRIANGLE_AREA = 1e-12


class SceneError(ValueError):
    """The scene cannot be planned as it is; the message says what to change."""


@dataclass
class Settings:
    """The operator's properties, as plain values."""

    planner: str = "sequential"
    frame_step: int = 12
    altitude: float = 0.0  # metres; 0 keeps each camera's own start height
    max_speed: float = 2.0  # m/s
    max_yaw_rate: float = 0.8  # rad/s
    max_acceleration: float = 3.0  # m/s^2
    safety_radius: float = 0.5  # metres
    cell_size: float = 1.0  # metres
    margin: float = 5.0  # metres around the scene's ground bounds
    render_scale: float = 0.1  # of each camera's resolution, for the candidate views


@dataclass
class MeshData:
    """Triangles: vertices (V, 3) float64 and indices (F, 3) uint32."""

    name: str
    vertices: np.ndarray
    triangles: np.ndarray
    face_ids: Optional[np.ndarray] = None  # (F,) uint32: the Blender polygon of each triangle


@dataclass
class ActorData:
    """A mesh actor: its mesh in its local frame (scale baked in) and one
    placement per step (x, y, z, qx, qy, qz, qw). A deforming one has
    `frames` (T, V, 3) instead: its vertices at every step relative to that
    step's placement (a translation to their ground centre), with body-part
    faces (`mesh.face_ids`) named `face_names`."""

    name: str
    mesh: MeshData
    placements: np.ndarray  # (T, 7)
    frames: Optional[np.ndarray] = None
    face_names: Optional[list[str]] = None


@dataclass
class DroneData:
    """A drone from a Blender camera at the first frame."""

    name: str  # the camera object's name
    start: tuple[float, float, float, float]  # x, y, z, yaw
    pitch: float  # below the horizon; mount tilt = pi/2 - pitch
    intrinsics: conventions.Intrinsics


@dataclass
class SceneInput:
    """Everything vp4d needs from the scene, read on the main thread."""

    frames: list[int]
    step_seconds: float
    set_meshes: list[MeshData]
    actors: list[ActorData]
    drones: list[DroneData]
    warnings: list[str] = field(default_factory=list)
    frame_rate: float = 0.0  # frames per second (fps / fps_base); 0: the scene's when the keys are written

    @property
    def horizon(self) -> int:
        return len(self.frames)


def step_frames(frame_start: int, frame_end: int, frame_step: int) -> list[int]:
    """The frames the plan's steps fall on: every `frame_step` frames from
    the first frame, up to the last frame."""
    if frame_step < 1:
        raise SceneError(f"frame step must be at least 1 (got {frame_step})")
    if frame_end < frame_start:
        raise SceneError(f"the frame range is empty ({frame_start} to {frame_end})")
    return list(range(frame_start, frame_end + 1, frame_step))


def _in_collection(obj, name: str) -> bool:
    import bpy

    coll = bpy.data.collections.get(name)
    return coll is not None and obj.name in coll.all_objects


def role_of(obj) -> Optional[str]:
    """The object's role ("set", "actor", "drone", "ignore"), or None when
    it plays none (a light, an empty, a hidden mesh)."""
    explicit = obj.get(ROLE_PROPERTY)
    if explicit is not None:
        role = str(explicit).lower()
        if role not in ROLES:
            raise SceneError(f'object "{obj.name}": {ROLE_PROPERTY} must be one of {", ".join(ROLES)} (got "{explicit}")')
        return role
    if _in_collection(obj, OUTPUT_COLLECTION):
        return "ignore"
    if obj.type == "MESH" and _in_collection(obj, ACTORS_COLLECTION):
        return "actor"
    if obj.type == "CAMERA" and _in_collection(obj, DRONES_COLLECTION):
        return "drone"
    if obj.type == "MESH" and not obj.hide_render:
        return "set"
    return None


def _triangles(obj_eval, name: str) -> MeshData:
    """The evaluated object's mesh as triangles in its local frame, with the
    polygon each triangle comes from (Blender's loop triangles keep the
    polygons' winding, so outward normals stay outward)."""
    mesh = obj_eval.to_mesh()
    try:
        mesh.calc_loop_triangles()
        nv, nt = len(mesh.vertices), len(mesh.loop_triangles)
        verts = np.empty(nv * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", verts)
        tris = np.empty(nt * 3, dtype=np.int32)
        mesh.loop_triangles.foreach_get("vertices", tris)
        polys = np.empty(nt, dtype=np.int32)
        mesh.loop_triangles.foreach_get("polygon_index", polys)
    finally:
        obj_eval.to_mesh_clear()
    return MeshData(name, verts.reshape(nv, 3).astype(np.float64), tris.reshape(nt, 3).astype(np.uint32), polys.astype(np.uint32))


def deforms(obj) -> bool:
    """Whether the object's mesh changes shape over time: an enabled
    Armature modifier or shape keys."""
    armature = any(mod.type == "ARMATURE" and mod.show_render for mod in obj.modifiers)
    return armature or obj.data.shape_keys is not None


def part_faces(weights: np.ndarray, triangles: np.ndarray, groups: list[str]) -> tuple[np.ndarray, list[str]]:
    """Body parts: `weights` (V, G) per vertex and vertex group; each
    triangle goes to the group with the largest summed weight over its three
    vertices (each vertex's weights normalised; the lower group index on a
    tie; triangles of no group to a face "(no group)"). Returns the face id
    of every triangle (0 .. F-1, in group order) and the faces' names."""
    sums = weights.sum(axis=1, keepdims=True)
    norm = np.divide(weights, sums, out=np.zeros_like(weights), where=sums > 0)
    per_tri = norm[triangles.astype(np.int64)].sum(axis=1)  # (F, G)
    best = np.argmax(per_tri, axis=1) if per_tri.shape[1] else np.zeros(len(triangles), dtype=np.int64)
    best = np.where(per_tri.max(axis=1, initial=0.0) > 0, best, len(groups))
    used = sorted(set(best.tolist()))
    ids = np.searchsorted(np.array(used), best).astype(np.uint32)
    names = [groups[g] if g < len(groups) else "(no group)" for g in used]
    return ids, names


def _vertex_weights(obj) -> tuple[np.ndarray, list[str]]:
    """(V, G) weights of the object's mesh vertices in its vertex groups."""
    groups = [g.name for g in obj.vertex_groups]
    w = np.zeros((len(obj.data.vertices), len(groups)))
    for v in obj.data.vertices:
        for g in v.groups:
            if g.group < len(groups):
                w[v.index, g.group] = g.weight
    return w, groups


def _deformed_frames(context, obj, frames: list[int], triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The object's evaluated mesh at every step frame in world space,
    relative to the ground centre of its bounds there: (T, V, 3) and the
    (T, 7) placements (that centre, no rotation). Its topology must not
    change from frame to frame."""
    scene = context.scene
    out = []
    placements = np.zeros((len(frames), 7))
    for t, frame in enumerate(frames):
        scene.frame_set(frame)
        ev = obj.evaluated_get(context.evaluated_depsgraph_get())
        m = _triangles(ev, obj.name)
        if m.triangles.shape != triangles.shape or np.any(m.triangles != triangles):
            raise SceneError(f'actor "{obj.name}" changes topology at frame {frame}: vp4d needs the same triangles at every step')
        world = _transform(m.vertices, ev.matrix_world)
        lo, hi = world.min(axis=0), world.max(axis=0)
        centre = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.0])
        placements[t] = (*centre, 0.0, 0.0, 0.0, 1.0)
        out.append(world - centre)
    return np.array(out), placements


def _drop_degenerate(m: MeshData) -> MeshData:
    """`m` without zero-area triangles (and face ids renumbered 0..n-1 in
    order, so a polygon that lost all its triangles leaves no gap)."""
    if len(m.triangles) == 0:
        return m
    p = m.vertices[m.triangles.astype(np.int64)]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    keep = area > MIN_TRIANGLE_AREA
    tris = m.triangles[keep]
    face_ids = None
    if m.face_ids is not None:
        _, face_ids = np.unique(m.face_ids[keep], return_inverse=True)
        face_ids = face_ids.astype(np.uint32)
    return MeshData(m.name, m.vertices, tris, face_ids)


def _transform(vertices: np.ndarray, matrix) -> np.ndarray:
    """(V, 3) points through a 4x4 Blender matrix."""
    m = np.array(matrix, dtype=np.float64)
    return vertices @ m[:3, :3].T + m[:3, 3]


def _camera_intrinsics(cam_obj, scene) -> conventions.Intrinsics:
    """The camera's pinhole in pixels at the scene's render resolution."""
    data = cam_obj.data
    if data.type != "PERSP":
        raise SceneError(f'camera "{cam_obj.name}" is {data.type.lower()}: vp4d drones are perspective (pinhole) cameras')
    r = scene.render
    width = round(r.resolution_x * r.resolution_percentage / 100)
    height = round(r.resolution_y * r.resolution_percentage / 100)
    if abs(r.pixel_aspect_x - r.pixel_aspect_y) > 1e-9:
        raise SceneError("the render's pixel aspect is not 1: vp4d cameras have square pixels")
    return conventions.intrinsics(
        data.lens, data.sensor_fit, data.sensor_width, data.sensor_height, width, height, data.shift_x, data.shift_y
    )


def _objects_by_role(view_layer) -> dict[str, list]:
    found: dict[str, list] = {r: [] for r in ROLES}
    for obj in view_layer.objects:
        role = role_of(obj)
        if role is None:
            continue
        if role in ("actor", "set") and obj.type != "MESH":
            raise SceneError(f'object "{obj.name}" is a {obj.type.lower()}, but {role}s must be mesh objects')
        if role == "drone" and obj.type != "CAMERA":
            raise SceneError(f'object "{obj.name}" is a {obj.type.lower()}, but drones must be camera objects')
        found[role].append(obj)
    for objs in found.values():
        objs.sort(key=lambda o: o.name)  # a stable drone order whatever the outliner's
    return found


def _instanced_set(depsgraph, warnings: list[str]) -> list[MeshData]:
    """The set's instanced meshes (collection instances, instancing by
    vertices, faces or geometry nodes), each at its instance's matrix.
    Instances count as set unless their object says otherwise with
    `vp4d_role`; actors and drones must be real objects."""
    meshes = []
    cache: dict[tuple[str, str], MeshData] = {}  # one evaluation per instanced mesh
    for inst in depsgraph.object_instances:
        if not inst.is_instance or inst.object.type != "MESH":
            continue
        original = inst.object.original
        role = original.get(ROLE_PROPERTY)
        if role is not None and str(role).lower() != "set":
            if str(role).lower() in ("actor", "drone"):
                msg = f'"{original.name}" is instanced: instances are set geometry, not {role}s (make it a real object)'
                if msg not in warnings:
                    warnings.append(msg)
            continue
        # One instancer can instance several meshes (geometry nodes): key
        # on the instanced mesh data too.
        key = (original.name, getattr(inst.object.data, "name", ""))
        local = cache.get(key)
        if local is None:
            local = cache[key] = _triangles(inst.object, original.name)
        m = _drop_degenerate(MeshData(original.name, _transform(local.vertices, inst.matrix_world.copy()), local.triangles))
        if len(m.triangles):
            meshes.append(m)
    return meshes


def read_scene(context, settings: Settings) -> SceneInput:
    """Reads the scene of `context` (its view layer's objects) at the step
    frames. Restores the current frame afterwards."""
    scene = context.scene
    view_layer = context.view_layer
    frames = step_frames(scene.frame_start, scene.frame_end, settings.frame_step)
    step_seconds = settings.frame_step * scene.render.fps_base / scene.render.fps
    objs = _objects_by_role(view_layer)
    if not objs["drone"]:
        raise SceneError(
            f'no drones: put camera objects in a collection named "{DRONES_COLLECTION}" '
            f'(or give them the custom property {ROLE_PROPERTY} = "drone")'
        )
    if not objs["actor"]:
        raise SceneError(
            f'no actors: put the filmed mesh objects in a collection named "{ACTORS_COLLECTION}" '
            f'(or give them the custom property {ROLE_PROPERTY} = "actor")'
        )
    warnings: list[str] = []
    frame_before = scene.frame_current, scene.frame_subframe
    try:
        scene.frame_set(frames[0])
        depsgraph = context.evaluated_depsgraph_get()

        set_meshes = []
        for obj in objs["set"]:
            ev = obj.evaluated_get(depsgraph)
            m = _triangles(ev, obj.name)
            m = _drop_degenerate(MeshData(obj.name, _transform(m.vertices, ev.matrix_world), m.triangles))
            if len(m.triangles):
                set_meshes.append(m)
            if obj.animation_data is not None and obj.animation_data.action is not None:
                warnings.append(f'set object "{obj.name}" is animated: the set is taken as it is at frame {frames[0]}')
        set_meshes += _instanced_set(depsgraph, warnings)

        actor_meshes = []
        deforming = []
        for obj in objs["actor"]:
            ev = obj.evaluated_get(depsgraph)
            _, _, scale = ev.matrix_world.decompose()
            m = _triangles(ev, obj.name)
            if deforms(obj):
                deforming.append((obj, m))
                continue
            m.vertices = m.vertices * np.array(scale, dtype=np.float64)
            m = _drop_degenerate(m)
            if len(m.triangles) == 0:
                raise SceneError(f'actor "{obj.name}" has no triangles with area')
            actor_meshes.append((obj, m, tuple(scale)))

        drones = []
        for obj in objs["drone"]:
            ev = obj.evaluated_get(depsgraph)
            x, y, z, yaw, pitch = conventions.pose_from_matrix(ev.matrix_world)
            if abs(conventions.roll_of_matrix(ev.matrix_world)) > 1e-3:
                warnings.append(f'camera "{obj.name}" is rolled: vp4d cameras are level, the roll is dropped')
            z = settings.altitude if settings.altitude > 0 else z
            drones.append(DroneData(obj.name, (x, y, z, yaw), pitch, _camera_intrinsics(obj, scene)))

        # Actors' placements at every step frame (frame_set evaluates
        # animation, drivers, constraints and parents).
        placements = {obj.name: np.empty((len(frames), 7)) for obj, _, _ in actor_meshes}
        for t, frame in enumerate(frames):
            scene.frame_set(frame)
            depsgraph = context.evaluated_depsgraph_get()
            for obj, _, scale0 in actor_meshes:
                loc, rot, scale = obj.evaluated_get(depsgraph).matrix_world.decompose()
                if max(abs(a - b) for a, b in zip(scale, scale0)) > 1e-6 * max(1.0, *map(abs, scale0)):
                    msg = f'actor "{obj.name}" changes scale: vp4d takes its scale at frame {frames[0]}'
                    if msg not in warnings:
                        warnings.append(msg)
                placements[obj.name][t] = (loc.x, loc.y, loc.z, rot.x, rot.y, rot.z, rot.w)
        actors = [ActorData(obj.name, m, placements[obj.name]) for obj, m, _ in actor_meshes]
        # Deforming actors: their evaluated mesh at every step frame, in
        # the parts of their vertex groups (the evaluated mesh of an
        # Armature modifier keeps the vertices of the object's own mesh).
        for obj, m in deforming:
            fr, place = _deformed_frames(context, obj, frames, m.triangles)
            if fr.shape[1] != len(obj.data.vertices):
                raise SceneError(f'actor "{obj.name}": its modifiers change the vertex count, so its vertex groups cannot name parts')
            w, groups = _vertex_weights(obj)
            p = fr[:, m.triangles.astype(np.int64)]
            area = 0.5 * np.linalg.norm(np.cross(p[..., 1, :] - p[..., 0, :], p[..., 2, :] - p[..., 0, :]), axis=-1)
            keep = (area > MIN_TRIANGLE_AREA).any(axis=0)
            if not keep.any():
                raise SceneError(f'actor "{obj.name}" has no triangles with area')
            ids, names = part_faces(w, m.triangles[keep], groups)
            mesh = MeshData(obj.name, fr[0], m.triangles[keep], ids)
            actors.append(ActorData(obj.name, mesh, place, frames=fr, face_names=names))
        for obj, _, _ in actor_meshes:
            if len(frames) > 1 and np.ptp(placements[obj.name], axis=0).max() == 0.0:
                ad = obj.animation_data
                muted = ad is not None and ad.action is None and ad.nla_tracks and all(t.mute for t in ad.nla_tracks)
                why = " (its animation is only in muted NLA tracks, as Blender's glTF importer leaves all but the first)" if muted else ""
                warnings.append(f'actor "{obj.name}" does not move over the frame range{why}')
    finally:
        scene.frame_set(frame_before[0], subframe=frame_before[1])
    return SceneInput(frames, step_seconds, set_meshes, actors, drones, warnings, scene.render.fps / scene.render.fps_base)


def ground_bounds(data: SceneInput) -> tuple[float, float, float, float]:
    """(xmin, ymin, xmax, ymax) of the set, the actors' paths (each as far as
    its mesh reaches) and the drones' starts."""
    xs: list[np.ndarray] = []
    ys: list[np.ndarray] = []
    for m in data.set_meshes:
        xs.append(m.vertices[:, 0])
        ys.append(m.vertices[:, 1])
    for a in data.actors:
        verts = a.frames.reshape(-1, 3) if a.frames is not None else a.mesh.vertices
        reach = float(np.max(np.linalg.norm(verts, axis=1)))
        xs.append(np.concatenate([a.placements[:, 0] - reach, a.placements[:, 0] + reach]))
        ys.append(np.concatenate([a.placements[:, 1] - reach, a.placements[:, 1] + reach]))
    xs.append(np.array([d.start[0] for d in data.drones]))
    ys.append(np.array([d.start[1] for d in data.drones]))
    x = np.concatenate(xs)
    y = np.concatenate(ys)
    return float(x.min()), float(y.min()), float(x.max()), float(y.max())


def height_map(data: SceneInput, settings: Settings) -> tuple[np.ndarray, tuple[float, float]]:
    """A flat zero height map over the ground bounds plus the margin, and
    its origin. The set's relief comes from its meshes, not from the map."""
    if settings.cell_size <= 0:
        raise SceneError(f"cell size must be positive (got {settings.cell_size})")
    if settings.margin < 0:
        raise SceneError(f"margin must not be negative (got {settings.margin})")
    x0, y0, x1, y1 = ground_bounds(data)
    g = settings.cell_size
    ox, oy = x0 - settings.margin, y0 - settings.margin
    # Drones fly between cell centres and start at the centre of the cell
    # their camera is in: shift the grid (by less than a cell) so that the
    # first drone's camera is a cell centre and its plan starts exactly there.
    sx, sy = data.drones[0].start[:2]
    ox -= (ox - (sx - g / 2)) % g
    oy -= (oy - (sy - g / 2)) % g
    nx = max(1, math.ceil((x1 + settings.margin - ox) / g))
    ny = max(1, math.ceil((y1 + settings.margin - oy) / g))
    if nx * ny > MAX_CELLS:
        raise SceneError(
            f"the ground spans {x1 - x0:.0f} x {y1 - y0:.0f} m: {nx} x {ny} cells of {g} m is too many; "
            f"raise the cell size, or give far or huge objects (a ground plane) {ROLE_PROPERTY} = \"ignore\""
        )
    return np.zeros((nx, ny), dtype=np.float64), (ox, oy)


def build_world(data: SceneInput, settings: Settings):
    """The vp4d world of the scene (raises vp4d.Error on what vp4d refuses,
    with vp4d's message)."""
    import vp4d

    heights, origin = height_map(data, settings)
    b = vp4d.WorldBuilder(heights, settings.cell_size, origin=origin, horizon=data.horizon, step=data.step_seconds)
    for m in data.set_meshes:
        b.add_mesh(m.vertices, m.triangles, name=m.name)
    for a in data.actors:
        if a.frames is not None:
            b.add_mesh_actor(
                None,
                a.mesh.triangles,
                placements=a.placements,
                face_ids=a.mesh.face_ids,
                name=a.name,
                frames=a.frames,
                face_names=a.face_names,
            )
        else:
            b.add_mesh_actor(a.mesh.vertices, a.mesh.triangles, placements=a.placements, face_ids=a.mesh.face_ids, name=a.name)
    for d in data.drones:
        i = d.intrinsics
        b.add_drone(
            start=d.start,
            focal_px=i.focal_px,
            width=i.width,
            height=i.height,
            tilt=math.pi / 2 - d.pitch,
            principal_point=i.principal_point,
            max_speed=settings.max_speed,
            max_yaw_rate=settings.max_yaw_rate,
            max_acceleration=settings.max_acceleration,
            safety_radius=settings.safety_radius,
        )
    return b.build()

