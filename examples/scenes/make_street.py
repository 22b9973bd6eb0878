#!/usr/bin/env python3
"""Writes the street set of vp4d's examples as a binary glTF 2.0 file.

No dependencies beyond the Python standard library, and deterministic: the
same arguments always write the same bytes (tests/scenes.rs checks that the
checked-in street.glb is what this script writes).

    python3 examples/scenes/make_street.py examples/scenes/street.glb
    python3 examples/scenes/make_street.py --detail 8 --blocks 5 /tmp/city.glb

The scene is authored in vp4d's frame (metres, z up, yaw 0 along +x) and
written in glTF's (+Y up): glTF (X, Y, Z) = vp4d (x, z, -y), so that vp4d's
importer, which maps vp4d (x, y, z) = glTF (x, -z, y), lands every vertex
where it was authored.

What is in it (the default street):
- a street along x with buildings on both sides (y < -8 and y > 8);
- a footbridge across the street, deck from z = 6.0 to 6.6 m at x in
  [-2, 2], on two pillars at the kerbs: drones flying at 4 m pass under it;
- an arch over a side passage (a gap between two buildings at y > 8), its
  opening 5 m high;
- a tree with a trunk and a canopy from 3 to 7 m;
- two walking actors ("Walker.A", "Walker.B": animated mesh nodes, linear
  translation and rotation keys every 0.5 s over 10 s);
- two cameras ("Cam.A", "Cam.B") at 4 m altitude, tilted 70 degrees from
  straight down.

`--blocks N` repeats the street N times along y (a city grid) and
`--detail K` cuts every facade into K x K quads and rounds the canopies
further: the benchmark's large set (`--detail 8 --blocks 5`: 53,410
triangles; the street itself has 368).
"""

import argparse
import json
import math
import struct

# ---------------------------------------------------------------- geometry


class Mesh:
    """Triangles in vp4d's frame, vertices shared within one mesh."""

    def __init__(self):
        self.vertices = []
        self.triangles = []

    def vertex(self, p):
        self.vertices.append(tuple(float(c) for c in p))
        return len(self.vertices) - 1

    def quad(self, a, b, c, d, detail=1):
        """A planar quad a-b-c-d (counter-clockwise seen from outside), cut
        into detail x detail quads of two triangles each."""
        grid = []
        for r in range(detail + 1):
            v = r / detail
            row = []
            for s in range(detail + 1):
                u = s / detail
                # Bilinear in the quad's corners (planar quads stay planar).
                p = [
                    (1 - u) * (1 - v) * a[k] + u * (1 - v) * b[k] + u * v * c[k] + (1 - u) * v * d[k]
                    for k in range(3)
                ]
                row.append(self.vertex(p))
            grid.append(row)
        for r in range(detail):
            for s in range(detail):
                i00, i01 = grid[r][s], grid[r][s + 1]
                i10, i11 = grid[r + 1][s], grid[r + 1][s + 1]
                self.triangles.append((i00, i01, i11))
                self.triangles.append((i00, i11, i10))

    def box(self, lo, hi, detail=1, bottom=False):
        """An axis-aligned box, faces wound outward."""
        (x0, y0, z0), (x1, y1, z1) = lo, hi
        p = lambda x, y, z: (x, y, z)  # noqa: E731
        self.quad(p(x1, y0, z0), p(x1, y1, z0), p(x1, y1, z1), p(x1, y0, z1), detail)  # +x
        self.quad(p(x1, y1, z0), p(x0, y1, z0), p(x0, y1, z1), p(x1, y1, z1), detail)  # +y
        self.quad(p(x0, y1, z0), p(x0, y0, z0), p(x0, y0, z1), p(x0, y1, z1), detail)  # -x
        self.quad(p(x0, y0, z0), p(x1, y0, z0), p(x1, y0, z1), p(x0, y0, z1), detail)  # -y
        self.quad(p(x0, y0, z1), p(x1, y0, z1), p(x1, y1, z1), p(x0, y1, z1), detail)  # top
        if bottom:
            self.quad(p(x0, y0, z0), p(x0, y1, z0), p(x1, y1, z0), p(x1, y0, z0), detail)

    def prism(self, cx, cy, radius, z0, z1, sides):
        """A vertical prism (a trunk, a pillar) with its top."""
        ring = [
            (cx + radius * math.cos(2 * math.pi * k / sides), cy + radius * math.sin(2 * math.pi * k / sides))
            for k in range(sides)
        ]
        for k in range(sides):
            (ax, ay), (bx, by) = ring[k], ring[(k + 1) % sides]
            self.quad((ax, ay, z0), (bx, by, z0), (bx, by, z1), (ax, ay, z1))
        top = [self.vertex((x, y, z1)) for x, y in ring]
        for k in range(1, sides - 1):
            self.triangles.append((top[0], top[k], top[k + 1]))

    def ellipsoid(self, c, r, rings, segments):
        """A closed UV ellipsoid (a canopy), wound outward."""
        top = self.vertex((c[0], c[1], c[2] + r[2]))
        bands = []
        for i in range(1, rings):
            th = math.pi * i / rings
            band = []
            for k in range(segments):
                ph = 2 * math.pi * k / segments
                band.append(
                    self.vertex(
                        (
                            c[0] + r[0] * math.sin(th) * math.cos(ph),
                            c[1] + r[1] * math.sin(th) * math.sin(ph),
                            c[2] + r[2] * math.cos(th),
                        )
                    )
                )
            bands.append(band)
        bottom = self.vertex((c[0], c[1], c[2] - r[2]))
        n = segments
        for k in range(n):
            self.triangles.append((top, bands[0][k], bands[0][(k + 1) % n]))
        for b in range(len(bands) - 1):
            for k in range(n):
                a0, a1 = bands[b][k], bands[b][(k + 1) % n]
                b0, b1 = bands[b + 1][k], bands[b + 1][(k + 1) % n]
                self.triangles.append((a0, b0, b1))
                self.triangles.append((a0, b1, a1))
        for k in range(n):
            self.triangles.append((bottom, bands[-1][(k + 1) % n], bands[-1][k]))


