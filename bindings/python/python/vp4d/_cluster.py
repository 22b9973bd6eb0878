"""Image clustering (thesis chapter 2): groups of the images of a capture
that look at the same structures, from a COLMAP model or a CSV of poses
(``vp4d_image_model_*``, ``vp4d_cluster_run``, ``vp4d_grouping_*``)."""

from __future__ import annotations

import dataclasses
import numbers
import os
from typing import Any, Callable, List, Optional, Tuple, Union, cast

import numpy as np

from . import _arrays as A
from ._errors import InvalidArgumentError, check, check_len
from ._handle import Handle
from ._native import ffi, lib

PathLike = Union[str, "os.PathLike[str]"]

#: Clustering methods for :func:`cluster` (``VP4D_CLUSTER_*``; a ``-`` may
#: stand for the ``_``, as ``vp4d cluster --method`` spells them):
#: ``sequence`` consecutive images in capture order; ``grid`` cells of a
#: square grid on the ground plane; ``ray_ground`` K-medoids on where each
#: image's centre ray meets the ground plane; ``shared_points`` K-medoids on
#: the SfM tie points two images share (the thesis's best; needs tie points).
CLUSTER_METHODS = {
    "sequence": lib.VP4D_CLUSTER_SEQUENCE,
    "grid": lib.VP4D_CLUSTER_GRID,
    "ray_ground": lib.VP4D_CLUSTER_RAY_GROUND,
    "shared_points": lib.VP4D_CLUSTER_SHARED_POINTS,
}

_METHOD_NAMES = {code: name for name, code in CLUSTER_METHODS.items()}

#: Where an :class:`ImageModel` came from (``VP4D_MODEL_SOURCE_*``).
MODEL_SOURCES = {
    lib.VP4D_MODEL_SOURCE_COLMAP_TEXT: "colmap_text",
    lib.VP4D_MODEL_SOURCE_COLMAP_BINARY: "colmap_binary",
    lib.VP4D_MODEL_SOURCE_CSV: "csv",
}

U64_MAX = 2**64 - 1


@dataclasses.dataclass(frozen=True)
class ImageModelInfo:
    """Counts of an image model (``vp4d_image_model_info``)."""

    source: str
    """``colmap_text``, ``colmap_binary`` or ``csv`` (:data:`MODEL_SOURCES`)."""
    images: int
    """Registered images."""
    cameras: int
    """Cameras (intrinsics shared by images)."""
    points: int
    """SfM tie points (0 without ``points3D`` and for CSV input)."""


class ImageModel(Handle):
    """A loaded image model: a COLMAP reconstruction (text or binary) or a
    CSV of poses. Immutable; safe to share between threads. Groupings made
    from it stay valid after it is closed."""

    def __init__(self, _ptr: Any) -> None:
        """Internal: use :meth:`load`."""
        self._own(_ptr, lib.vp4d_image_model_free)
        self._info: Optional[ImageModelInfo] = None

    @classmethod
    def load(cls, path: PathLike) -> "ImageModel":
        """Loads a COLMAP sparse model folder (``cameras``, ``images`` and
        optionally ``points3D``, as ``.txt`` or ``.bin``: binary when both
        are there) or a ``.csv`` file of poses (columns ``x, y, z`` the
        camera centre, ``qw, qx, qy, qz`` the camera-to-world rotation in
        COLMAP's camera axes; optional ``name`` and ``fx, fy, cx, cy,
        width, height``). Image ids are COLMAP's, or a CSV's 0-based row
        numbers; images are taken in capture order (by name, then id).

        Raises :class:`IoError` for a missing file or a folder without a
        model, :class:`ParseError` for malformed files,
        :class:`InvalidArgumentError` for values out of their domain and
        :class:`UnsupportedError` for camera models without a pinhole part
        (the message names the file, the line and the field).
        """
        c_path = A.c_string(os.fspath(path), "path")
        out = ffi.new("vp4d_image_model **")
        check(lib.vp4d_image_model_load(c_path, out))
        return cls(out[0])

    @property
    def info(self) -> ImageModelInfo:
        """The model's counts and source (:class:`ImageModelInfo`)."""
        with self._use() as ptr:
            if self._info is None:
                s = A.sized("vp4d_image_model_info")
                check(lib.vp4d_image_model_get_info(ptr, s))
                self._info = ImageModelInfo(MODEL_SOURCES.get(s.source, str(s.source)), s.images, s.cameras, s.points)
            return self._info

    def __repr__(self) -> str:
        if self.closed:
            return "<vp4d.ImageModel closed>"
        i = self.info
        return f"<vp4d.ImageModel {i.source}: {i.images} images, {i.cameras} cameras, {i.points} tie points>"


