"""``vp4d.export`` writes, in every format, the bytes ``vp4d export`` writes
for the same plan; one-drone formats write a file per drone as the CLI
does; bad requests raise InvalidArgumentError naming the field."""

import json
import subprocess
import zipfile

import pytest
import vp4d

GEO = (47.3769, 8.5417, 408.0, 30.0)


@pytest.fixture(scope="module")
def split():
    from conftest import ROOT

    path = ROOT / "examples/scenarios/split.yaml"
    world = vp4d.World.load(path)
    plan = vp4d.plan(world, planner="sequential", backend="cpu", render_scale=0.05)
    smoothed = vp4d.smooth(world, plan)
    yield path, plan, smoothed
    smoothed.close()
    plan.close()
    world.close()


def cli_export(cli, scenario, plan, tmp_path, out_name, *args):
    plan_path = tmp_path / "plan.json"
    plan_path.write_text(plan.to_json())
    out = tmp_path / out_name
    cmd = [cli.exe, "export", str(scenario), "--plan", str(plan_path), "--no-score", "--out", str(out)]
    run = subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True)
    assert run.returncode == 0, f"{' '.join(cmd)}: {run.stderr}"
    return out


CASES = [
    ("csv", {}, []),
    ("csv", {"rate": 7.5, "altitude": "ground", "geo": GEO}, ["--rate", 7.5, "--altitude", "ground"]),
    ("json", {"geo": GEO}, []),
    ("kml", {"geo": GEO, "altitude": "ground"}, ["--altitude", "ground"]),
    ("usd", {"with_scene": True}, ["--with-scene"]),
    ("gltf", {}, []),
    ("qgc-plan", {"geo": GEO, "drone": 2}, []),
    ("litchi", {"geo": GEO, "drone": 1, "altitude": "ground"}, ["--altitude", "ground"]),
    ("wpml", {"geo": dict(zip(("latitude", "longitude", "altitude", "heading"), GEO)), "drone": 3}, []),
    ("wpml", {"geo": GEO, "drone": 0, "rate": 2, "altitude": "ellipsoid"}, ["--rate", 2, "--altitude", "ellipsoid"]),
]


@pytest.mark.parametrize("format, options, args", CASES, ids=[f"{c[0]}-{i}" for i, c in enumerate(CASES)])
def test_bytes_equal_the_cli_export(cli, tmp_path, split, format, options, args):
    scenario, plan, smoothed = split
    geo_args = ["--geo", ",".join(map(str, GEO))] if "geo" in options else []
    out = cli_export(cli, scenario, plan, tmp_path, "cli.out", "--format", format, *geo_args, *args)
    drone = options.get("drone")
    if drone is not None:
        out = out.with_name(f"cli-d{drone}.out")
    want = out.read_bytes()
    got = vp4d.export(smoothed, format, **options)
    assert isinstance(got, bytes)
    if format == "json":
        mine, theirs = json.loads(got), json.loads(want)
        for v in (mine, theirs):
            del v["smoothing"]["wall_seconds"]  # the only number two smoothings differ in
        assert mine == theirs
    else:
        assert got == want, f"{len(got)} bytes from Python, {len(want)} from the CLI"


def test_files_per_drone_and_glb_by_name_like_the_cli(cli, tmp_path, split):
    scenario, plan, smoothed = split
    written = vp4d.export(smoothed, "wpml", tmp_path / "shot.kmz", geo=GEO)
    assert [p.name for p in written] == [f"shot-d{k}.kmz" for k in range(4)]
    cli_out = cli_export(cli, scenario, plan, tmp_path, "c.kmz", "--format", "wpml", "--geo", ",".join(map(str, GEO)))
    for k, p in enumerate(written):
        assert p.read_bytes() == cli_out.with_name(f"c-d{k}.kmz").read_bytes()
        with zipfile.ZipFile(p) as z:
            assert z.namelist() == ["wpmz/template.kml", "wpmz/waylines.wpml"] and z.testzip() is None
    # One drone's mission into the name given; a .glb by its name.
    assert vp4d.export(smoothed, "litchi", tmp_path / "one.csv", geo=GEO, drone=2) == [tmp_path / "one.csv"]
    (glb,) = vp4d.export(smoothed, "gltf", tmp_path / "cams.glb", with_scene=True)
    cli_glb = cli_export(cli, scenario, plan, tmp_path, "c.glb", "--format", "gltf", "--with-scene")
    assert glb.read_bytes()[:4] == b"glTF" and glb.read_bytes() == cli_glb.read_bytes()


@pytest.mark.parametrize(
    "format, options, words",
    [
        ("dji", {}, "format = 'dji'"),
        ("csv", {"altitude": "sea"}, "altitude = 'sea'"),
        ("csv", {"rate": 0}, "rate = 0"),
        ("csv", {"rate": 5000}, "desc.rate = 5000"),
        ("csv", {"geo": (91, 0, 0)}, "desc.geo_latitude = 91"),
        ("csv", {"geo": (1, 2)}, "geo = (1, 2)"),
        ("csv", {"geo": {"latitude": 1}}, "geo: missing longitude, altitude"),
        ("csv", {"with_scene": True}, "desc.with_scene = csv"),
        ("kml", {}, "geo origin"),
        ("litchi", {"geo": GEO, "drone": 0, "altitude": "ellipsoid"}, "desc.altitude = ellipsoid"),
        ("usd", {"altitude": "ground"}, "not altitudes"),
        ("wpml", {"geo": GEO}, "desc.drone = VP4D_EXPORT_ALL_DRONES"),
        ("wpml", {"geo": GEO, "drone": 9}, "desc.drone = 9"),
        ("gltf", {"binary": "yes"}, "binary = 'yes'"),
    ],
)
def test_bad_requests_name_the_field(split, format, options, words):
    _, _, smoothed = split
    with pytest.raises(vp4d.InvalidArgumentError) as e:
        vp4d.export(smoothed, format, **options)
    assert words in str(e.value)
