"""Ownership of native objects: freed exactly once, never during a call."""

from __future__ import annotations

import contextlib
import dataclasses
import threading
import weakref
from typing import Any, Callable, Iterator, Type, TypeVar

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

    The header forbids freeing an object during a call that uses it. Python
    code can try (a progress callback closing the world being planned, a
    ``with`` block ending while pool threads still query), so every C call
    holds the object through :meth:`_use`: ``close()`` then marks it closed
    at once (new calls raise :class:`ClosedError`) and the last call still
    running frees it when it returns.
    """

    _ptr: Any = ffi.NULL
    _users: int = 0
    _closing: bool = False

    def _own(self, ptr: Any, free: Callable[[Any], None]) -> None:
        self._lock = threading.Lock()
        self._ptr = ptr
        self._finalizer = weakref.finalize(self, free, ptr)

    @property
    def closed(self) -> bool:
        """True once :meth:`close` was called (or the object was used up)."""
        return self._closing or self._ptr == ffi.NULL

    def close(self) -> None:
        """Frees the native object (at once, or when the calls using it
        return); later use raises :class:`ClosedError`. Closing twice is
        harmless."""
        if self._ptr == ffi.NULL:
            return
        with self._lock:
            if self._closing:
                return
            self._closing = True
            free_now = self._users == 0
        if free_now:
            self._free()

    def _free(self) -> None:
        self._ptr = ffi.NULL
        self._finalizer()

    @contextlib.contextmanager
    def _use(self) -> Iterator[Any]:
        """The live pointer for the length of one C call (or several), or
        :class:`ClosedError`."""
        if self._ptr == ffi.NULL:
            raise closed(self)
        with self._lock:
            if self._closing:
                raise closed(self)
            self._users += 1
        try:
            yield self._ptr
        finally:
            with self._lock:
                self._users -= 1
                free_now = self._closing and self._users == 0
            if free_now:
                self._free()

    def _cached(self, key: Any, make: Callable[[Any], Any]) -> Any:
        """``make(ptr)`` once per ``key`` for the immutable objects (plans,
        smoothings, groupings): their results never change, so each C copy
        is made once and shared."""
        with self._use() as ptr:
            cache = self.__dict__.setdefault("_cache", {})
            if key not in cache:
                cache[key] = make(ptr)
            return cache[key]

    def __enter__(self: T) -> T:
        with self._use():
            pass
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
