"""The exceptions of sdofid: one base class, sdofid.Error, and a subclass per kind of failure
that is also the built-in exception a Python user expects (FileNotFoundError for a missing
record, PermissionError for an unreadable one, ValueError for an invalid one).

Every one carries the library's error: ``kind`` (``'invalid_argument'``, ``'io'``,
``'malformed_input'``, ``'not_identifiable'``, ``'internal'``; ``code`` is the same string),
``exit_code`` (what ``sdof-id`` exits with on it), ``message`` (the sentence without the
location), ``file``, ``line`` and ``column`` (1-based; 0 where they do not apply).
``str(e)`` is ``file:line:column: message`` with the parts that apply, as the CLI prints it.
"""
import errno
import os

__all__ = [
    "Error", "RecordNotFoundError", "RecordPermissionError", "RecordIsADirectoryError",
    "RecordIOError", "InvalidArgumentError", "MalformedRecordError", "NotIdentifiableError",
    "InternalError",
]


class Error(Exception):
    """A library error (the base of every sdofid exception). Attributes: kind (= code),
    exit_code, message, file, line, column; str(e) is the library's full message."""

    kind = "internal"
    exit_code = 1
    message = ""
    file = ""
    line = 0
    column = 0

    @property
    def code(self) -> str:
        """The library error kind (the same as ``kind``)."""
        return self.kind

    def __str__(self) -> str:
        return self._text

    def __reduce__(self):
        # Picklable (Dask and multiprocessing send exceptions between processes).
        return (library_error, (self.kind, self.exit_code, self.message, self.file, self.line,
                                self.column, self._text))


class RecordNotFoundError(Error, FileNotFoundError):
    """The record file does not exist (library kind 'io', exit code 3)."""


class RecordPermissionError(Error, PermissionError):
    """The record file exists but may not be read (library kind 'io', exit code 3)."""


class RecordIsADirectoryError(Error, IsADirectoryError):
    """A directory was given where a record file was expected (kind 'io', exit code 3)."""


class RecordIOError(Error, OSError):
    """The record cannot be read for another reason (library kind 'io', exit code 3)."""


class InvalidArgumentError(Error, ValueError):
    """An option or argument is out of range or inconsistent (kind 'invalid_argument')."""


class MalformedRecordError(Error, ValueError):
    """The record was read but is not a valid record (kind 'malformed_input', exit code 4)."""


class NotIdentifiableError(Error, ValueError):
    """A valid record with no identifiable resonance (kind 'not_identifiable', exit code 5)."""


class InternalError(Error, RuntimeError):
    """An unexpected failure inside the library: please report it (kind 'internal')."""


_BY_KIND = {
    "invalid_argument": InvalidArgumentError,
    "malformed_input": MalformedRecordError,
    "not_identifiable": NotIdentifiableError,
    "internal": InternalError,
}


def _io_class(file: str):
    """Which OSError an unreadable `file` is: asked of the file system (the library reports
    'io' only), at the moment of the error."""
    if not file:
        return RecordIOError, errno.EIO
    if not os.path.lexists(file):
        return RecordNotFoundError, errno.ENOENT
    if os.path.isdir(file):
        return RecordIsADirectoryError, errno.EISDIR
    if not os.access(file, os.R_OK):
        return RecordPermissionError, errno.EACCES
    return RecordIOError, errno.EIO


def library_error(kind: str, exit_code: int, message: str, file: str, line: int, column: int,
                  text: str) -> Error:
    """The exception for a library error (called by the compiled module)."""
    if kind == "io":
        cls, err = _io_class(file)
        e = cls(err, message, file or None)  # OSError's errno, strerror and filename
    else:
        e = _BY_KIND.get(kind, InternalError)(text)
    e.kind, e.exit_code, e.message = kind, exit_code, message
    e.file, e.line, e.column, e._text = file, line, column, text
    return e
