"""Headless test of the vp4d Blender add-on in a real Blender (PyPI's `bpy`
5.0.1), run by tests/blender_addon.rs:

    python tests/blender/addon_test.py WHEEL WORK_DIR

Steps, each timed:
1. build the extension zip around WHEEL (bindings/blender/build_extension.py,
   dependency wheels fetched with pip, or `--deps` from VP4D_BLENDER_DEPS);
2. install it the way a user does (Blender's "Install from Disk",
   `extensions.package_install_files`, into a throwaway user resources
   folder) and enable it: Blender itself installs the bundled wheels, and
   `vp4d` must then be imported from the extension's site-packages;
3. build a scene with bpy: a ground plane and box buildings (one made of
   two by an Array modifier, one a collection instance), an animated actor
   "Walker" in "Actors", two
   cameras in "Drones" (one with AUTO, one with VERTICAL sensor fit);
4. run the operator "Plan drone cameras" (background mode: synchronous),
   keying the step poses;
5. check the output: the "vp4d plan" collection, names, custom properties,
   the report, the plan JSON; each camera's F-curves (through Blender 5's
   channelbags) and its world matrix at every step frame equal the plan's
   trajectory within 1e-6 after the axis conversion (done here
   independently of the add-on); the intrinsics vp4d planned with equal
   Blender's own camera frame (`Camera.view_frame`), and so do the drones
   the world gives back (`World.drone`), with the settings' limits (the
   acceleration limit too); the set's triangle count is the evaluated
   (modifier-applied) one;
5c. run it with the default keys, the flyable trajectory: the report gives
   the smoothing's duration, lag and clearance; every location and rotation
   F-curve has a Bezier key per frame of the flight with FREE handles; at
   10 instants between every two steps (fractional frames, set with
   `frame_set(frame, subframe=...)`) each camera's world matrix is the
   trajectory of an independent `Plan.smooth` at 240 Hz (those instants are
   its samples) within 0.1 mm and 0.01 degree, level; at the knot times it
   is the plan's step pose; once more with a drone turned away that turns
   140 degrees (the yaw keys); the keyed cameras' fields of view are the
   drones' within 0.01 degree, also for cameras the add-on makes without a
   source camera (the lens from the intrinsics), and the lens mapping
   inverts the scene reader's for every sensor fit; a flight that fails its
   clearance check is summarised as UNSAFE, its first failure in words;
6. render every planned camera through vp4d's own `Coverage.query` at the
   pose read back from its keys: it sees the actor at every step;
7. a second run replaces the collection; a scene without drones, and one
   with a drone starting at a wall (vp4d's own message, naming the camera), are refused with a
   clear error; a cancelled progress callback (what Esc does) stops the
   plan.

Exit status 0 when everything holds; an AssertionError says what did not.
"""

from __future__ import annotations

import importlib
import json
import math
import os
import re
import subprocess
import sys
import time
import types
from pathlib import Path

import numpy as np

WHEEL = Path(sys.argv[1]).resolve()
WORK = Path(sys.argv[2]).resolve()
REPO = Path(__file__).resolve().parents[2]
RESOURCES = WORK / "blender-user"
# Blender reads its user folders when `bpy` is imported: set them first, so
# that the extension is installed into a throwaway folder.
os.environ["BLENDER_USER_RESOURCES"] = str(RESOURCES)

TOL = 1e-6
FPS, FRAME_START, FRAME_END, FRAME_STEP = 24, 1, 97, 12
T0 = time.perf_counter()
_last = [T0]


def step(name: str) -> None:
    """Prints the time the previous step took, as the Rust test shows it."""
    now = time.perf_counter()
    print(f"[addon test] {name}: {now - _last[0]:.2f} s (total {now - T0:.2f} s)", flush=True)
    _last[0] = now


# ----------------------------------------------------------------- 1. build

sys.path.insert(0, str(REPO / "bindings/blender"))
import build_extension  # noqa: E402

deps = os.environ.get("VP4D_BLENDER_DEPS", "fetch")
archive = build_extension.build(WHEEL, WORK / "ext", deps)
assert archive.is_file(), archive
step(f"built {archive.name}")

# --------------------------------------------------------------- 2. install

import bpy  # noqa: E402
from bpy_shapes import box_mesh  # noqa: E402  (beside this script)

# Blender's own extension tool finds the zip and its manifest valid.
blender_ext = Path(bpy.utils.system_resource("SCRIPTS")) / "addons_core/bl_pkg/cli/blender_ext.py"
validated = subprocess.run([sys.executable, str(blender_ext), "validate", str(archive)], capture_output=True, text=True)
assert validated.returncode == 0, validated.stdout + validated.stderr

bpy.ops.wm.read_factory_settings(use_empty=True)
result = bpy.ops.extensions.package_install_files(filepath=str(archive), repo="user_default", enable_on_install=True)
assert result == {"FINISHED"}, result
ADDON = "bl_ext.user_default.vp4d"
assert ADDON in bpy.context.preferences.addons, list(bpy.context.preferences.addons.keys())
addon = importlib.import_module(ADDON)
conventions = importlib.import_module(ADDON + ".conventions")
keys_mod = importlib.import_module(ADDON + ".keys")
scene_mod = importlib.import_module(ADDON + ".scene")
import vp4d  # noqa: E402

