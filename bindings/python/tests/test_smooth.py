"""Flyable trajectories from Python are exactly what ``vp4d export`` writes
for the same plan, their columns are what they say, the options reach the
smoothing, and bad input raises the right error naming the field."""

import json
import math
import subprocess

import numpy as np
import pytest
import vp4d

# The columns `vp4d export --format json` writes (the first nine of a sample).
CLI_COLUMNS = ["t", "x", "y", "z", "yaw", "pitch", "vx", "vy", "vz"]


def export_json(cli, scenario, plan_json, tmp_path, *args, allowed_rc=(0,)):
    """`vp4d export --format json` of `plan_json` on `scenario`: the samples
    and its smoothing report."""
    plan_path = tmp_path / "plan.json"
    plan_path.write_text(plan_json)
    out = tmp_path / "export.json"
    cmd = [cli.exe, "export", str(scenario), "--plan", str(plan_path), "--format", "json", "--out", str(out), "--no-score"]
    run = subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True)
    assert run.returncode in allowed_rc, f"{' '.join(cmd)}: exit {run.returncode}\n{run.stdout}\n{run.stderr}"
    return json.loads(out.read_text())


def assert_smoothing_equals_cli(s: vp4d.Smoothed, expected: dict, rate: float) -> None:
    assert expected["columns"] == CLI_COLUMNS == list(vp4d.SAMPLE_COLUMNS[:9])
    assert len(expected["drones"]) == s.info.drones
    for d, theirs in enumerate(expected["drones"]):
        mine = s.samples(d)
        assert mine.shape == (len(theirs["samples"]), len(vp4d.SAMPLE_COLUMNS))
        assert mine[:, :9].tolist() == theirs["samples"], f"drone {d}"
    report, info = expected["smoothing"], s.info
    assert s.knot_times.tolist() == report["knot_times"]
    assert info.clear == report["clear"] and info.violations == report["violation_count"]
    assert (info.duration, info.plan_duration, info.max_lag) == (report["duration"], report["plan_duration"], report["max_lag"])
    assert (info.segments, info.retimed_segments) == (report["segments"], report["retimed_segments"])
    assert info.fallback_segments == sum(len(d["fallback_segments"]) for d in report["drones"])
    assert info.sample_rate == rate


@pytest.mark.parametrize(
    "scene, rate, max_speed",
    [("examples/scenarios/split.yaml", 50.0, 0.8), ("examples/scenes/street.glb", None, None)],
)
def test_samples_equal_the_cli_export_bit_for_bit(cli, tmp_path, scene, rate, max_speed):
    from conftest import ROOT

    path = ROOT / scene
    with vp4d.World.load(path) as world:
        plan = vp4d.plan(world, planner="view_search", backend="cpu")
        options = {}
        args = []
        if rate is not None:
            options["sample_rate"], args = rate, ["--rate", rate]
        if max_speed is not None:
            options["max_speed"] = max_speed
            args += ["--max-speed", max_speed]
        s = plan.smooth(world, **options)
        # The module function is the method.
        same = vp4d.smooth(world, plan, **options)
    expected = export_json(cli, path, plan.to_json(), tmp_path, *args)
    assert_smoothing_equals_cli(s, expected, rate or 20.0)
    assert all(np.array_equal(s.samples(d), same.samples(d)) for d in range(s.info.drones))
    if max_speed is not None:
        # The limit binds: the smoothing is slower than the plan.
        assert s.info.retimed_segments > 0 and s.info.duration > s.info.plan_duration


