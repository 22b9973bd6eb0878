"""Reads a vp4d USD stage with Pixar's own library (usd-core) and reports
what it sees, for tests/usd.rs to compare with the trajectory it knows.

usage: check_stage.py STAGE.usda TIMES.json OUT.json
TIMES.json: {"times": [seconds, ...]} at which to evaluate every camera.
OUT.json gets the stage metadata, and per camera (in the stage's order) its
path, vp4d drone index, fields of view in degrees, and at each time its
world position and viewing direction (the camera's -Z).
"""
import json
import sys

from pxr import Gf, Usd, UsdGeom

stage_path, times_path, out_path = sys.argv[1:4]
stage = Usd.Stage.Open(stage_path)
assert stage is not None, f"usd-core could not open {stage_path}"
times = json.load(open(times_path))["times"]
tcps = stage.GetTimeCodesPerSecond()
out = {
    "up_axis": UsdGeom.GetStageUpAxis(stage),
    "meters_per_unit": UsdGeom.GetStageMetersPerUnit(stage),
    "time_codes_per_second": tcps,
    "start": stage.GetStartTimeCode(),
    "end": stage.GetEndTimeCode(),
    "cameras": [],
    "meshes": [],
}
cache = UsdGeom.XformCache()
for prim in stage.Traverse():
    if prim.IsA(UsdGeom.Camera):
        cam = UsdGeom.Camera(prim)
        gf = cam.GetCamera(Usd.TimeCode.Default())
        entry = {
            "path": str(prim.GetPath()),
            "drone": prim.GetAttribute("vp4d:drone").Get(),
            "hfov": gf.GetFieldOfView(Gf.Camera.FOVHorizontal),
            "vfov": gf.GetFieldOfView(Gf.Camera.FOVVertical),
            "samples": [],
        }
        for t in times:
            cache.SetTime(Usd.TimeCode(t * tcps))
            m = cache.GetLocalToWorldTransform(prim)
            p = m.ExtractTranslation()
            # A USD camera looks down its local -Z.
            d = m.TransformDir(Gf.Vec3d(0, 0, -1))
            entry["samples"].append({"t": t, "position": list(p), "direction": list(d)})
        out["cameras"].append(entry)
    elif prim.IsA(UsdGeom.Mesh):
        mesh = UsdGeom.Mesh(prim)
        pts = mesh.GetPointsAttr()
        out["meshes"].append({
            "path": str(prim.GetPath()),
            "faces": len(mesh.GetFaceVertexCountsAttr().Get()),
            "samples": len(pts.GetTimeSamples()),
            "first_point": list(pts.Get(Usd.TimeCode(times[0] * tcps))[0]),
        })
json.dump(out, open(out_path, "w"))