site = RESOURCES / "extensions" / ".local"
assert Path(vp4d.__file__).resolve().is_relative_to(site.resolve()), f"vp4d from {vp4d.__file__}, not the extension's {site}"
# cffi and pycparser came with it (a real Blender's Python has no cffi; this
# test's Python may, which is why their files are checked, not the import).
packages = next(site.glob("lib/python3.*/site-packages"))
assert list(packages.glob("_cffi_backend*")) and (packages / "cffi").is_dir() and (packages / "pycparser").is_dir(), sorted(
    p.name for p in packages.iterdir()
)
bpy.ops.vp4d.plan_drone_cameras.get_rna_type()  # registered (KeyError otherwise)
op_props = bpy.ops.vp4d.plan_drone_cameras.get_rna_type().properties
for name in ("planner", "frame_step", "altitude", "max_speed", "max_yaw_rate", "max_acceleration", "safety_radius", "cell_size", "margin"):
    assert name in op_props, name
# Every planner the operator offers is one the package knows.
offered = [item.identifier for item in op_props["planner"].enum_items]
assert offered and set(offered) <= set(vp4d.PLANNERS), (offered, vp4d.PLANNERS)
# The sidebar panel: tab "vp4d", drawing the scene's settings and the button
# (drawn here into a stand-in layout: background mode has no regions).
panel = bpy.types.VIEW3D_PT_vp4d
assert (panel.bl_space_type, panel.bl_region_type, panel.bl_category) == ("VIEW_3D", "UI", "vp4d")


class _Layout:
    use_property_split = False

    def __init__(self):
        self.props, self.operators, self.labels = [], [], []

    def prop(self, data, name):
        assert hasattr(data, name), name
        self.props.append(name)

    def operator(self, idname, **_):
        self.operators.append(idname)
        return types.SimpleNamespace()

    def label(self, text=""):
        self.labels.append(text)


layout = _Layout()
panel.draw(types.SimpleNamespace(layout=layout), bpy.context)
assert layout.operators == ["vp4d.plan_drone_cameras"] and "planner" in layout.props, (layout.operators, layout.props)
step(f"installed and enabled {ADDON} (vp4d {vp4d.__version__} from the bundled wheel; operator and panel registered)")

# ----------------------------------------------------------------- 3. scene


def box(name: str, lo, hi, location=(0.0, 0.0, 0.0), collection=None):
    """A box mesh object, faces wound outward, origin at `location`."""
    obj = bpy.data.objects.new(name, box_mesh(name, lo, hi))
    obj.location = location
    (collection or bpy.context.scene.collection).objects.link(obj)
    return obj


def camera(name: str, location, yaw: float, tilt: float, collection, **data):
    cam = bpy.data.cameras.new(name)
    for k, v in data.items():
        setattr(cam, k, v)
    obj = bpy.data.objects.new(name, cam)
    obj.location = location
    # Blender looks along local -Z: tilt about x from straight down, then turn.
    obj.rotation_euler = (tilt, 0.0, yaw - math.pi / 2)
    collection.objects.link(obj)
    return obj


scene = bpy.context.scene
scene.render.fps, scene.render.fps_base = FPS, 1.0
scene.frame_start, scene.frame_end = FRAME_START, FRAME_END
scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 1600, 1200, 50

ground = bpy.data.objects.new("Ground", bpy.data.meshes.new("Ground"))
ground.data.from_pydata([(-25, -20, 0), (25, -20, 0), (25, 20, 0), (-25, 20, 0)], [], [(0, 1, 2, 3)])
scene.collection.objects.link(ground)
# Buildings north and south of the walker's street, and one in the far corner
# made of two boxes by an Array modifier (the set is read with modifiers applied).
box("Building.N", (-3, -2, 0), (3, 2, 9), location=(0, 11, 0))
box("Building.S", (-4, -2, 0), (4, 2, 7), location=(2, -11, 0))
arrayed = box("Building.Array", (-1.5, -1.5, 0), (1.5, 1.5, 6), location=(-18, 13, 0))
mod = arrayed.modifiers.new("Array", "ARRAY")
mod.count, mod.relative_offset_displace = 2, (1.5, 0.0, 0.0)

# A kiosk as a collection instance (an empty instancing a collection that is
# not in the scene): instanced meshes are set geometry too.
props = bpy.data.collections.new("Props")
box("Kiosk", (-1, -1, 0), (1, 1, 3), collection=props)
kiosk = bpy.data.objects.new("Kiosk.instance", None)
kiosk.instance_type, kiosk.instance_collection = "COLLECTION", props
kiosk.location = (10.0, -16.0, 0.0)
scene.collection.objects.link(kiosk)