def test_the_columns_are_what_they_say(examples):
    with vp4d.World.load(examples / "split.yaml") as world:
        plan = vp4d.plan(world, planner="view_search", backend="cpu")
        s = plan.smooth(world, sample_rate=1000.0)
    h = 1e-3
    for d in range(s.info.drones):
        a = s.samples(d)
        rec = s.sample_records(d)
        assert rec.dtype == vp4d.SAMPLE_DTYPE and rec.shape == (len(a),)
        for k, name in enumerate(vp4d.SAMPLE_COLUMNS):
            assert np.array_equal(rec[name], a[:, k]), name
        body = a[:-1]  # the last interval may be shorter
        assert np.allclose(np.diff(body[:, 0]), h, atol=1e-12, rtol=0)
        # Central differences of position, velocity and yaw give velocity,
        # acceleration and yaw rate. The acceleration may jump (a drone that
        # stops at a step pose brakes, then accelerates), so a few samples
        # beside a jump differ by up to h x the jump; all others agree to
        # rounding. A column of another quantity would differ almost
        # everywhere.
        mid = body[1:-1]
        centre = (body[2:] - body[:-2]) / (2 * h)
        for value, rate in [(1, 6), (2, 7), (3, 8), (6, 9), (7, 10), (8, 11), (4, 12)]:
            err = np.abs(centre[:, value] - mid[:, rate])
            names = (d, vp4d.SAMPLE_COLUMNS[value], vp4d.SAMPLE_COLUMNS[rate])
            assert np.mean(err < 1e-6) > 0.99 and np.median(err) < 1e-9, (names, np.mean(err < 1e-6), np.median(err))
        assert np.abs(body[:, 9:12]).max() > 1.0 and np.abs(body[:, 12]).max() > 0.1, "the drones accelerate and turn"
        # The trajectory passes its step poses at the knot times.
        plan_xy = plan.trajectories[d][:, :3]
        at_knots = a[np.searchsorted(a[:, 0], s.knot_times - 1e-9), 1:4]
        assert np.abs(at_knots - plan_xy).max() < 1e-9


def test_the_options_reach_the_smoothing(examples):
    with vp4d.World.load(examples / "split.yaml") as world:
        plan = vp4d.plan(world, planner="view_search", backend="cpu")
        free = plan.smooth(world)
        slow = plan.smooth(world, max_speed=0.8)
        stretched = plan.smooth(world, max_acceleration=0.5, catch_up=False)
        caught_up = plan.smooth(world, max_acceleration=0.5)
        turning = plan.smooth(world, max_yaw_rate=0.2, sample_rate=5.0)

    def top(s, cols):
        return max(float(np.linalg.norm(s.samples(d)[:, cols], axis=1).max()) for d in range(s.info.drones))

    assert top(free, [6, 7, 8]) > 0.8 >= top(slow, [6, 7, 8]) - 1e-9
    assert top(free, [12]) > 0.2 >= top(turning, [12]) - 1e-9
    assert top(caught_up, [9, 10, 11]) <= 0.5 + 1e-9
    # Without catch-up the segments are only stretched: never shorter than
    # the plan's 1 s step, and the flight ends later.
    assert np.diff(stretched.knot_times).min() >= 1.0 - 1e-12
    assert stretched.info.duration > caught_up.info.duration
    # Samples at the rate asked for, from 0 to the end included.
    t = turning.samples(0)[:, 0]
    assert turning.info.sample_rate == 5.0 and t[0] == 0.0 and t[-1] == turning.info.duration
    assert np.allclose(np.diff(t)[:-1], 0.2, atol=1e-12, rtol=0) and 0 < t[-1] - t[-2] <= 0.2 + 1e-12


def test_an_unsafe_smoothing_is_refused_or_flagged_as_the_cli_flags_it(cli, examples, tmp_path):
    # The plan of split.yaml smoothed on the same set with a 9 m wall
    # across the drones' way (a plan of another world with as many steps
    # is smoothed there, and checked against that world's set).
    lines = (examples / "split.yaml").read_text().split("\n")
    rows = [k for k, line in enumerate(lines) if line.startswith("    - [")]
    lines[rows[12]] = "    - [" + ", ".join(["9.0"] * 30) + "]"
    walled = tmp_path / "walled.yaml"
    walled.write_text("\n".join(lines))
    with vp4d.World.load(examples / "split.yaml") as world:
        plan = vp4d.plan(world, planner="view_search", backend="cpu")
    with vp4d.World.load(walled) as world:
        with pytest.raises(vp4d.InfeasibleError, match="clearance") as e:
            plan.smooth(world)
        assert "from the set" in e.value.message and "trajectory" in e.value.message, e.value.message
        s = plan.smooth(world, allow_violations=True)
    expected = export_json(cli, walled, plan.to_json(), tmp_path, "--allow-unsafe", allowed_rc=(3,))
    assert_smoothing_equals_cli(s, expected, 20.0)
    assert not s.info.clear and s.info.violations == len(s.violations) > 0
    theirs = expected["smoothing"]["violations"]
    mine = [
        {"trajectory": v.drone, "time": v.time, "kind": v.kind, "other": v.other, "distance": v.distance, "required": v.required, "position": list(v.position)}
        for v in s.violations
    ]
    assert mine == theirs
    assert {v.kind for v in s.violations} == {"set"} and all(11.0 < v.position[0] < 14.0 for v in s.violations)
    assert "UNSAFE" in repr(s)


