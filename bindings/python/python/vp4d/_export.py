"""Hand-off formats: a smoothing written as ``vp4d export`` writes it
(``vp4d_smooth_export``), as bytes or files."""

from __future__ import annotations

import math
import numbers
import os
import pathlib
from typing import Any, List, Mapping, Optional, Sequence, Tuple, Union

from . import _arrays as A
from ._errors import InvalidArgumentError, check, check_len
from ._native import ffi, lib
from ._smooth import Smoothed

#: The formats of :func:`export`, by the CLI's names (``--format``).
EXPORT_FORMATS = {
    "csv": lib.VP4D_EXPORT_CSV,
    "json": lib.VP4D_EXPORT_JSON,
    "qgc-plan": lib.VP4D_EXPORT_QGC_PLAN,
    "kml": lib.VP4D_EXPORT_KML,
    "usd": lib.VP4D_EXPORT_USD,
    "gltf": lib.VP4D_EXPORT_GLTF,
    "litchi": lib.VP4D_EXPORT_LITCHI,
    "wpml": lib.VP4D_EXPORT_WPML,
}

#: What altitudes are measured from (``--altitude``): above the take-off
#: point, above the WGS84 ellipsoid, above the height map under the drone.
ALTITUDE_REFERENCES = {
    "takeoff": lib.VP4D_ALTITUDE_TAKEOFF,
    "ellipsoid": lib.VP4D_ALTITUDE_ELLIPSOID,
    "ground": lib.VP4D_ALTITUDE_GROUND,
}

#: The formats that write one file per drone (``OUT-d<k>.<ext>`` for several).
PER_DRONE_FORMATS = ("qgc-plan", "litchi", "wpml")

Geo = Union[Sequence[float], Mapping[str, float]]


def _geo(geo: Geo) -> Tuple[float, ...]:
    """``(latitude, longitude, altitude[, heading])`` or a mapping of those names."""
    if isinstance(geo, Mapping):
        missing = [k for k in ("latitude", "longitude", "altitude") if k not in geo]
        if missing:
            raise InvalidArgumentError(f"geo: missing {', '.join(missing)}")
        values = [geo["latitude"], geo["longitude"], geo["altitude"], geo.get("heading", 0.0)]
    else:
        values = list(geo)
        if len(values) not in (3, 4):
            raise InvalidArgumentError(
                f"geo = {geo!r}: expected (latitude, longitude, altitude[, heading]) in degrees, metres, degrees"
            )
        values += [0.0] * (4 - len(values))
    names = ("geo.latitude", "geo.longitude", "geo.altitude", "geo.heading")
    return tuple(A.number(v, n) for v, n in zip(values, names))


def _bytes(smoothed: Smoothed, desc: Any) -> bytes:
    with smoothed.world._use() as w, smoothed._use() as s:
        n = ffi.new("size_t *")
        check_len(lib.vp4d_smooth_export(w, s, desc, ffi.NULL, 0, n))
        buf = ffi.new("uint8_t[]", n[0])
        check(lib.vp4d_smooth_export(w, s, desc, buf, n[0], n))
        return bytes(ffi.buffer(buf, n[0]))


def _per_drone(path: pathlib.Path, k: int) -> pathlib.Path:
    return path.with_name(f"{path.stem}-d{k}{path.suffix}")


def export(
    smoothed: Smoothed,
    format: str,
    path: Union[str, "os.PathLike[str]", None] = None,
    *,
    rate: Optional[float] = None,
    drone: Optional[int] = None,
    altitude: Optional[str] = None,
    geo: Optional[Geo] = None,
    with_scene: bool = False,
    binary: Optional[bool] = None,
) -> Union[bytes, List[pathlib.Path]]:
    """Writes ``smoothed`` in ``format`` (:data:`EXPORT_FORMATS`: ``csv``,
    ``json``, ``qgc-plan``, ``kml``, ``usd``, ``gltf``, ``litchi``,
    ``wpml``), byte for byte what ``vp4d export --format FORMAT`` writes
    for the same plan (the JSON's ``smoothing`` is the smoothing's report,
    without the CLI's scores).

    Without ``path``, returns the bytes (UTF-8 text; ``.glb`` and ``.kmz``
    binary); the one-drone formats (:data:`PER_DRONE_FORMATS`) then need
    ``drone`` unless the plan has one drone. With ``path``, writes the file
    and returns its path in a list; a one-drone format without ``drone``
    writes every drone, ``STEM-d<k>.EXT`` each when there are several, as
    the CLI does.

    ``rate`` (Hz, within (0, 1000]; None: 20 Hz, and a waypoint per plan
    step for the missions); ``drone`` (a trajectory's index: only that
    one); ``altitude`` (:data:`ALTITUDE_REFERENCES`; None: the format's
    default, ellipsoid for csv, json and kml, takeoff for the missions);
    ``geo`` (``(latitude, longitude, altitude[, heading])`` or a mapping
    of those names; None: the world's, from its scenario file);
    ``with_scene`` (usd, gltf: the actors and the set too); ``binary``
    (gltf as ``.glb``; None: when ``path`` ends in ``.glb``).

    A request the format cannot take (a geo format without a geo origin,
    an altitude reference it cannot state, ``with_scene`` elsewhere) raises
    :class:`InvalidArgumentError` naming the field. The GIL is released
    while vp4d works.
    """
    if not isinstance(smoothed, Smoothed):
        raise InvalidArgumentError(f"smoothed: expected a vp4d.Smoothed, got {type(smoothed).__name__}")
    if format not in EXPORT_FORMATS:
        raise InvalidArgumentError(f"format = {format!r}: expected one of {', '.join(EXPORT_FORMATS)}")
    d = A.sized("vp4d_export_desc")
    check(lib.vp4d_export_desc_init(d))
    d.format = EXPORT_FORMATS[format]
    if rate is not None:
        if isinstance(rate, bool) or not isinstance(rate, numbers.Real) or not math.isfinite(rate) or rate <= 0:
            raise InvalidArgumentError(f"rate = {rate!r}: expected a number of Hz within (0, 1000] (None: the default)")
        d.rate = float(rate)
    if altitude is not None:
        if altitude not in ALTITUDE_REFERENCES:
            raise InvalidArgumentError(f"altitude = {altitude!r}: expected one of {', '.join(ALTITUDE_REFERENCES)}")
        d.altitude = ALTITUDE_REFERENCES[altitude]
    if geo is not None:
        d.use_geo = 1
        d.geo_latitude, d.geo_longitude, d.geo_altitude, d.geo_heading = _geo(geo)
    if not isinstance(with_scene, bool):
        raise InvalidArgumentError(f"with_scene = {with_scene!r}: expected True or False")
    d.with_scene = int(with_scene)
    out = None if path is None else pathlib.Path(os.fspath(path))
    if binary is None:
        binary = format == "gltf" and out is not None and out.suffix.lower() == ".glb"
    if not isinstance(binary, bool):
        raise InvalidArgumentError(f"binary = {binary!r}: expected True, False or None")
    d.binary = int(binary)
    drones = smoothed.info.drones
    if drone is not None:
        d.drone = A.index(drone, "drone")
    if out is None:
        return _bytes(smoothed, d)
    if format in PER_DRONE_FORMATS and drone is None and drones > 1:
        written = []
        for k in range(drones):
            d.drone = k
            target = _per_drone(out, k)
            target.write_bytes(_bytes(smoothed, d))
            written.append(target)
        return written
    out.write_bytes(_bytes(smoothed, d))
    return [out]
