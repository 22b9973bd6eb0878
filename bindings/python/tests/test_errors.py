"""Every failure raises the vp4d.Error subclass of its C status, with vp4d's
message (which names the field and the value)."""

import math

import numpy as np
import pytest
import vp4d


@pytest.fixture
def world(corpus):
    with vp4d.World.load(corpus / "split/seq.yaml") as w:
        yield w


def test_a_missing_file_is_an_io_error_naming_it(tmp_path):
    missing = tmp_path / "nope.yaml"
    with pytest.raises(vp4d.IoError) as e:
        vp4d.World.load(missing)
    assert str(missing) in e.value.message
    assert e.value.status == 4 and e.value.status_name == "VP4D_STATUS_IO"
    assert isinstance(e.value, OSError) and isinstance(e.value, vp4d.Error)


def test_bad_text_is_a_parse_error_naming_the_field():
    with pytest.raises(vp4d.ParseError) as e:
        vp4d.World.from_yaml_text("format: vp4d-scenario\nversion: 1\ntime: {horizon: banana, step: 1.0}\n")
    assert "horizon" in e.value.message
    assert isinstance(e.value, ValueError)
    with pytest.raises(vp4d.ParseError):
        vp4d.World.from_json_text("{not json")
    with pytest.raises(vp4d.InvalidArgumentError, match="format"):
        vp4d.World.from_text("", format="xml")


def test_a_bad_pose_names_what_is_wrong(world):
    with vp4d.Coverage(world) as cov:
        with pytest.raises(vp4d.InvalidArgumentError, match=r"pose\[2\] = NaN"):
            cov.query(0, 0, [15.5, 1.5, math.nan, 0.0])
        with pytest.raises(vp4d.InvalidArgumentError, match=r"expected shape \(4,\), got \(3,\)"):
            cov.query(0, 0, [15.5, 1.5, 5.0])
        with pytest.raises(vp4d.InvalidArgumentError, match=r"not an array of numbers"):
            cov.query(0, 0, ["a", "b", "c", "d"])
        with pytest.raises(vp4d.InvalidArgumentError, match=r"queries\[1\]\.pose\[1\] = inf"):
            cov.query_batch(0, [[15.5, 1.5, 5.0, 0.0], [15.5, math.inf, 5.0, 0.0]], 0)
        with pytest.raises(vp4d.InvalidArgumentError, match=r"expected shape \(N, 4\)"):
            cov.query_batch(0, np.zeros((2, 3)), 0)
        with pytest.raises(vp4d.InvalidArgumentError, match=r"steps: expected shape \(2,\)"):
            cov.query_batch(0, np.zeros((2, 4)) + [15.5, 1.5, 5.0, 0.0], [0, 1, 2])


def test_indices_out_of_range(world):
    with vp4d.Coverage(world) as cov:
        with pytest.raises(vp4d.OutOfRangeError, match="drone") as e:
            cov.query(99, 0, [15.5, 1.5, 5.0, 0.0])
        assert isinstance(e.value, IndexError) and e.value.status == 6
        with pytest.raises(vp4d.OutOfRangeError):
            cov.query(0, 10_000, [15.5, 1.5, 5.0, 0.0])
        with pytest.raises(vp4d.OutOfRangeError, match="drone = -1"):
            cov.query(-1, 0, [15.5, 1.5, 5.0, 0.0])
        with pytest.raises(vp4d.InvalidArgumentError, match="expected an integer"):
            cov.query(0.5, 0, [15.5, 1.5, 5.0, 0.0])


def test_bad_planner_and_options(world):
    with pytest.raises(vp4d.InvalidArgumentError, match="planner = 'greedy'.*sequential"):
        vp4d.plan(world, planner="greedy")
    with pytest.raises(vp4d.InvalidArgumentError, match="render_scale"):
        vp4d.plan(world, render_scale=1.5)
    with pytest.raises(vp4d.InvalidArgumentError, match="render_scale"):
        vp4d.Coverage(world, render_scale=math.nan)
    with pytest.raises(vp4d.InvalidArgumentError, match="backend = 'tpu'"):
        vp4d.Coverage(world, backend="tpu")
    with pytest.raises(vp4d.InvalidArgumentError, match="iterations = 0"):
        vp4d.plan(world, iterations=0)
    with pytest.raises(vp4d.InvalidArgumentError, match="progress"):
        vp4d.plan(world, progress=42)


def test_evaluate_names_the_trajectory_and_the_field(world):
    plan = vp4d.plan(world)
    trs = [t.copy() for t in plan.trajectories]
    trs[2][7, 4] = 2.0  # a pitch beyond pi/2
    with pytest.raises(vp4d.InvalidArgumentError, match=r"trajectories\[2\]\.poses\[7\]\.pitch"):
        vp4d.evaluate(world, trs)
    short = [t[:5] for t in plan.trajectories]
    with pytest.raises(vp4d.InvalidArgumentError, match="poses"):
        vp4d.evaluate(world, short)
    with pytest.raises(vp4d.InvalidArgumentError, match="columns"):
        vp4d.evaluate(world, [t[:, :3] for t in plan.trajectories])
    with pytest.raises(vp4d.InvalidArgumentError, match="2 indices for 4 trajectories"):
        vp4d.evaluate(world, plan.trajectories, drones=[0, 1])


