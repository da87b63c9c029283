# SPDX-License-Identifier: MIT
"""The library's statuses as Python exceptions (include/tsg_status.h)."""


class TensegrityError(Exception):
    """A library call failed.  `status` is the library's status name
    ("TSG_EPARSE", ...), `code` its number, `message` the library's message
    (for a problem file: "FILE: PLACE: PROBLEM", as the CLI prints it after
    "tensegrity: ")."""

    def __init__(self, status, message, code=None, result=None):
        super().__init__(message)
        self.status = status
        self.code = code
        self.message = message
        self.result = result  # a NotConverged error: the result, as returned without raise_on_failure


class InputError(TensegrityError, ValueError):
    """Bad input: a problem the reader rejects (TSG_EPARSE) or an invalid
    argument or model (TSG_EINVAL).  The CLI's exit status 3 (a file) or 2."""


class NotConvergedError(TensegrityError):
    """TSG_ENOCONV: the computation ran and did not reach what was asked.
    Raised only with raise_on_failure=True; `result` holds what was reached."""


class SingularError(TensegrityError):
    """TSG_ESINGULAR: a linear system was singular where it had to be solved."""


class DomainError(TensegrityError):
    """TSG_EDOMAIN: a configuration is undefined (no unloaded prism, a tie of
    zero length)."""


class BackendError(TensegrityError):
    """TSG_EBACKEND: the requested method is not built into the library."""


class LibraryIOError(TensegrityError, OSError):
    """TSG_EIO: a stream could not be read or written."""


class LibraryMemoryError(TensegrityError, MemoryError):
    """TSG_ENOMEM: out of memory inside the library."""


BY_STATUS = {
    "TSG_ENOCONV": NotConvergedError,
    "TSG_ESINGULAR": SingularError,
    "TSG_EDOMAIN": DomainError,
    "TSG_EINVAL": InputError,
    "TSG_ENOMEM": LibraryMemoryError,
    "TSG_EPARSE": InputError,
    "TSG_EIO": LibraryIOError,
    "TSG_EBACKEND": BackendError,
}
