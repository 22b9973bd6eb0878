"""Exceptions: one :class:`Error` subclass per C status."""

from __future__ import annotations

from typing import Any, Dict, NoReturn, Optional, Type, cast

from ._native import ffi, lib


def _text(c_string: Any) -> str:
    """A vp4d static or thread-local C string as text."""
    return cast(bytes, ffi.string(c_string)).decode("utf-8", "replace")


class Error(Exception):
    """A vp4d call failed.

    ``status`` is the C status (``VP4D_STATUS_*``), ``status_name`` its name
    and ``message`` the library's explanation (it names the field and the
    value that were refused).
    """

    status: int = -1

    def __init__(self, message: str, status: Optional[int] = None) -> None:
        super().__init__(message)
        if status is not None:
            self.status = status
        self.message = message

    @property
    def status_name(self) -> str:
        """The status's C name, e.g. ``"VP4D_STATUS_PARSE"``."""
        return _text(lib.vp4d_status_str(self.status))

    def __str__(self) -> str:
        return f"{self.message} ({self.status_name})"


class NullArgumentError(Error):
    """A required argument was missing (``VP4D_STATUS_NULL_ARGUMENT``)."""

    status = lib.VP4D_STATUS_NULL_ARGUMENT


class InvalidArgumentError(Error, ValueError):
    """An argument is out of its domain (``VP4D_STATUS_INVALID_ARGUMENT``)."""

    status = lib.VP4D_STATUS_INVALID_ARGUMENT


class ParseError(Error, ValueError):
    """A file or text could not be parsed (``VP4D_STATUS_PARSE``)."""

    status = lib.VP4D_STATUS_PARSE


class IoError(Error, OSError):
    """A file could not be read or written (``VP4D_STATUS_IO``)."""

    status = lib.VP4D_STATUS_IO


class BufferTooSmallError(Error):
    """An output buffer was too small (``VP4D_STATUS_BUFFER_TOO_SMALL``).

    The package sizes its buffers itself, so this means a bug in it.
    """

    status = lib.VP4D_STATUS_BUFFER_TOO_SMALL


class OutOfRangeError(Error, IndexError):
    """An index (drone, actor, step, group) is out of range
    (``VP4D_STATUS_OUT_OF_RANGE``)."""

    status = lib.VP4D_STATUS_OUT_OF_RANGE


class MemoryBudgetError(Error, MemoryError):
    """The work would need more memory than the budget allows
    (``VP4D_STATUS_TOO_LARGE``; the message names the field that drives the
    estimate, the estimate and the budget); nothing was allocated. See
    :func:`vp4d.set_memory_budget`."""

    status = lib.VP4D_STATUS_TOO_LARGE


class InfeasibleError(Error):
    """No valid plan exists (``VP4D_STATUS_INFEASIBLE``)."""

    status = lib.VP4D_STATUS_INFEASIBLE


class UnsupportedError(Error):
    """Valid, but not in this build, e.g. a GPU backend (``VP4D_STATUS_UNSUPPORTED``)."""

    status = lib.VP4D_STATUS_UNSUPPORTED


class CancelledError(Error):
    """The progress callback asked to stop (``VP4D_STATUS_CANCELLED``)."""

    status = lib.VP4D_STATUS_CANCELLED


class PanicError(Error):
    """A bug inside vp4d was caught at the C boundary (``VP4D_STATUS_PANIC``)."""

    status = lib.VP4D_STATUS_PANIC


class ClosedError(NullArgumentError, ValueError):
    """An object was used after ``close()`` (or after its ``with`` block).

    Its native object is gone, so the call never reaches C; the status is
    ``VP4D_STATUS_NULL_ARGUMENT``, what C answers for a freed (NULL) handle.
    """


_BY_STATUS: Dict[int, Type[Error]] = {
    cls.status: cls
    for cls in (
        NullArgumentError,
        InvalidArgumentError,
        ParseError,
        IoError,
        BufferTooSmallError,
        OutOfRangeError,
        InfeasibleError,
        UnsupportedError,
        CancelledError,
        PanicError,
        MemoryBudgetError,
    )
}


def last_error_message() -> str:
    """The calling thread's last vp4d error message ("" after a success)."""
    return _text(lib.vp4d_last_error_message())


def raise_status(status: int, context: str = "") -> NoReturn:
    """Raises the :class:`Error` subclass of ``status`` with the last message.

    Called on the thread that made the failed call, right after it, so the
    thread-local message is that call's.
    """
    message = last_error_message() or _text(lib.vp4d_status_str(status))
    if context:
        message = f"{context}: {message}"
    raise _BY_STATUS.get(status, Error)(message, status)


def check(status: int, context: str = "") -> None:
    """Raises for any status but OK."""
    if status != lib.VP4D_STATUS_OK:
        raise_status(status, context)


def check_len(status: int) -> None:
    """For a size query (capacity 0): BUFFER_TOO_SMALL is the expected answer."""
    if status not in (lib.VP4D_STATUS_OK, lib.VP4D_STATUS_BUFFER_TOO_SMALL):
        raise_status(status)


def set_memory_budget(nbytes: int) -> None:
    """Sets the process-wide memory budget in bytes (0: the default, 4 GiB,
    or ``VP4D_MEMORY_BUDGET``). Work that would need more is refused with
    :class:`MemoryBudgetError` before anything is allocated."""
    if not isinstance(nbytes, int) or isinstance(nbytes, bool) or not 0 <= nbytes < 1 << 64:
        raise InvalidArgumentError(f"memory_budget = {nbytes!r}: expected bytes, an int in [0, 2**64)")
    check(lib.vp4d_set_memory_budget(nbytes))


def memory_budget() -> int:
    """The memory budget in force, in bytes."""
    return int(lib.vp4d_get_memory_budget())


def closed(what: Any) -> ClosedError:
    """The error for using ``what`` after it was closed."""
    return ClosedError(f"{type(what).__name__} is closed (close() was called or its with block ended)")
