#!/usr/bin/env python3
"""Writes the bundled example scenarios of vp4d (native schema v1).

One scenario per row of the VP4D thesis's Table 3.1 (split, large, merge,
corridor, forest, bottleneck), plus `tiny.json` / `tiny.toml`, a 10 x 10 world
that shows the JSON and TOML spellings of the same schema. The maps and the
trajectories are designed here; nothing is taken from the GreedyPerspectives
data.

Standard library only (no numpy). Run from anywhere:

    python3 examples/scenarios/generate.py          # (re)write every file
    python3 examples/scenarios/generate.py --check  # only check and draw the maps

Every scenario shares these settings (thesis 3.9.2, adapted):
  * camera: focal 2500 px, 4000 x 3000 px, tilt 1.4 rad from straight down
    (about 10 degrees below the horizon); drones at z = 5 m;
  * time step 1.0 s and drone limits 1.5 m/s, 0.8 rad/s, so that a drone can
    move one 1 m cell (diagonals included, 1.41 m) and turn one of the 8
    lattice headings (0.785 rad) per step. The thesis's 0.3 s steps with
    0.8 m/s would be less than a cell per step on these 1 m maps;
  * actors walk 1.0 - 1.5 m/s on smooth paths, yaw along the walking
    direction (yaw 0 = +x, counter-clockwise), on free ground (height 0),
    safety radius 0.5 m; drones have a safety radius of 0.4 m.

The script checks its own output (actors on free ground with a 0.3 m body
clearance, walking speeds, actor separation, drone starts free and clear of
the actors) before writing anything.
"""

import json
import math
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))

STEP = 1.0
DRONE_Z = 5.0
CAMERA = {"focal_px": 2500.0, "width": 4000, "height": 3000, "tilt": 1.4}
LIMITS = {"max_speed": 1.5, "max_yaw_rate": 0.8}
DRONE_SAFETY = 0.4
ACTOR_SAFETY = 0.5
FREE_GROUND = 2.5  # actors never stand in a cell at least this high

BOX = {"type": "box", "length": 0.5, "width": 0.6, "height": 1.8}
BOX_TRI = {"type": "box", "length": 0.5, "width": 0.6, "height": 1.8, "faces": "triangles"}
CYL = {"type": "cylinder", "sides": 8, "radius": 0.35, "height": 1.8}


def wedge_mesh():
    """A small triangle-mesh actor: a 1.7 m triangular prism whose sharp edge
    points forward (+x). Six vertices, eight triangles wound counter-clockwise
    seen from outside; each rectangular side is one face of two triangles."""
    outline = [(0.35, 0.0), (-0.25, 0.3), (-0.25, -0.3)]  # counter-clockwise
    h = 1.7
    verts = [[x, y, 0.0] for x, y in outline] + [[x, y, h] for x, y in outline]
    tris = []
    for k in range(3):
        b0, b1, t0, t1 = k, (k + 1) % 3, k + 3, (k + 1) % 3 + 3
        tris += [[b0, b1, t1], [b0, t1, t0]]
    tris.append([3, 4, 5])  # top, normal +z
    tris.append([0, 2, 1])  # bottom, normal -z
    # Check the winding: every normal points away from the centroid.
    c = [sum(v[a] for v in verts) / len(verts) for a in range(3)]
    for t in tris:
        p = [verts[i] for i in t]
        u = [p[1][a] - p[0][a] for a in range(3)]
        w = [p[2][a] - p[0][a] for a in range(3)]
        n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
        m = [sum(q[a] for q in p) / 3 - c[a] for a in range(3)]
        assert sum(n[a] * m[a] for a in range(3)) > 0, t
    faces = [[0, 1], [2, 3], [4, 5], [6], [7]]
    return {"type": "mesh", "vertices": verts, "triangles": tris, "faces": faces}


MESH = wedge_mesh()


# ---------------------------------------------------------------- maps


class Map:
    """heights[i][j]: cell x in [i, i+1), y in [j, j+1), 1 m cells, origin 0."""

    def __init__(self, nx, ny):
        self.nx, self.ny = nx, ny
        self.h = [[0.0] * ny for _ in range(nx)]

    def rect(self, x0, x1, y0, y1, height):
        """Fills cells i in [x0, x1), j in [y0, y1)."""
        for i in range(max(0, x0), min(self.nx, x1)):
            for j in range(max(0, y0), min(self.ny, y1)):
                self.h[i][j] = float(height)

    def at(self, x, y):
        i, j = math.floor(x), math.floor(y)
        if 0 <= i < self.nx and 0 <= j < self.ny:
            return self.h[i][j]
        return None

    def obstacles(self, z):
        return sum(1 for col in self.h for v in col if v >= z)


