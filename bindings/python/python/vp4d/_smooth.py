"""Flyable trajectories: a plan smoothed within the drones' limits
(``vp4d_plan_smooth``) and sampled."""

from __future__ import annotations

import dataclasses
import math
import numbers
from typing import Any, List, Optional, Tuple, cast

import numpy as np

from . import _arrays as A
from ._errors import InvalidArgumentError, check, check_len
from ._handle import Handle, from_struct
from ._native import ffi, lib
from ._plan import Plan
from ._world import World

#: Columns of :meth:`Smoothed.samples` (``vp4d_sample``'s fields, in order):
#: time (s), position (m), yaw (rad, unwrapped), pitch (rad below the
#: horizon), velocity (m/s), acceleration (m/s^2), yaw rate (rad/s).
SAMPLE_COLUMNS = ("t", "x", "y", "z", "yaw", "pitch", "vx", "vy", "vz", "ax", "ay", "az", "yaw_rate")

#: The structured dtype of :meth:`Smoothed.sample_records` (one float64
#: field per column of :data:`SAMPLE_COLUMNS`).
SAMPLE_DTYPE = np.dtype([(name, np.float64) for name in SAMPLE_COLUMNS])

# The samples are copied straight into numpy rows: that needs the C struct
# to be exactly these doubles, in this order, with no padding.
if ffi.sizeof("vp4d_sample") != SAMPLE_DTYPE.itemsize or any(
    ffi.offsetof("vp4d_sample", name) != 8 * k for k, name in enumerate(SAMPLE_COLUMNS)
):  # pragma: no cover - a header these bindings were not written for
    raise ImportError("vp4d: vp4d_sample is not the 13 doubles t, x, ..., yaw_rate the bindings expect")

#: What a failed clearance check came too close to (``VP4D_VIOLATION_*``).
VIOLATION_KINDS = {
    lib.VP4D_VIOLATION_MAP: "map",
    lib.VP4D_VIOLATION_SET: "set",
    lib.VP4D_VIOLATION_ACTOR: "actor",
    lib.VP4D_VIOLATION_DRONE: "drone",
}

#: The most violations a smoothing lists (``vp4d_smooth_get_violation``);
#: :attr:`SmoothInfo.violations` counts them all.
MAX_VIOLATIONS_LISTED = 10_000


@dataclasses.dataclass(frozen=True)
class SmoothInfo:
    """What a smoothing did (``vp4d_smooth_info``)."""

    drones: int
    """Trajectories (one per plan drone)."""
    segments: int
    """Segments (plan steps - 1)."""
    retimed_segments: int
    """Segments whose duration differs from the plan's step."""
    fallback_segments: int
    """Segments flown straight because the smooth curve broke clearance."""
    clear: bool
    """Every clearance check passed."""
    violations: int
    """Failed clearance checks (0 unless ``allow_violations``; one sample
    can fail several)."""
    duration: float
    """End of the smoothed trajectories, seconds."""
    plan_duration: float
    """End of the plan, seconds ((steps - 1) x step)."""
    max_lag: float
    """Largest lag of a step pose behind its step time, seconds."""
    wall_seconds: float
    """Smoothing time, seconds."""
    sample_rate: float
    """The rate of :meth:`Smoothed.samples`, Hz."""


@dataclasses.dataclass(frozen=True)
class Violation:
    """One failed clearance check (``vp4d_violation``)."""

    drone: int
    """The trajectory (drone) that failed."""
    kind: str
    """What it came too close to: ``map``, ``set``, ``actor`` or ``drone``
    (:data:`VIOLATION_KINDS`)."""
    other: Optional[int]
    """The actor's index or the other trajectory; None for the map and the set."""
    time: float
    """Seconds since the start."""
    distance: float
    """Distance, metres (negative: inside a height-map box)."""
    required: float
    """The distance needed, metres."""
    position: Tuple[float, float, float]
    """Where the drone was, metres."""


