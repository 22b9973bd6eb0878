"""vp4d.Replanner: ticks fed back from their own commands, the commands
against the plans, the options and the errors."""

import math

import pytest
import vp4d


@pytest.fixture
def world(corpus):
    with vp4d.World.load(corpus / "split/seq.yaml") as w:
        yield w


def actors_at(k):
    """The two actors of split/seq.yaml near where their script has them at step k."""
    return [(5.5 + 0.375 * k, 14.4, 0.0), (5.5 + 0.375 * k, 15.6, 0.0)]


def test_commands_follow_the_plans(world):
    n = world.info.drones
    drones = [world.drone(d).start for d in range(n)]
    with vp4d.Replanner(world, horizon=6, budget_ms=0.0) as r:
        with pytest.raises(vp4d.InvalidArgumentError):
            r.command(0, 0.0)
        time, velocities = 0.0, None
        for k in range(6):
            r.observe(time, drones, actors_at(k), velocities=velocities)
            if k % 2:
                r.tick()
            else:
                while not r.step(1):
                    pass
            info = r.info()
            assert info["has_plan"] is True and info["in_progress"] is False
            assert info["drones"] == n and info["horizon"] == 6 and info["time"] == time
            step = info["step_seconds"]
            assert step > 0
            drones, velocities = [], []
            for d in range(n):
                plan = r.plan(d)
                assert len(plan) == 6
                c0 = r.command(d, 0.0)
                assert set(c0) == set(vp4d.COMMAND_KEYS)
                assert c0["time"] == time
                for key, want in zip("xyz", plan[0][:3]):
                    assert abs(c0[key] - want) <= 1e-9, (k, d, key, c0, plan[0])
                c1 = r.command(d, step)
                assert abs(c1["time"] - (time + step)) <= 1e-9
                for key, want in zip("xyz", plan[1][:3]):
                    assert abs(c1[key] - want) <= 1e-9, (k, d, key, c1, plan[1])
                for tau in (0.0, 0.5 * step, step):
                    c = r.command(d, tau)
                    assert all(math.isfinite(c[key]) for key in vp4d.COMMAND_KEYS), c
                drones.append((c1["x"], c1["y"], c1["z"], c1["yaw"]))
                velocities.append((c1["vx"], c1["vy"]))
            time += step
        with pytest.raises(vp4d.OutOfRangeError):
            r.command(0, 1e6)
        with pytest.raises(vp4d.OutOfRangeError):
            r.command(n, 0.0)
        with pytest.raises(vp4d.OutOfRangeError):
            r.plan(n)


def test_predicted_actors_and_the_options(world):
    n = world.info.drones
    drones = [world.drone(d).start for d in range(n)]
    with vp4d.Replanner(
        world, horizon=4, planner="sequential", budget_ms=0.0, predictor="observed", keep_out_sigmas=0.0, safety_filter=False
    ) as r:
        # Per actor its poses over the horizon (actor-major).
        predicted = [[actors_at(k)[a] for k in range(4)] for a in range(2)]
        r.observe(0.0, drones, predicted)
        r.tick()
        assert r.info()["has_plan"]
        assert len(r.plan(0)) == 4
    with pytest.raises(vp4d.InvalidArgumentError, match="predictor"):
        vp4d.Replanner(world, predictor="oracle")
    with pytest.raises(vp4d.InvalidArgumentError, match="planner"):
        vp4d.Replanner(world, planner="formation")
    with pytest.raises(vp4d.InvalidArgumentError, match="horizon"):
        vp4d.Replanner(world, horizon=1)


def test_a_bad_observation_names_the_field_and_keeps_the_replanner(world):
    n = world.info.drones
    drones = [world.drone(d).start for d in range(n)]
    r = vp4d.Replanner(world, horizon=4, budget_ms=0.0)
    r.observe(0.0, drones, actors_at(0))
    r.tick()
    before = r.plan(0)
    with pytest.raises(vp4d.InvalidArgumentError, match="time") as e:
        r.observe(float("nan"), drones, actors_at(1))
    assert e.value.status == vp4d.InvalidArgumentError.status
    with pytest.raises(vp4d.InvalidArgumentError, match="drones"):
        r.observe(1.0, drones[:-1], actors_at(1))
    with pytest.raises(vp4d.InvalidArgumentError, match="velocity_count"):
        r.observe(1.0, drones, actors_at(1), velocities=[(0.0, 0.0)])
    with pytest.raises(vp4d.InvalidArgumentError, match="actors"):
        r.observe(1.0, drones, actors_at(1)[:1])
    with pytest.raises(vp4d.InvalidArgumentError, match="drones"):
        r.observe(1.0, [(0.0, 0.0, 1.0)], actors_at(1))
    assert r.plan(0) == before
    r.close()
    r.close()
    assert r.closed
    with pytest.raises(vp4d.ClosedError):
        r.info()
