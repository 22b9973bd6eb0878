"""Progress callbacks: called with rising fractions, cancel on False, and an
exception raised in one cancels the plan and comes out of vp4d.plan."""

import threading

import pytest
import vp4d


@pytest.fixture
def world(corpus):
    with vp4d.World.load(corpus / "split/seq.yaml") as w:
        yield w


def test_progress_rises_to_one_on_the_calling_thread(world):
    seen = []
    caller = threading.get_ident()

    def progress(fraction):
        seen.append((fraction, threading.get_ident()))

    plan = vp4d.plan(world, progress=progress)
    fractions = [f for f, _ in seen]
    assert len(fractions) >= 2
    assert all(0.0 <= f <= 1.0 for f in fractions)
    assert fractions == sorted(fractions)
    assert fractions[-1] == 1.0
    assert {t for _, t in seen} == {caller}
    # With a callback the plan is the same as without.
    assert plan.view_rewards.tolist() == vp4d.plan(world).view_rewards.tolist()


def test_returning_false_cancels(world):
    calls = []

    def progress(fraction):
        calls.append(fraction)
        return False

    with pytest.raises(vp4d.CancelledError, match="cancel") as e:
        vp4d.plan(world, progress=progress)
    assert e.value.status == 9
    assert len(calls) == 1, "vp4d stops at the first refusal"


def test_an_exception_in_the_callback_cancels_and_is_re_raised(world):
    class Stop(Exception):
        pass

    calls = []

    def progress(fraction):
        calls.append(fraction)
        if len(calls) == 2:
            raise Stop(f"stopped at {fraction}")

    with pytest.raises(Stop, match="stopped at"):
        vp4d.plan(world, progress=progress)
    assert len(calls) == 2, "no call after the one that raised"


def test_keyboard_interrupt_in_the_callback_is_not_lost(world):
    def progress(fraction):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        vp4d.plan(world, progress=progress)


def test_planning_releases_the_gil(world):
    # While one thread plans (in C), another keeps running Python: the
    # counter's longest pause during the plan is a small part of it (with
    # the GIL held it would be the whole plan).
    import time

    stamps = []
    done = threading.Event()

    def count():
        while not done.is_set():
            stamps.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    try:
        time.sleep(0.05)
        start = time.perf_counter()
        vp4d.plan(world, planner="sequential", iterations=2)
        end = time.perf_counter()
    finally:
        done.set()
        t.join()
    during = [s for s in stamps if start <= s <= end]
    gaps = [b - a for a, b in zip([start] + during, during + [end])]
    assert end - start > 0.2, "a plan long enough to tell"
    assert max(gaps) < 0.25 * (end - start), (max(gaps), end - start)


def test_closing_the_world_from_the_callback_waits_for_the_plan(world):
    def progress(fraction):
        world.close()

    plan = vp4d.plan(world, progress=progress)
    assert len(plan.trajectories) == 4
    assert world.closed
    with pytest.raises(vp4d.ClosedError):
        world.info