@dataclasses.dataclass(frozen=True)
class GroupingInfo:
    """A grouping's counts and quality measures (``vp4d_grouping_info``).
    The means are over the groups of two or more images, of every pair of
    images in a group."""

    method: str
    """The method that made it (a key of :data:`CLUSTER_METHODS`)."""
    groups: int
    """Number of groups."""
    has_medoids: bool
    """One medoid per group (``ray_ground``, ``shared_points``)."""
    images_in_no_group: int
    """Images in no group."""
    images_in_several_groups: int
    """Images in more than one group."""
    mean_shared_points: Optional[float]
    """Mean number of tie points two images of a group share (None: the
    model has no tie points)."""
    mean_view_angle_deg: float
    """Mean angle between the viewing directions of two images of a group, degrees."""
    mean_footprint_overlap: Optional[float]
    """Mean intersection over union of two images' ground footprints, in
    [0, 1] (None: there was no ground plane)."""
    ground: Optional[Tuple[float, float, float, float]]
    """The ground plane used, ``(a, b, c, d)`` with ``a x + b y + c z + d
    = 0`` and ``(a, b, c)`` the unit normal towards the cameras (None:
    there was none)."""


def _ids(make: Callable[[Any, int, Any], int]) -> np.ndarray:
    """A read-only uint32 array from a C call filling image ids (asked for
    their count first)."""
    n = ffi.new("size_t *")
    check_len(make(ffi.NULL, 0, n))
    out = np.empty(n[0], dtype=np.uint32)
    check(make(A.uint32s(out), len(out), n))
    out.setflags(write=False)
    return out


class Grouping(Handle):
    """Groups of a model's images (from :func:`cluster`), as image ids
    (COLMAP's image ids; a CSV's row numbers). Immutable; safe to share
    between threads; it does not depend on its model afterwards."""

    def __init__(self, _ptr: Any) -> None:
        """Internal: made by :func:`cluster`."""
        self._own(_ptr, lib.vp4d_grouping_free)

    @property
    def info(self) -> GroupingInfo:
        """The grouping's counts and quality measures (:class:`GroupingInfo`)."""

        def make(ptr: Any) -> GroupingInfo:
            s = A.sized("vp4d_grouping_info")
            check(lib.vp4d_grouping_get_info(ptr, s))
            return GroupingInfo(
                method=_METHOD_NAMES.get(s.method, str(s.method)),
                groups=s.groups,
                has_medoids=bool(s.has_medoids),
                images_in_no_group=s.images_in_no_group,
                images_in_several_groups=s.images_in_several_groups,
                mean_shared_points=s.mean_shared_points if s.has_shared_points else None,
                mean_view_angle_deg=s.mean_view_angle_deg,
                mean_footprint_overlap=s.mean_footprint_overlap if s.has_footprint_overlap else None,
                ground=cast(Tuple[float, float, float, float], tuple(s.ground)) if s.has_ground else None,
            )

        return cast(GroupingInfo, self._cached("info", make))

    @property
    def groups(self) -> List[np.ndarray]:
        """Every group's image ids in capture order: one (n,) uint32 array
        (read-only) per group."""

        def make(ptr: Any) -> List[np.ndarray]:
            def group(i: int) -> np.ndarray:
                return _ids(lambda ids, cap, n: lib.vp4d_grouping_get_group(ptr, i, ids, cap, n))

            count = self.info.groups
            return [group(i) for i in range(count)]

        return list(self._cached("groups", make))

    @property
    def medoids(self) -> Optional[np.ndarray]:
        """The groups' medoids' image ids, one per group in group order
        (medoid ``i`` is in group ``i``): (groups,) uint32 (read-only); None
        for the methods without medoids (``sequence``, ``grid``)."""

        def make(ptr: Any) -> Optional[np.ndarray]:
            if not self.info.has_medoids:
                return None
            return _ids(lambda ids, cap, n: lib.vp4d_grouping_get_medoids(ptr, ids, cap, n))

        return cast(Optional[np.ndarray], self._cached("medoids", make))

    def __len__(self) -> int:
        return self.info.groups

    def __repr__(self) -> str:
        if self.closed:
            return "<vp4d.Grouping closed>"
        i = self.info
        sizes = [len(g) for g in self.groups]
        span = f"sizes {min(sizes)}..{max(sizes)}" if sizes else "no groups"
        return f"<vp4d.Grouping {i.method}: {i.groups} groups ({span}), mean view angle {i.mean_view_angle_deg:.1f} deg>"