actors = bpy.data.collections.new("Actors")
scene.collection.children.link(actors)
walker = box("Walker", (-0.3, -0.25, 0), (0.3, 0.25, 1.5), collection=actors)
walker.scale = (1.0, 1.0, 1.2)  # 1.8 m tall: the scale is baked into the actor's mesh
walker.location, walker.rotation_euler = (-6.0, -1.0, 0.0), (0.0, 0.0, 0.0)
walker.keyframe_insert("location", frame=FRAME_START)
walker.keyframe_insert("rotation_euler", frame=FRAME_START)
walker.location, walker.rotation_euler = (6.0, 1.0, 0.0), (0.0, 0.0, 0.4)
walker.keyframe_insert("location", frame=FRAME_END)
walker.keyframe_insert("rotation_euler", frame=FRAME_END)

drones = bpy.data.collections.new("Drones")
scene.collection.children.link(drones)
cam_a = camera("Cam.A", (-14.0, -4.0, 4.0), yaw=math.radians(15), tilt=math.radians(75), collection=drones, lens=24.0, sensor_width=36.0)
cam_b = camera(
    "Cam.B", (14.0, 4.0, 5.0), yaw=math.radians(195), tilt=math.radians(70), collection=drones,
    lens=20.0, sensor_fit="VERTICAL", sensor_height=24.0, shift_x=0.04, shift_y=-0.03,
)
scene.frame_set(FRAME_START)
step("built the scene (ground, 4 buildings, actor Walker, cameras Cam.A and Cam.B)")

# ------------------------------------------------------------ 4. operator

t_plan = time.perf_counter()
# First the step poses (the keys that are exactly the plan); the flyable
# trajectory, the default, is checked in 5c.
result = bpy.ops.vp4d.plan_drone_cameras(planner="sequential", frame_step=FRAME_STEP, keying="STEPS")
assert result == {"FINISHED"}, result
step("ran the operator Plan drone cameras (sequential, step poses)")

# ---------------------------------------------------------------- 5. checks

frames = list(range(FRAME_START, FRAME_END + 1, FRAME_STEP))
T = len(frames)
coll = bpy.data.collections.get("vp4d plan")
assert coll is not None and coll.name in scene.collection.children, "collection 'vp4d plan'"
planned = {o.name: o for o in coll.objects if o.type == "CAMERA"}
assert sorted(planned) == ["vp4d Cam.A", "vp4d Cam.B"], sorted(planned)
text = bpy.data.texts.get("vp4d plan.json")
assert text is not None, "text datablock 'vp4d plan.json'"
plan_json = json.loads(text.as_string())
trajs = plan_json["trajectories"]
assert len(trajs) == 2 and all(len(t["poses"]) == T for t in trajs), [len(t["poses"]) for t in trajs]
rewards = plan_json["view_reward_per_step"]
report = scene.get("vp4d_report", "")
m = re.fullmatch(r"vp4d: planned 2 drones over (\d+) steps, mean view reward ([0-9.]+)", report)
assert m and int(m.group(1)) == T, report
assert abs(float(m.group(2)) - plan_json["mean_view_reward"]) < 0.051, (report, plan_json["mean_view_reward"])
assert abs(scene["vp4d_mean_view_reward"] - plan_json["mean_view_reward"]) < 1e-9
assert list(scene["vp4d_frames"]) == frames
print(report)


def fcurves(obj) -> dict:
    """{(data_path, index): FCurve} of the object's action, through Blender
    5's layered actions (the channelbag of the object's slot)."""
    from bpy_extras import anim_utils

    ad = obj.animation_data
    bag = anim_utils.action_get_channelbag_for_slot(ad.action, ad.action_slot)
    return {(fc.data_path, fc.array_index): fc for fc in bag.fcurves}


def pose_of_matrix(mw):
    """vp4d (x, y, z, yaw, pitch) of a Blender camera matrix: it looks along
    its local -Z, so the view direction is minus the third column."""
    d = [-mw[0][2], -mw[1][2], -mw[2][2]]
    n = math.sqrt(sum(c * c for c in d))
    return (mw[0][3], mw[1][3], mw[2][3], math.atan2(d[1], d[0]), math.asin(-d[2] / n))


def angle_diff(a: float, b: float) -> float:
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


