"""Receding-horizon replanning for live use (``vp4d_replanner_*``)."""

from __future__ import annotations

import contextlib
import threading
from typing import Any, Dict, Iterator, List, Optional, Tuple

import numpy as np

from . import _arrays as A
from ._coverage import backend_code
from ._errors import InvalidArgumentError, check
from ._handle import Handle
from ._native import ffi, lib
from ._world import World

#: Planner names for :class:`Replanner` (``VP4D_PLANNER_*``; a ``-`` may
#: stand for the ``_``).
REPLANNERS = {
    "view_search": lib.VP4D_PLANNER_VIEW_SEARCH,
    "sequential": lib.VP4D_PLANNER_SEQUENTIAL,
    "coordinated": lib.VP4D_PLANNER_COORDINATED,
    "coordinated_search": lib.VP4D_PLANNER_COORDINATED_SEARCH,
}

#: Predictors of observed actors for :class:`Replanner` (``VP4D_PREDICTOR_*``):
#: ``script`` the script ahead plus the observed offset and its trend,
#: fading; ``observed`` a constant turn-rate and velocity Kalman filter on
#: the observations alone.
PREDICTORS = {
    "script": lib.VP4D_PREDICTOR_SCRIPT,
    "observed": lib.VP4D_PREDICTOR_OBSERVED,
}

#: Keys of :meth:`Replanner.command`'s dict (``vp4d_command``'s fields).
COMMAND_KEYS = ("time", "x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az", "yaw", "yaw_rate")

_INFO_BOOLS = ("has_plan", "in_progress", "budget_exhausted")
_INFO_KEYS = (
    "has_plan",
    "in_progress",
    "drones",
    "horizon",
    "budget_exhausted",
    "shifted_drones",
    "myopic_drones",
    "time",
    "step_seconds",
    "wall_seconds",
    "views_rendered",
    "views_reused",
    "view_reward",
)


