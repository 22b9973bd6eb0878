"""Plans camera drones over the glTF street in Blender and saves the result.

    blender --background --python examples/blender/plan_street.py -- [OUT.blend] [--png PICTURE.png] [--planner NAME]
    python examples/blender/plan_street.py [OUT.blend] [--png PICTURE.png]     # with PyPI's bpy module

Imports `examples/scenes/street.glb` with Blender's glTF importer, puts the
walkers in the collection "Actors" and the cameras (Cam.A, Cam.B) in
"Drones", runs the vp4d add-on's operator "Plan drone cameras" and saves a
`.blend` (default `street_plan.blend` in the current folder) with the
keyframed cameras in the collection "vp4d plan". With `--png` it also
renders an overview picture with Workbench: the street, the walkers and the
planned cameras drawn every few steps along their paths.

The add-on is the installed extension when Blender has it (enabled here if
it is not), else `bindings/blender/vp4d_blender` of this checkout, which
then needs the vp4d package importable (for example `pip install` of the
wheel into Blender's Python, or PYTHONPATH).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import bpy

REPO = Path(__file__).resolve().parents[2]
STREET = REPO / "examples/scenes/street.glb"
FPS = 24
STEP_FRAMES = 12  # 0.5 s, the street's key interval


def arguments() -> argparse.Namespace:
    """This script's arguments: after `--` (Blender's convention), or all of
    them when run by a plain Python with the bpy module."""
    argv = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:] if sys.argv[0].endswith(".py") else []
    ap = argparse.ArgumentParser(prog="plan_street.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("out", nargs="?", default="street_plan.blend", help="the .blend to save")
    ap.add_argument("--png", help="also render an overview picture (Workbench) to this PNG")
    ap.add_argument("--planner", default="sequential", help="vp4d planner (default sequential)")
    return ap.parse_args(argv)


def enable_add_on() -> None:
    """Enables the installed vp4d extension, or registers this checkout's
    add-on when no extension is installed."""
    import addon_utils

    try:
        bpy.ops.vp4d.plan_drone_cameras.get_rna_type()
        return  # already enabled
    except KeyError:
        pass
    installed = [m.__name__ for m in addon_utils.modules() if m.__name__.startswith("bl_ext.") and m.__name__.endswith(".vp4d")]
    if installed:
        addon_utils.enable(installed[0], default_set=True)
        return
    sys.path.insert(0, str(REPO / "bindings/blender"))
    import vp4d_blender

    vp4d_blender.register()


def collection(name: str) -> bpy.types.Collection:
    coll = bpy.data.collections.get(name) or bpy.data.collections.new(name)
    if coll.name not in bpy.context.scene.collection.children:
        bpy.context.scene.collection.children.link(coll)
    return coll


def move_to(obj: bpy.types.Object, coll: bpy.types.Collection) -> None:
    for c in list(obj.users_collection):
        c.objects.unlink(obj)
    coll.objects.link(obj)


def load_street() -> None:
    """The street with its walkers as actors and its cameras as drones, at
    the scene settings the street was made for: 24 fps over its 10 s
    (frames 0 to 240) and 4000 x 3000 images (the cameras' 2000 px focal
    length)."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=str(STREET))
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = FPS, 1.0
    # The importer keys glTF time t at frame t * fps.
    scene.frame_start, scene.frame_end = 0, 240
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 4000, 3000, 100
    # Blender's glTF importer makes the file's first animation the active
    # action and leaves the others in muted NLA tracks: make each walker's
    # own walk its active action, so that both walk.
    for obj in scene.objects:
        ad = obj.animation_data
        if ad is not None and ad.action is None and ad.nla_tracks:
            ad.action = ad.nla_tracks[0].strips[0].action
    actors, drones = collection("Actors"), collection("Drones")
    for obj in list(scene.objects):
        if obj.name.startswith("Walker."):
            move_to(obj, actors)
        elif obj.type == "CAMERA":
            move_to(obj, drones)
    if len(actors.objects) != 2 or len(drones.objects) != 2:
        raise SystemExit(f"unexpected street: actors {[o.name for o in actors.objects]}, drones {[o.name for o in drones.objects]}")


def camera_marker(name: str, size: float = 1.6) -> bpy.types.Mesh:
    """A small pyramid pointing along the local -Z (a camera's view), apex
    at the origin: what the overview draws where a planned camera is."""
    w, h, d = size * 0.6, size * 0.45, size
    verts = [(0, 0, 0), (-w, -h, -d), (w, -h, -d), (w, h, -d), (-w, h, -d), (0, h * 1.6, -d)]
    faces = [(0, 2, 1), (0, 3, 2), (0, 4, 3), (0, 1, 4), (1, 2, 3, 4), (3, 5, 4)]
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    return mesh


