"""Image clustering from Python groups exactly as ``vp4d cluster`` does, on
a synthetic COLMAP model and a CSV of poses, and refuses bad input with
vp4d's message naming the field."""

import math
import pathlib
from typing import List, Tuple

import numpy as np
import pytest
import vp4d

# The two 2 m boxes the cameras look at: centre on the ground.
BOXES = [(-4.0, 0.0), (4.0, 0.0)]
IMAGES = 12


def _quaternion(r: np.ndarray) -> Tuple[float, float, float, float]:
    """(w, x, y, z) of a rotation matrix (Shepperd's method)."""
    t = np.trace(r)
    if t > 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = (0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s)
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
        v = [0.0, 0.0, 0.0]
        v[i] = 0.25 * s
        v[j] = (r[j, i] + r[i, j]) / s
        v[k] = (r[k, i] + r[i, k]) / s
        q = ((r[k, j] - r[j, k]) / s, v[0], v[1], v[2])
    n = math.sqrt(sum(c * c for c in q))
    return tuple(float(c / n) for c in q)  # type: ignore[return-value]


def _cameras() -> List[Tuple[np.ndarray, np.ndarray, int]]:
    """(centre, world-to-camera rotation, box looked at) of 12 images on a
    circle of radius 12, 6 m up, each looking at the nearer box's middle
    (COLMAP camera axes: +z forward, +x right, +y down)."""
    out = []
    for k in range(IMAGES):
        a = 2 * math.pi * (k + 0.5) / IMAGES
        c = np.array([12 * math.cos(a), 12 * math.sin(a), 6.0])
        b = int(c[0] > 0)
        target = np.array([BOXES[b][0], BOXES[b][1], 1.0])
        f = (target - c) / np.linalg.norm(target - c)
        r = np.cross(f, [0.0, 0.0, 1.0])
        r /= np.linalg.norm(r)
        d = np.cross(f, r)
        out.append((c, np.array([r, d, f]), b))
    return out


def _points(cams) -> List[Tuple[np.ndarray, List[int]]]:
    """Tie points on the boxes' tops and sides and on the ground around
    them, each seen by the images that look at its box from its side."""
    pts = []
    for b, (bx, by) in enumerate(BOXES):
        centre = np.array([bx, by, 0.0])
        surface = [centre + [u, v, 2.0] for u in (-0.5, 0.5) for v in (-0.5, 0.5)]
        for side in range(4):
            a = side * math.pi / 2
            n, t = np.array([math.cos(a), math.sin(a), 0.0]), np.array([-math.sin(a), math.cos(a), 0.0])
            surface += [centre + n + t * u + [0, 0, h] for u in (-0.5, 0.5) for h in (0.5, 1.5)]
        for g in range(16):
            a = 2 * math.pi * (g + 0.25) / 16
            rad = 2.0 + 0.5 * (g % 3)
            surface.append(centre + [rad * math.cos(a), rad * math.sin(a), 0.0])
        for xyz in surface:
            out = (xyz - centre) * [1, 1, 0]
            seen = []
            for i, (c, _, lb) in enumerate(cams):
                toward = (c - centre) * [1, 1, 0]
                side_ok = np.linalg.norm(out) < 0.75 or np.dot(out / np.linalg.norm(out), toward / np.linalg.norm(toward)) > 0.2
                if lb == b and side_ok:
                    seen.append(i)
            if len(seen) >= 2:
                pts.append((xyz, seen))
    return pts


def image_id(k: int) -> int:
    """Image ids a permutation of 1..12 unlike capture (name) order, so
    that ids and indices cannot be confused."""
    return (k * 5) % IMAGES + 1


@pytest.fixture(scope="module")
def colmap_text(tmp_path_factory) -> pathlib.Path:
    """The synthetic model as a COLMAP text model (doubles written exactly)."""
    d = tmp_path_factory.mktemp("colmap")
    cams = _cameras()
    (d / "cameras.txt").write_text("# CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]\n1 PINHOLE 1000 750 800 800 500 375\n")
    lines = ["# IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME", "# POINTS2D[] as (X, Y, POINT3D_ID)"]
    for k, (c, r, _) in enumerate(cams):
        q = _quaternion(r)
        t = -(r @ c)
        lines.append(" ".join(map(repr, [image_id(k), *q, *t.tolist()])) + f" 1 img_{k:02d}.jpg")
        lines.append("")
    (d / "images.txt").write_text("\n".join(lines) + "\n")
    rows = ["# POINT3D_ID X Y Z R G B ERROR TRACK[] as (IMAGE_ID, POINT2D_IDX)"]
    for p, (xyz, seen) in enumerate(_points(cams)):
        track = " ".join(f"{image_id(i)} {j}" for j, i in enumerate(seen))
        rows.append(" ".join(map(repr, [p + 1, *xyz.tolist()])) + f" 128 128 128 0 {track}")
    (d / "points3D.txt").write_text("\n".join(rows) + "\n")
    return d


