"""Worlds built from numpy arrays: equal to the same world from text, and
the mesh calls of the glTF work reach the core."""

import dataclasses
import json
import math

import numpy as np
import pytest
import vp4d

NX, NY = 24, 18


def heights():
    h = np.zeros((NX, NY))
    h[10:13, 7:11] = 8.0  # a block, cells x 10..12, y 7..10
    return h


def actor_path(steps, y0):
    return np.array([[3.5 + 1.2 * t, y0 + 0.2 * math.sin(t), 0.1 * t] for t in range(steps)])


def drones():
    return [
        dict(start=(2.5, 2.5, 5.0, 0.8), focal_px=500.0, width=640, height=480, tilt=1.3,
             max_speed=1.5, max_yaw_rate=0.8, safety_radius=0.4),
        dict(start=(2.5, 15.5, 5.0, -0.8), focal_px=500.0, width=640, height=480, tilt=1.3,
             max_speed=1.5, max_yaw_rate=0.8, safety_radius=0.4, max_acceleration=2.5, max_yaw_acceleration=1.5),
    ]


STEPS = 10


def built():
    b = vp4d.WorldBuilder(heights(), cell_size=1.0, origin=(0.0, 0.0), horizon=STEPS, step=1.0)
    b.add_actor(actor_path(STEPS, 5.0), shape="box", length=0.5, width=0.6, height=1.8, safety_radius=0.5)
    b.add_actor(actor_path(STEPS, 13.0), shape="cylinder", radius=0.4, height=1.7, sides=8, safety_radius=0.5)
    for d in drones():
        b.add_drone(**d)
    return b.build()


def as_json():
    def drone(d):
        return {
            "start": list(d["start"]),
            "camera": {"focal_px": d["focal_px"], "width": d["width"], "height": d["height"], "tilt": d["tilt"]},
            "limits": {"max_speed": d["max_speed"], "max_yaw_rate": d["max_yaw_rate"],
                       **({"max_acceleration": d["max_acceleration"]} if "max_acceleration" in d else {}),
                       **({"max_yaw_acceleration": d["max_yaw_acceleration"]} if "max_yaw_acceleration" in d else {})},
            "safety_radius": d["safety_radius"],
        }

    return json.dumps({
        "format": "vp4d-scenario",
        "version": 1,
        "name": "built",
        "profile": "native",
        "time": {"horizon": STEPS, "step": 1.0},
        "height_map": {"cell_size": 1.0, "origin": [0.0, 0.0], "heights": heights().tolist()},
        "actors": [
            {"shape": {"type": "box", "length": 0.5, "width": 0.6, "height": 1.8}, "safety_radius": 0.5,
             "trajectory": actor_path(STEPS, 5.0).tolist()},
            {"shape": {"type": "cylinder", "radius": 0.4, "height": 1.7, "sides": 8}, "safety_radius": 0.5,
             "trajectory": actor_path(STEPS, 13.0).tolist()},
        ],
        "drones": [drone(d) for d in drones()],
    })


def test_a_built_world_plans_as_the_same_world_from_text():
    with built() as a, vp4d.World.from_json_text(as_json()) as b:
        assert a.info == b.info
        assert (a.info.actors, a.info.drones, a.info.steps, a.info.map_nx, a.info.map_ny) == (2, 2, STEPS, NX, NY)
        pa, pb = vp4d.plan(a), vp4d.plan(b)
        assert pa.view_rewards.tolist() == pb.view_rewards.tolist()
        assert [t.tolist() for t in pa.trajectories] == [t.tolist() for t in pb.trajectories]
        assert pa.summary.mean_view_reward > 0


def test_a_world_gives_back_its_drones_as_add_drone_takes_them():
    with built() as a, vp4d.World.from_json_text(as_json()) as b:
        for i, given in enumerate(drones()):
            mine = a.drone(i)
            assert isinstance(mine, vp4d.DroneDesc) and mine == b.drone(i)
            assert mine.start == given["start"] and mine.tilt == given["tilt"]
            assert (mine.focal_px, mine.width, mine.height) == (given["focal_px"], given["width"], given["height"])
            assert mine.principal_point == (320.0, 240.0), "the image centre when none is given"
            assert (mine.max_speed, mine.max_yaw_rate, mine.safety_radius) == (1.5, 0.8, 0.4)
            # add_drone's default acceleration limit is 3 m/s^2, the file's too.
            assert mine.max_acceleration == given.get("max_acceleration", 3.0)
            # And its yaw-acceleration limit 2 rad/s^2, the file's too.
            assert mine.max_yaw_acceleration == given.get("max_yaw_acceleration", 2.0)
        with pytest.raises(vp4d.OutOfRangeError, match="drone = 2"):
            a.drone(2)
        # The description is add_drone's keywords: a copy of the world's drone.
        c = vp4d.WorldBuilder(heights(), cell_size=1.0, horizon=STEPS, step=1.0)
        c.add_actor(actor_path(STEPS, 5.0), length=0.5, width=0.6, height=1.8, name="walker")
        off_centre = dataclasses.replace(a.drone(1), principal_point=(300.0, 250.0), max_acceleration=1.25)
        c.add_drone(**dataclasses.asdict(off_centre))
        with c.build() as w:
            assert w.drone(0) == off_centre