def render_overview(png: Path, every: int = 4) -> None:
    """Renders the street from above with Workbench: set grey, walkers
    orange, each planned camera (a pyramid looking where it looks, the
    'roof' marking the image's top) every `every` steps along its path, in
    its drone's colour. The markers and the overview camera are removed
    again afterwards, so the saved .blend has only the plan."""
    scene = bpy.context.scene
    plan = bpy.data.collections["vp4d plan"]
    frames = list(scene["vp4d_frames"])
    colours = [(0.10, 0.45, 0.95, 1.0), (0.90, 0.15, 0.55, 1.0)]
    extra = bpy.data.collections.new("overview")
    scene.collection.children.link(extra)
    made = []
    for obj in plan.objects:
        d = obj.get("vp4d_drone")
        if d is None:
            obj.color = colours[int(obj.name.endswith("Cam.B"))]  # the path curves
            continue
        obj.color = colours[d]
        for k, frame in enumerate(frames[::every]):
            scene.frame_set(frame)
            m = bpy.data.objects.new(f"marker {obj.name} {k}", camera_marker(f"marker {obj.name} {k}"))
            m.matrix_world = obj.matrix_world.copy()
            m.color = colours[d]
            extra.objects.link(m)
            made.append(m)
    for obj in bpy.data.collections["Actors"].objects:
        obj.color = (1.0, 0.55, 0.1, 1.0)
    # The walkers where they are at the marked steps (linked copies).
    for obj in bpy.data.collections["Actors"].objects:
        for k, frame in enumerate(frames[::every]):
            scene.frame_set(frame)
            ghost = bpy.data.objects.new(f"ghost {obj.name} {k}", obj.data)
            ghost.matrix_world = obj.matrix_world.copy()
            ghost.color = (1.0, 0.55, 0.1, 1.0)
            extra.objects.link(ghost)
            made.append(ghost)
    # Walker paths: thin curves through their step positions.
    for obj in bpy.data.collections["Actors"].objects:
        curve = bpy.data.curves.new(f"path {obj.name}", "CURVE")
        curve.dimensions, curve.bevel_depth = "3D", 0.1
        spline = curve.splines.new("POLY")
        spline.points.add(len(frames) - 1)
        for i, frame in enumerate(frames):
            scene.frame_set(frame)
            spline.points[i].co = (*obj.matrix_world.translation, 1.0)
        p = bpy.data.objects.new(f"path {obj.name}", curve)
        p.color = (1.0, 0.55, 0.1, 1.0)
        extra.objects.link(p)
        made.append(p)
    scene.frame_set(frames[len(frames) // 2])  # walkers mid-way

    cam = bpy.data.objects.new("overview", bpy.data.cameras.new("overview"))
    cam.data.lens = 36.0
    cam.location = (0.0, -13.0, 72.0)
    cam.rotation_euler = (math.radians(11), 0.0, 0.0)
    ground = bpy.data.objects.new("overview ground", bpy.data.meshes.new("overview ground"))
    ground.data.from_pydata([(-40, -30, -0.01), (40, -30, -0.01), (40, 30, -0.01), (-40, 30, -0.01)], [], [(0, 1, 2, 3)])
    ground.color = (0.20, 0.24, 0.21, 1.0)
    extra.objects.link(ground)
    made.append(ground)
    extra.objects.link(cam)
    scene.camera = cam
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.display.shading.light = "STUDIO"
    scene.display.shading.color_type = "OBJECT"
    scene.display.shading.show_cavity = False
    scene.display.shading.show_shadows = True
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 1280, 800, 100
    scene.render.film_transparent = False
    scene.render.dither_intensity = 0.0  # no noise: a PNG a tenth the size
    scene.render.filepath = str(png)
    settings = scene.render.image_settings
    settings.file_format, settings.color_mode, settings.color_depth, settings.compression = "PNG", "RGB", "8", 100
    for obj in scene.objects:
        if obj.type == "MESH" and obj.name not in bpy.data.collections["Actors"].objects and obj not in made:
            obj.color = (0.78, 0.77, 0.74, 1.0)
    bpy.ops.render.render(write_still=True)
    print(f"rendered {png}")

    for obj in made + [cam]:
        data = obj.data
        bpy.data.objects.remove(obj)
        if data is not None and data.users == 0:
            (bpy.data.cameras if isinstance(data, bpy.types.Camera) else bpy.data.curves if isinstance(data, bpy.types.Curve) else bpy.data.meshes).remove(data)
    bpy.data.collections.remove(extra)
    # 4000 x 3000 again: the resolution the plan's cameras were planned with.
    scene.render.resolution_x, scene.render.resolution_y = 4000, 3000
    scene.camera = bpy.data.objects.get("vp4d Cam.A")


def main() -> None:
    args = arguments()
    load_street()
    enable_add_on()
    result = bpy.ops.vp4d.plan_drone_cameras(planner=args.planner, frame_step=STEP_FRAMES)
    if result != {"FINISHED"}:
        raise SystemExit(f"planning failed: {result}")
    print(bpy.context.scene["vp4d_report"])
    if args.png:
        render_overview(Path(args.png).resolve())
    out = Path(args.out).resolve()
    bpy.ops.wm.save_as_mainfile(filepath=str(out))
    print(f"saved {out}")


if __name__ == "__main__":
    main()
