"""Writes a vp4d plan back into the Blender scene as keyframed cameras.

One camera object per drone ("vp4d <camera name>", a copy of the source
camera's data: lens, sensor, clipping) in the collection "vp4d plan", which
is replaced on every run. Each is keyed at every step frame: `location` and
`rotation_euler` (XYZ) from the plan's pose with Blender's camera convention
(see `conventions`), with LINEAR interpolation, so that the keyed frames are
exactly the plan's poses and the camera flies the straight moves between
steps that vp4d planned and checked for collisions. The yaw is unwrapped
from key to key so that interpolation turns the short way.

Custom properties: each planned camera has `vp4d_drone` (the drone index),
`vp4d_source` (the camera it was planned from) and a keyed
`vp4d_view_reward` (the step's view reward of the whole plan: the
objective is joint over the drones); the scene has the same keyed
`vp4d_view_reward`, `vp4d_mean_view_reward`, `vp4d_frames` (the step frames),
`vp4d_report`, and the plan's JSON (schema vp4d-plan/1, native conventions)
is the text datablock "vp4d plan.json". Optionally each drone's path is a
poly curve "vp4d path <camera name>" through its step positions.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from . import conventions
from .scene import OUTPUT_COLLECTION, SceneInput

PLAN_TEXT = "vp4d plan.json"
REWARD_PROPERTY = "vp4d_view_reward"


@dataclass
class PlanResult:
    """What the add-on keeps of a vp4d.Plan (plain data, so that writing
    keys needs no vp4d and the Plan can be closed)."""

    planner: str
    trajectories: list[np.ndarray]  # per drone (T, 6): x, y, z, yaw, pitch, time
    view_rewards: np.ndarray  # (T,)
    mean_view_reward: float
    json_text: str

    @classmethod
    def from_plan(cls, plan, planner: str) -> "PlanResult":
        return cls(
            planner,
            [np.array(t, dtype=np.float64) for t in plan.trajectories],
            np.array(plan.view_rewards, dtype=np.float64),
            float(plan.summary.mean_view_reward),
            plan.to_json(),
        )


def fcurves_of(id_data) -> list:
    """The F-curves animating `id_data` (an object, a scene), on Blender
    4.2-4.3 (`Action.fcurves`) and 4.4+ (layered actions: the channelbag of
    the datablock's action slot; Blender 5.0 has only these)."""
    ad = id_data.animation_data
    if ad is None or ad.action is None:
        return []
    action = ad.action
    slot = getattr(ad, "action_slot", None)
    if slot is not None:
        try:
            from bpy_extras import anim_utils

            bag = anim_utils.action_get_channelbag_for_slot(action, slot)
            return list(bag.fcurves) if bag is not None else []
        except (ImportError, AttributeError):
            pass
    return list(getattr(action, "fcurves", []))


def set_interpolation(id_data, interpolation: str, data_path_prefix: str = "") -> None:
    """Sets every key of `id_data`'s F-curves whose data path starts with
    `data_path_prefix` to `interpolation` ('LINEAR', 'CONSTANT', ...)."""
    for fc in fcurves_of(id_data):
        if fc.data_path.startswith(data_path_prefix):
            for kp in fc.keyframe_points:
                kp.interpolation = interpolation
            fc.update()


def remove_output(scene) -> None:
    """Removes the previous run's collection, its objects and what only they
    used (camera data, curves, actions)."""
    import bpy

    coll = bpy.data.collections.get(OUTPUT_COLLECTION)
    if coll is None:
        return
    for obj in list(coll.all_objects):
        data = obj.data
        action = obj.animation_data.action if obj.animation_data else None
        bpy.data.objects.remove(obj)
        if data is not None and data.users == 0:
            if isinstance(data, bpy.types.Camera):
                bpy.data.cameras.remove(data)
            elif isinstance(data, bpy.types.Curve):
                bpy.data.curves.remove(data)
        if action is not None and action.users == 0:
            bpy.data.actions.remove(action)
    bpy.data.collections.remove(coll)


def _key(id_data, path: str, frame: int) -> None:
    id_data.keyframe_insert(path, frame=frame)


def camera_keys(trajectory: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(T, 3) locations and (T, 3) XYZ Euler rotations of a (T, 6)
    trajectory, the yaw unwrapped from step to step."""
    loc = trajectory[:, 0:3].copy()
    rot = np.empty((len(trajectory), 3))
    previous = None
    for t, pose in enumerate(trajectory):
        rx, ry, rz = conventions.euler_from_pose(float(pose[3]), float(pose[4]))
        # The first key in [-pi, pi), every later one the short way round.
        rz = conventions.wrap_angle(rz) if previous is None else conventions.unwrap_near(rz, previous)
        rot[t] = (rx, ry, rz)
        previous = rz
    return loc, rot


def write_plan(context, data: SceneInput, result: PlanResult, draw_paths: bool = True, report: Optional[str] = None) -> list:
    """Writes `result` into the scene; returns the new camera objects in
    drone order."""
    import bpy

    scene = context.scene
    remove_output(scene)
    coll = bpy.data.collections.new(OUTPUT_COLLECTION)
    scene.collection.children.link(coll)

    frames: Sequence[int] = data.frames
    cameras = []
    for d, (drone, traj) in enumerate(zip(data.drones, result.trajectories)):
        # The source camera's lens and sensor (it may have gone while an
        # interactive plan ran: then a default camera, which only affects the
        # viewport's frame, not the plan).
        source = bpy.data.objects.get(drone.name)
        if source is not None and source.type == "CAMERA":
            cam_data = source.data.copy()
            cam_data.name = f"vp4d {drone.name}"
        else:
            cam_data = bpy.data.cameras.new(f"vp4d {drone.name}")
        obj = bpy.data.objects.new(f"vp4d {drone.name}", cam_data)
        coll.objects.link(obj)
        obj.rotation_mode = "XYZ"
        obj["vp4d_drone"] = d
        obj["vp4d_source"] = drone.name
        loc, rot = camera_keys(traj)
        for t, frame in enumerate(frames):
            obj.location = loc[t]
            obj.rotation_euler = rot[t]
            obj[REWARD_PROPERTY] = float(result.view_rewards[t])
            _key(obj, "location", frame)
            _key(obj, "rotation_euler", frame)
            _key(obj, f'["{REWARD_PROPERTY}"]', frame)
        set_interpolation(obj, "LINEAR")
        # The reward is a per-step figure: hold it until the next step.
        set_interpolation(obj, "CONSTANT", f'["{REWARD_PROPERTY}"]')
        if obj.animation_data and obj.animation_data.action:
            obj.animation_data.action.name = f"vp4d {drone.name}"
        cameras.append(obj)

        if draw_paths:
            curve = bpy.data.curves.new(f"vp4d path {drone.name}", "CURVE")
            curve.dimensions = "3D"
            curve.bevel_depth = 0.08
            spline = curve.splines.new("POLY")
            spline.points.add(len(frames) - 1)
            for t in range(len(frames)):
                spline.points[t].co = (*loc[t], 1.0)
            path = bpy.data.objects.new(f"vp4d path {drone.name}", curve)
            path["vp4d_role"] = "ignore"
            coll.objects.link(path)

    for t, frame in enumerate(frames):
        scene[REWARD_PROPERTY] = float(result.view_rewards[t])
        _key(scene, f'["{REWARD_PROPERTY}"]', frame)
    set_interpolation(scene, "CONSTANT", f'["{REWARD_PROPERTY}"]')
    scene["vp4d_mean_view_reward"] = result.mean_view_reward
    scene["vp4d_frames"] = list(frames)
    scene["vp4d_planner"] = result.planner
    if report is not None:
        scene["vp4d_report"] = report

    text = bpy.data.texts.get(PLAN_TEXT) or bpy.data.texts.new(PLAN_TEXT)
    text.clear()
    text.write(result.json_text)
    # Re-evaluate at the current frame so the new cameras show their pose.
    scene.frame_set(scene.frame_current)
    return cameras