sources = {"vp4d Cam.A": cam_a, "vp4d Cam.B": cam_b}
worst = 0.0
keyed_poses = {}
for d, name in enumerate(["vp4d Cam.A", "vp4d Cam.B"]):
    obj = planned[name]
    assert obj["vp4d_drone"] == d and obj["vp4d_source"] == name[5:], (obj["vp4d_drone"], obj["vp4d_source"])
    src = sources[name].data
    assert (obj.data.lens, obj.data.sensor_fit) == (src.lens, src.sensor_fit) and obj.data != src
    fc = fcurves(obj)
    for path in ("location", "rotation_euler"):
        for i in range(3):
            curve = fc[(path, i)]
            assert [k.co[0] for k in curve.keyframe_points] == frames, (name, path, i)
            assert all(k.interpolation == "LINEAR" for k in curve.keyframe_points), (name, path, i)
    reward_curve = fc[('["vp4d_view_reward"]', 0)]
    keyed_rewards = [k.co[1] for k in reward_curve.keyframe_points]
    # Keys are single precision: equal to the plan's reward to float32's 1e-7.
    assert len(keyed_rewards) == T and all(abs(k - r) <= 1e-6 * max(1.0, abs(r)) for k, r in zip(keyed_rewards, rewards)), name
    # The lattice is laid so that the first drone starts exactly at its camera
    # (the test's cameras all sit at whole metres, so both do).
    start = sources[name].matrix_world.translation
    p0 = trajs[d]["poses"][0]
    assert max(abs(p0["x"] - start.x), abs(p0["y"] - start.y), abs(p0["z"] - start.z)) < 1e-6, (name, p0, start)
    keyed_poses[d] = []
    for t, frame in enumerate(frames):
        p = trajs[d]["poses"][t]
        assert p["t"] == t
        # The F-curves at the key frames: location is the plan's, rotation
        # (pi/2 - pitch, 0, yaw - pi/2).
        loc = [fc[("location", i)].evaluate(frame) for i in range(3)]
        rot = [fc[("rotation_euler", i)].evaluate(frame) for i in range(3)]
        errs = [abs(loc[0] - p["x"]), abs(loc[1] - p["y"]), abs(loc[2] - p["z"])]
        errs += [abs(rot[0] - (math.pi / 2 - p["pitch"])), abs(rot[1]), angle_diff(rot[2], p["yaw"] - math.pi / 2)]
        # The evaluated world matrix at that frame says the same.
        scene.frame_set(frame)
        x, y, z, yaw, pitch = pose_of_matrix(obj.matrix_world)
        errs += [abs(x - p["x"]), abs(y - p["y"]), abs(z - p["z"]), angle_diff(yaw, p["yaw"]), abs(pitch - p["pitch"])]
        worst = max(worst, *errs)
        assert max(errs) <= TOL, (name, frame, errs, p)
        keyed_poses[d].append((x, y, z, yaw, pitch))
step(f"keys and world matrices of {2 * T} poses equal the plan (largest difference {worst:.2e})")

# The intrinsics vp4d planned with are Blender's own camera frame: at the
# frame's depth, its width spans the image's width in pixels.
width, height = 800, 600
blender_cameras = []
for d, src in enumerate([cam_a, cam_b]):
    tr, br, bl, tl = src.data.view_frame(scene=scene)
    focal = width * -tr.z / (tr.x - tl.x)
    assert abs(focal - height * -tr.z / (tl.y - bl.y)) < 1e-3 * focal, "square pixels"
    cam_json = trajs[d]["camera"]
    assert (cam_json["width"], cam_json["height"]) == (width, height), cam_json
    assert abs(cam_json["focal"] - focal) <= 1e-5 * focal, (src.name, cam_json["focal"], focal)
    # The principal point (pixels from the top-left) where the optical axis
    # meets the frame: the lens shift moves it.
    cx, cy = width * -tl.x / (tr.x - tl.x), height * tl.y / (tl.y - bl.y)
    pp = cam_json.get("principal_point", [width / 2, height / 2])
    assert abs(pp[0] - cx) < 1e-3 and abs(pp[1] - cy) < 1e-3, (src.name, pp, (cx, cy))
    blender_cameras.append((focal, cx, cy))
    # The mount tilt is the camera's start pitch.
    start_pitch = pose_of_matrix(src.matrix_world)[4]
    assert all(abs(p[4] - start_pitch) < TOL for p in keyed_poses[d]), (src.name, start_pitch)

# The world the add-on builds from this scene: the set's triangles are the
# evaluated ones (ground 2, two boxes 12 each, the arrayed box 24, the
# instanced kiosk 12).
settings = scene_mod.Settings(frame_step=FRAME_STEP)
data = scene_mod.read_scene(bpy.context, settings)
world = scene_mod.build_world(data, settings)
info = world.info
assert (info.actors, info.drones, info.steps, info.set_triangles) == (1, 2, T, 2 + 12 + 12 + 24 + 12), info
assert abs(info.step_seconds - FRAME_STEP / FPS) < 1e-12, info.step_seconds
# Its drones, as vp4d gives them back: Blender's camera frames and the
# settings' limits (the acceleration limit's default 3 m/s^2 included).
for d, (focal, cx, cy) in enumerate(blender_cameras):
    desc = world.drone(d)
    assert (desc.width, desc.height) == (width, height) and abs(desc.focal_px - focal) <= 1e-5 * focal, desc
    assert abs(desc.principal_point[0] - cx) < 1e-3 and abs(desc.principal_point[1] - cy) < 1e-3, desc
    limits = (desc.max_speed, desc.max_yaw_rate, desc.max_acceleration, desc.safety_radius)
    assert limits == (settings.max_speed, settings.max_yaw_rate, 3.0, settings.safety_radius), desc
slow = scene_mod.Settings(frame_step=FRAME_STEP, max_acceleration=1.5)
with scene_mod.build_world(data, slow) as slow_world:
    assert [slow_world.drone(d).max_acceleration for d in range(2)] == [1.5, 1.5]