class Rng:
    """A small deterministic generator (xorshift64*), so that the maps do not
    depend on the Python version."""

    def __init__(self, seed):
        self.s = seed & 0xFFFFFFFFFFFFFFFF or 1

    def random(self):
        s = self.s
        s ^= (s >> 12)
        s ^= (s << 25) & 0xFFFFFFFFFFFFFFFF
        s ^= (s >> 27)
        self.s = s
        return ((s * 0x2545F4914F6CDD1D) & 0xFFFFFFFFFFFFFFFF) / 2.0**64

    def uniform(self, lo, hi):
        return lo + (hi - lo) * self.random()


# ---------------------------------------------------------------- paths


def round_corners(points, r):
    """Inserts a point `r` before and after each interior waypoint, so that
    the smoothing below rounds each corner locally."""
    out = [points[0]]
    for k in range(1, len(points) - 1):
        p = points[k]
        for q in (points[k - 1], points[k + 1]):
            d = math.dist(p, q)
            t = min(r, 0.45 * d) / d
            pt = (p[0] + (q[0] - p[0]) * t, p[1] + (q[1] - p[1]) * t)
            if q is points[k - 1]:
                before = pt
            else:
                after = pt
        out += [before, p, after]
    out.append(points[-1])
    return out


def chaikin(points, iterations=5):
    """Corner cutting; the ends stay fixed. Converges to a smooth curve."""
    pts = list(points)
    for _ in range(iterations):
        new = [pts[0]]
        for a, b in zip(pts, pts[1:]):
            new.append((0.75 * a[0] + 0.25 * b[0], 0.75 * a[1] + 0.25 * b[1]))
            new.append((0.25 * a[0] + 0.75 * b[0], 0.25 * a[1] + 0.75 * b[1]))
        new.append(pts[-1])
        pts = new
    return pts


def smooth_path(waypoints, corner=None):
    pts = round_corners(waypoints, corner) if corner else waypoints
    return chaikin(pts)


def path_length(poly):
    return sum(math.dist(a, b) for a, b in zip(poly, poly[1:]))


def point_at(poly, s):
    """Position and tangent yaw at arc length s along a dense polyline."""
    acc = 0.0
    for a, b in zip(poly, poly[1:]):
        d = math.dist(a, b)
        if acc + d >= s or b is poly[-1]:
            t = 0.0 if d == 0 else min(1.0, max(0.0, (s - acc) / d))
            return (a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)
        acc += d
    return poly[-1]


def yaw_at(poly, s, total):
    lo, hi = max(0.0, s - 0.3), min(total, s + 0.3)
    a, b = point_at(poly, lo), point_at(poly, hi)
    return math.atan2(b[1] - a[1], b[0] - a[0])


def walk(poly, speed, steps, start=0.0):
    """One pose [x, y, yaw] per step, walking `speed` m/s from arc length
    `start`; rounded to millimetres and milliradians."""
    total = path_length(poly)
    need = start + speed * STEP * (steps - 1)
    assert need <= total + 1e-9, f"path too short: {total:.2f} m < {need:.2f} m"
    traj = []
    for k in range(steps):
        s = start + speed * STEP * k
        x, y = point_at(poly, s)
        traj.append([round(x, 3), round(y, 3), round(yaw_at(poly, s, total), 3)])
    return traj


def towards(p, q):
    return round(math.atan2(q[1] - p[1], q[0] - p[0]), 3)


# ---------------------------------------------------------------- scenarios


