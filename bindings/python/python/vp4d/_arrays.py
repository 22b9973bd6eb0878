"""Checked conversions between Python values and what the C calls take."""

from __future__ import annotations

import math
import numbers
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np

from ._errors import InvalidArgumentError, OutOfRangeError
from ._native import ffi

ArrayLike = Union[np.ndarray, Sequence[Any]]

U32_MAX = 2**32 - 1


def float_array(value: ArrayLike, name: str, shape: Tuple[Optional[int], ...]) -> np.ndarray:
    """``value`` as a C-contiguous float64 array of ``shape`` (None: any length).

    Values (NaN, ranges) are left to the C side, which names the element;
    shapes are checked here because C sees only a pointer and a count.
    """
    try:
        arr = np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise InvalidArgumentError(f"{name}: not an array of numbers ({e})") from None
    if arr.ndim != len(shape) or any(want is not None and got != want for got, want in zip(arr.shape, shape)):
        want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
        raise InvalidArgumentError(f"{name}: expected shape {want}, got {arr.shape}")
    return arr


def index_array(value: ArrayLike, name: str, shape: Tuple[Optional[int], ...]) -> np.ndarray:
    """``value`` as a C-contiguous uint32 array, refusing negative or huge entries."""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as e:
        raise InvalidArgumentError(f"{name}: not an array of integers ({e})") from None
    if raw.size and not np.issubdtype(raw.dtype, np.integer):
        if not np.issubdtype(raw.dtype, np.floating) or not np.all(np.isfinite(raw)) or np.any(raw != np.round(raw)):
            raise InvalidArgumentError(f"{name}: expected integers, got dtype {raw.dtype}")
    wide = raw.astype(np.int64) if raw.size else raw.astype(np.int64).reshape(raw.shape)
    if wide.ndim != len(shape) or any(want is not None and got != want for got, want in zip(wide.shape, shape)):
        want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
        raise InvalidArgumentError(f"{name}: expected shape {want}, got {wide.shape}")
    bad = np.argwhere((wide < 0) | (wide > U32_MAX))
    if len(bad):
        at = tuple(int(i) for i in bad[0])
        raise InvalidArgumentError(f"{name}[{', '.join(map(str, at))}] = {wide[at]}: must be in 0 ..= {U32_MAX}")
    return np.ascontiguousarray(wide, dtype=np.uint32)


def index(value: Any, name: str) -> int:
    """A non-negative integer that fits the C ``uint32_t`` (drone, step)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InvalidArgumentError(f"{name} = {value!r}: expected an integer")
    v = int(value)
    if v < 0 or v > U32_MAX:
        raise OutOfRangeError(f"{name} = {v}: out of range")
    return v


def number(value: Any, name: str) -> float:
    """A real number (NaN passes: the C side names it)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidArgumentError(f"{name} = {value!r}: expected a number")
    return float(value)


def finite(value: Any, name: str) -> float:
    """A finite real number, for values the C struct has no check for."""
    v = number(value, name)
    if not math.isfinite(v):
        raise InvalidArgumentError(f"{name} = {v}: must be finite")
    return v


def pose(value: ArrayLike, name: str = "pose") -> Any:
    """A ``vp4d_pose`` (x, y, z, yaw) from four numbers."""
    arr = float_array(value, name, (4,))
    p = ffi.new("vp4d_pose *")
    p.x, p.y, p.z, p.yaw = (float(v) for v in arr)
    return p


def c_string(text: Optional[str], name: str) -> Any:
    """A NUL-terminated UTF-8 copy of ``text`` (NULL for None)."""
    if text is None:
        return ffi.NULL
    if not isinstance(text, str):
        raise InvalidArgumentError(f"{name} = {text!r}: expected a string")
    if "\0" in text:
        raise InvalidArgumentError(f"{name} = {text!r}: contains a NUL character")
    return ffi.new("char[]", text.encode("utf-8"))


def sized(ctype: str) -> Any:
    """A new zeroed ``ctype`` struct with its ``struct_size`` set, as every
    call that reads or fills one (a ``_desc_init`` too) expects."""
    s = ffi.new(f"{ctype} *")
    s.struct_size = ffi.sizeof(ctype)
    return s


def doubles(arr: np.ndarray) -> Any:
    """A ``double*`` into ``arr`` (float64, C-contiguous; keep ``arr`` alive)."""
    return ffi.from_buffer("double[]", arr) if arr.size else ffi.NULL


def uint32s(arr: np.ndarray) -> Any:
    """A ``uint32_t*`` into ``arr`` (uint32, C-contiguous; keep ``arr`` alive)."""
    return ffi.from_buffer("uint32_t[]", arr) if arr.size else ffi.NULL