# An independent plan of the same world is the same plan.
with vp4d.plan(world, planner="sequential", render_scale=settings.render_scale) as again:
    for d in range(2):
        for t in range(T):
            p = trajs[d]["poses"][t]
            assert max(abs(a - b) for a, b in zip(again.trajectories[d][t][:5], [p[k] for k in ("x", "y", "z", "yaw", "pitch")])) < 1e-9
step("intrinsics, set triangles and a re-plan agree")

# ------------------------------------- 5c. the flyable trajectory (default)

# The oracle: the add-on's plan (equal to an independent plan of the
# scene's world) smoothed by vp4d at 240 Hz, with the add-on's options (the
# drones' own limits). The instants checked are 10 per step interval,
# (j - 0.5) / 10 of the way, over the whole flight: multiples of 1/40 s, so
# 240 Hz samples, and fractional frames (at 24 fps) between the add-on's
# keys. Where the flight is smooth, the Bezier keys are its cubic Hermite
# curve between frames, within float32 rounding and the cubic's error of
# micrometres; linear keys at every frame would be 0.6 mm off in this
# scene, flat handles 1.3 mm: the bound is 0.1 mm (the issue asks 1 mm).
ORACLE_RATE = 240.0
STEP_SECONDS = FRAME_STEP / FPS
REPORT_RE = (
    r"vp4d: planned 2 drones over (\d+) steps, mean view reward ([0-9.]+); flyable trajectory ([0-9.]+) s \(plan ([0-9.]+) s\), "
    r"max lag ([0-9.]+) s, (\d+) of (\d+) segments re-timed, clearance checks passed"
)


def check_flight(planner: str, scene_world, **limits):
    """Runs the operator with `planner` (default keys: flyable) and checks
    the keyed cameras against the oracle, smoothed on `scene_world` (the
    world of the scene as it is); returns the plan, the oracle smoothing
    and the largest yaw turn of a drone. `limits` go to the operator (and
    must be those of `scene_world`)."""
    result = bpy.ops.vp4d.plan_drone_cameras(planner=planner, frame_step=FRAME_STEP, **limits)
    assert result == {"FINISHED"}, result
    keyed_plan = json.loads(bpy.data.texts["vp4d plan.json"].as_string())["trajectories"]
    own = vp4d.plan(scene_world, planner=planner, render_scale=settings.render_scale)
    assert json.loads(own.to_json())["trajectories"] == keyed_plan, "an independent plan is the add-on's"
    oracle = own.smooth(scene_world, sample_rate=ORACLE_RATE, allow_violations=True)
    info = oracle.info
    report = scene["vp4d_report"]
    m = re.fullmatch(REPORT_RE, report)
    assert m and int(m.group(1)) == T and info.clear, (report, info)
    assert abs(float(m.group(3)) - info.duration) < 0.0051 and abs(float(m.group(5)) - info.max_lag) < 0.0051, (report, info)
    assert (int(m.group(6)), int(m.group(7))) == (info.retimed_segments, info.segments), (report, info)
    assert scene["vp4d_keying"] == "flyable" and scene["vp4d_flight"] in report
    print(report)
    planned = {o.name: o for o in bpy.data.collections["vp4d plan"].objects if o.type == "CAMERA"}
    worst_mm, worst_deg, worst_knot_mm, instants, turn = 0.0, 0.0, 0.0, 0, 0.0
    for d, name in enumerate(["vp4d Cam.A", "vp4d Cam.B"]):
        obj = planned[name]
        assert obj["vp4d_keying"] == "flyable"
        fc = fcurves(obj)
        for path in ("location", "rotation_euler"):
            for i in range(3):
                points = fc[(path, i)].keyframe_points
                # A key per frame over the whole flight (24 fps, 24 Hz keys).
                assert len(points) == math.ceil(info.duration * FPS - 1e-9) + 1, (name, path, len(points), info.duration)
                assert all(k.interpolation == "BEZIER" and k.handle_left_type == k.handle_right_type == "FREE" for k in points)
        samples = oracle.samples(d)
        for k in range(math.ceil(info.duration / STEP_SECONDS - 1e-9)):
            for j in range(1, 11):
                index = round((k + (j - 0.5) / 10) * STEP_SECONDS * ORACLE_RATE)
                if index >= len(samples) - 1:
                    continue  # past the flight's end (its last sample may come early)
                t, x, y, z, yaw, pitch = samples[index][:6]
                assert abs(t - index / ORACLE_RATE) < 1e-12, (t, index)
                frame = FRAME_START + t * FPS
                scene.frame_set(math.floor(frame), subframe=frame - math.floor(frame))
                mw = obj.matrix_world
                kx, ky, kz, kyaw, kpitch = pose_of_matrix(mw)
                mm = 1000 * math.sqrt((kx - x) ** 2 + (ky - y) ** 2 + (kz - z) ** 2)
                deg = math.degrees(max(angle_diff(kyaw, yaw), abs(kpitch - pitch)))
                roll = math.degrees(abs(conventions.roll_of_matrix(mw)))
                assert mm <= 0.1 and deg <= 0.01 and roll <= 1e-4, (planner, name, t, frame, mm, deg, roll)
                worst_mm, worst_deg, instants = max(worst_mm, mm), max(worst_deg, deg), instants + 1
        turn = max(turn, float(samples[:, 4].max() - samples[:, 4].min()))
        # At the knot times the camera passes the plan's step poses.
        for k, tk in enumerate(oracle.knot_times):
            frame = FRAME_START + tk * FPS
            scene.frame_set(math.floor(frame), subframe=frame - math.floor(frame))
            p = keyed_plan[d]["poses"][k]
            kx, ky, kz, kyaw, _ = pose_of_matrix(obj.matrix_world)
            mm = 1000 * math.sqrt((kx - p["x"]) ** 2 + (ky - p["y"]) ** 2 + (kz - p["z"]) ** 2)
            assert mm <= 0.1 and math.degrees(angle_diff(kyaw, p["yaw"])) <= 0.01, (planner, name, k, mm)
            worst_knot_mm = max(worst_knot_mm, mm)
    assert instants >= 2 * 10 * (T - 1), instants
    step(
        f"{planner}: the keyed flyable cameras at {instants} instants between steps are the trajectory within "
        f"{worst_mm:.4f} mm and {worst_deg:.5f} deg, and at the knots the plan's poses within {worst_knot_mm:.4f} mm "
        f"(yaw turns up to {math.degrees(turn):.0f} deg)"
    )
    return own, oracle, turn


