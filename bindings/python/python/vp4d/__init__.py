"""vp4d: occlusion-aware view planning for camera drones, from Python.

A thin, typed layer over vp4d's stable C ABI (``include/vp4d.h``), loaded
through cffi: worlds (files, text, or numpy arrays), per-face pixel density
queries, planners and evaluation, flyable trajectories (:func:`smooth`), simulated shoots
(:func:`simulate`) and image clustering (:func:`cluster`). Units are metres, radians and seconds,
z up, yaw 0 along +x counter-clockwise.

>>> import vp4d
>>> with vp4d.World.load("street.glb") as world:
...     plan = vp4d.plan(world, planner="sequential")
...     plan.trajectories[0][:, :4]   # x, y, z, yaw per step

Every failed C call raises a :class:`vp4d.Error` subclass carrying the C
status and vp4d's message. Worlds, engines and plans are immutable and may
be shared between threads; the GIL is released during every C call.
"""

from ._native import ffi as _ffi
from ._native import lib as _lib

#: The C ABI these bindings are written for (the structs' layouts they fill).
_ABI = 2

if _lib.vp4d_abi_version() != _ABI or _lib.VP4D_ABI_VERSION != _ABI:  # pragma: no cover - a mismatched build
    raise ImportError(
        f"vp4d: the bundled library has ABI {_lib.vp4d_abi_version()} and its header ABI {_lib.VP4D_ABI_VERSION}, "
        f"the bindings expect {_ABI}"
    )

from ._cluster import CLUSTER_METHODS, MODEL_SOURCES, Grouping, GroupingInfo, ImageModel, ImageModelInfo, cluster
from ._coverage import BACKENDS, FACE_COVERAGE_DTYPE, Coverage
from ._errors import (
    BufferTooSmallError,
    CancelledError,
    ClosedError,
    Error,
    InfeasibleError,
    InvalidArgumentError,
    IoError,
    MemoryBudgetError,
    NullArgumentError,
    OutOfRangeError,
    PanicError,
    ParseError,
    UnsupportedError,
    memory_budget,
    set_memory_budget,
)
from ._export import ALTITUDE_REFERENCES, EXPORT_FORMATS, PER_DRONE_FORMATS, export
from ._plan import MOTIONS, PLANNERS, TRAJECTORY_COLUMNS, Evaluation, Plan, PlanSummary, evaluate, plan
from ._replanner import COMMAND_KEYS, PREDICTORS, REPLANNERS, Replanner
from ._simulate import SIMULATION_MODES, SIMULATION_PREDICTORS, Simulation, SimulationInfo, simulate
from ._smooth import SAMPLE_COLUMNS, SAMPLE_DTYPE, VIOLATION_KINDS, SmoothInfo, Smoothed, Violation, smooth
from ._world import DroneDesc, World, WorldBuilder, WorldInfo

#: The native library's version ("0.5.0").
__version__: str = _ffi.string(_lib.vp4d_version_string()).decode("ascii")

#: The C ABI version the bindings were built for.
ABI_VERSION: int = _lib.VP4D_ABI_VERSION

__all__ = [
    "ABI_VERSION",
    "ALTITUDE_REFERENCES",
    "BACKENDS",
    "CLUSTER_METHODS",
    "COMMAND_KEYS",
    "EXPORT_FORMATS",
    "FACE_COVERAGE_DTYPE",
    "MODEL_SOURCES",
    "MOTIONS",
    "PER_DRONE_FORMATS",
    "PLANNERS",
    "PREDICTORS",
    "REPLANNERS",
    "SAMPLE_COLUMNS",
    "SAMPLE_DTYPE",
    "SIMULATION_MODES",
    "SIMULATION_PREDICTORS",
    "TRAJECTORY_COLUMNS",
    "VIOLATION_KINDS",
    "BufferTooSmallError",
    "CancelledError",
    "ClosedError",
    "Coverage",
    "DroneDesc",
    "Error",
    "Evaluation",
    "Grouping",
    "GroupingInfo",
    "ImageModel",
    "ImageModelInfo",
    "InfeasibleError",
    "InvalidArgumentError",
    "IoError",
    "MemoryBudgetError",
    "NullArgumentError",
    "OutOfRangeError",
    "PanicError",
    "ParseError",
    "Plan",
    "PlanSummary",
    "Replanner",
    "Simulation",
    "SimulationInfo",
    "SmoothInfo",
    "Smoothed",
    "UnsupportedError",
    "Violation",
    "World",
    "WorldBuilder",
    "WorldInfo",
    "cluster",
    "evaluate",
    "export",
    "memory_budget",
    "plan",
    "set_memory_budget",
    "simulate",
    "smooth",
]
