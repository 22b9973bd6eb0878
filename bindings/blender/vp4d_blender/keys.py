"""Writes a vp4d plan back into the Blender scene as keyframed cameras.

One camera object per drone ("vp4d <camera name>", a copy of the source
camera's data: sensor, clipping; its lens and shift set from the drone's
intrinsics, so that its field of view is the one vp4d planned with) in the
collection "vp4d plan", which is replaced on every run. `location` and
`rotation_euler` (XYZ) follow Blender's camera convention (see
`conventions`), keyed one of two ways:

- flyable (the default): the plan smoothed into the trajectory the drones
  can fly (`vp4d.smooth`: within their speed, acceleration and yaw-rate
  limits, re-timed where a limit binds, checked for clearance), keyed at
  every sample (one per frame, or more for low frame rates) with Bezier
  keys whose handles are a third of the interval away in frame and a third
  of the interval times the sample's velocity (yaw rate) away in value.
  Handles evenly spaced in frame make Blender's Bezier linear in time, so
  each F-curve between two keys is the cubic Hermite curve of the samples'
  positions and velocities, and the timeline plays what the drones fly, at
  subframes too;
- step poses: the plan's poses at the step frames with LINEAR
  interpolation, the straight moves between steps that the planner checked.

Frames and times map as the scene reader maps them: time t (seconds) is
frame `frame_start + t * fps / fps_base`. The yaw is unwrapped from key to
key so that interpolation turns the short way.

Custom properties: each planned camera has `vp4d_drone` (the drone index),
`vp4d_source` (the camera it was planned from), `vp4d_keying` ("flyable" or
"steps") and a keyed `vp4d_view_reward` (the step's view reward of the
whole plan: the objective is joint over the drones); the scene has the same
keyed `vp4d_view_reward`, `vp4d_mean_view_reward`, `vp4d_frames` (the step
frames), `vp4d_keying`, `vp4d_flight` (the smoothing's summary, flyable
only), `vp4d_report`, and the plan's JSON (schema vp4d-plan/1, native
conventions) is the text datablock "vp4d plan.json". Optionally each
drone's path is a poly curve "vp4d path <camera name>" through the flight's
samples (or its step positions).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from . import conventions
from .scene import OUTPUT_COLLECTION, SceneInput

PLAN_TEXT = "vp4d plan.json"
REWARD_PROPERTY = "vp4d_view_reward"


@dataclass
class Flight:
    """What the add-on keeps of a vp4d.Smoothed (plain data)."""

    samples: list[np.ndarray]  # per drone (N, 13): vp4d.SAMPLE_COLUMNS
    knot_times: np.ndarray  # (T,) when the drones pass their step poses, seconds
    sample_rate: float
    clear: bool
    violations: int
    first_violation: Optional[str]  # the earliest failed clearance check, in words
    duration: float
    plan_duration: float
    max_lag: float
    retimed_segments: int
    segments: int

    @classmethod
    def from_smoothed(cls, s, drone_names: Sequence[str] = ()) -> "Flight":
        """The flight of a `vp4d.Smoothed`; `drone_names` name the drones in
        the violation's text."""
        info = s.info

        def drone(i: int) -> str:
            return f'camera "{drone_names[i]}"' if i < len(drone_names) else f"drone {i}"

        first = None
        if s.violations:
            v = s.violations[0]
            what = {"drone": drone(v.other or 0), "actor": f"actor {v.other}"}.get(v.kind, f"the {v.kind}")
            first = f"{drone(v.drone)} at t = {v.time:.2f} s is {v.distance:.2f} m from {what} (needs {v.required:.2f} m)"
        return cls(
            [np.array(s.samples(d), dtype=np.float64) for d in range(info.drones)],
            np.array(s.knot_times, dtype=np.float64),
            float(info.sample_rate),
            bool(info.clear),
            int(info.violations),
            first,
            float(info.duration),
            float(info.plan_duration),
            float(info.max_lag),
            int(info.retimed_segments),
            int(info.segments),
        )

    def summary(self) -> str:
        """One line: duration, lag, re-timing, clearance."""
        safety = "clearance checks passed" if self.clear else f"UNSAFE: {self.violations} failed clearance checks"
        return (
            f"flyable trajectory {self.duration:.2f} s (plan {self.plan_duration:.2f} s), max lag {self.max_lag:.2f} s, "
            f"{self.retimed_segments} of {self.segments} segments re-timed, {safety}"
        )


