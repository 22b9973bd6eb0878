"""Planning and evaluation."""

from __future__ import annotations

import dataclasses
import json
from typing import TYPE_CHECKING, Any, Callable, List, Optional, Sequence, cast

import numpy as np

from . import _arrays as A
from ._coverage import backend_code
from ._errors import CancelledError, InvalidArgumentError, check, check_len, last_error_message, raise_status
from ._handle import Handle, from_struct
from ._native import ffi, lib
from ._world import World

if TYPE_CHECKING:  # pragma: no cover - types only (_smooth imports this module)
    from ._smooth import Smoothed

#: Planner names for :func:`plan` (``VP4D_PLANNER_*``).
PLANNERS = {
    "sequential": lib.VP4D_PLANNER_SEQUENTIAL,
    "sequential_unconstrained": lib.VP4D_PLANNER_SEQUENTIAL_UNCONSTRAINED,
    "formation": lib.VP4D_PLANNER_FORMATION,
    "from_file": lib.VP4D_PLANNER_FROM_FILE,
    "coordinated": lib.VP4D_PLANNER_COORDINATED,
    "coordinated_search": lib.VP4D_PLANNER_COORDINATED_SEARCH,
    "view_search": lib.VP4D_PLANNER_VIEW_SEARCH,
    "myopic": lib.VP4D_PLANNER_MYOPIC,
    "formation_flyable": lib.VP4D_PLANNER_FORMATION_FLYABLE,
}

#: Motion models for :func:`plan` (``VP4D_MOTION_*``): ``from_file`` the
#: scenario's ``lattice.motion``; ``dynamic`` velocity in the state, every
#: step a flight within the drone's limits; ``limits`` hops at full speed;
#: ``one_cell`` the GreedyPerspectives reference's lattice.
MOTIONS = {
    "from_file": lib.VP4D_MOTION_FROM_FILE,
    "dynamic": lib.VP4D_MOTION_DYNAMIC,
    "limits": lib.VP4D_MOTION_LIMITS,
    "one_cell": lib.VP4D_MOTION_ONE_CELL,
}

#: Columns of each array of :attr:`Plan.trajectories`.
TRAJECTORY_COLUMNS = ("x", "y", "z", "yaw", "pitch", "time")

ProgressFn = Callable[[float], Optional[bool]]


@dataclasses.dataclass(frozen=True)
class PlanSummary:
    """Summary of a plan or an evaluation (``vp4d_plan_summary``)."""

    drones: int
    """Trajectories (world drones, or formation drones)."""
    steps: int
    """Steps per trajectory."""
    collisions: int
    """Drones in at least one inter-robot conflict."""
    mean_view_reward: float
    """Mean over steps of the view reward."""
    mean_view_reward_per_drone: float
    """The same divided by the number of drones (the thesis's Table 3.2 figure)."""
    wall_seconds: float
    """Planning time, seconds (0 for an evaluation)."""
    conflict_events: int
    """Conflicting (drone pair, step) events."""
    coordinated_nodes_expanded: int
    """Coordinated planners: constraint-tree nodes expanded (0 otherwise)."""
    coordinated_budget_exhausted: bool
    """Coordinated planners: the node or time budget ran out."""
    coordinated_from_incumbent: bool
    """Coordinated planners: the plan is the sequential plan the tree started from."""


def _summary_struct() -> Any:
    return A.sized("vp4d_plan_summary")


def _summary(s: Any) -> PlanSummary:
    return from_struct(PlanSummary, s)


def _read_only(arr: np.ndarray) -> np.ndarray:
    arr.setflags(write=False)
    return arr


