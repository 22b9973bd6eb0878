"""Imports a vp4d glTF export with Blender's own glTF importer (bpy, headless)
and reports where every camera is at the given instants.

usage: python import_gltf_cameras.py PLAN.gltf TIMES.json OUT.json
OUT.json: {"fps": ..., "cameras": {name: [[t, x, y, z], ...]}} with the
camera objects' world positions (Blender's Z-up frame) at each time t
(seconds), the scene frame set to t * fps (where the importer keys time t),
and each camera's lens angles.
"""
import json
import sys

import bpy

gltf_path, times_path, out_path = sys.argv[-3:]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=gltf_path)
scene = bpy.context.scene
fps = scene.render.fps / scene.render.fps_base
times = json.load(open(times_path))["times"]
cams = [o for o in scene.objects if o.type == "CAMERA"]
assert cams, "the importer made no camera"
out = {"fps": fps, "cameras": {}, "lens": {}}
for o in cams:
    out["cameras"][o.name] = []
    out["lens"][o.name] = {"angle_x": o.data.angle_x, "angle_y": o.data.angle_y,
                           "sensor_fit": o.data.sensor_fit}
for t in times:
    # The importer keys time t on frame t * fps.
    f = t * fps
    scene.frame_set(int(f // 1), subframe=f - f // 1)
    for o in cams:
        p = o.matrix_world.translation
        out["cameras"][o.name].append([t, p.x, p.y, p.z])
json.dump(out, open(out_path, "w"))