@pytest.fixture(scope="module")
def poses_csv(tmp_path_factory) -> pathlib.Path:
    """The same cameras as a CSV of poses (centre and camera-to-world rotation)."""
    path = tmp_path_factory.mktemp("csv") / "poses.csv"
    rows = ["name,x,y,z,qw,qx,qy,qz"]
    for k, (c, r, _) in enumerate(_cameras()):
        rows.append(",".join([f"img_{k:02d}.jpg", *map(repr, c.tolist()), *map(repr, _quaternion(r.T))]))
    path.write_text("\n".join(rows) + "\n")
    return path


def cli_cluster(cli, model, method: str, target: str, n: int, seed: int = 0, ground=None) -> dict:
    args = ["cluster", model, "--method", method.replace("_", "-"), f"--{target}", n, "--seed", seed, "--json", "-"]
    if ground is not None:
        args += ["--ground", ",".join(map(repr, ground))]
    return cli.json(*args)


def assert_grouping_equals_cli(g: vp4d.Grouping, expected: dict) -> None:
    assert [list(map(int, grp)) for grp in g.groups] == expected["groups"]
    assert (None if g.medoids is None else list(map(int, g.medoids))) == expected["medoids"]
    info, q = g.info, expected["quality"]
    assert info.method.replace("_", "-") == expected["method"]
    assert info.groups == len(expected["groups"]) == len(g)
    assert info.mean_shared_points == q["mean_shared_points"]
    assert info.mean_view_angle_deg == q["mean_view_angle_deg"]
    assert info.mean_footprint_overlap == q["mean_footprint_overlap"]
    assert (info.images_in_no_group, info.images_in_several_groups) == (q["images_in_no_group"], q["images_in_several_groups"])
    assert [len(grp) for grp in g.groups] == q["group_sizes"]
    if expected["ground"] is None:
        assert info.ground is None
    else:
        n, p = expected["ground"]["normal"], expected["ground"]["point"]
        assert info.ground is not None and list(info.ground[:3]) == n
        assert info.ground[3] == -(n[0] * p[0] + n[1] * p[1] + n[2] * p[2])


@pytest.mark.parametrize("method", ["sequence", "grid", "ray_ground", "shared_points"])
def test_every_method_groups_the_colmap_model_as_the_cli_does(cli, colmap_text, method):
    with vp4d.ImageModel.load(colmap_text) as model:
        for target, n, seed in [("size", 4, 7), ("clusters", 3, 7), ("clusters", 2, 0)]:
            g = vp4d.cluster(model, method, seed=seed, **{target: n})
            assert_grouping_equals_cli(g, cli_cluster(cli, colmap_text, method, target, n, seed))
            assert all(grp.dtype == np.uint32 and not grp.flags.writeable for grp in g.groups)


def test_the_model_counts_what_was_written_and_ids_are_colmaps(colmap_text):
    points = len(_points(_cameras()))
    with vp4d.ImageModel.load(colmap_text) as model:
        assert model.info == vp4d.ImageModelInfo(source="colmap_text", images=IMAGES, cameras=1, points=points)
        g = vp4d.cluster(model, "sequence", size=IMAGES)
        # The two boxes are two structures: shared points split the images by the box they look at.
        sp = vp4d.cluster(model, "shared-points", clusters=2)
    # One group of every image in capture (name) order: the ids of img_00, img_01, ...
    assert g.groups[0].tolist() == [image_id(k) for k in range(IMAGES)]
    looks_at = {image_id(k): b for k, (_, _, b) in enumerate(_cameras())}
    assert sorted(sorted({looks_at[int(i)] for i in grp}) for grp in sp.groups) == [[0], [1]]


def test_a_csv_of_poses_groups_by_ray_ground_as_the_cli_does(cli, poses_csv):
    ground = (0.0, 0.0, 2.0, 0.0)  # z = 0, any length of the normal
    with vp4d.ImageModel.load(poses_csv) as model:
        assert model.info == vp4d.ImageModelInfo(source="csv", images=IMAGES, cameras=1, points=0)
        g = vp4d.cluster(model, "ray_ground", clusters=2, ground=ground)
    expected = cli_cluster(cli, poses_csv, "ray_ground", "clusters", 2, ground=ground)
    assert expected["source"] == "csv"
    assert_grouping_equals_cli(g, expected)
    # CSV ids are row numbers; the plane comes back as a unit normal.
    assert sorted(int(i) for grp in g.groups for i in grp) == list(range(IMAGES))
    assert g.info.ground == (0.0, 0.0, 1.0, 0.0) and g.info.mean_shared_points is None