class Plan(Handle):
    """A finished plan (from :func:`plan`). Immutable; safe to read from
    many threads. It does not depend on its world afterwards."""

    def __init__(self, _ptr: Any) -> None:
        """Internal: made by :func:`plan`."""
        self._own(_ptr, lib.vp4d_plan_free)

    @property
    def summary(self) -> PlanSummary:
        """The plan's :class:`PlanSummary`."""

        def make(ptr: Any) -> PlanSummary:
            s = _summary_struct()
            check(lib.vp4d_plan_get_summary(ptr, s))
            return _summary(s)

        return cast(PlanSummary, self._cached("summary", make))

    @property
    def view_rewards(self) -> np.ndarray:
        """The view reward at every step, (T,) float64 (read-only)."""

        def make(ptr: Any) -> np.ndarray:
            n = ffi.new("size_t *")
            check_len(lib.vp4d_plan_get_view_rewards(ptr, ffi.NULL, 0, n))
            out = np.empty(n[0], dtype=np.float64)
            check(lib.vp4d_plan_get_view_rewards(ptr, A.doubles(out), len(out), n))
            return _read_only(out)

        return cast(np.ndarray, self._cached("rewards", make))

    def to_json(self) -> str:
        """The plan as JSON (schema ``vp4d-plan/1``, as ``vp4d plan --json``
        writes it)."""

        def make(ptr: Any) -> str:
            n = ffi.new("size_t *")
            check_len(lib.vp4d_plan_to_json(ptr, ffi.NULL, 0, n))
            buf = ffi.new("char[]", n[0])
            check(lib.vp4d_plan_to_json(ptr, buf, n[0], n))
            return cast(bytes, ffi.string(buf)).decode("utf-8")

        return cast(str, self._cached("json", make))

    @property
    def trajectories(self) -> List[np.ndarray]:
        """One (T, 6) float64 array per drone (read-only), columns x, y, z,
        yaw (the C poses, exactly), pitch (camera angle below the horizon,
        radians) and time (seconds), as :data:`TRAJECTORY_COLUMNS` names."""

        def make(ptr: Any) -> List[np.ndarray]:
            poses_json = [t["poses"] for t in json.loads(self.to_json())["trajectories"]]
            out = []
            n = ffi.new("size_t *")
            for d, jp in enumerate(poses_json):
                check_len(lib.vp4d_plan_get_trajectory(ptr, d, ffi.NULL, 0, n))
                buf = ffi.new("vp4d_pose[]", max(n[0], 1))
                check(lib.vp4d_plan_get_trajectory(ptr, d, buf, n[0], n))
                if len(jp) != n[0]:
                    raise RuntimeError(f"plan JSON has {len(jp)} poses for drone {d}, the C plan {n[0]}")
                arr = np.empty((n[0], 6), dtype=np.float64)
                for t in range(n[0]):
                    q = buf[t]
                    arr[t] = (q.x, q.y, q.z, q.yaw, jp[t]["pitch"], jp[t]["time"])
                out.append(_read_only(arr))
            return out

        return list(self._cached("trajectories", make))

    def smooth(
        self,
        world: World,
        *,
        sample_rate: float = 20.0,
        max_speed: Optional[float] = None,
        max_acceleration: Optional[float] = None,
        max_yaw_rate: Optional[float] = None,
        check_interval: float = 0.05,
        allow_violations: bool = False,
        catch_up: bool = True,
    ) -> Smoothed:
        """This plan smoothed on ``world`` (the world it was made on) into
        flyable trajectories, a :class:`vp4d.Smoothed`: :func:`vp4d.smooth`
        ``(world, self, ...)``, which documents the options."""
        from ._smooth import smooth  # _smooth imports this module

        return smooth(
            world,
            self,
            sample_rate=sample_rate,
            max_speed=max_speed,
            max_acceleration=max_acceleration,
            max_yaw_rate=max_yaw_rate,
            check_interval=check_interval,
            allow_violations=allow_violations,
            catch_up=catch_up,
        )

    def __repr__(self) -> str:
        if self.closed:
            return "<vp4d.Plan closed>"
        s = self.summary
        return f"<vp4d.Plan {s.drones} drones x {s.steps} steps, mean view reward {s.mean_view_reward:.1f}>"


