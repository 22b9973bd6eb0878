"""Ownership of native objects: freed exactly once, by close() or by the GC."""

from __future__ import annotations

import dataclasses
import weakref
from typing import Any, Callable, Type, TypeVar

from ._errors import closed
from ._native import ffi

T = TypeVar("T", bound="Handle")
D = TypeVar("D")


def from_struct(cls: Type[D], struct: Any) -> D:
    """The dataclass `cls` from the same-named fields of a C struct
    (fields annotated `bool` from the struct's 0/1)."""
    values = {f.name: getattr(struct, f.name) for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        if f.type in (bool, "bool"):
            values[f.name] = bool(values[f.name])
    return cls(**values)


class Handle:
    """A Python owner of one native vp4d object.

    The object is freed by :meth:`close`, at the end of a ``with`` block, or
    when the owner is garbage collected (``weakref.finalize``, which also
    runs at interpreter exit), whichever comes first, and only once.
    Closing while another thread uses the object is the caller's error, as
    in C (the header's "handle" rule).
    """

    _ptr: Any

    def _own(self, ptr: Any, free: Callable[[Any], None]) -> None:
        self._ptr = ptr
        self._finalizer = weakref.finalize(self, free, ptr)

    @property
    def closed(self) -> bool:
        """True once the native object is freed."""
        return bool(self._ptr == ffi.NULL)

    def close(self) -> None:
        """Frees the native object now; later use raises :class:`ClosedError`."""
        if getattr(self, "_ptr", ffi.NULL) != ffi.NULL:
            self._ptr = ffi.NULL
            self._finalizer()

    def _handle(self) -> Any:
        """The live pointer, or :class:`ClosedError`."""
        ptr = getattr(self, "_ptr", ffi.NULL)
        if ptr == ffi.NULL:
            raise closed(self)
        return ptr

    def __enter__(self: T) -> T:
        self._handle()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