class Replanner(Handle):
    """A receding-horizon replanner on one world (it keeps its own copy; the
    world may be closed afterwards).

    Per tick: :meth:`observe` where the drones and actors are, then
    :meth:`step` until it returns True (bounded work per call) or
    :meth:`tick` for all of it; then read :meth:`plan`, :meth:`command` and
    :meth:`info`. Calls are serialised (the native replanner needs one call
    at a time).

    ``horizon`` steps per plan (at least 2); ``planner`` one of
    :data:`REPLANNERS`; ``budget_ms`` most milliseconds per tick (0: no
    limit); ``render_scale`` None for the default; ``predictor`` one of
    :data:`PREDICTORS`; ``keep_out_sigmas`` how many sigmas of the
    prediction's uncertainty each actor's keep-out grows by per look-ahead
    step (0: the safety radius alone); ``safety_filter`` False skips the
    safety filter that ends every tick.
    """

    def __init__(
        self,
        world: World,
        horizon: int = 10,
        planner: str = "view_search",
        budget_ms: float = 100.0,
        render_scale: Optional[float] = None,
        predictor: str = "script",
        keep_out_sigmas: float = 3.0,
        safety_filter: bool = True,
        threads: int = 0,
        backend: str = "cpu",
    ) -> None:
        if not isinstance(world, World):
            raise InvalidArgumentError(f"world: expected a vp4d.World, got {type(world).__name__}")
        key = planner.replace("-", "_") if isinstance(planner, str) else planner
        if key not in REPLANNERS:
            raise InvalidArgumentError(f"planner = {planner!r}: expected one of {', '.join(REPLANNERS)}")
        if predictor not in PREDICTORS:
            raise InvalidArgumentError(f"predictor = {predictor!r}: expected one of {', '.join(PREDICTORS)}")
        if not isinstance(safety_filter, bool):
            raise InvalidArgumentError(f"safety_filter = {safety_filter!r}: expected True or False")
        d = A.sized("vp4d_replanner_desc")
        check(lib.vp4d_replanner_desc_init(d))
        d.horizon = A.index(horizon, "horizon")
        d.planner = REPLANNERS[key]
        d.budget_ms = A.number(budget_ms, "budget_ms")
        if render_scale is not None:
            d.render_scale = A.number(render_scale, "render_scale")
        d.predictor = PREDICTORS[predictor]
        d.keep_out_sigmas = A.number(keep_out_sigmas, "keep_out_sigmas")
        d.safety_filter = 1 if safety_filter else 0
        d.threads = A.index(threads, "threads")
        d.backend = backend_code(backend)
        out = ffi.new("vp4d_replanner **")
        with world._use() as w:
            check(lib.vp4d_replanner_new(w, d, out))
        self._own(out[0], lib.vp4d_replanner_free)
        self._gate = threading.Lock()
        self._horizon = int(d.horizon)

    @contextlib.contextmanager
    def _call(self) -> Iterator[Any]:
        """The live pointer for one C call, one call at a time."""
        with self._use() as ptr, self._gate:
            yield ptr

    def observe(
        self,
        time: float,
        drones: A.ArrayLike,
        actors: A.ArrayLike,
        velocities: Optional[A.ArrayLike] = None,
    ) -> None:
        """Starts a tick at ``time`` (seconds, after the last observation's).

        ``drones``: every drone's actual pose now, (D, 4) x, y, z, yaw.
        ``actors``: every actor's ground pose now, (A, 3) x, y, yaw (the
        replanner's predictor predicts), or per actor its predicted poses
        at ``time`` and the ``horizon - 1`` steps after, (A, horizon, 3).
        ``velocities``: every drone's horizontal velocity now, (D, 2) m/s
        (None: the last plan's where the drone is where it has it, else
        rest). A tick in progress is abandoned; on failure (the message
        names the field) the replanner is as it was.
        """
        t = A.number(time, "time")
        dr = A.float_array(drones, "drones", (None, 4))
        if _ndim(actors) == 3:
            ac = A.float_array(actors, "actors", (None, None, 3)).reshape(-1, 3)
        else:
            ac = A.float_array(actors, "actors", (None, 3))
        ac = np.ascontiguousarray(ac)
        dp = ffi.from_buffer("vp4d_pose[]", dr) if len(dr) else ffi.NULL
        ap = ffi.from_buffer("vp4d_pose2[]", ac) if len(ac) else ffi.NULL
        with self._call() as ptr:
            if velocities is None:
                check(lib.vp4d_replanner_observe(ptr, t, dp, len(dr), ap, len(ac)))
            else:
                ve = A.float_array(velocities, "velocities", (None, 2))
                vp = ffi.from_buffer("vp4d_vec2[]", ve) if len(ve) else ffi.NULL
                check(lib.vp4d_replanner_observe_with_velocities(ptr, t, dp, len(dr), vp, len(ve), ap, len(ac)))

    def step(self, max_work: int = 1) -> bool:
        """Up to ``max_work`` units of the observed tick's work (a unit is
        one drone's plan); True when the plan is ready."""
        n = A.index(max_work, "max_work")
        done = ffi.new("uint32_t *")
        with self._call() as ptr:
            status = lib.vp4d_replanner_step(ptr, n, done)
        if status == lib.VP4D_STATUS_IN_PROGRESS:
            return False
        check(status)
        return bool(done[0])

    def tick(self, budget_ms: float = 0.0) -> None:
        """Finishes the observed tick within ``budget_ms`` milliseconds
        (0: the replanner's budget)."""
        b = A.number(budget_ms, "budget_ms")
        with self._call() as ptr:
            check(lib.vp4d_replanner_tick(ptr, b))

    def plan(self, drone: int) -> List[Tuple[float, float, float, float]]:
        """Drone ``drone``'s plan of the last finished tick: ``horizon``
        poses (x, y, z, yaw) at the tick's time and each step after (pose 1
        is the next to fly)."""
        d = A.index(drone, "drone")
        n = ffi.new("size_t *")
        buf = ffi.new("vp4d_pose[]", max(self._horizon, 1))
        with self._call() as ptr:
            check(lib.vp4d_replanner_get_plan(ptr, d, buf, self._horizon, n))
        return [(buf[k].x, buf[k].y, buf[k].z, buf[k].yaw) for k in range(n[0])]

    def command(self, drone: int, tau: float) -> Dict[str, float]:
        """Drone ``drone``'s command ``tau`` seconds after the last finished
        tick (0 <= tau <= (horizon - 1) * step; up to one step is what to fly
        until the next tick): a dict of :data:`COMMAND_KEYS` (position,
        velocity, acceleration, yaw and yaw rate)."""
        d = A.index(drone, "drone")
        t = A.number(tau, "tau")
        c = A.sized("vp4d_command")
        with self._call() as ptr:
            check(lib.vp4d_replanner_get_command(ptr, d, t, c))
        return {k: float(getattr(c, k)) for k in COMMAND_KEYS}

    def info(self) -> Dict[str, Any]:
        """What the last finished tick did (``vp4d_replanner_info``'s fields;
        ``has_plan``, ``in_progress`` and ``budget_exhausted`` as bools)."""
        i = A.sized("vp4d_replanner_info")
        with self._call() as ptr:
            check(lib.vp4d_replanner_get_info(ptr, i))
        return {k: bool(getattr(i, k)) if k in _INFO_BOOLS else getattr(i, k) for k in _INFO_KEYS}

    def __repr__(self) -> str:
        if self.closed:
            return "<vp4d.Replanner closed>"
        return f"<vp4d.Replanner horizon {self._horizon}>"


def _ndim(value: Any) -> int:
    """The dimensions of ``value`` as a float array (-1: not one)."""
    try:
        return int(np.asarray(value, dtype=np.float64).ndim)
    except (TypeError, ValueError):
        return -1