def plan(
    world: World,
    planner: str = "from_file",
    iterations: Optional[int] = 1,
    progress: Optional[ProgressFn] = None,
    threads: int = 0,
    backend: str = "auto",
    render_scale: Optional[float] = None,
    stationary_bonus: Optional[float] = None,
    time_budget: Optional[float] = None,
    focal_weight: Optional[float] = None,
    coordinated_nodes: Optional[int] = None,
    motion: str = "from_file",
) -> Plan:
    """Plans the world's drones.

    ``planner`` is one of :data:`PLANNERS` (``from_file``: what the scenario
    file asks for); ``iterations`` planning rounds (> 1: round robin;
    None: the file's); ``threads`` rendering workers (0: this thread only);
    ``render_scale`` None is the world's default; ``stationary_bonus``
    replaces the world's bonuses with one bonus per drone and still step;
    ``time_budget`` (seconds), ``focal_weight`` and ``coordinated_nodes``
    bound the coordinated planners. ``motion`` is one of :data:`MOTIONS`:
    the lattice to plan on (``from_file``: the scenario's).

    ``progress(fraction)`` is called on this thread while planning, with
    ``fraction`` in [0, 1]: at the start, after each drone (each round of
    each drone; the coordinated planners also per constraint-tree node, the
    formation baseline per step) and at 1.0 when done. Returning ``False``
    cancels (:class:`CancelledError`) at that point; the answer to the
    final 1.0 call is ignored (the plan is complete). An exception raised
    in it cancels the plan likewise and is re-raised here once the C call
    has returned. The GIL is released while vp4d works, so other Python
    threads run meanwhile.

    The world is held for the whole call: closing it meanwhile (from the
    callback, or another thread) frees it only once the call has returned.
    """
    if not isinstance(world, World):
        raise InvalidArgumentError(f"world: expected a vp4d.World, got {type(world).__name__}")
    with world._use() as w:
        d = plan_desc(
            planner,
            iterations=iterations,
            threads=threads,
            backend=backend,
            render_scale=render_scale,
            stationary_bonus=stationary_bonus,
            time_budget=time_budget,
            focal_weight=focal_weight,
            coordinated_nodes=coordinated_nodes,
            motion=motion,
        )
        raised: List[BaseException] = []
        callback = progress_callback(progress, raised)
        d.progress = callback
        out = ffi.new("vp4d_plan **")
        status = lib.vp4d_plan_run(w, d, out)
        # Owned at once: nothing (a KeyboardInterrupt) may come between.
        result = Plan(out[0]) if status == lib.VP4D_STATUS_OK else None
        message = last_error_message()
        del callback
        settle(status, result, raised, message, "planning cancelled")
        return cast(Plan, result)


def plan_desc(
    planner: str,
    *,
    iterations: Optional[int],
    threads: int,
    backend: str,
    render_scale: Optional[float],
    stationary_bonus: Optional[float],
    time_budget: Optional[float],
    focal_weight: Optional[float],
    coordinated_nodes: Optional[int],
    motion: str,
) -> Any:
    """A ``vp4d_plan_desc`` with :func:`plan`'s options (their docs are
    there), each checked and named."""
    if planner not in PLANNERS:
        raise InvalidArgumentError(f"planner = {planner!r}: expected one of {', '.join(PLANNERS)}")
    d = A.sized("vp4d_plan_desc")
    check(lib.vp4d_plan_desc_init(d))
    d.planner = PLANNERS[planner]
    if motion not in MOTIONS:
        raise InvalidArgumentError(f"motion = {motion!r}: expected one of {', '.join(MOTIONS)}")
    d.motion = MOTIONS[motion]
    d.iterations = 0 if iterations is None else A.index(iterations, "iterations")
    if iterations is not None and d.iterations == 0:
        raise InvalidArgumentError("iterations = 0: expected at least 1 (None: the file's)")
    d.threads = A.index(threads, "threads")
    d.backend = backend_code(backend)
    if render_scale is not None:
        d.render_scale = A.number(render_scale, "render_scale")
    if stationary_bonus is not None:
        d.has_stationary_bonus, d.stationary_bonus = 1, A.number(stationary_bonus, "stationary_bonus")
    if time_budget is not None:
        d.time_budget_seconds = A.number(time_budget, "time_budget")
    if focal_weight is not None:
        d.focal_weight = A.number(focal_weight, "focal_weight")
    if coordinated_nodes is not None:
        d.coordinated_nodes = A.index(coordinated_nodes, "coordinated_nodes")
        if d.coordinated_nodes == 0:
            raise InvalidArgumentError("coordinated_nodes = 0: expected at least 1 (None: the default)")
    return d