class Scenario:
    def __init__(self, name, comment, m, steps, source):
        self.name, self.comment, self.map, self.steps = name, comment, m, steps
        self.source = source  # ("heights",) | ("csv", layout) | ("npy",)
        self.actors, self.drones = [], []
        self.render_scale = None  # the file's default render scale, if not 1

    def actor(self, name, shape, traj):
        assert len(traj) == self.steps, (name, len(traj))
        self.actors.append({"name": name, "shape": shape, "trajectory": traj})

    def drone(self, name, x, y, yaw=None, look_at=None):
        if look_at is not None:
            yaw = towards((x, y), look_at)
        self.drones.append({"name": name, "start": [float(x), float(y), DRONE_Z, float(yaw)]})

    def centroid0(self):
        ps = [a["trajectory"][0] for a in self.actors]
        return (sum(p[0] for p in ps) / len(ps), sum(p[1] for p in ps) / len(ps))


def check(sc, collision):
    m = sc.map
    for a in sc.actors:
        tr = a["trajectory"]
        for t, (x, y, yaw) in enumerate(tr):
            for dx in (-0.3, 0.0, 0.3):
                for dy in (-0.3, 0.0, 0.3):
                    h = m.at(x + dx, y + dy)
                    assert h is not None, f"{sc.name}/{a['name']} t={t} off the map"
                    assert h == 0.0, f"{sc.name}/{a['name']} t={t} ({x}, {y}) touches a {h} m cell"
            if t:
                px, py, pyaw = tr[t - 1]
                v = math.hypot(x - px, y - py) / STEP
                assert 0.9 <= v <= 1.55, f"{sc.name}/{a['name']} t={t} speed {v:.2f}"
                dyaw = (yaw - pyaw + math.pi) % (2 * math.pi) - math.pi
                assert abs(dyaw) < 1.0, f"{sc.name}/{a['name']} t={t} turns {dyaw:.2f} rad"
    for t in range(sc.steps):
        for p, a in enumerate(sc.actors):
            for b in sc.actors[p + 1:]:
                pa, pb = a["trajectory"][t], b["trajectory"][t]
                d = math.hypot(pa[0] - pb[0], pa[1] - pb[1])
                assert d >= 1.0, f"{sc.name}: {a['name']} and {b['name']} {d:.2f} m apart at t={t}"
    cells = set()
    for d in sc.drones:
        x, y, z, _ = d["start"]
        h = m.at(x, y)
        assert h is not None and h < z, f"{sc.name}/{d['name']} starts in an obstacle"
        cell = (math.floor(x), math.floor(y))
        assert cell not in cells, f"{sc.name}/{d['name']} shares a start cell"
        cells.add(cell)
        for a in sc.actors:
            ax, ay, _ = a["trajectory"][0]
            assert math.hypot(ax - x, ay - y) > ACTOR_SAFETY + DRONE_SAFETY + 0.1, (sc.name, d["name"], a["name"])
        for e in sc.drones:
            if e is not d:
                ex, ey = e["start"][:2]
                assert math.hypot(ex - x, ey - y) >= 2 * DRONE_SAFETY + 0.1, (d["name"], e["name"])
    obstacles = m.obstacles(DRONE_Z)
    assert (obstacles > 0) == collision, f"{sc.name}: {obstacles} obstacle cells at {DRONE_Z} m"


def draw(sc):
    """ASCII picture, y up: '#' blocks flight, '+' occludes only, digits actors."""
    m = sc.map
    grid = [["#" if m.h[i][j] >= DRONE_Z else "+" if m.h[i][j] > 0 else "." for j in range(m.ny)] for i in range(m.nx)]
    for k, a in enumerate(sc.actors):
        for x, y, _ in a["trajectory"]:
            grid[math.floor(x)][math.floor(y)] = str(k)
    for d in sc.drones:
        x, y = d["start"][:2]
        grid[math.floor(x)][math.floor(y)] = "D"
    lines = ["".join(grid[i][j] for i in range(m.nx)) for j in reversed(range(m.ny))]
    return f"{sc.name}: {len(sc.drones)} drones, {len(sc.actors)} actors, {sc.steps} steps, " \
        f"{m.obstacles(DRONE_Z)} obstacle cells\n" + "\n".join(lines)


