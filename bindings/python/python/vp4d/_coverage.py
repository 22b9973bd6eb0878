"""Pixel-density queries: what a drone's camera sees of each actor face."""

from __future__ import annotations

from typing import Any, Optional, Union, cast

import numpy as np

from . import _arrays as A
from ._errors import InvalidArgumentError, check, check_len
from ._handle import Handle
from ._native import ffi, lib
from ._world import World

#: One row of :meth:`Coverage.query`: the C struct ``vp4d_face_coverage``.
FACE_COVERAGE_DTYPE = np.dtype([("actor", "<u4"), ("face", "<u4"), ("pixels", "<f8"), ("ppa", "<f8")])
assert FACE_COVERAGE_DTYPE.itemsize == ffi.sizeof("vp4d_face_coverage")

#: Backend names for :class:`Coverage` and :func:`vp4d.plan`.
BACKENDS = {
    "auto": lib.VP4D_BACKEND_AUTO,
    "cpu": lib.VP4D_BACKEND_CPU,
    "gpu": lib.VP4D_BACKEND_GPU,
    "cpu_reference": lib.VP4D_BACKEND_CPU_REFERENCE,
    "gpu_raster": lib.VP4D_BACKEND_GPU_RASTER,
}


def backend_code(backend: str) -> int:
    """The ``VP4D_BACKEND_*`` value of a backend name."""
    if backend not in BACKENDS:
        raise InvalidArgumentError(f"backend = {backend!r}: expected one of {', '.join(BACKENDS)}")
    return int(BACKENDS[backend])


class Coverage(Handle):
    """A pixel-density engine on one world (occlusion-aware, per face).

    ``render_scale`` in (0, 1] is the fraction of each camera's resolution
    that is rendered (None: the world's default); ``backend`` is one of
    ``auto``, ``cpu``, ``gpu``, ``cpu_reference``, ``gpu_raster``
    (:class:`UnsupportedError` when this build or machine has no GPU);
    ``threads`` are worker threads for batches (0: the calling thread).
    Immutable: one engine may be queried from many threads at once.
    """

    def __init__(
        self, world: World, render_scale: Optional[float] = 0.1, backend: str = "auto", threads: int = 0
    ) -> None:
        self._ptr = ffi.NULL
        if not isinstance(world, World):
            raise InvalidArgumentError(f"world: expected a vp4d.World, got {type(world).__name__}")
        with world._use() as w:
            d = A.sized("vp4d_coverage_desc")
            check(lib.vp4d_coverage_desc_init(d))
            d.backend = backend_code(backend)
            d.threads = A.index(threads, "threads")
            d.render_scale = 0.0 if render_scale is None else A.number(render_scale, "render_scale")
            out = ffi.new("vp4d_coverage **")
            check(lib.vp4d_coverage_new(w, d, out))
            self._own(out[0], lib.vp4d_coverage_free)
            # The engine holds its own copy of the world; the reference keeps the
            # Python World (and what the caller reads from it) alive beside it.
            self.world = world
            self._faces = world.info.faces

    @property
    def backend_name(self) -> str:
        """What answers the queries: ``cpu`` or ``gpu: <adapter> (...)``."""
        with self._use() as ptr:
            n = ffi.new("size_t *")
            check_len(lib.vp4d_coverage_get_backend_name(ptr, ffi.NULL, 0, n))
            buf = ffi.new("char[]", n[0])
            check(lib.vp4d_coverage_get_backend_name(ptr, buf, n[0], n))
            return cast(bytes, ffi.string(buf)).decode("utf-8")

    def query(self, drone: int, t: int, pose: A.ArrayLike) -> np.ndarray:
        """The faces drone ``drone``'s camera sees at ``pose`` = (x, y, z,
        yaw) at step ``t``: a structured array with fields ``actor``,
        ``face``, ``pixels`` (at full camera resolution) and ``ppa`` (pixels
        per square metre), one row per face with pixels > 0, in (actor,
        face) order."""
        with self._use() as ptr:
            p = A.pose(pose)
            out = ffi.new("vp4d_face_coverage[]", max(self._faces, 1))
            n = ffi.new("size_t *")
            check(lib.vp4d_coverage_query(ptr, A.index(drone, "drone"), A.index(t, "t"), p, out, self._faces, n))
            return np.frombuffer(ffi.buffer(out, n[0] * FACE_COVERAGE_DTYPE.itemsize), dtype=FACE_COVERAGE_DTYPE).copy()

    def query_batch(self, drone: int, poses: A.ArrayLike, steps: Union[int, A.ArrayLike]) -> np.ndarray:
        """Many poses of one drone at once, in parallel on the engine's
        threads: ``poses`` (N, 4), ``steps`` one step for all or (N,).
        Returns (N, faces) float64: the pixels of every global face (faces
        of actor 0 first) for every query."""
        with self._use() as ptr:
            ps = A.float_array(poses, "poses", (None, 4))
            if np.ndim(steps) == 0:
                ts = np.full(len(ps), A.index(steps, "steps"), dtype=np.uint32)
            else:
                ts = A.index_array(cast(A.ArrayLike, steps), "steps", (len(ps),))
            out = np.empty((len(ps), self._faces), dtype=np.float64)
            n = ffi.new("size_t *")
            c_poses: Any = ffi.from_buffer("vp4d_pose[]", ps) if len(ps) else ffi.NULL
            check(
                lib.vp4d_coverage_query_batch(
                    ptr, A.index(drone, "drone"), c_poses, A.uint32s(ts), len(ps), A.doubles(out), out.size, n
                )
            )
            return out

    def __repr__(self) -> str:
        return "<vp4d.Coverage closed>" if self.closed else f"<vp4d.Coverage {self.backend_name}>"