def test_the_height_map_is_indexed_x_then_y():
    # heights[i, j] is cell x = i, y = j: a block at x 10..12, y 7..10 hides
    # an actor east of it from a low camera looking east along y = 9; the
    # same block transposed (x 7..10, y 10..12) and a flat map do not.
    def seen(h):
        b = vp4d.WorldBuilder(h, cell_size=1.0, horizon=1, step=1.0)
        b.add_actor([[15.5, 9.0, 0.0]], length=0.5, width=0.6, height=1.8)
        b.add_drone(**drones()[0])
        with b.build() as w, vp4d.Coverage(w) as cov:
            return cov.query(0, 0, (5.5, 9.0, 2.0, 0.0))["pixels"].sum()

    transposed = np.zeros((NX, NY))
    transposed[7:11, 10:13] = 8.0
    assert seen(heights()) == 0
    assert seen(transposed) > 0
    assert seen(np.zeros((NX, NY))) == seen(transposed)


def box_mesh(x0, x1, y0, y1, z0, z1):
    v = np.array([[x, y, z] for z in (z0, z1) for y in (y0, y1) for x in (x0, x1)], dtype=float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return v, np.array(tris)


def mesh_world(placements):
    b = vp4d.WorldBuilder(np.zeros((NX, NY)), cell_size=1.0, horizon=STEPS, step=1.0)
    v, t = box_mesh(10.0, 13.0, 7.0, 11.0, 0.0, 8.0)
    b.add_mesh(v, t, name="block")
    av, at = box_mesh(-0.25, 0.25, -0.3, 0.3, 0.0, 1.8)
    path = actor_path(STEPS, 5.0)
    if placements:
        q = [(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)) for yaw in path[:, 2]]
        place = np.array([[x, y, 0.0, *qq] for (x, y, _), qq in zip(path, q)])
        b.add_mesh_actor(av, at, placements=place, face_ids=np.arange(12) // 2, safety_radius=0.5, name="walker")
    else:
        b.add_mesh_actor(av, at, poses=path, face_ids=np.arange(12) // 2, safety_radius=0.5, name="walker")
    b.add_drone(**drones()[0])
    return b.build()


def test_mesh_actors_by_poses_and_by_placements_are_the_same():
    with mesh_world(False) as a, mesh_world(True) as b:
        assert a.info.set_triangles == 12 and a.info.faces == 6
        ca, cb = vp4d.Coverage(a), vp4d.Coverage(b)
        seen = 0
        for t in range(STEPS):
            x, y, _ = actor_path(STEPS, 5.0)[t]
            for pose in [(x - 5, y - 2, 4.0, 0.4), (x + 2, y - 6, 5.0, 1.6)]:
                ra, rb = ca.query(0, t, pose), cb.query(0, t, pose)
                assert ra.tolist() == rb.tolist()
                seen += len(ra)
        assert seen > 0
        pa, pb = vp4d.plan(a), vp4d.plan(b)
        assert pa.view_rewards.tolist() == pb.view_rewards.tolist()


def test_a_set_mesh_occludes_like_the_height_map_block():
    # The block as height-map cells (x 10..12, y 7..10 -> [10, 13) x [7, 11))
    # and as a mesh box over the same extent hide the same pixels.
    b = vp4d.WorldBuilder(heights(), cell_size=1.0, horizon=STEPS, step=1.0)
    av, at = box_mesh(-0.25, 0.25, -0.3, 0.3, 0.0, 1.8)
    path = actor_path(STEPS, 5.0)
    b.add_mesh_actor(av, at, poses=path, face_ids=np.arange(12) // 2)
    b.add_drone(**drones()[0])
    cells = b.build()
    with cells, mesh_world(False) as mesh:
        cc, cm = vp4d.Coverage(cells), vp4d.Coverage(mesh)
        differ = 0
        for t in range(STEPS):
            x, y, _ = path[t]
            # Views across the block (from its north-east) onto the actor.
            for pose in [(16.5, 12.5, 3.0, math.atan2(y - 12.5, x - 16.5)), (x - 4, y, 2.5, 0.0)]:
                differ += cc.query(0, t, pose).tolist() != cm.query(0, t, pose).tolist()
        assert differ == 0


def test_placements_must_be_unit_quaternions():
    b = vp4d.WorldBuilder(np.zeros((NX, NY)), cell_size=1.0, horizon=2, step=1.0)
    av, at = box_mesh(-0.25, 0.25, -0.3, 0.3, 0.0, 1.8)
    with pytest.raises(vp4d.InvalidArgumentError, match="placements"):
        b.add_mesh_actor(av, at, placements=[[5, 5, 0, 0, 0, 0, 2.0], [5, 5, 0, 0, 0, 0, 1.0]])
    with pytest.raises(vp4d.InvalidArgumentError, match=r"expected shape \(N, 7\)"):
        b.add_mesh_actor(av, at, placements=np.zeros((2, 4)))


def test_box_faces_and_cylinder_sides_reach_the_actor():
    def faces(**kw):
        b = vp4d.WorldBuilder(np.zeros((NX, NY)), cell_size=1.0, horizon=2, step=1.0)
        b.add_actor([[5.5, 5.5, 0.0]] * 2, name="walker", **kw)
        b.add_drone(**drones()[0])
        with b.build() as w:
            return w.info.faces

    # A box: one face per side, or per triangle of the sides' split; a
    # cylinder: its sides and two caps.
    assert (faces(), faces(faces_per_triangle=True)) == (6, 12)
    assert (faces(shape="cylinder", sides=5), faces(shape="cylinder")) == (7, 10)


def test_limits_are_checked_naming_the_field():
    b = vp4d.WorldBuilder(np.zeros((NX, NY)), cell_size=1.0, horizon=2, step=1.0)
    b.add_actor([[5.5, 5.5, 0.0]] * 2, name="walker")
    b.add_drone(start=(2.5, 2.5, 5.0, 0.0), focal_px=500.0, width=640, height=480, max_acceleration=-1.0)
    with pytest.raises(vp4d.InvalidArgumentError, match=r"drones\[0\]\..*max_acceleration = -1"):
        b.build()
    c = vp4d.WorldBuilder(np.zeros((NX, NY)), cell_size=1.0, horizon=2, step=1.0)
    with pytest.raises(vp4d.InvalidArgumentError, match="NUL"):
        c.add_actor([[5.5, 5.5, 0.0]] * 2, name="a\0b")


def test_a_deforming_mesh_actor_renders_each_steps_own_vertices():
    # The box given as the same frame at every step renders like the rigid
    # box; squashed to a quarter of its height at odd steps, it is seen less
    # there and the same at even steps.
    av, at = box_mesh(-0.25, 0.25, -0.3, 0.3, 0.0, 1.8)
    path = actor_path(STEPS, 5.0)

    def world(frames, names=None):
        b = vp4d.WorldBuilder(np.zeros((NX, NY)), cell_size=1.0, horizon=STEPS, step=1.0)
        if frames is None:
            b.add_mesh_actor(av, at, poses=path, face_ids=np.arange(12) // 2)
        else:
            b.add_mesh_actor(None, at, poses=path, face_ids=np.arange(12) // 2, frames=frames, face_names=names)
        b.add_drone(**drones()[0])
        return b.build()

    squashed = np.array([av * ([1, 1, 0.25] if t % 2 else [1, 1, 1]) for t in range(STEPS)])
    names = ["bottom", "top", "south", "north", "west", "east"]
    with world(None) as rigid, world(np.array([av] * STEPS)) as same, world(squashed, names) as squat:
        assert squat.info.faces == 6
        cr, cs, cq = vp4d.Coverage(rigid), vp4d.Coverage(same), vp4d.Coverage(squat)
        fewer = seen = 0
        for t in range(STEPS):
            x, y, _ = path[t]
            pose = (x - 5, y - 2, 4.0, 0.4)
            r = cr.query(0, t, pose)
            assert cs.query(0, t, pose).tolist() == r.tolist()
            q = cq.query(0, t, pose)
            if t % 2 == 0:
                assert q.tolist() == r.tolist()
            elif len(r):
                seen += 1
                fewer += q["pixels"].sum() < r["pixels"].sum()
        assert seen > 0 and fewer == seen
    b = vp4d.WorldBuilder(np.zeros((NX, NY)), cell_size=1.0, horizon=STEPS, step=1.0)
    with pytest.raises(vp4d.InvalidArgumentError, match="one frame per step"):
        b.add_mesh_actor(None, at, poses=path, frames=np.array([av] * (STEPS - 1)))
    with pytest.raises(vp4d.InvalidArgumentError, match="exactly one of vertices and frames"):
        b.add_mesh_actor(av, at, poses=path, frames=np.array([av] * STEPS))
    with pytest.raises(vp4d.InvalidArgumentError, match="face_count"):
        b.add_mesh_actor(None, at, poses=path, face_ids=np.arange(12) // 2, frames=np.array([av] * STEPS), face_names=["a"])