def test_builder_errors_name_the_element():
    b = vp4d.WorldBuilder(np.zeros((10, 10)), cell_size=1.0, horizon=3, step=1.0)
    verts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, math.nan]])
    with pytest.raises(vp4d.InvalidArgumentError, match=r"vertices\[8\] = NaN.*vertex 2"):
        b.add_mesh(verts, [[0, 1, 2]])
    with pytest.raises(vp4d.InvalidArgumentError, match=r"triangles\[0, 2\] = -1"):
        b.add_mesh(np.eye(3), [[0, 1, -1]])
    with pytest.raises(vp4d.InvalidArgumentError, match=r"indices\[2\] = 7: vertex index out of range"):
        b.add_mesh(np.eye(3), [[0, 1, 7]])
    with pytest.raises(vp4d.InvalidArgumentError, match="exactly one of poses and placements"):
        b.add_mesh_actor(np.eye(3), [[0, 1, 2]])
    with pytest.raises(vp4d.InvalidArgumentError, match="shape"):
        b.add_actor(np.zeros((3, 2)))
    with pytest.raises(vp4d.InvalidArgumentError, match="shape = 'cone'"):
        b.add_actor(np.zeros((3, 3)), shape="cone")
    with pytest.raises(vp4d.InvalidArgumentError, match="heights"):
        vp4d.WorldBuilder(np.zeros(10), cell_size=1.0)
    # Values checked when the world is built name the field; the builder is used up.
    b.add_actor(np.array([[1.5, 1.5, 0.0]] * 3))
    b.add_drone(start=(5.5, 5.5, 5.0, 0.0), focal_px=-1.0, width=400, height=300)
    with pytest.raises(vp4d.InvalidArgumentError, match=r"drones\[0\]\.camera\.focal_px = -1"):
        b.build()
    assert b.closed
    with pytest.raises(vp4d.ClosedError):
        b.add_mesh(np.eye(3), [[0, 1, 2]])


def test_using_a_closed_object_raises(world, corpus):
    cov = vp4d.Coverage(world)
    plan = vp4d.plan(world)
    cov.close()
    plan.close()
    cov.close()  # twice is fine
    with pytest.raises(vp4d.ClosedError, match="Coverage is closed") as e:
        cov.query(0, 0, [15.5, 1.5, 5.0, 0.0])
    assert e.value.status == 1 and isinstance(e.value, vp4d.NullArgumentError) and isinstance(e.value, ValueError)
    with pytest.raises(vp4d.ClosedError, match="Plan is closed"):
        plan.trajectories
    with pytest.raises(vp4d.ClosedError):
        plan.to_json()
    w = vp4d.World.load(corpus / "split/seq.yaml")
    with w:
        pass
    assert w.closed
    with pytest.raises(vp4d.ClosedError, match="World is closed"):
        w.info
    with pytest.raises(vp4d.ClosedError):
        vp4d.plan(w)
    with pytest.raises(vp4d.ClosedError):
        vp4d.Coverage(w)
    with pytest.raises(vp4d.ClosedError):
        with w:
            pass
    assert "closed" in repr(w) and "closed" in repr(cov) and "closed" in repr(plan)


def test_a_drone_inside_a_wall_is_refused_naming_its_start():
    h = np.zeros((8, 8))
    h[3:6, 3:6] = 20.0
    b = vp4d.WorldBuilder(h, cell_size=1.0, horizon=3, step=1.0)
    b.add_actor(np.array([[1.5, 1.5, 0.0]] * 3))
    b.add_drone(start=(4.5, 4.5, 5.0, 0.0), focal_px=300.0, width=400, height=300)
    with pytest.raises(vp4d.InvalidArgumentError, match=r"drones\[0\]\.start = .*inside an obstacle"):
        vp4d.plan(b.build())


def test_work_over_the_memory_budget_is_a_memory_error_naming_the_field(world):
    assert vp4d.memory_budget() == 4 << 30
    try:
        # 1 MiB: the split world's engine (its frames at full resolution)
        # does not fit, and nothing is allocated for it.
        vp4d.set_memory_budget(1 << 20)
        assert vp4d.memory_budget() == 1 << 20
        with pytest.raises(vp4d.MemoryBudgetError) as e:
            vp4d.Coverage(world)
        # Its own status since ABI 2 (TOO_LARGE), no longer an index error.
        assert isinstance(e.value, MemoryError) and isinstance(e.value, vp4d.Error)
        assert not isinstance(e.value, (vp4d.OutOfRangeError, IndexError))
        assert e.value.status == 12 and e.value.status_name == "VP4D_STATUS_TOO_LARGE"
        assert "over the memory budget of 1.0 MiB" in e.value.message
        with pytest.raises(vp4d.MemoryBudgetError, match="planning would need"):
            vp4d.plan(world)
    finally:
        vp4d.set_memory_budget(0)
    assert vp4d.memory_budget() == 4 << 30
    with pytest.raises(vp4d.InvalidArgumentError, match="memory_budget = 12"):
        vp4d.set_memory_budget(12)
    with pytest.raises(vp4d.InvalidArgumentError):
        vp4d.set_memory_budget(-1)
    # Indices (OUT_OF_RANGE) are plain OutOfRangeErrors.
    with vp4d.Coverage(world) as cov:
        with pytest.raises(vp4d.OutOfRangeError) as e:
            cov.query(99, 0, [15.5, 1.5, 5.0, 0.0])
        assert e.value.status == 6 and not isinstance(e.value, (vp4d.MemoryBudgetError, MemoryError))
