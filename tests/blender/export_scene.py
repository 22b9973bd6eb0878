"""Builds a small set in a real (headless) Blender, exports it with Blender's
own glTF exporter, and writes what Blender itself knows about it as the
oracle for tests/blender.rs.

Run with a Python that has `bpy` 5.0.1 (PyPI's Blender as a module):

    python tests/blender/export_scene.py OUT_DIR

Writes OUT_DIR/scene.glb and OUT_DIR/oracle.json:
- `fps`, `frame_start`, `frame_end`, `first_key_time` (read back from the
  exported file's animation samplers);
- `steps`: for every sample time the importer is expected to use (the
  animation's whole range every 0.5 s), the Blender frame, the runner's
  world-space origin, heading and bounds, and what a ray cast through Blender's
  own BVH (`Scene.ray_cast`) from the camera sees at each of ORACLE_W x
  ORACLE_H pixel centres (the runner, the set or nothing);
- `camera`: its world position, heading, tilt from straight down and the
  focal length in pixels of a 4000 x 3000 image.

Blender's frame is z up with the same handedness as vp4d, so the numbers
here are directly vp4d's: the exporter turns them into glTF's +Y up and
vp4d's importer turns them back.
"""

import json
import math
import struct
import sys

import bpy
from bpy_shapes import box_mesh

ORACLE_W, ORACLE_H = 200, 150
FPS = 24
FRAME_START, FRAME_END = 1, 49  # 2 s of animation, first key at 1/24 s
STEP = 0.5


def add_object(name, mesh, location=(0, 0, 0)):
    obj = bpy.data.objects.new(name, mesh)
    obj.location = location
    bpy.context.scene.collection.objects.link(obj)
    return obj


def main(out_dir):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = FPS
    scene.render.resolution_x, scene.render.resolution_y = 4000, 3000
    scene.render.resolution_percentage = 100
    scene.frame_start, scene.frame_end = FRAME_START, FRAME_END

    # The set: a building between the camera and part of the runner's path
    # (its mesh in local coordinates, placed by the object's location), and
    # a deck the runner passes under.
    add_object("Building", box_mesh("Building", (-2, -2, 0), (2, 2, 10)), location=(6, 1.7, 0))
    add_object("Deck", box_mesh("Deck", (-6, -1.5, 6.0), (6, 1.5, 6.6)), location=(0, -6, 0))

    # The actor: a 0.5 x 0.4 x 1.8 m body, origin at its feet, walking along
    # +y across the camera's view with a turn (keyframes at the range's
    # ends; the exporter bakes every frame).
    runner = add_object("Runner", box_mesh("Runner", (-0.25, -0.2, 0), (0.25, 0.2, 1.8)))
    runner.location = (0.0, -8.0, 0.0)
    runner.rotation_euler = (0.0, 0.0, 0.0)
    runner.keyframe_insert("location", frame=FRAME_START)
    runner.keyframe_insert("rotation_euler", frame=FRAME_START)
    runner.location = (0.5, 8.0, 0.0)
    runner.rotation_euler = (0.0, 0.0, 0.6)
    runner.keyframe_insert("location", frame=FRAME_END)
    runner.keyframe_insert("rotation_euler", frame=FRAME_END)

    # The camera: at 3 m, looking along -x, 80 degrees from straight down.
    # A Blender camera looks along its local -Z with +Y up: rotating by the
    # tilt about x, then by (heading - 90 degrees) about z, aims it.
    cam_data = bpy.data.cameras.new("Cam")
    cam_data.lens = 24.0
    cam_data.sensor_width = 36.0
    cam_data.sensor_fit = "HORIZONTAL"
    cam = bpy.data.objects.new("Cam", cam_data)
    heading, tilt = math.pi, math.radians(80.0)
    cam.location = (12.0, -1.0, 3.0)
    cam.rotation_euler = (tilt, 0.0, heading - math.pi / 2)
    scene.collection.objects.link(cam)
    scene.camera = cam

    glb = f"{out_dir}/scene.glb"
    bpy.ops.export_scene.gltf(
        filepath=glb,
        export_format="GLB",
        export_animations=True,
        export_cameras=True,
        export_yup=True,
        export_apply=False,
    )

    # The exported time of the first key, from the file itself.
    with open(glb, "rb") as f:
        data = f.read()
    (json_len,) = struct.unpack("<I", data[12:16])
    doc = json.loads(data[20 : 20 + json_len])
    inputs = [s["input"] for a in doc.get("animations", []) for s in a["samplers"]]
    first = min(doc["accessors"][i]["min"][0] for i in inputs)
    last = max(doc["accessors"][i]["max"][0] for i in inputs)

    depsgraph = bpy.context.evaluated_depsgraph_get()
    steps = []
    k = 0
    while first + k * STEP <= last + 1e-9:
        time = first + k * STEP
        frame = time * FPS
        whole = math.floor(frame + 1e-9)
        scene.frame_set(whole, subframe=frame - whole)
        depsgraph = bpy.context.evaluated_depsgraph_get()
        m = runner.matrix_world
        x_axis = m.to_3x3().col[0]
        corners = [m @ v.co for v in runner.data.vertices]
        steps.append(
            {
                "time": time,
                "frame": frame,
                "runner": [m.translation.x, m.translation.y, m.translation.z],
                "runner_yaw": math.atan2(x_axis.y, x_axis.x),
                "runner_bounds": [[min(c[k] for c in corners) for k in range(3)], [max(c[k] for c in corners) for k in range(3)]],
                "labels": ray_cast_labels(scene, depsgraph, cam),
            }
        )
        k += 1

    cm = cam.matrix_world
    view = cm.to_3x3() @ __import__("mathutils").Vector((0.0, 0.0, -1.0))
    oracle = {
        "fps": FPS,
        "frame_start": FRAME_START,
        "frame_end": FRAME_END,
        "first_key_time": first,
        "last_key_time": last,
        "oracle_size": [ORACLE_W, ORACLE_H],
        "camera": {
            "position": [cm.translation.x, cm.translation.y, cm.translation.z],
            "heading": math.atan2(view.y, view.x),
            "tilt": math.acos(max(-1.0, min(1.0, -view.z))),
            "focal_px": 4000 * cam_data.lens / cam_data.sensor_width,
        },
        "steps": steps,
    }
    with open(f"{out_dir}/oracle.json", "w") as f:
        json.dump(oracle, f, indent=1)


def ray_cast_labels(scene, depsgraph, cam):
    """What is seen at each pixel centre of an ORACLE_W x ORACLE_H image,
    through Blender's camera frame and Blender's own ray cast: one string
    per row, top first; `R` the runner, `S` the set, `.` nothing."""
    frame = cam.data.view_frame(scene=scene)  # top-right, bottom-right, bottom-left, top-left
    tr, br, bl, tl = frame
    m = cam.matrix_world
    rot = m.to_3x3()
    origin = m.translation
    rows = []
    for j in range(ORACLE_H):
        row = []
        for i in range(ORACLE_W):
            u, v = (i + 0.5) / ORACLE_W, (j + 0.5) / ORACLE_H
            p = tl + (tr - tl) * u + (bl - tl) * v
            d = (rot @ p).normalized()
            hit, _loc, _n, _idx, obj, _m = scene.ray_cast(depsgraph, origin, d)
            row.append("." if not hit else "R" if obj.name == "Runner" else "S")
        rows.append("".join(row))
    return rows


if __name__ == "__main__":
    main(sys.argv[1])