def person():
    """A walker in its own frame (x forward, y left, z up, feet at z = 0):
    legs, torso and head as boxes, about 0.5 x 0.4 x 1.8 m."""
    m = Mesh()
    m.box((-0.1, -0.2, 0.0), (0.1, -0.03, 0.85))
    m.box((-0.1, 0.03, 0.0), (0.1, 0.2, 0.85))
    m.box((-0.15, -0.25, 0.85), (0.15, 0.25, 1.5))
    m.box((-0.1, -0.1, 1.5), (0.12, 0.1, 1.8))
    return m


# --------------------------------------------------------------- the scene


def street(detail, blocks):
    """Static meshes: (name, Mesh) in vp4d's frame."""
    meshes = []
    for b in range(blocks):
        dy = 40.0 * b
        north, south = Mesh(), Mesh()
        # Buildings on the south side (y < -8) and the north side (y > 8),
        # with a side passage on the north at x in [4, 8].
        for x0, x1, h in [(-30, -18, 12), (-17, -6, 9), (-5, 6, 14), (7, 18, 10), (19, 30, 11)]:
            south.box((x0, -20 + dy, 0), (x1, -8 + dy, h), detail)
        for x0, x1, h in [(-30, -20, 10), (-19, -9, 13), (-8, 4, 9), (8, 18, 12), (19, 30, 9)]:
            north.box((x0, 8 + dy, 0), (x1, 20 + dy, h), detail)
        meshes.append((f"Buildings.South.{b}", south))
        meshes.append((f"Buildings.North.{b}", north))
        arch = Mesh()
        # The arch over the passage between x = 4 and x = 8: two piers and a
        # lintel whose underside is 5 m up.
        arch.box((4, 8 + dy, 0), (4.6, 9 + dy, 7), detail)
        arch.box((7.4, 8 + dy, 0), (8, 9 + dy, 7), detail)
        arch.box((4, 8 + dy, 5), (8, 9 + dy, 7), detail)
        meshes.append((f"Arch.{b}", arch))
        bridge = Mesh()
        # The footbridge: deck over the whole street, two pillars at the kerbs.
        bridge.box((-2, -8 + dy, 6.0), (2, 8 + dy, 6.6), detail, bottom=True)
        bridge.prism(0, -7.5 + dy, 0.3, 0, 6.0, 8)
        bridge.prism(0, 7.5 + dy, 0.3, 0, 6.0, 8)
        meshes.append((f"Footbridge.{b}", bridge))
        tree = Mesh()
        tree.prism(-12, 5 + dy, 0.25, 0, 3.5, 8)
        tree.ellipsoid((-12, 5 + dy, 5.0), (2.2, 2.2, 2.0), 4 + 2 * detail, 8 + 4 * detail)
        meshes.append((f"Tree.{b}", tree))
    return meshes