def _read_only(arr: np.ndarray) -> np.ndarray:
    arr.setflags(write=False)
    return arr


class Smoothed(Handle):
    """A plan smoothed into flyable trajectories (from :func:`smooth` or
    :meth:`Plan.smooth`): per drone a minimum-jerk trajectory through the
    step poses within the drones' limits, re-timed fleet-wide where a limit
    would be broken, checked densely for clearance. Immutable; safe to read
    from many threads.

    ``world`` and ``plan`` are what it was made from (kept for
    :func:`vp4d.export`, which writes the drones' cameras and the scene;
    the native smoothing itself does not depend on them).
    """

    world: World
    """The world the plan was smoothed on."""
    plan: Plan
    """The plan that was smoothed."""

    def __init__(self, _ptr: Any, world: World, plan: Plan) -> None:
        """Internal: made by :func:`smooth`."""
        self._own(_ptr, lib.vp4d_smooth_free)
        self.world = world
        self.plan = plan

    @property
    def info(self) -> SmoothInfo:
        """What the smoothing did (:class:`SmoothInfo`)."""

        def make(ptr: Any) -> SmoothInfo:
            s = A.sized("vp4d_smooth_info")
            check(lib.vp4d_smooth_get_info(ptr, s))
            return from_struct(SmoothInfo, s)

        return cast(SmoothInfo, self._cached("info", make))

    def samples(self, drone: int) -> np.ndarray:
        """Drone ``drone``'s trajectory at :attr:`SmoothInfo.sample_rate`
        from t = 0 to its end (included, so the last interval may be
        shorter): an (N, 13) float64 array (read-only), columns
        :data:`SAMPLE_COLUMNS`. :class:`OutOfRangeError` for a drone the
        plan does not have."""
        index = A.index(drone, "drone")

        def make(ptr: Any) -> np.ndarray:
            n = ffi.new("size_t *")
            check_len(lib.vp4d_smooth_get_samples(ptr, index, ffi.NULL, 0, n))
            out = np.empty((n[0], len(SAMPLE_COLUMNS)), dtype=np.float64)
            # Straight into the array's rows (the layout is checked at import).
            buf = ffi.from_buffer("vp4d_sample[]", out) if n[0] else ffi.NULL
            check(lib.vp4d_smooth_get_samples(ptr, index, buf, n[0], n))
            return _read_only(out)

        return cast(np.ndarray, self._cached(("samples", index), make))

    def sample_records(self, drone: int) -> np.ndarray:
        """:meth:`samples` as a structured (N,) array of :data:`SAMPLE_DTYPE`
        (``records["x"]``, ``records["yaw_rate"]``), a read-only view of the
        same numbers."""
        return self.samples(drone).view(SAMPLE_DTYPE).reshape(-1)

    @property
    def knot_times(self) -> np.ndarray:
        """When the drones pass their step poses (one per plan step, shared
        by the fleet), seconds: (T,) float64 (read-only)."""

        def make(ptr: Any) -> np.ndarray:
            n = ffi.new("size_t *")
            check_len(lib.vp4d_smooth_get_knot_times(ptr, ffi.NULL, 0, n))
            out = np.empty(n[0], dtype=np.float64)
            check(lib.vp4d_smooth_get_knot_times(ptr, A.doubles(out), len(out), n))
            return _read_only(out)

        return cast(np.ndarray, self._cached("knots", make))

    @property
    def violations(self) -> List[Violation]:
        """The failed clearance checks (:class:`Violation`) in time order;
        at most the first :data:`MAX_VIOLATIONS_LISTED`
        (:attr:`SmoothInfo.violations` counts them all). Empty when clear."""
        count = min(self.info.violations, MAX_VIOLATIONS_LISTED)

        def make(ptr: Any) -> List[Violation]:
            out = []
            v = A.sized("vp4d_violation")
            for i in range(count):
                check(lib.vp4d_smooth_get_violation(ptr, i, v))
                kind = VIOLATION_KINDS.get(v.kind, str(v.kind))
                other = int(v.other) if kind in ("actor", "drone") else None
                out.append(Violation(int(v.drone), kind, other, v.time, v.distance, v.required, (v.x, v.y, v.z)))
            return out

        return list(self._cached("violations", make))

    def __repr__(self) -> str:
        if self.closed:
            return "<vp4d.Smoothed closed>"
        i = self.info
        state = "clear" if i.clear else f"UNSAFE: {i.violations} failed clearance checks"
        return (
            f"<vp4d.Smoothed {i.drones} drones, {i.duration:.2f} s (plan {i.plan_duration:.2f} s), "
            f"max lag {i.max_lag:.2f} s, {i.retimed_segments} of {i.segments} segments re-timed, "
            f"{state}, {i.sample_rate:g} Hz>"
        )


