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
    assert ref() is None, "once the engine is gone, so is the world"


def test_engines_and_plans_outlive_a_closed_world(corpus):
    world = vp4d.World.load(corpus / "split/seq.yaml")
    cov = vp4d.Coverage(world)
    plan = vp4d.plan(world)
    before = cov.query(0, 0, (15.5, 1.5, 5.0, 1.5707963267948966)).tolist()
    world.close()
    assert cov.query(0, 0, (15.5, 1.5, 5.0, 1.5707963267948966)).tolist() == before
    assert len(plan.trajectories) == 4 and plan.summary.steps == 15


def test_garbage_collection_frees_without_close(corpus):
    # Objects dropped without close() are freed by their finalizers.
    finalizers = []
    for _ in range(20):
        w = vp4d.World.load(corpus / "split/seq.yaml")
        c = vp4d.Coverage(w)
        finalizers += [w._finalizer, c._finalizer]
        del w, c
    gc.collect()
    assert finalizers and not any(f.alive for f in finalizers)


def test_closing_an_engine_while_threads_query_it_waits_for_them(corpus):
    # A with block ending while pool threads still query: the calls in
    # flight finish with right answers, later ones raise ClosedError, and
    # the engine is freed once the last call returns.
    import threading

    with vp4d.World.load(corpus / "split/seq.yaml") as w:
        pose = (15.5, 1.5, 5.0, 1.5707963267948966)
        cov = vp4d.Coverage(w)
        want = cov.query(0, 0, pose).tolist()
        answers, errors = [], []
        started = threading.Barrier(5)

        def query_until_closed():
            started.wait()
            while True:
                try:
                    answers.append(cov.query(0, 0, pose).tolist())
                except vp4d.ClosedError as e:
                    errors.append(e)
                    return

        threads = [threading.Thread(target=query_until_closed) for _ in range(4)]
        for t in threads:
            t.start()
        started.wait()
        while len(answers) < 20:
            pass
        cov.close()
        for t in threads:
            t.join()
        assert len(errors) == 4 and answers and all(a == want for a in answers)
        assert not cov._finalizer.alive, "freed once the last query returned"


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
    assert vp4d.__version__ == "0.5.0"
    assert vp4d.ABI_VERSION == 2
    for name in vp4d.__all__:
        assert getattr(vp4d, name).__doc__ or not callable(getattr(vp4d, name)), name