STEP = 0.5
DURATION = 10.0


def walker_keys(name):
    """(times, translations, yaws) in vp4d's frame for one walker."""
    times = [STEP * k for k in range(int(DURATION / STEP) + 1)]
    keys = []
    for t in times:
        if name == "Walker.A":
            # Walks east along the street, drifting towards the north kerb.
            x, y = -14.0 + 2.0 * t, -2.0 + 0.35 * t
            yaw = math.atan2(0.35, 2.0)
        else:
            # Walks west, then turns into the passage under the arch.
            if t <= 6.0:
                x, y, yaw = 14.0 - 1.5 * t, 3.0, math.pi
            else:
                u = t - 6.0
                x, y, yaw = 5.0 + 0.25 * u, 3.0 + 1.4 * u, math.pi / 2 - 0.18
        keys.append((x, y, yaw))
    return times, keys


CAMERAS = [
    # name, position (vp4d), yaw, tilt from straight down
    ("Cam.A", (-22.0, -5.0, 4.0), 0.0, math.radians(70)),
    ("Cam.B", (22.0, 5.0, 4.0), math.pi, math.radians(70)),
]


# ------------------------------------------------------------ glTF writing


def to_gltf(p):
    """vp4d (x, y, z) -> glTF (x, z, -y)."""
    return (p[0], p[2], -p[1])


def quat_from_matrix(m):
    """Unit quaternion (x, y, z, w) of a rotation matrix given as columns."""
    (m00, m10, m20), (m01, m11, m21), (m02, m12, m22) = m
    tr = m00 + m11 + m22
    if tr > 0:
        s = 0.5 / math.sqrt(tr + 1.0)
        q = ((m21 - m12) * s, (m02 - m20) * s, (m10 - m01) * s, 0.25 / s)
    elif m00 > m11 and m00 > m22:
        s = 2.0 * math.sqrt(1.0 + m00 - m11 - m22)
        q = (0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s)
    elif m11 > m22:
        s = 2.0 * math.sqrt(1.0 + m11 - m00 - m22)
        q = ((m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m22 - m00 - m11)
        q = ((m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s)
    n = math.sqrt(sum(c * c for c in q))
    return tuple(c / n for c in q)


def yaw_quat(yaw):
    """glTF rotation of a vp4d heading: about glTF +Y (vp4d's up) by yaw."""
    return (0.0, math.sin(yaw / 2), 0.0, math.cos(yaw / 2))


def camera_quat(yaw, tilt):
    """glTF rotation of a camera (looking along its local -Z, +Y up) whose
    view direction has heading `yaw` and is `tilt` from straight down."""
    d = (math.cos(yaw) * math.sin(tilt), math.sin(yaw) * math.sin(tilt), -math.cos(tilt))
    fwd = to_gltf(d)
    up_world = (0.0, 1.0, 0.0)

    def cross(a, b):
        return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])

    def norm(a):
        n = math.sqrt(sum(c * c for c in a))
        return tuple(c / n for c in a)

    right = norm(cross(fwd, up_world))
    up = cross(right, fwd)
    back = tuple(-c for c in fwd)
    return quat_from_matrix((right, up, back))


