"""``vp4d.simulate`` against ``vp4d simulate``: the same settings give the
CLI's JSON (without its wall-clock times), the info record and view rewards
are that JSON's figures, the progress callback cancels, and bad options are
refused naming the option or the C desc field."""

import math

import pytest
import vp4d

TIMES = ("wall_seconds", "tick_ms", "tick_ms_p50", "tick_ms_p99", "tick_ms_max")


def timeless(v):
    return {k: x for k, x in v.items() if k not in TIMES}


@pytest.fixture(scope="module")
def split(examples):
    with vp4d.World.load(examples / "split.yaml") as w:
        yield w


@pytest.mark.parametrize(
    "options, flags",
    [
        ({"predictor": "script"}, ["--predictor", "script"]),
        ({"predictor": "observed"}, ["--predictor", "observed"]),
        ({"predictor": "oracle"}, ["--predictor", "oracle"]),
        ({"mode": "offline"}, ["--mode", "offline"]),
        (
            {"planner": "sequential", "render_scale": 0.05, "horizon": 6, "keep_out_sigmas": 1.5, "keep_out_cap": 2.0,
             "safety_filter": False},
            ["--planner", "sequential", "--render-scale", "0.05", "--horizon", "6", "--keep-out-sigmas", "1.5",
             "--keep-out-cap", "2", "--no-safety-filter"],
        ),
    ],
)
def test_a_simulation_is_the_cli_s_bit_for_bit(cli, examples, split, options, flags):
    mode = options.pop("mode", "receding") if "mode" in options else "receding"
    sim = vp4d.simulate(split, mode, deviation=1.0, seed=3, budget_ms=None, backend="cpu", **options)
    theirs = cli.json("simulate", examples / "split.yaml", "--deviation", "1", "--seed", "3", "--budget-ms", "inf",
                      *flags, "--json", "-")
    ours = sim.to_dict()
    assert timeless(ours) == timeless(theirs)
    i = sim.info
    assert i.realized_mean_view_reward == theirs["realized_mean_view_reward"]
    assert i.realized_mean_view_reward_per_drone == theirs["realized_mean_view_reward_per_drone"]
    assert (i.collisions, i.actor_safety_violations, i.drone_separation_violations) == (
        theirs["collisions"], theirs["actor_safety_violations"], theirs["drone_separation_violations"])
    assert (i.mode, i.deviation, i.seed, i.steps) == (mode, 1.0, 3, theirs["steps"])
    assert i.ticks == len(theirs["views_rendered_per_tick"]) and i.views_rendered == sum(theirs["views_rendered_per_tick"])
    assert i.planned_mean_view_reward == theirs["planned_mean_view_reward"]  # None receding
    assert list(sim.view_rewards) == theirs["realized_view_reward_per_step"]
    assert not sim.view_rewards.flags.writeable
    assert i.tick_ms_p50 == ours["tick_ms_p50"] and i.wall_seconds == ours["wall_seconds"]


def test_the_defaults_are_the_cli_s(split):
    with vp4d.simulate(split) as sim:
        v = sim.to_dict()
    assert (v["mode"], v["planner"], v["predictor"], v["horizon"], v["budget_ms"], v["render_scale"]) == (
        "receding", "view-search", "script", 10, 100.0, 0.1)
    assert (v["deviation"], v["seed"], v["keep_out_sigmas"], v["safety_filter"]) == (0.0, 0, 3.0, True)
    assert "closed" in repr(sim)


def test_the_progress_callback_cancels_and_its_exception_is_raised(split):
    seen = []
    with pytest.raises(vp4d.CancelledError, match="cancelled"):
        vp4d.simulate(split, budget_ms=None, progress=lambda f: seen.append(f) or f < 0.3)
    assert len(seen) >= 2 and seen == sorted(seen)

    def boom(f):
        if f > 0.2:
            raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        vp4d.simulate(split, "offline", progress=boom)


@pytest.mark.parametrize(
    "kwargs, error, words",
    [
        ({"mode": "online"}, vp4d.InvalidArgumentError, "mode = 'online'"),
        ({"predictor": "kalman"}, vp4d.InvalidArgumentError, "predictor = 'kalman'"),
        ({"horizon": 1}, vp4d.InvalidArgumentError, "desc.horizon = 1"),
        ({"deviation": math.nan}, vp4d.InvalidArgumentError, "desc.deviation = NaN"),
        ({"deviation": -2}, vp4d.InvalidArgumentError, "desc.deviation = -2"),
        ({"budget_ms": 0}, vp4d.InvalidArgumentError, "budget_ms = 0"),
        ({"budget_ms": -1.0}, vp4d.InvalidArgumentError, "budget_ms = -1.0"),
        ({"keep_out_cap": -1.0}, vp4d.InvalidArgumentError, "desc.keep_out_cap = -1"),
        ({"seed": -1}, vp4d.InvalidArgumentError, "seed = -1"),
        ({"safety_filter": "yes"}, vp4d.InvalidArgumentError, "safety_filter = 'yes'"),
        ({"planner": "formation"}, vp4d.InvalidArgumentError, "plan.planner = formation"),
        ({"render_scale": 3.0}, vp4d.InvalidArgumentError, "plan.render_scale = 3"),
        ({"motion": "teleport"}, vp4d.InvalidArgumentError, "motion = 'teleport'"),
    ],
)
def test_bad_options_are_refused_naming_them(split, kwargs, error, words):
    with pytest.raises(error) as e:
        vp4d.simulate(split, **kwargs)
    assert words in str(e.value)


def test_a_simulation_outlives_its_world(examples):
    world = vp4d.World.load(examples / "split.yaml")
    sim = vp4d.simulate(world, "offline", deviation=0.5, seed=1)
    world.close()
    assert sim.info.steps == len(sim.view_rewards) > 0
    assert sim.info.planned_mean_view_reward is not None
    sim.close()
    with pytest.raises(vp4d.ClosedError):
        sim.info