def split():
    m = Map(30, 30)
    m.rect(13, 17, 13, 17, 8.0)  # the obstacle the group splits around
    m.rect(6, 8, 23, 25, 6.0)  # two pillars
    m.rect(22, 24, 5, 7, 6.5)
    m.rect(9, 10, 5, 7, 2.0)  # low boulders: occlusion only
    m.rect(20, 21, 23, 25, 1.5)
    m.rect(26, 28, 12, 13, 3.0)
    sc = Scenario("split", [
        "Split (thesis Table 3.1): two actors walk east side by side, split around",
        "a 4 x 4 m, 8 m tall block (one north, one south) and merge again behind it.",
        "Pillars (6 m) block flight too; low boulders only occlude.",
    ], m, 15, ("heights",))
    for name, lane, detour, shape in (("north", 15.6, 18.6, BOX), ("south", 14.4, 11.4, BOX)):
        path = smooth_path([(5.5, lane), (9, lane), (12, detour), (17.5, detour), (20.5, lane), (26, lane)])
        sc.actor(name, shape, walk(path, 1.4, sc.steps))
    c = sc.centroid0()
    for name, x, y in (("d0", 2.5, 19.5), ("d1", 2.5, 10.5), ("d2", 8.5, 20.5), ("d3", 8.5, 9.5)):
        sc.drone(name, x, y, look_at=c)
    return sc, True


