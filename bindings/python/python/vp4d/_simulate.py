"""Simulated shoots: a plan flown with actors that stray from their script
(``vp4d simulate``)."""

from __future__ import annotations

import dataclasses
import json
import math
import numbers
from typing import Any, Dict, List, Optional, cast

import numpy as np

from . import _arrays as A
from ._errors import InvalidArgumentError, check, check_len, last_error_message
from ._handle import Handle
from ._native import ffi, lib
from ._plan import ProgressFn, plan_desc, progress_callback, settle
from ._world import World

#: Simulation modes (``VP4D_SIMULATE_*``): ``receding`` replans every step
#: from the observed actors; ``offline`` flies the plan made once on the
#: script.
SIMULATION_MODES = {"receding": lib.VP4D_SIMULATE_RECEDING, "offline": lib.VP4D_SIMULATE_OFFLINE}

#: Where a receding run gets the actors' future from (``VP4D_PREDICTOR_*``):
#: ``script`` the script ahead plus the observed offset and its trend,
#: fading; ``observed`` a constant turn-rate-and-velocity Kalman filter on
#: the observations alone; ``oracle`` the true future (a bound: no host has it).
SIMULATION_PREDICTORS = {
    "script": lib.VP4D_PREDICTOR_SCRIPT,
    "observed": lib.VP4D_PREDICTOR_OBSERVED,
    "oracle": lib.VP4D_PREDICTOR_ORACLE,
}


def _name_of(table: Dict[str, int], code: int) -> str:
    return next(k for k, v in table.items() if v == code)


@dataclasses.dataclass(frozen=True)
class SimulationInfo:
    """What a simulation measured (``vp4d_simulation_info``; the names are
    those of ``vp4d simulate --json``)."""

    mode: str
    predictor: str
    drones: int
    steps: int
    ticks: int
    collisions: int
    conflict_events: int
    actor_safety_violations: int
    actor_safety_violations_at_steps: int
    drone_separation_violations: int
    budget_exhausted_ticks: int
    failed_ticks: int
    safety_filtered_segments: int
    fallback_plans: int
    seed: int
    deviation: float
    realized_mean_view_reward: float
    realized_mean_view_reward_per_drone: float
    #: Offline: the plan's own mean view reward on the script; None receding.
    planned_mean_view_reward: Optional[float]
    tick_ms_p50: float
    tick_ms_p99: float
    tick_ms_max: float
    views_rendered: int
    wall_seconds: float


class Simulation(Handle):
    """A finished simulation (from :func:`simulate`). Immutable; safe to
    read from many threads. It does not depend on its world afterwards."""

    def __init__(self, _ptr: Any) -> None:
        """Internal: made by :func:`simulate`."""
        self._own(_ptr, lib.vp4d_simulation_free)

    @property
    def info(self) -> SimulationInfo:
        """The simulation's :class:`SimulationInfo`."""

        def make(ptr: Any) -> SimulationInfo:
            s = A.sized("vp4d_simulation_info")
            check(lib.vp4d_simulation_get_info(ptr, s))
            fields = {f.name: getattr(s, f.name) for f in dataclasses.fields(SimulationInfo)}
            fields["mode"] = _name_of(SIMULATION_MODES, s.mode)
            fields["predictor"] = _name_of(SIMULATION_PREDICTORS, s.predictor)
            if not s.has_planned:
                fields["planned_mean_view_reward"] = None
            return SimulationInfo(**fields)

        return cast(SimulationInfo, self._cached("info", make))

    @property
    def view_rewards(self) -> np.ndarray:
        """The view reward on the true actors at every step, (T,) float64
        (read-only)."""

        def make(ptr: Any) -> np.ndarray:
            n = ffi.new("size_t *")
            check_len(lib.vp4d_simulation_get_view_rewards(ptr, ffi.NULL, 0, n))
            out = np.empty(n[0], dtype=np.float64)
            check(lib.vp4d_simulation_get_view_rewards(ptr, A.doubles(out), len(out), n))
            out.setflags(write=False)
            return out

        return cast(np.ndarray, self._cached("rewards", make))

    def to_json(self) -> str:
        """The simulation as JSON (schema ``vp4d-simulation/1``, as ``vp4d
        simulate --json`` writes it: the figures, every tick's record, the
        flown trajectories and the true actors)."""

        def make(ptr: Any) -> str:
            n = ffi.new("size_t *")
            check_len(lib.vp4d_simulation_to_json(ptr, ffi.NULL, 0, n))
            buf = ffi.new("char[]", n[0])
            check(lib.vp4d_simulation_to_json(ptr, buf, n[0], n))
            return cast(bytes, ffi.string(buf)).decode("utf-8")

        return cast(str, self._cached("json", make))

    def to_dict(self) -> Dict[str, Any]:
        """:meth:`to_json`, parsed (a new dict on every call)."""
        return cast(Dict[str, Any], json.loads(self.to_json()))

    def __repr__(self) -> str:
        if self.closed:
            return "<vp4d.Simulation (closed)>"
        i = self.info
        return (
            f"<vp4d.Simulation {i.mode} deviation {i.deviation} m seed {i.seed}: "
            f"realized mean view reward {i.realized_mean_view_reward:.1f}>"
        )