def _count(value: Any, name: str) -> int:
    """A group size or cluster count: an integer >= 1 that fits uint32."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not 1 <= int(value) <= A.U32_MAX:
        raise InvalidArgumentError(f"{name} = {value!r}: expected an integer >= 1 (at most the model's image count)")
    return int(value)


def cluster(
    model: ImageModel,
    method: str = "shared_points",
    *,
    size: Optional[int] = None,
    clusters: Optional[int] = None,
    seed: int = 0,
    ground: Optional[A.ArrayLike] = None,
) -> Grouping:
    """Groups the images of ``model``, as ``vp4d cluster`` does.

    ``method`` is one of :data:`CLUSTER_METHODS`. Give exactly one of
    ``size`` (groups of exactly this many images; groups may overlap and a
    few images may be in none) and ``clusters`` (this many clusters that
    partition the images; the grid can give fewer), each within 1 and the
    model's image count. ``seed`` seeds the K-medoids start and the ground
    fit (the same seed gives the same grouping). ``ground`` is the ground
    plane ``(a, b, c, d)`` (``a x + b y + c z + d = 0`` in the model's
    frame; any length and sign of the normal), or None to fit one to the
    tie points (``ray_ground`` then needs tie points; ``grid`` without them
    uses the plane across the mean viewing direction).

    Raises :class:`InvalidArgumentError` naming the field and its value for
    a bad option, and for a model the method cannot group
    (``shared_points`` without tie points, ``ray_ground`` without a ground
    plane to fit or given). Deterministic. The GIL is released while vp4d
    works.
    """
    if not isinstance(model, ImageModel):
        raise InvalidArgumentError(f"model: expected a vp4d.ImageModel, got {type(model).__name__}")
    key = method.replace("-", "_") if isinstance(method, str) else None
    if key not in CLUSTER_METHODS:
        raise InvalidArgumentError(f"method = {method!r}: expected one of {', '.join(CLUSTER_METHODS)}")
    if (size is None) == (clusters is None):
        given = "both" if size is not None else "neither"
        raise InvalidArgumentError(f"size = {size!r} and clusters = {clusters!r}: give exactly one of them ({given} given)")
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or not 0 <= int(seed) <= U64_MAX:
        raise InvalidArgumentError(f"seed = {seed!r}: expected an integer in [0, 2**64)")
    d = A.sized("vp4d_cluster_desc")
    check(lib.vp4d_cluster_desc_init(d))
    d.method = CLUSTER_METHODS[key]
    if size is not None:
        d.size = _count(size, "size")
    else:
        d.clusters = _count(clusters, "clusters")
    d.seed = int(seed)
    if ground is not None:
        plane = A.float_array(ground, "ground", (4,))
        d.has_ground = 1
        for i in range(4):
            d.ground[i] = float(plane[i])
    with model._use() as m:
        out = ffi.new("vp4d_grouping **")
        check(lib.vp4d_cluster_run(m, d, out))
        return Grouping(out[0])
