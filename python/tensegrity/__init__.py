# SPDX-License-Identifier: MIT
"""Python binding of the tensegrity library (docs/python.md).

    import tensegrity
    r = tensegrity.solve("problems/example1.json")
    r["steps"][-1]["A"]          # the tops of the final state, a 3 x 3 array

The binding loads libtensegrity.so.0 with ctypes and reads every result from
the library's own JSON writers; it holds no model or solver logic of its
own."""

from ._core import (ARRAY_KEYS, Problem, explore, live_handles, load, loads, path, solve,
                    version)
from ._lib import LibraryNotFound, library_path, load_library
from .errors import (BackendError, DomainError, InputError, LibraryIOError, LibraryMemoryError,
                     NotConvergedError, SingularError, TensegrityError)

__version__ = "0.1.0"

__all__ = ["ARRAY_KEYS", "Problem", "explore", "live_handles", "load", "loads", "path", "solve",
           "version", "LibraryNotFound", "library_path", "load_library", "BackendError",
           "DomainError", "InputError", "LibraryIOError", "LibraryMemoryError",
           "NotConvergedError", "SingularError", "TensegrityError"]