def large():
    m = Map(30, 30)
    lanes = [2.5, 7.5, 12.5, 17.5, 22.5, 27.5]
    heights = [1.5, 2.0, 3.0, 4.0, 4.5, 3.5, 2.5]
    for c, i in enumerate((8, 12, 16, 20)):
        # A wall across the map at x = i with a 3 m gap at every lane.
        for j in range(30):
            if all(abs(j + 0.5 - lane) > 1.0 for lane in lanes):
                m.h[i][j] = heights[(c + j // 5) % len(heights)]
    for i, j, h in ((4, 5, 1.0), (5, 15, 1.2), (25, 10, 1.0), (24, 20, 2.0), (10, 25, 1.0), (18, 5, 1.2)):
        m.h[i][j] = h  # crates
    sc = Scenario("large", [
        "Large (thesis Table 3.1): 18 drones film six actors crossing a series of",
        "short walls (1.5 - 4.5 m, all below the 5 m flight altitude): the walls",
        "occlude but never block flight. Three actors walk east, three west,",
        "through 3 m gaps; three drones start near each actor.",
    ], m, 10, ("csv", "xy"))
    shapes = [BOX, CYL, BOX_TRI, CYL, BOX, CYL]
    for k, lane in enumerate(lanes):
        east = k % 2 == 0
        xs = [3.0, 7.0, 11.0, 15.0, 19.0] if east else [27.0, 23.0, 19.0, 15.0, 11.0]
        wiggle = [0.0, 0.3, -0.3, 0.3, 0.0]
        path = smooth_path([(x, lane + w) for x, w in zip(xs, wiggle)])
        traj = walk(path, 1.5, sc.steps)
        sc.actor(f"walker{k}", shapes[k], traj)
        x0, y0 = traj[0][0], traj[0][1]
        back, front = (x0 - 1.5, x0 + 2.5) if east else (x0 + 1.5, x0 - 2.5)
        sc.drone(f"d{3 * k}", back, lane - 1, look_at=(x0, y0))
        sc.drone(f"d{3 * k + 1}", back, lane + 1, look_at=(x0, y0))
        sc.drone(f"d{3 * k + 2}", front, min(lane + 2, 29.5), look_at=(x0, y0))
    return sc, False


def merge():
    m = Map(30, 30)
    m.rect(12, 30, 0, 17, 9.0)  # the inner block of the corner
    m.rect(12, 15, 0, 6, 3.0)  # a low annex: drones may fly over it
    m.rect(0, 4, 2, 8, 7.0)  # west side of the street
    m.rect(0, 4, 10, 16, 3.0)
    m.rect(0, 4, 18, 30, 8.0)
    m.rect(5, 11, 25, 30, 6.0)  # north side of the street
    m.rect(13, 19, 26, 30, 2.5)
    m.rect(21, 30, 25, 30, 7.0)
    sc = Scenario("merge", [
        "Merge (thesis Table 3.1): an L-shaped street around the corner of a 9 m",
        "block. One actor walks north then turns east (outer lane), the other",
        "walks west then turns south (inner lane): they pass each other at the",
        "corner around t = 11, where the drones can hand them over.",
    ], m, 17, ("npy",))
    a = smooth_path([(7.0, 7.0), (7.0, 21.0), (22.0, 21.0)], corner=4.0)
    b = smooth_path([(24.0, 19.5), (9.5, 19.5), (9.5, 8.0)], corner=3.0)
    sc.actor("northbound", CYL, walk(a, 1.2, sc.steps))
    sc.actor("westbound", CYL, walk(b, 1.2, sc.steps))
    a0, b0 = (7.0, 7.0), (24.0, 19.5)
    sc.drone("d0", 5.5, 3.5, look_at=a0)
    sc.drone("d1", 10.5, 4.5, look_at=a0)
    sc.drone("d2", 27.5, 22.5, look_at=b0)
    sc.drone("d3", 27.5, 18.5, look_at=b0)
    return sc, True


def corridor():
    m = Map(30, 30)
    for i in range(8, 22):
        # Two-cell-thick walls, 6 - 9 m, around a 3 m wide corridor (y 13..16).
        m.rect(i, i + 1, 11, 13, 6.0 + (i * 7 % 4))
        m.rect(i, i + 1, 16, 18, 6.0 + (i * 5 % 4))
    m.rect(25, 26, 9, 11, 7.0)  # pillars beyond the exit
    m.rect(25, 26, 18, 20, 7.0)
    m.rect(4, 5, 5, 6, 1.5)  # a crate and a low wall at the entrance
    m.rect(3, 6, 25, 26, 2.0)
    sc = Scenario("corridor", [
        "Corridor (thesis Table 3.1): two actors converge from the open west side",
        "and walk in single file through a 3 m wide, 14 m long corridor between",
        "6 - 9 m walls; the drones start outside it and must follow them in.",
    ], m, 17, ("heights",))
    a = smooth_path([(3.5, 10.0), (6.0, 12.5), (8.5, 14.5), (27.0, 14.5)])
    b = smooth_path([(1.5, 19.0), (4.5, 17.0), (8.5, 14.5), (27.0, 14.5)])
    sc.actor("leader", BOX, walk(a, 1.4, sc.steps))
    sc.actor("follower", CYL, walk(b, 1.3, sc.steps))
    sc.drone("d0", 1.5, 7.5, look_at=(3.5, 10.0))
    sc.drone("d1", 2.5, 23.5, look_at=(1.5, 19.0))
    return sc, True


def corridor8():
    m = Map(30, 30)
    for i in range(6, 26):
        # Two-cell-thick 7 - 8 m walls around a 1 m wide corridor (y 14..15).
        m.rect(i, i + 1, 12, 14, 7.0 + (i % 2))
        m.rect(i, i + 1, 15, 17, 7.0 + ((i + 1) % 2))
    sc = Scenario("corridor-8", [
        "Corridor for the ego-centric test of thesis 3.10.1 (Figure 3.13, Table",
        "3.3): 8 steps, 2 drones, 2 actors walking one behind the other into a",
        "1 m wide corridor between 7 - 8 m walls. The drones start outside and",
        "can only follow in single file inside it: a greedy drone that takes",
        "the best cell behind the actors leaves the other a worse one. Rendered",
        "at 400 x 300 (render_scale 0.1), as the thesis's experiments are.",
    ], m, 8, ("heights",))
    sc.render_scale = 0.1
    sc.actor("leader", BOX, walk([(6.5, 14.5), (29.0, 14.5)], 1.3, sc.steps))
    sc.actor("follower", CYL, walk([(4.5, 14.5), (29.0, 14.5)], 1.3, sc.steps))
    sc.drone("d0", 2.5, 13.5, look_at=(6.0, 14.5))
    sc.drone("d1", 1.5, 15.5, look_at=(6.0, 14.5))
    return sc, True


def forest():
    paths = [
        ("ranger", CYL, [(1.0, 8.0), (6.0, 5.5), (11.0, 9.0), (16.0, 6.5), (21.0, 10.5), (27.0, 12.0)], 1.1),
        ("hiker", BOX, [(14.0, 1.0), (12.5, 7.0), (16.5, 13.0), (13.5, 19.0), (16.0, 26.0)], 1.2),
        ("scout", MESH, [(28.5, 27.0), (23.0, 24.5), (19.0, 19.5), (10.0, 21.0), (4.0, 17.0)], 1.25),
    ]
    smooth = {name: smooth_path(w) for name, _, w, _ in paths}
    drones = [("d0", 2.5, 14.5), ("d1", 22.5, 2.5)]
    m = Map(30, 30)
    rng = Rng(20240917)
    for i in range(30):
        for j in range(30):
            c = (i + 0.5, j + 0.5)
            near_path = any(math.dist(c, p) < 1.6 for poly in smooth.values() for p in poly)
            near_drone = any(math.dist(c, (x, y)) < 1.2 for _, x, y in drones)
            if near_path or near_drone or rng.random() > 0.3:
                continue
            # A third are shrubs below the flight altitude, the rest trees.
            m.h[i][j] = round(rng.uniform(1.0, 4.0) if rng.random() < 0.35 else rng.uniform(5.5, 12.0), 1)
    sc = Scenario("forest", [
        "Forest (thesis Table 3.1): a dense, seeded random forest: about 30 % of",
        "the cells hold a shrub (1 - 4 m, occludes) or a tree (5.5 - 12 m, blocks",
        "flight). Three actors walk winding trails that cross; only two drones.",
    ], m, 20, ("npy",))
    for name, shape, _, speed in paths:
        sc.actor(name, shape, walk(smooth[name], speed, sc.steps))
    c = sc.centroid0()
    for name, x, y in drones:
        sc.drone(name, x, y, look_at=c)
    return sc, True


def seg_dist(p, a, b):
    ab = (b[0] - a[0], b[1] - a[1])
    t = ((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / (ab[0] ** 2 + ab[1] ** 2)
    t = min(1.0, max(0.0, t))
    return math.dist(p, (a[0] + t * ab[0], a[1] + t * ab[1]))


def bottleneck():
    junction = (15.0, 15.0)
    legs = [((0.0, 25.0), junction), ((0.0, 5.0), junction), (junction, (30.0, 15.0))]
    m = Map(30, 30)
    for i in range(30):
        for j in range(30):
            d = min(seg_dist((i + 0.5, j + 0.5), a, b) for a, b in legs)
            if d < 1.5:
                continue  # the corridors (the exit one is 2 cells wide)
            if d < 5.0:
                m.h[i][j] = 7.0 + ((i + 2 * j) % 3) * 0.5
    for i, j in ((3, 14), (4, 16), (24, 24), (25, 5)):
        m.h[i][j] = 1.5  # a few boulders in the open areas
    sc = Scenario("bottleneck", [
        "Bottleneck (thesis Table 3.1): two 3 m corridors from the west merge into",
        "one 2 m gap between 7 - 8 m walls (a funnel; the walls reach the map",
        "edges, so nothing flies around it). Two actors in each corridor zip",
        "into the gap in turn; two drones follow in each corridor.",
    ], m, 11, ("csv", "yx"))
    north = smooth_path([(0.0, 25.0), junction, (30.0, 15.0)], corner=2.5)
    south = smooth_path([(0.0, 5.0), junction, (30.0, 15.0)], corner=2.5)
    leg = math.dist((0.0, 25.0), junction)
    sc.actor("n1", CYL, walk(north, 1.2, sc.steps, start=leg - 3.0))
    sc.actor("s1", BOX, walk(south, 1.2, sc.steps, start=leg - 4.5))
    sc.actor("n2", BOX, walk(north, 1.2, sc.steps, start=leg - 6.0))
    sc.actor("s2", CYL, walk(south, 1.2, sc.steps, start=leg - 7.5))
    sc.drone("d0", 6.5, 21.5, look_at=junction)
    sc.drone("d1", 8.5, 20.5, look_at=junction)
    sc.drone("d2", 5.5, 8.5, look_at=junction)
    sc.drone("d3", 7.5, 9.5, look_at=junction)
    return sc, True


def tiny():
    m = Map(10, 10)
    m.rect(4, 6, 4, 6, 6.0)  # a pillar
    m.rect(1, 2, 6, 9, 2.0)  # a low wall
    sc = Scenario("tiny", [
        "A 10 x 10 world: one mesh actor circles a 6 m pillar, one drone.",
    ], m, 6, ("heights",))
    poly = [(5.0 + 3.0 * math.cos(a), 5.0 + 3.0 * math.sin(a))
            for a in (-math.pi / 2 + k * math.pi / 60 for k in range(61))]
    sc.actor("walker", MESH, walk(poly, 1.0, sc.steps))
    sc.drone("d0", 8.5, 1.5, look_at=(5.0, 2.0))
    return sc, True


# ---------------------------------------------------------------- writers


def num(v):
    return repr(float(v)) if isinstance(v, float) else str(v)


def flow(seq):
    return "[" + ", ".join(num(v) for v in seq) + "]"


def yaml_map(d):
    return "{" + ", ".join(f"{k}: {flow(v) if isinstance(v, list) else num(v) if not isinstance(v, str) else v}"
                           for k, v in d.items()) + "}"


SETTINGS = [
    "Time step 1.0 s; drones at z = 5 m with max_speed 1.5 m/s and max_yaw_rate",
    "0.8 rad/s: on the dynamic lattice (motion: dynamic) a drone flies at most one",
    "1 m cell (1.41 m diagonally) a step within 3 m/s^2, and turns one of 16",
    "headings (the 8 refined) a step (the thesis's 0.3 s steps would be under a",
    "cell per step on 1 m cells).",
    "Camera: focal 2500 px, 4000 x 3000 px, tilt 1.4 rad from straight down.",
    "Actors walk 1.0 - 1.5 m/s on free ground, yaw along the walking direction",
    "(yaw 0 = +x, counter-clockwise); safety radii: actors 0.5 m, drones 0.4 m.",
    "Written by generate.py (python3 examples/scenarios/generate.py).",
]


def height_map_block(sc):
    """(fields for the file, side files to write {name: bytes})."""
    kind = sc.source[0]
    hm = {"cell_size": 1.0, "origin": [0.0, 0.0]}
    files = {}
    if kind == "heights":
        hm["heights"] = sc.map.h
    elif kind == "csv":
        layout = sc.source[1]
        path = f"{sc.name}-map.csv"
        hm["layout"] = layout
        hm["csv"] = path
        m = sc.map
        if layout == "xy":
            head = "# heights in metres; row i is x = i, column j is y = j\n"
            rows = [[m.h[i][j] for j in range(m.ny)] for i in range(m.nx)]
        else:
            head = "# heights in metres; row r is y = r, column c is x = c (layout: yx)\n"
            rows = [[m.h[i][j] for i in range(m.nx)] for j in range(m.ny)]
        files[path] = (head + "".join(",".join(num(v) for v in r) + "\n" for r in rows)).encode()
    else:
        path = f"{sc.name}-map.npy"
        hm["npy"] = path
        files[path] = npy_bytes(sc.map.h)
    return hm, files


def npy_bytes(rows):
    """A float64, C-order .npy (format 1.0) of a 2-D list."""
    nx, ny = len(rows), len(rows[0])
    header = "{'descr': '<f8', 'fortran_order': False, 'shape': (%d, %d), }" % (nx, ny)
    pad = (-(10 + len(header) + 1)) % 64
    header = header + " " * pad + "\n"
    out = b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode("latin1")
    return out + b"".join(struct.pack("<d", v) for r in rows for v in r)


def to_yaml(sc):
    hm, files = height_map_block(sc)
    out = [f"# {line}" for line in sc.comment] + ["#"] + [f"# {line}" for line in SETTINGS]
    out += [
        "format: vp4d-scenario",
        "version: 1",
        f"name: {sc.name}",
        "profile: native",
        "time:",
        f"  horizon: {sc.steps}",
        f"  step: {num(STEP)}",
    ]
    if sc.render_scale is not None:
        out.append(f"render_scale: {num(sc.render_scale)}")
    out += [
        "height_map:",
        f"  cell_size: {num(hm['cell_size'])}",
        f"  origin: {flow(hm['origin'])}",
    ]
    if "layout" in hm:
        out.append(f"  layout: {hm['layout']}")
    if "heights" in hm:
        out.append("  # heights[i][j] is cell x = i, y = j (metres)")
        out.append("  heights:")
        out += [f"    - {flow(r)}" for r in hm["heights"]]
    for key in ("csv", "npy"):
        if key in hm:
            out.append(f"  {key}: {hm[key]}")
    out += [
        "lattice:",
        "  headings: 8",
        "  heading_zero_yaw: 0.0",
        "  start_heading: nearest",
        "  motion: dynamic",
        "actors:",
    ]
    for a in sc.actors:
        out.append(f"  - name: {a['name']}")
        shape = a["shape"]
        if shape["type"] == "mesh":
            out.append("    shape:")
            out.append("      type: mesh")
            for key in ("vertices", "triangles", "faces"):
                out.append(f"      {key}: [" + ", ".join(flow(v) for v in shape[key]) + "]")
        else:
            out.append(f"    shape: {yaml_map(shape)}")
        out.append(f"    safety_radius: {num(ACTOR_SAFETY)}")
        out.append("    trajectory:  # [x, y, yaw] per step")
        out += [f"      - {flow(p)}" for p in a["trajectory"]]
    out.append("drones:")
    for d in sc.drones:
        out += [
            f"  - name: {d['name']}",
            f"    start: {flow(d['start'])}  # [x, y, z, yaw]",
            f"    camera: {yaml_map(CAMERA)}",
            f"    limits: {yaml_map(LIMITS)}",
            f"    safety_radius: {num(DRONE_SAFETY)}",
        ]
    return "\n".join(out) + "\n", files


def as_document(sc):
    """The scenario as plain data (for JSON and TOML)."""
    hm, files = height_map_block(sc)
    assert not files, "tiny keeps its map inline"
    return {
        "format": "vp4d-scenario",
        "version": 1,
        "name": sc.name,
        "profile": "native",
        "time": {"horizon": sc.steps, "step": STEP},
        "height_map": hm,
        "lattice": {"headings": 8, "heading_zero_yaw": 0.0, "start_heading": "nearest", "motion": "dynamic"},
        "actors": [dict(a, safety_radius=ACTOR_SAFETY) for a in sc.actors],
        "drones": [dict(d, camera=CAMERA, limits=LIMITS, safety_radius=DRONE_SAFETY) for d in sc.drones],
    }


def json_value(v, indent=0):
    """Pretty JSON with every list of numbers on one line."""
    pad = "  " * (indent + 1)
    if isinstance(v, dict):
        items = [f"{pad}{json.dumps(k)}: {json_value(x, indent + 1)}" for k, x in v.items()]
        return "{\n" + ",\n".join(items) + "\n" + "  " * indent + "}"
    if isinstance(v, list):
        if all(not isinstance(x, (list, dict)) for x in v):
            return "[" + ", ".join(json_value(x) for x in v) + "]"
        items = [pad + json_value(x, indent + 1) for x in v]
        return "[\n" + ",\n".join(items) + "\n" + "  " * indent + "]"
    if isinstance(v, str):
        return json.dumps(v)
    return num(v)


def to_json(sc):
    return json_value(as_document(sc)) + "\n"


def toml_value(v):
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return num(v)


def to_toml(sc):
    doc = as_document(sc)
    out = [f"# {line}" for line in sc.comment] + ["#"] + [f"# {line}" for line in SETTINGS]
    for key in ("format", "version", "name", "profile"):
        out.append(f"{key} = {toml_value(doc[key])}")

    def table(header, d):
        out.append("")
        out.append(header)
        for k, v in d.items():
            if isinstance(v, dict):
                continue
            if isinstance(v, list) and v and isinstance(v[0], list):
                out.append(f"{k} = [")
                out.extend(f"  {toml_value(r)}," for r in v)
                out.append("]")
            else:
                out.append(f"{k} = {toml_value(v)}")
        for k, v in d.items():
            if isinstance(v, dict):
                sub = header.strip("[]")
                table(f"[{sub}.{k}]", v)

    table("[time]", doc["time"])
    table("[height_map]", doc["height_map"])
    table("[lattice]", doc["lattice"])
    for a in doc["actors"]:
        table("[[actors]]", a)
    for d in doc["drones"]:
        table("[[drones]]", d)
    return "\n".join(out) + "\n"


def main():
    only_check = "--check" in sys.argv[1:]
    outputs = {}
    for make in (split, large, merge, corridor, corridor8, forest, bottleneck, tiny):
        sc, collision = make()
        check(sc, collision)
        print(draw(sc), end="\n\n")
        if sc.name == "tiny":
            outputs["tiny.json"] = to_json(sc).encode()
            outputs["tiny.toml"] = to_toml(sc).encode()
        else:
            text, files = to_yaml(sc)
            outputs[f"{sc.name}.yaml"] = text.encode()
            outputs.update(files)
    if only_check:
        return
    for name, data in outputs.items():
        with open(os.path.join(HERE, name), "wb") as f:
            f.write(data)
        print(f"wrote {name} ({len(data)} bytes)")


if __name__ == "__main__":
    main()