# The drones fly the street without turning (at 0.8 rad/s a drone cannot
# turn by one of the lattice's 45 degree headings in a 0.5 s step); turned
# away from it at the start and allowed 2 rad/s, Cam.B turns towards the
# walker, which exercises the yaw keys.
cam_b.rotation_euler[2] = math.radians(15) - math.pi / 2
agile = scene_mod.Settings(frame_step=FRAME_STEP, max_yaw_rate=2.0)
with scene_mod.build_world(scene_mod.read_scene(bpy.context, agile), agile) as turned_world:
    _, _, turn = check_flight("sequential", turned_world, max_yaw_rate=2.0)
assert math.degrees(turn) > 30, math.degrees(turn)
cam_b.rotation_euler[2] = math.radians(195) - math.pi / 2
fly_plan, oracle, _ = check_flight("sequential", world)

def blender_fov(cam_obj):
    """(horizontal, vertical) angle of view of a Blender camera, degrees,
    from its frame at the scene's render size (Blender's own geometry)."""
    tr, br, bl, tl = cam_obj.data.view_frame(scene=scene)
    z = -tr.z
    return (math.degrees(math.atan(tr.x / z) - math.atan(tl.x / z)), math.degrees(math.atan(tl.y / z) - math.atan(bl.y / z)))


def drone_fov(desc):
    """(horizontal, vertical) angle of view of a vp4d drone's pinhole, degrees."""
    (cx, cy), f = desc.principal_point, desc.focal_px
    return (
        math.degrees(math.atan(cx / f) + math.atan((desc.width - cx) / f)),
        math.degrees(math.atan(cy / f) + math.atan((desc.height - cy) / f)),
    )


# The keyed cameras frame what the drones see: their field of view is the
# drone's (the lens is set from the drone's intrinsics) ...
planned = {o.name: o for o in bpy.data.collections["vp4d plan"].objects if o.type == "CAMERA"}
for d, name in enumerate(["vp4d Cam.A", "vp4d Cam.B"]):
    got, want = blender_fov(planned[name]), drone_fov(world.drone(d))
    assert max(abs(a - b) for a, b in zip(got, want)) <= 0.01, (name, got, want)
# ... also where there is no source camera to copy: the add-on's own camera
# (Blender's default 50 mm lens, 36 mm AUTO sensor) gets the drone's lens.
orphans = scene_mod.SceneInput(
    data.frames, data.step_seconds, data.set_meshes, data.actors,
    [scene_mod.DroneData("Gone." + dd.name, dd.start, dd.pitch, dd.intrinsics) for dd in data.drones], [], data.frame_rate,
)
made = keys_mod.write_plan(bpy.context, orphans, keys_mod.PlanResult.from_plan(fly_plan, "sequential"), draw_paths=False)
for d, cam in enumerate(made):
    assert cam.data.sensor_fit == "AUTO" and cam.data.lens != 50.0, (cam.name, cam.data.lens)
    got, want = blender_fov(cam), drone_fov(world.drone(d))
    assert max(abs(a - b) for a, b in zip(got, want)) <= 0.01, (cam.name, got, want)
# The forward mapping inverts the scene reader's for every sensor fit, shifted or not.
for fit in ("AUTO", "HORIZONTAL", "VERTICAL"):
    for size in ((1600, 1200), (900, 1600)):
        intr = conventions.Intrinsics(1234.5, size[0], size[1], (size[0] / 2 + 37.25, size[1] / 2 - 81.5))
        lens = conventions.lens_from_intrinsics(intr, fit, 36.0, 24.0)
        back = conventions.intrinsics(lens.lens_mm, fit, 36.0, 24.0, size[0], size[1], lens.shift_x, lens.shift_y)
        assert abs(back.focal_px - intr.focal_px) < 1e-9 and (back.width, back.height) == size, (fit, size, back)
        assert max(abs(a - b) for a, b in zip(back.principal_point, intr.principal_point)) < 1e-9, (fit, size, back)
