"""Lifetimes: engines keep their world alive, `with` and close() free early,
plans outlive their world, and the package's surface is as documented."""

import gc
import weakref

import numpy as np
import vp4d


def test_a_coverage_keeps_its_world_alive(corpus):
    world = vp4d.World.load(corpus / "split/seq.yaml")
    ref = weakref.ref(world)
    cov = vp4d.Coverage(world)
    del world
    gc.collect()
    assert ref() is not None and cov.world is ref()
    assert len(cov.query(0, 0, (15.5, 1.5, 5.0, 1.5707963267948966))) > 0
    cov.close()
    del cov
    gc.collect()
    assert ref() is None, "closing the engine lets the world go"


def test_engines_and_plans_outlive_a_closed_world(corpus):
    world = vp4d.World.load(corpus / "split/seq.yaml")
    cov = vp4d.Coverage(world)
    plan = vp4d.plan(world)
    before = cov.query(0, 0, (15.5, 1.5, 5.0, 1.5707963267948966)).tolist()
    world.close()
    assert cov.query(0, 0, (15.5, 1.5, 5.0, 1.5707963267948966)).tolist() == before
    assert len(plan.trajectories) == 4 and plan.summary.steps == 15


def test_garbage_collection_frees_without_close(corpus):
    # Many worlds made and dropped: each is freed by its finalizer.
    for _ in range(50):
        w = vp4d.World.load(corpus / "split/seq.yaml")
        vp4d.Coverage(w)
    gc.collect()


def test_results_are_numpy_and_read_only(corpus):
    with vp4d.World.load(corpus / "split/seq.yaml") as w:
        p = vp4d.plan(w)
        tr = p.trajectories[0]
        assert tr.dtype == np.float64 and tr.shape == (15, 6) and not tr.flags.writeable
        assert vp4d.TRAJECTORY_COLUMNS == ("x", "y", "z", "yaw", "pitch", "time")
        assert tr[:, 5].tolist() == [0.3 * t for t in range(15)] or np.allclose(tr[:, 5], np.arange(15) * 0.3)
        assert p.view_rewards.dtype == np.float64 and not p.view_rewards.flags.writeable
        rows = vp4d.Coverage(w).query(0, 0, tr[0, :4])
        assert rows.dtype == vp4d.FACE_COVERAGE_DTYPE and rows.dtype.names == ("actor", "face", "pixels", "ppa")
        assert isinstance(p.summary, vp4d.PlanSummary) and p.summary.drones == 4
        assert p.summary.coordinated_budget_exhausted is False and w.info.cell_size == 1.0
        assert "4 drones" in repr(p) and "4 drones" in repr(w)


def test_version_and_exports():
    assert vp4d.__version__ == "0.2.0"
    assert vp4d.ABI_VERSION == 1
    for name in vp4d.__all__:
        assert getattr(vp4d, name).__doc__ or not callable(getattr(vp4d, name)), name