@dataclass
class PlanResult:
    """What the add-on keeps of a vp4d.Plan (plain data, so that writing
    keys needs no vp4d and the Plan can be closed)."""

    planner: str
    trajectories: list[np.ndarray]  # per drone (T, 6): x, y, z, yaw, pitch, time
    view_rewards: np.ndarray  # (T,)
    mean_view_reward: float
    json_text: str
    flight: Optional[Flight] = None  # the flyable trajectory; None: key the step poses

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


# Fewest keys per second of a flight: between keys the F-curves are cubic,
# which follows the drones' acceleration changes to well under a millimetre
# at this rate (the error grows with the square of the key interval).
MIN_KEY_RATE = 24.0


def flight_sample_rate(frame_rate: float) -> float:
    """The rate to sample a flight at for keys: every frame (so the keys at
    whole frames are the samples themselves), or a whole number of keys per
    frame for frame rates under MIN_KEY_RATE; at most vp4d's 1000 Hz."""
    if frame_rate >= MIN_KEY_RATE:
        return min(frame_rate, 1000.0)
    return frame_rate * math.ceil(MIN_KEY_RATE / frame_rate)


def flight_keys(samples: np.ndarray, frame_start: float, frame_rate: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Bezier keys of a drone's (N, 13) samples: their frames (N,), and (N, 3)
    locations, location slopes per frame, XYZ Euler rotations and their
    slopes per frame. The yaw (unwrapped in the samples) is shifted by a
    whole number of turns so that the first key is in [-pi, pi); the pitch
    has no rate in the samples, so its slope is the samples' own
    (second-order differences; 0 for the fixed mount)."""
    t = samples[:, 0]
    frames = frame_start + t * frame_rate
    per_frame = 1.0 / frame_rate
    loc = samples[:, 1:4].copy()
    loc_slope = samples[:, 6:9] * per_frame
    yaw, pitch, yaw_rate = samples[:, 4], samples[:, 5], samples[:, 12]
    rx = conventions.HALF_PI - pitch
    rz = yaw - conventions.HALF_PI
    rz = rz + (conventions.wrap_angle(float(rz[0])) - rz[0])
    rot = np.stack([rx, np.zeros_like(rx), rz], axis=1)
    pitch_rate = np.gradient(pitch, t) if len(t) > 2 else np.zeros_like(pitch)
    rot_slope = np.stack([-pitch_rate, np.zeros_like(rx), yaw_rate], axis=1) * per_frame
    return frames, loc, loc_slope, rot, rot_slope


def _bezier(fc, frames: np.ndarray, values: np.ndarray, slopes: np.ndarray) -> None:
    """Replaces the keys of F-curve `fc` by Bezier keys at `frames` with
    `values` and FREE handles a third of the neighbouring interval away,
    along `slopes` (value per frame): between two keys the curve is then
    the cubic Hermite of their values and slopes, linear in frame."""
    n = len(frames)
    gaps = np.diff(frames)
    left = np.concatenate([gaps[:1], gaps]) / 3.0 if n > 1 else np.ones(1)
    right = np.concatenate([gaps, gaps[-1:]]) / 3.0 if n > 1 else np.ones(1)
    points = fc.keyframe_points
    if len(points) > n:
        for kp in reversed(list(points)[n:]):
            points.remove(kp, fast=True)
    points.add(n - len(points))
    co = np.stack([frames, values], axis=1)
    handle_left = np.stack([frames - left, values - slopes * left], axis=1)
    handle_right = np.stack([frames + right, values + slopes * right], axis=1)
    points.foreach_set("co", co.astype(np.float32).ravel())
    for kp in points:
        kp.interpolation = "BEZIER"
        kp.handle_left_type = kp.handle_right_type = "FREE"
    # After the types: a FREE handle is left where it is set.
    points.foreach_set("handle_left", handle_left.astype(np.float32).ravel())
    points.foreach_set("handle_right", handle_right.astype(np.float32).ravel())
    fc.update()


def _lens(cam_data, intr: conventions.Intrinsics) -> None:
    """Sets the camera's lens and shift from the drone's pinhole (its sensor
    fit and size kept), so that Blender frames what vp4d planned with."""
    cam_data.type = "PERSP"
    lens = conventions.lens_from_intrinsics(intr, cam_data.sensor_fit, cam_data.sensor_width, cam_data.sensor_height)
    cam_data.lens, cam_data.shift_x, cam_data.shift_y = lens


def write_plan(context, data: SceneInput, result: PlanResult, draw_paths: bool = True, report: Optional[str] = None) -> list:
    """Writes `result` into the scene (the flyable trajectory when
    `result.flight` is set, else the step poses); returns the new camera
    objects in drone order."""
    import bpy

    scene = context.scene
    flight = result.flight
    frame_rate = data.frame_rate or scene.render.fps / scene.render.fps_base
    remove_output(scene)
    coll = bpy.data.collections.new(OUTPUT_COLLECTION)
    scene.collection.children.link(coll)

    frames: Sequence[int] = data.frames
    cameras = []
    for d, (drone, traj) in enumerate(zip(data.drones, result.trajectories)):
        # The source camera's sensor and clipping (it may have gone while an
        # interactive plan ran: then a default camera); the lens and shift
        # come from the drone's intrinsics either way, so the camera frames
        # what vp4d planned with.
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
        obj["vp4d_keying"] = "steps" if flight is None else "flyable"
        _lens(cam_data, drone.intrinsics)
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
        if flight is not None:
            # The step keys made the F-curves (in the object's action slot,
            # whichever Blender's action layout); the flight replaces their keys.
            path_points = flight.samples[d][:, 1:4]
            f, floc, floc_slope, frot, frot_slope = flight_keys(flight.samples[d], frames[0], frame_rate)
            curves = {(fc.data_path, fc.array_index): fc for fc in fcurves_of(obj)}
            for i in range(3):
                _bezier(curves[("location", i)], f, floc[:, i], floc_slope[:, i])
                _bezier(curves[("rotation_euler", i)], f, frot[:, i], frot_slope[:, i])
        else:
            path_points = loc
        if obj.animation_data and obj.animation_data.action:
            obj.animation_data.action.name = f"vp4d {drone.name}"
        cameras.append(obj)

        if draw_paths:
            curve = bpy.data.curves.new(f"vp4d path {drone.name}", "CURVE")
            curve.dimensions = "3D"
            curve.bevel_depth = 0.08
            spline = curve.splines.new("POLY")
            spline.points.add(len(path_points) - 1)
            co = np.concatenate([path_points, np.ones((len(path_points), 1))], axis=1)
            spline.points.foreach_set("co", co.astype(np.float32).ravel())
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
    scene["vp4d_keying"] = "steps" if flight is None else "flyable"
    if flight is not None:
        scene["vp4d_flight"] = flight.summary()
    elif "vp4d_flight" in scene:
        del scene["vp4d_flight"]
    if report is not None:
        scene["vp4d_report"] = report

    text = bpy.data.texts.get(PLAN_TEXT) or bpy.data.texts.new(PLAN_TEXT)
    text.clear()
    text.write(result.json_text)
    # Re-evaluate at the current frame so the new cameras show their pose.
    scene.frame_set(scene.frame_current)
    return cameras