def settle(status: int, result: Optional[Handle], raised: List[BaseException], message: str, what: str) -> None:
    """Raises what a call with a progress callback ended in: the callback's
    exception (closing the call's ``result``), :class:`CancelledError`
    (``what`` says what stopped), or the status's error; returns when it
    succeeded. ``message`` is vp4d's, read right after the call."""
    if raised:
        if result is not None:
            result.close()
        raise raised[0]
    if status == lib.VP4D_STATUS_CANCELLED:
        raise CancelledError(message or f"the progress callback returned False: {what}", status)
    if result is None:
        raise_status(status)


def progress_callback(progress: Optional[ProgressFn], raised: List[BaseException]) -> Any:
    """``progress`` as a ``vp4d_progress_fn`` (NULL for None). An exception
    it raises is appended to ``raised`` and stops the call (the callback
    returns 0); the caller re-raises it once the C call has returned. Keep
    the result alive through the call."""
    if progress is None:
        return ffi.NULL
    if not callable(progress):
        raise InvalidArgumentError(f"progress = {progress!r}: expected a callable")

    def on_progress(_user: Any, fraction: float) -> int:
        # Nothing may unwind through the C frames below: keep the
        # exception, ask vp4d to stop, and raise it after the call.
        try:
            return 0 if progress(fraction) is False else 1
        except BaseException as e:  # noqa: B036 - KeyboardInterrupt too
            raised.append(e)
            return 0

    return ffi.callback("vp4d_progress_fn", on_progress)


@dataclasses.dataclass(frozen=True)
class Evaluation:
    """What :func:`evaluate` scores."""

    view_rewards: np.ndarray
    """The view reward at every step, (T,) float64."""
    summary: PlanSummary
    """Means, conflicts; ``wall_seconds`` is 0."""


def evaluate(
    world: World,
    trajectories: Sequence[A.ArrayLike],
    drones: Optional[Sequence[int]] = None,
) -> Evaluation:
    """Scores trajectories on ``world`` as the planner scores its own.

    ``trajectories[k]`` is an array (T, >= 4) of poses x, y, z, yaw, one row
    per step, flown by world drone ``drones[k]`` (default: drone k) with its
    camera; a fifth column is the gimbal pitch per pose (radians below the
    horizon), as :attr:`Plan.trajectories` has it, else the drone's mount
    is used. Values are checked by vp4d (the message names the trajectory,
    pose and field).
    """
    if not isinstance(world, World):
        raise InvalidArgumentError(f"world: expected a vp4d.World, got {type(world).__name__}")
    with world._use() as w:
        trs = list(trajectories)
        ids = list(range(len(trs))) if drones is None else [A.index(i, f"drones[{k}]") for k, i in enumerate(drones)]
        if len(ids) != len(trs):
            raise InvalidArgumentError(f"drones: {len(ids)} indices for {len(trs)} trajectories")
        descs = ffi.new("vp4d_trajectory_desc[]", max(len(trs), 1))
        keep = []
        for k, (tr, drone) in enumerate(zip(trs, ids)):
            arr = A.float_array(tr, f"trajectories[{k}]", (None, None))
            if arr.shape[1] < 4:
                raise InvalidArgumentError(f"trajectories[{k}]: expected columns x, y, z, yaw[, pitch], got shape {arr.shape}")
            poses = np.ascontiguousarray(arr[:, :4])
            keep.append(poses)
            descs[k].struct_size = ffi.sizeof("vp4d_trajectory_desc")  # init fills up to it
            check(lib.vp4d_trajectory_desc_init(ffi.addressof(descs, k)))
            descs[k].drone = drone
            descs[k].poses = ffi.from_buffer("vp4d_pose[]", poses) if len(poses) else ffi.NULL
            descs[k].poses_len = len(poses)
            if arr.shape[1] >= 5:
                pitch = np.ascontiguousarray(arr[:, 4])
                keep.append(pitch)
                descs[k].pitch = A.doubles(pitch)
        steps = world.info.steps
        rewards = np.empty(steps, dtype=np.float64)
        s = _summary_struct()
        check(lib.vp4d_evaluate_trajectories(w, descs, len(trs), A.doubles(rewards), len(rewards), s))
        del keep
        return Evaluation(view_rewards=_read_only(rewards), summary=_summary(s))