scene.frame_set(FRAME_START)
step("the keyed cameras' fields of view are the drones' (within 0.01 deg), with or without a source camera")

# A flight that fails its clearance check is reported in words, naming the
# cameras: two drones without safety radii sharing a start (the builder
# accepts it; the smoothing flags it).
b = vp4d.WorldBuilder(np.zeros((8, 8)), 1.0, horizon=6, step=1.0)
b.add_actor([(6.5, 2.5 + 0.5 * k, math.pi / 2) for k in range(6)], length=0.5, width=0.6, height=1.8)
for _ in range(2):
    b.add_drone(start=(1.5, 1.5, 4.0, 0.0), focal_px=250.0, width=400, height=300, tilt=1.2, safety_radius=0.0)
with b.build() as twin_world, vp4d.plan(twin_world) as twin_plan:
    with twin_plan.smooth(twin_world, allow_violations=True) as twin:
        unsafe = keys_mod.Flight.from_smoothed(twin, ["Cam.X", "Cam.Y"])
        assert not unsafe.clear and unsafe.violations == twin.info.violations >= 1, unsafe
assert unsafe.summary().endswith(f"UNSAFE: {unsafe.violations} failed clearance checks"), unsafe.summary()
assert unsafe.first_violation.startswith('camera "Cam.X" at t = 0.00 s is 0.00 m from camera "Cam.Y"'), unsafe.first_violation
step(f"an unsafe flight is reported: {unsafe.first_violation}")

# ------------------------------------------- 6. the planned cameras see him

with vp4d.Coverage(world, render_scale=settings.render_scale) as cov:
    seen = {}
    for d in range(2):
        seen[d] = []
        for t, (x, y, z, yaw, _pitch) in enumerate(keyed_poses[d]):
            rows = cov.query(d, t, (x, y, z, yaw))
            seen[d].append(float(rows["pixels"][rows["actor"] == 0].sum()))
for d in range(2):
    print(f"drone {d}: pixels on the actor per step {[round(p) for p in seen[d]]}")
    assert all(p > 0 for p in seen[d]), (d, seen[d])
step(f"each planned camera sees the actor at all {T} steps (vp4d query at the keyed poses)")

# ------------------------------- 6b. an armature-deformed character in parts

# A 1.8 m figure of two vertex groups, "Lower" and "Upper", on a two-bone
# armature; the upper bone bends 80 degrees over the frame range. The
# add-on reads its evaluated mesh at every step frame, in those two parts.
fig_mesh = bpy.data.meshes.new("Figure")
verts = [(x, y, z) for z in (0.0, 0.6, 1.2, 1.8) for y in (-0.2, 0.2) for x in (-0.2, 0.2)]
quads = []
for level in range(3):
    b0 = 4 * level
    ring = [b0 + 0, b0 + 1, b0 + 3, b0 + 2]
    for k in range(4):
        a, b = ring[k], ring[(k + 1) % 4]
        quads.append((a, b, b + 4, a + 4))
quads += [(0, 2, 3, 1), (12, 13, 15, 14)]
fig_mesh.from_pydata(verts, [], quads)
fig_mesh.update()
figure = bpy.data.objects.new("Figure", fig_mesh)
figure.location = (0.0, -5.0, 0.0)
actors.objects.link(figure)
arm_data = bpy.data.armatures.new("Rig")
rig = bpy.data.objects.new("Rig", arm_data)
rig.location = figure.location
scene.collection.objects.link(rig)
bpy.context.view_layer.objects.active = rig
bpy.ops.object.mode_set(mode="EDIT")
lower_bone = arm_data.edit_bones.new("Lower")
lower_bone.head, lower_bone.tail = (0, 0, 0), (0, 0, 0.9)
upper_bone = arm_data.edit_bones.new("Upper")
upper_bone.head, upper_bone.tail = (0, 0, 0.9), (0, 0, 1.8)
upper_bone.parent = lower_bone
bpy.ops.object.mode_set(mode="OBJECT")
lower_group, upper_group = figure.vertex_groups.new(name="Lower"), figure.vertex_groups.new(name="Upper")
for i, (_, _, z) in enumerate(verts):
    (upper_group if z > 0.9 else lower_group).add([i], 1.0, "REPLACE")
mod = figure.modifiers.new("Armature", "ARMATURE")
mod.object = rig
figure.parent = rig
figure.location = (0.0, 0.0, 0.0)
pb = rig.pose.bones["Upper"]
pb.rotation_mode = "XYZ"
pb.rotation_euler = (0.0, 0.0, 0.0)
pb.keyframe_insert("rotation_euler", frame=FRAME_START)
pb.rotation_euler = (math.radians(80), 0.0, 0.0)
pb.keyframe_insert("rotation_euler", frame=FRAME_END)
scene.frame_set(FRAME_START)