def simulate(
    world: World,
    mode: str = "receding",
    *,
    deviation: float = 0.0,
    seed: int = 0,
    predictor: str = "script",
    horizon: int = 10,
    budget_ms: Optional[float] = 100.0,
    keep_out_sigmas: float = 3.0,
    keep_out_cap: float = 3.0,
    safety_filter: bool = True,
    planner: str = "view_search",
    iterations: Optional[int] = None,
    threads: int = 0,
    backend: str = "auto",
    render_scale: Optional[float] = None,
    stationary_bonus: Optional[float] = None,
    time_budget: Optional[float] = None,
    focal_weight: Optional[float] = None,
    coordinated_nodes: Optional[int] = None,
    motion: str = "from_file",
    progress: Optional[ProgressFn] = None,
) -> Simulation:
    """Flies the world with actors that stray from their script and scores
    the flight on the true actors: ``vp4d simulate``, whose flags these are.

    ``mode`` is one of :data:`SIMULATION_MODES`; the true actors follow the
    script with a seeded smooth deviation of ``deviation`` metres (RMS per
    axis, and a time warp). Receding runs replan ``horizon`` steps every
    step within ``budget_ms`` per tick (None or ``math.inf``: no limit, and
    the run is then the same on any machine), predicting the actors with
    ``predictor`` (:data:`SIMULATION_PREDICTORS`), keeping out of each
    actor's radius plus ``keep_out_sigmas`` of the prediction's uncertainty
    (at most ``keep_out_cap`` metres more), and end each tick with the
    safety filter unless ``safety_filter`` is False.

    The planner and its options are :func:`vp4d.plan`'s (``planner``
    default the view search; ``iterations`` None: the file's;
    ``render_scale`` None: 0.1, the simulator's, which also scores).
    ``progress(fraction)`` is called on this thread as in :func:`vp4d.plan`;
    returning False cancels (:class:`vp4d.CancelledError`).
    """
    if not isinstance(world, World):
        raise InvalidArgumentError(f"world: expected a vp4d.World, got {type(world).__name__}")
    if mode not in SIMULATION_MODES:
        raise InvalidArgumentError(f"mode = {mode!r}: expected one of {', '.join(SIMULATION_MODES)}")
    if predictor not in SIMULATION_PREDICTORS:
        raise InvalidArgumentError(f"predictor = {predictor!r}: expected one of {', '.join(SIMULATION_PREDICTORS)}")
    with world._use() as w:
        p = plan_desc(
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
        d = A.sized("vp4d_simulate_desc")
        check(lib.vp4d_simulate_desc_init(d))
        d.mode = SIMULATION_MODES[mode]
        d.predictor = SIMULATION_PREDICTORS[predictor]
        d.horizon = A.index(horizon, "horizon")
        if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or not 0 <= int(seed) < 2**64:
            raise InvalidArgumentError(f"seed = {seed!r}: expected an integer in [0, 2**64)")
        d.seed = int(seed)
        d.deviation = A.number(deviation, "deviation")
        if budget_ms is None or budget_ms == math.inf:
            d.budget_ms = 0.0
        else:
            ms = A.number(budget_ms, "budget_ms")
            if not ms > 0:
                raise InvalidArgumentError(f"budget_ms = {budget_ms!r}: expected > 0 ms, or None for no limit")
            d.budget_ms = ms
        d.keep_out_sigmas = A.number(keep_out_sigmas, "keep_out_sigmas")
        d.keep_out_cap = A.number(keep_out_cap, "keep_out_cap")
        if not isinstance(safety_filter, bool):
            raise InvalidArgumentError(f"safety_filter = {safety_filter!r}: expected True or False")
        d.safety_filter = int(safety_filter)
        raised: List[BaseException] = []
        callback = progress_callback(progress, raised)
        p.progress = callback
        out = ffi.new("vp4d_simulation **")
        status = lib.vp4d_simulate(w, d, p, out)
        # Owned at once: nothing (a KeyboardInterrupt) may come between.
        result = Simulation(out[0]) if status == lib.VP4D_STATUS_OK else None
        message = last_error_message()
        del callback
        settle(status, result, raised, message, "simulation cancelled")
        return cast(Simulation, result)