def test_a_grouping_outlives_its_model_and_closes_once(colmap_text):
    model = vp4d.ImageModel.load(colmap_text)
    g = vp4d.cluster(model, "shared_points", size=4, seed=1)
    model.close()
    with pytest.raises(vp4d.ClosedError):
        vp4d.cluster(model, "sequence", size=2)
    assert len(g.groups) == g.info.groups and g.medoids is not None and len(g.medoids) == len(g)
    assert all(int(m) in grp.tolist() for m, grp in zip(g.medoids, g.groups)), "medoid i is in group i"
    assert "shared_points" in repr(g) and repr(model) == "<vp4d.ImageModel closed>"
    g.close()
    g.close()
    with pytest.raises(vp4d.ClosedError):
        g.info


def test_bad_models_raise_the_error_of_their_status_naming_the_file(tmp_path, colmap_text):
    missing = tmp_path / "nowhere"
    with pytest.raises(vp4d.IoError) as e:
        vp4d.ImageModel.load(missing)
    assert str(missing) in e.value.message
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "cameras.txt").write_text((colmap_text / "cameras.txt").read_text())
    lines = (colmap_text / "images.txt").read_text().splitlines()
    lines[2] = lines[2].replace(" 1 img_00", " banana img_00")
    (broken / "images.txt").write_text("\n".join(lines) + "\n")
    with pytest.raises(vp4d.ParseError) as e:
        vp4d.ImageModel.load(broken)
    assert "images.txt" in e.value.message and "banana" in e.value.message, e.value.message
    bad_csv = tmp_path / "bad.csv"
    bad_csv.write_text("name,x,y\na,1,2\n")
    with pytest.raises(vp4d.ParseError, match="missing required column"):
        vp4d.ImageModel.load(bad_csv)


def test_bad_options_raise_invalid_argument_naming_the_field(colmap_text, poses_csv):
    with vp4d.ImageModel.load(colmap_text) as model, vp4d.ImageModel.load(poses_csv) as csv:
        with pytest.raises(vp4d.InvalidArgumentError, match="method = 'kmeans'"):
            vp4d.cluster(model, "kmeans", size=3)
        with pytest.raises(vp4d.InvalidArgumentError, match="give exactly one.*neither"):
            vp4d.cluster(model, "grid")
        with pytest.raises(vp4d.InvalidArgumentError, match="give exactly one.*both"):
            vp4d.cluster(model, "grid", size=3, clusters=2)
        with pytest.raises(vp4d.InvalidArgumentError, match="size = 0"):
            vp4d.cluster(model, "grid", size=0)
        with pytest.raises(vp4d.InvalidArgumentError, match="clusters = 2.5"):
            vp4d.cluster(model, "grid", clusters=2.5)
        # Past the image count: vp4d's own message names the field and value.
        with pytest.raises(vp4d.InvalidArgumentError, match="size = 99"):
            vp4d.cluster(model, "sequence", size=99)
        with pytest.raises(vp4d.InvalidArgumentError, match="seed = -1"):
            vp4d.cluster(model, "sequence", size=2, seed=-1)
        with pytest.raises(vp4d.InvalidArgumentError, match=r"ground\[1\] = NaN"):
            vp4d.cluster(model, "ray_ground", size=3, ground=(0.0, math.nan, 1.0, 0.0))
        with pytest.raises(vp4d.InvalidArgumentError, match=r"ground: expected shape \(4,\)"):
            vp4d.cluster(model, "ray_ground", size=3, ground=(0.0, 0.0, 1.0))
        with pytest.raises(vp4d.InvalidArgumentError, match="ground"):
            vp4d.cluster(model, "ray_ground", size=3, ground=(0.0, 0.0, 0.0, 1.0))
        # What a method cannot do with a model: no tie points in a CSV.
        with pytest.raises(vp4d.InvalidArgumentError, match="tie points"):
            vp4d.cluster(csv, "shared_points", size=3)
        with pytest.raises(vp4d.InvalidArgumentError, match="ground"):
            vp4d.cluster(csv, "ray_ground", size=3)
        with pytest.raises(vp4d.InvalidArgumentError, match="model: expected a vp4d.ImageModel"):
            vp4d.cluster(str(colmap_text), "sequence", size=2)