def test_bad_options_raise_invalid_argument_naming_the_field(examples):
    with vp4d.World.load(examples / "split.yaml") as world:
        plan = vp4d.plan(world, planner="view_search", backend="cpu")
        for options, field in [
            ({"sample_rate": 0.0}, "sample_rate = 0"),
            ({"sample_rate": 2000.0}, "sample_rate = 2000"),
            ({"sample_rate": math.nan}, "sample_rate = NaN"),
            ({"sample_rate": "fast"}, "sample_rate = 'fast': expected a number"),
            ({"check_interval": 5.0}, "check_interval = 5"),
            ({"max_speed": -1.0}, "max_speed = -1.0"),
            ({"max_speed": 0}, "max_speed = 0"),
            ({"max_acceleration": math.inf}, "max_acceleration = inf"),
            ({"max_yaw_rate": math.nan}, "max_yaw_rate = nan"),
            ({"allow_violations": "yes"}, "allow_violations = 'yes'"),
            ({"catch_up": 1}, "catch_up = 1"),
        ]:
            with pytest.raises(vp4d.InvalidArgumentError) as e:
                plan.smooth(world, **options)
            assert field in e.value.message, (options, e.value.message)
        with pytest.raises(vp4d.InvalidArgumentError, match="world: expected a vp4d.World"):
            vp4d.smooth(plan, plan)
        with pytest.raises(vp4d.InvalidArgumentError, match="plan: expected a vp4d.Plan"):
            vp4d.smooth(world, plan.trajectories)
        s = plan.smooth(world)
        with pytest.raises(vp4d.OutOfRangeError, match="drone = 4: the plan has 4 trajectories"):
            s.samples(4)
        with pytest.raises(vp4d.OutOfRangeError, match="drone = -1"):
            s.samples(-1)
    # A plan of a world with another horizon (the corpus's split has 15
    # steps too, so take one with another count).
    with vp4d.World.load(examples / "tiny.json") as tiny:
        short = vp4d.plan(tiny, backend="cpu")
    with vp4d.World.load(examples / "split.yaml") as world:
        with pytest.raises(vp4d.InvalidArgumentError, match="plan: its trajectories have 6 steps, the world 15"):
            short.smooth(world)


def test_a_smoothing_outlives_its_world_and_plan_and_closes_once(examples):
    world = vp4d.World.load(examples / "split.yaml")
    plan = vp4d.plan(world, planner="view_search", backend="cpu")
    s = plan.smooth(world)
    assert s.world is world and s.plan is plan
    first = s.samples(0).copy()
    world.close()
    plan.close()
    with pytest.raises(vp4d.ClosedError):
        plan.smooth(vp4d.World.load(examples / "split.yaml"))
    # The native smoothing holds what it needs; a fresh read gives the same.
    s._cache.clear()
    assert np.array_equal(s.samples(0), first)
    with pytest.raises(ValueError):
        s.samples(0)[0, 0] = 1.0  # read-only
    with pytest.raises(ValueError):
        s.knot_times[0] = 1.0
    s.close()
    s.close()
    assert s.closed and repr(s) == "<vp4d.Smoothed closed>"
    with pytest.raises(vp4d.ClosedError):
        s.samples(0)
    with pytest.raises(vp4d.ClosedError):
        s.info
