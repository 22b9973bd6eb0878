"""The Python package gives exactly what the Rust core gives through the CLI.

Every comparison is ``==`` on doubles: the package passes the C ABI's
values through untouched, and the CLI's JSON round-trips doubles exactly.
"""

import json

import numpy as np
import pytest
import vp4d

from conftest import rows

SCENARIOS = ["split/seq.yaml", "merge/seq.yaml", "corridor/seq.yaml"]


def assert_plan_equals_cli(plan: vp4d.Plan, expected: dict) -> None:
    assert plan.view_rewards.tolist() == expected["view_reward_per_step"]
    assert plan.summary.mean_view_reward == expected["mean_view_reward"]
    assert plan.summary.drones == len(expected["trajectories"])
    assert len(plan.trajectories) == len(expected["trajectories"])
    for mine, theirs in zip(plan.trajectories, expected["trajectories"]):
        want = [[p["x"], p["y"], p["z"], p["yaw"], p["pitch"], p["time"]] for p in theirs["poses"]]
        assert mine.shape == (len(want), 6)
        assert mine.tolist() == want


@pytest.mark.parametrize("name", SCENARIOS)
def test_sequential_plans_equal_the_cli_bit_for_bit(cli, corpus, name):
    path = corpus / name
    expected = cli.json("plan", path, "--planner", "sequential", "--iterations", 1, "--backend", "cpu", "--json", "-")
    with vp4d.World.load(path) as world:
        plan = vp4d.plan(world, planner="sequential", iterations=1, backend="cpu")
    assert_plan_equals_cli(plan, expected)
    # The JSON the package hands out is the CLI's, but for the wall time.
    mine = json.loads(plan.to_json())
    for key in ("view_reward_per_step", "trajectories", "planner", "world"):
        assert mine[key] == expected[key], key


def test_view_search_and_round_robin_equal_the_cli(cli, corpus):
    path = corpus / "split/seq.yaml"
    for planner, cli_name, rounds in [("view_search", "view-search", 1), ("sequential", "sequential", 2)]:
        expected = cli.json("plan", path, "--planner", cli_name, "--iterations", rounds, "--backend", "cpu", "--json", "-")
        with vp4d.World.load(path) as world:
            assert_plan_equals_cli(vp4d.plan(world, planner=planner, iterations=rounds, backend="cpu"), expected)


def test_the_motion_model_chosen_here_is_the_one_the_cli_chooses(cli, examples):
    path = examples / "split.yaml"
    means = {}
    for motion, cli_name in [("dynamic", "dynamic"), ("limits", "limits"), ("one_cell", "one-cell")]:
        expected = cli.json("plan", path, "--planner", "view-search", "--motion", cli_name, "--backend", "cpu", "--json", "-")
        with vp4d.World.load(path) as world:
            plan = vp4d.plan(world, planner="view_search", motion=motion, backend="cpu")
        assert_plan_equals_cli(plan, expected)
        means[motion] = plan.summary.mean_view_reward
    # The file asks for the dynamic lattice; the other two plan otherwise.
    with vp4d.World.load(path) as world:
        assert vp4d.plan(world, planner="view_search", backend="cpu").summary.mean_view_reward == means["dynamic"]
        with pytest.raises(vp4d.InvalidArgumentError, match="motion = 'hops'"):
            vp4d.plan(world, motion="hops")
    # At 1.5 m/s and 0.8 rad/s a 1 s hop is one cell and one heading: the
    # limits lattice is the one-cell one here, and the dynamic one differs.
    assert means["limits"] == means["one_cell"] != means["dynamic"], means


def test_the_gltf_street_plans_as_the_cli_does(cli, street):
    expected = cli.json("plan", street, "--planner", "sequential", "--iterations", 1, "--backend", "cpu", "--json", "-")
    with vp4d.World.load(street) as world:
        assert world.info.set_triangles == 328
        assert_plan_equals_cli(vp4d.plan(world, planner="sequential", backend="cpu"), expected)


@pytest.mark.parametrize("name", SCENARIOS)
def test_queries_equal_the_cli(cli, corpus, name):
    path = corpus / name
    with vp4d.World.load(path) as world, vp4d.Coverage(world, render_scale=0.1, backend="cpu") as cov:
        plan = vp4d.plan(world, planner="sequential", backend="cpu")
        checked = 0
        for d, tr in enumerate(plan.trajectories):
            for t in range(0, len(tr), 4):
                pose = tr[t, :4]
                got = rows(cov.query(d, t, pose))
                want = cli.json(
                    "query", path, "--drone", d, "--t", t, "--pose", ",".join(repr(float(v)) for v in pose),
                    "--render-scale", 0.1, "--backend", "cpu", "--json",
                )
                assert got == rows(want["faces"]), (name, d, t)
                checked += len(got)
        assert checked > 0, "the plans' views see something"


def test_a_batch_equals_its_single_queries(corpus):
    with vp4d.World.load(corpus / "split/seq.yaml") as world, vp4d.Coverage(world, threads=2) as cov:
        plan = vp4d.plan(world)
        tr = plan.trajectories[1]
        steps = np.arange(len(tr))
        batch = cov.query_batch(1, tr[:, :4], steps)
        assert batch.shape == (len(tr), world.info.faces)
        offsets = np.cumsum([0] + [0] * 0)  # faces are numbered actor by actor
        for t in range(len(tr)):
            single = cov.query(1, t, tr[t, :4])
            dense = np.zeros(world.info.faces)
            faces_per_actor = world.info.faces // world.info.actors
            for r in single:
                dense[r["actor"] * faces_per_actor + r["face"]] = r["pixels"]
            assert batch[t].tolist() == dense.tolist(), t
        assert batch.sum() > 0
        # One step for all queries, as an int.
        assert cov.query_batch(1, tr[:3, :4], 0).tolist() == cov.query_batch(1, tr[:3, :4], [0, 0, 0]).tolist()
        del offsets


def test_evaluating_a_plan_gives_its_rewards_and_the_cli_agrees(cli, corpus, tmp_path):
    path = corpus / "merge/seq.yaml"
    with vp4d.World.load(path) as world:
        plan = vp4d.plan(world, backend="cpu")
        ev = vp4d.evaluate(world, plan.trajectories)
        assert ev.view_rewards.tolist() == plan.view_rewards.tolist()
        # Without the pitch column the drones' mounts are used: on this
        # world that is the pitch the plan recorded, so nothing changes.
        assert vp4d.evaluate(world, [t[:, :4] for t in plan.trajectories]).view_rewards.tolist() == plan.view_rewards.tolist()
        saved = tmp_path / "plan.json"
        saved.write_text(plan.to_json())
        theirs = cli.json("evaluate", path, "--trajectories", saved, "--json", "-")
        assert theirs["view_reward_per_step"] == ev.view_rewards.tolist()
        # A pitch changes the score: the fifth column is used.
        tilted = [t.copy() for t in plan.trajectories]
        tilted[0][:, 4] = 1.2
        assert vp4d.evaluate(world, tilted).view_rewards.tolist() != plan.view_rewards.tolist()