class Writer:
    def __init__(self):
        self.bin = bytearray()
        self.doc = {
            "asset": {"version": "2.0", "generator": "vp4d examples/scenes/make_street.py"},
            "scene": 0,
            "scenes": [{"name": "Street", "nodes": [], "extras": {"vp4d": {"step": STEP}}}],
            "nodes": [],
            "meshes": [],
            "cameras": [],
            "accessors": [],
            "bufferViews": [],
            "buffers": [],
            "animations": [],
        }

    def view(self, data, target=None):
        while len(self.bin) % 4:
            self.bin.append(0)
        v = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if target:
            v["target"] = target
        self.bin.extend(data)
        self.doc["bufferViews"].append(v)
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, kind, rows, component, target=None, minmax=False):
        width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[kind]
        fmt = {5126: "f", 5125: "I"}[component]
        flat = [c for r in rows for c in (r if isinstance(r, tuple) else (r,))]
        assert len(flat) == width * len(rows)
        a = {
            "bufferView": self.view(struct.pack(f"<{len(flat)}{fmt}", *flat), target),
            "componentType": component,
            "count": len(rows),
            "type": kind,
        }
        if minmax:
            cols = list(zip(*[(r if isinstance(r, tuple) else (r,)) for r in rows]))
            # min/max of the values as stored (f32), as the spec requires.
            f32 = lambda v: struct.unpack("<f", struct.pack("<f", v))[0]  # noqa: E731
            a["min"] = [min(f32(v) for v in c) for c in cols]
            a["max"] = [max(f32(v) for v in c) for c in cols]
        self.doc["accessors"].append(a)
        return len(self.doc["accessors"]) - 1

    def mesh(self, name, m):
        pos = self.accessor("VEC3", [to_gltf(v) for v in m.vertices], 5126, 34962, minmax=True)
        idx = self.accessor("SCALAR", [i for t in m.triangles for i in t], 5125, 34963)
        self.doc["meshes"].append({"name": name, "primitives": [{"attributes": {"POSITION": pos}, "indices": idx}]})
        return len(self.doc["meshes"]) - 1

    def node(self, node):
        self.doc["nodes"].append(node)
        n = len(self.doc["nodes"]) - 1
        self.doc["scenes"][0]["nodes"].append(n)
        return n

    def glb(self):
        self.doc["buffers"] = [{"byteLength": len(self.bin)}]
        self.doc = {k: v for k, v in self.doc.items() if v != []}
        text = json.dumps(self.doc, separators=(",", ":")).encode()
        text += b" " * (-len(text) % 4)
        data = bytes(self.bin) + b"\0" * (-len(self.bin) % 4)
        total = 12 + 8 + len(text) + 8 + len(data)
        out = struct.pack("<4sII", b"glTF", 2, total)
        out += struct.pack("<I4s", len(text), b"JSON") + text
        out += struct.pack("<I4s", len(data), b"BIN\0") + data
        return out


def build(detail, blocks):
    w = Writer()
    for name, m in street(detail, blocks):
        w.node({"name": name, "mesh": w.mesh(name, m)})
    body = w.mesh("Walker", person())
    for name in ["Walker.A", "Walker.B"]:
        times, keys = walker_keys(name)
        x, y, yaw = keys[0]
        n = w.node({"name": name, "mesh": body, "translation": list(to_gltf((x, y, 0.0))), "rotation": list(yaw_quat(yaw))})
        t_in = w.accessor("SCALAR", times, 5126, minmax=True)
        t_out = w.accessor("VEC3", [to_gltf((x, y, 0.0)) for x, y, _ in keys], 5126)
        r_out = w.accessor("VEC4", [yaw_quat(yaw) for _, _, yaw in keys], 5126)
        w.doc["animations"].append(
            {
                "name": f"{name}.walk",
                "samplers": [
                    {"input": t_in, "output": t_out, "interpolation": "LINEAR"},
                    {"input": t_in, "output": r_out, "interpolation": "LINEAR"},
                ],
                "channels": [
                    {"sampler": 0, "target": {"node": n, "path": "translation"}},
                    {"sampler": 1, "target": {"node": n, "path": "rotation"}},
                ],
            }
        )
    for name, pos, yaw, tilt in CAMERAS:
        w.doc["cameras"].append(
            {
                "name": name,
                "type": "perspective",
                # 4000 x 3000 at a 2000 px focal length: yfov = 2 atan(1500 / 2000).
                "perspective": {"yfov": 2 * math.atan(1500 / 2000), "aspectRatio": 4 / 3, "znear": 0.05, "zfar": 200},
            }
        )
        w.node(
            {
                "name": name,
                "camera": len(w.doc["cameras"]) - 1,
                "translation": list(to_gltf(pos)),
                "rotation": list(camera_quat(yaw, tilt)),
            }
        )
    return w.glb()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", help="the .glb file to write")
    ap.add_argument("--detail", type=int, default=1, help="facade subdivision (1: plain boxes)")
    ap.add_argument("--blocks", type=int, default=1, help="street blocks along y")
    args = ap.parse_args()
    if args.detail < 1 or args.blocks < 1:
        ap.error("--detail and --blocks must be >= 1")
    data = build(args.detail, args.blocks)
    with open(args.out, "wb") as f:
        f.write(data)


if __name__ == "__main__":
    main()
