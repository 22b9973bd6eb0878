"""Meshes the Blender test scripts build scenes from (they import it from
their own folder, which Python puts first on sys.path)."""

import bpy


def box_mesh(name, lo, hi):
    """An axis-aligned box mesh from corner `lo` to corner `hi`."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    verts = [(x, y, z) for z in (z0, z1) for y in (y0, y1) for x in (x0, x1)]
    # Corner k: x = bit 0, y = bit 1, z = bit 2; faces wound outward.
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    return mesh
