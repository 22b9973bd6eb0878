"""Worlds and engines are shared by threads: 4 Python threads querying one
Coverage get what one thread gets."""

import concurrent.futures

import numpy as np
import vp4d


def test_four_threads_querying_one_coverage_agree_with_serial(corpus):
    with vp4d.World.load(corpus / "merge/seq.yaml") as world, vp4d.Coverage(world) as cov:
        plan = vp4d.plan(world)
        jobs = [(d, t, tuple(tr[t, :4])) for d, tr in enumerate(plan.trajectories) for t in range(len(tr))]
        jobs += [(d, t, (x + 0.3, y - 0.2, z, yaw + 0.1)) for d, t, (x, y, z, yaw) in jobs]

        def one(job):
            d, t, pose = job
            return cov.query(d, t, pose).tolist()

        serial = [one(j) for j in jobs]
        with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
            parallel = list(pool.map(one, jobs * 2))
        assert parallel == serial * 2
        assert sum(len(r) for r in serial) > 0


def test_threads_planning_one_world_agree(corpus):
    with vp4d.World.load(corpus / "split/seq.yaml") as world:
        with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
            rewards = list(pool.map(lambda _: vp4d.plan(world).view_rewards.tolist(), range(4)))
        assert all(r == rewards[0] for r in rewards)


def test_worker_threads_do_not_change_results(corpus):
    with vp4d.World.load(corpus / "split/seq.yaml") as world:
        one = vp4d.plan(world, threads=0)
        two = vp4d.plan(world, threads=2)
        assert one.view_rewards.tolist() == two.view_rewards.tolist()
        assert [t.tolist() for t in one.trajectories] == [t.tolist() for t in two.trajectories]
        a = vp4d.Coverage(world, threads=0)
        b = vp4d.Coverage(world, threads=2)
        poses = np.array([tr[t, :4] for tr in one.trajectories for t in range(len(tr))])
        assert a.query_batch(0, poses, 0).tolist() == b.query_batch(0, poses, 0).tolist()