def _limit(value: Optional[float], name: str) -> float:
    """A limit override for the C desc: None is each drone's own (C's 0)."""
    if value is None:
        return 0.0
    v = A.number(value, name)
    if not (math.isfinite(v) and v > 0):
        raise InvalidArgumentError(f"{name} = {v}: must be finite and > 0 (None: each drone's own)")
    return v


def _flag(value: Any, name: str) -> int:
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidArgumentError(f"{name} = {value!r}: expected True or False")
    return int(bool(value))


def smooth(
    world: World,
    plan: Plan,
    *,
    sample_rate: float = 20.0,
    max_speed: Optional[float] = None,
    max_acceleration: Optional[float] = None,
    max_yaw_rate: Optional[float] = None,
    check_interval: float = 0.05,
    allow_violations: bool = False,
    catch_up: bool = True,
) -> Smoothed:
    """Smooths ``plan`` (made on ``world``) into flyable trajectories, as
    ``vp4d export`` does.

    ``sample_rate`` (Hz, within (0, 1000]) is the rate of
    :meth:`Smoothed.samples`; ``max_speed`` (m/s), ``max_acceleration``
    (m/s^2) and ``max_yaw_rate`` (rad/s) replace every drone's own limit
    (None: each drone's); ``check_interval`` (seconds, within [1e-4, 1])
    spaces the clearance checks; ``catch_up`` shortens segments with slack
    after a stretch to catch up with the plan's clock.

    A smoothing that still fails its clearance check after the fallbacks
    raises :class:`InfeasibleError` (the message gives the first failure),
    unless ``allow_violations``: then it is returned with
    :attr:`SmoothInfo.clear` False and its :attr:`Smoothed.violations`.
    A bad option raises :class:`InvalidArgumentError` naming it. The plan
    must be one of this world (a plan of another world with as many steps
    is not detected, and is checked against this world's set and actors).
    The GIL is released while vp4d works.
    """
    if not isinstance(world, World):
        raise InvalidArgumentError(f"world: expected a vp4d.World, got {type(world).__name__}")
    if not isinstance(plan, Plan):
        raise InvalidArgumentError(f"plan: expected a vp4d.Plan, got {type(plan).__name__}")
    d = A.sized("vp4d_smooth_desc")
    check(lib.vp4d_smooth_desc_init(d))
    # The C side checks ranges and NaN, naming `desc.<field>`; types here.
    for name, value in (("sample_rate", sample_rate), ("check_interval", check_interval)):
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise InvalidArgumentError(f"{name} = {value!r}: expected a number")
    d.sample_rate = float(sample_rate)
    d.check_interval = float(check_interval)
    d.max_speed = _limit(max_speed, "max_speed")
    d.max_acceleration = _limit(max_acceleration, "max_acceleration")
    d.max_yaw_rate = _limit(max_yaw_rate, "max_yaw_rate")
    d.allow_violations = _flag(allow_violations, "allow_violations")
    d.catch_up = _flag(catch_up, "catch_up")
    with world._use() as w, plan._use() as p:
        out = ffi.new("vp4d_smooth **")
        check(lib.vp4d_plan_smooth(w, p, d, out))
        return Smoothed(out[0], world, plan)