data2 = scene_mod.read_scene(bpy.context, settings)
assert not [w for w in data2.warnings if "deforms" in w], data2.warnings
fig = next(a for a in data2.actors if a.name == "Figure")
assert fig.frames is not None and fig.frames.shape == (T, len(verts), 3), None if fig.frames is None else fig.frames.shape
assert fig.face_names == ["Lower", "Upper"], fig.face_names
# Each frame is Blender's own evaluated mesh at that step frame (world
# space), less the placement.
worst_vertex = 0.0
for t, frame in enumerate(frames):
    scene.frame_set(frame)
    ev = figure.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = ev.to_mesh()
    blender = [ev.matrix_world @ v.co for v in mesh.vertices]
    ev.to_mesh_clear()
    for v, b in zip(fig.frames[t], blender):
        worst_vertex = max(worst_vertex, *(abs(v[i] + fig.placements[t][i] - b[i]) for i in range(3)))
assert worst_vertex < 1e-5, worst_vertex
# The top of the figure comes down as the upper bone bends.
tops = [float((fig.frames[t][:, 2] + fig.placements[t][2]).max()) for t in range(T)]
assert tops[0] > 1.79 and tops[-1] < 1.6, tops
with scene_mod.build_world(data2, settings) as world2:
    assert (world2.info.actors, world2.info.faces) == (2, 6 + 2), world2.info
    with vp4d.Coverage(world2, render_scale=settings.render_scale) as cov2:
        # From 7 m west, level with the figure's middle: its upper part is
        # seen less once it bends away from the camera's view of its side.
        upper = []
        for t in range(T):
            rows = cov2.query(0, t, (-7.0, -5.0, 1.2, 0.0))
            upper.append(float(rows["pixels"][(rows["actor"] == 1) & (rows["face"] == 1)].sum()))
        print(f"figure: pixels on its upper part per step {[round(p) for p in upper]}")
        assert upper[0] > 0 and len(set(round(p) for p in upper)) > 1, upper
bpy.data.objects.remove(figure)
bpy.data.objects.remove(rig)
scene.frame_set(FRAME_START)
step(f"an armature-deformed figure is read per step in its vertex groups' parts (largest vertex difference {worst_vertex:.1e})")

# ------------------------------------------------- 7. re-run, errors, Esc

result = bpy.ops.vp4d.plan_drone_cameras(planner="view_search", frame_step=FRAME_STEP)
assert result == {"FINISHED"}, result
assert sorted(o.name for o in bpy.data.collections["vp4d plan"].objects if o.type == "CAMERA") == ["vp4d Cam.A", "vp4d Cam.B"]
assert not [o.name for o in bpy.data.objects if o.name.startswith("vp4d") and o.name.endswith(".001")]
assert len([c for c in bpy.data.collections if c.name.startswith("vp4d plan")]) == 1

for cam in (cam_a, cam_b):
    cam["vp4d_role"] = "ignore"
try:
    bpy.ops.vp4d.plan_drone_cameras()
    raise AssertionError("a scene without drones was planned")
except RuntimeError as e:
    assert "no drones" in str(e) and "Drones" in str(e), str(e)
for cam in (cam_a, cam_b):
    del cam["vp4d_role"]

# What vp4d refuses is reported with vp4d's own message: a drone starting
# 0.2 m from a wall, inside its safety radius.
cam_b.location = (0.0, 8.8, 4.0)
try:
    bpy.ops.vp4d.plan_drone_cameras(frame_step=FRAME_STEP)
    raise AssertionError("a drone inside a building was planned")
except RuntimeError as e:
    assert "vp4d: " in str(e) and 'drones[1] (camera "Cam.B")' in str(e) and "safety radius" in str(e), str(e)
cam_b.location = (14.0, 4.0, 5.0)

# Esc sets the job's cancel flag, which the progress callback returns as
# False: vp4d stops and raises CancelledError. Pressed while the first of
# the two drones plans, it stops the plan at the next drone.
job = addon.PlanJob(scene_mod.build_world(data, settings), "sequential", settings.render_scale)
seen_fractions = []
own_progress = job.progress


def esc_during_the_first_drone(fraction):
    seen_fractions.append(fraction)
    if fraction == 0.0:
        job.cancel.set()  # what modal() does on Esc
    return own_progress(fraction)


job.progress = esc_during_the_first_drone
job.run()
assert isinstance(job.error, vp4d.CancelledError), repr(job.error)
assert seen_fractions == [0.0], seen_fractions
world.close()
step("re-run replaces the collection; no drones and a drone at a wall are refused; a cancelled plan stops")

out = WORK / "addon_test.blend"
bpy.ops.wm.save_as_mainfile(filepath=str(out))

# Disabling the extension unregisters everything it registered.
bpy.ops.preferences.addon_disable(module=ADDON)
try:
    bpy.ops.vp4d.plan_drone_cameras.get_rna_type()
    raise AssertionError("the operator outlived its add-on")
except KeyError:
    pass
assert not hasattr(bpy.types.Scene, "vp4d") and not hasattr(bpy.types, "VIEW3D_PT_vp4d")
print(f"[addon test] all checks passed in {time.perf_counter() - T0:.2f} s")
