# SPDX-License-Identifier: MIT
"""Finding and loading the shared library libtensegrity.so.0 (once per
process), the prototypes of the functions the binding calls, and the
in-memory streams the library's JSON writers write to."""

import ctypes
import ctypes.util
import os
import threading

_LIB = None
_LIB_PATH = None
_LOCK = threading.Lock()

SONAME = "libtensegrity.so.0"
ENV = "TENSEGRITY_LIB"

# The library's status codes (include/tsg_status.h), by value.
STATUS_NAMES = ("TSG_OK", "TSG_ENOCONV", "TSG_ESINGULAR", "TSG_EDOMAIN", "TSG_EINVAL",
                "TSG_ENOMEM", "TSG_EPARSE", "TSG_EIO", "TSG_EBACKEND")
globals().update({name: value for value, name in enumerate(STATUS_NAMES)})

P = ctypes.c_void_p
_PROTOTYPES = {
    # name: (restype, argtypes)
    "tsg_version": (ctypes.c_char_p, []),
    "tsg_version_number": (ctypes.c_int, []),
    "tsg_backends": (ctypes.c_char_p, []),
    "tsg_strerror": (ctypes.c_char_p, [ctypes.c_int]),
    "tsg_method_from_name": (ctypes.c_int, [ctypes.c_char_p, ctypes.POINTER(ctypes.c_int)]),
    "tsg_method_list": (ctypes.c_char_p, []),
    "tsg_read_problem_string": (ctypes.c_int, [ctypes.c_char_p, ctypes.c_size_t,
                                               ctypes.c_char_p, ctypes.POINTER(P),
                                               ctypes.c_char_p, ctypes.c_size_t]),
    "tsg_problem_free": (None, [P]),
    "tsg_problem_set_steps": (ctypes.c_int, [P, ctypes.c_size_t]),
    "tsg_solve": (ctypes.c_int, [P, ctypes.POINTER(P), ctypes.c_char_p, ctypes.c_size_t]),
    "tsg_result_free": (None, [P]),
    "tsg_result_status": (ctypes.c_int, [P]),
    "tsg_write_json": (ctypes.c_int, [P, P, P]),
    "tsg_path_options_size": (ctypes.c_size_t, []),
    "tsg_path_options_default": (None, [P]),
    "tsg_path_options_set": (ctypes.c_int, [P, ctypes.c_char_p, ctypes.c_double,
                                            ctypes.c_char_p, ctypes.c_size_t]),
    "tsg_path": (ctypes.c_int, [P, P, ctypes.POINTER(P), ctypes.c_char_p, ctypes.c_size_t]),
    "tsg_path_result_free": (None, [P]),
    "tsg_path_status": (ctypes.c_int, [P]),
    "tsg_write_path_json": (ctypes.c_int, [P, P, P]),
    "tsg_explore_options_size": (ctypes.c_size_t, []),
    "tsg_explore_options_default": (None, [P]),
    "tsg_explore_options_set": (ctypes.c_int, [P, ctypes.c_char_p, ctypes.c_double,
                                               ctypes.c_char_p, ctypes.c_size_t]),
    "tsg_explore": (ctypes.c_int, [P, P, P, P, ctypes.POINTER(P), ctypes.c_char_p,
                                   ctypes.c_size_t]),
    "tsg_catalogue_free": (None, [P]),
    "tsg_write_catalogue_json": (ctypes.c_int, [P, P, P]),
}



class LibraryNotFound(OSError):
    """libtensegrity.so.0 was not found where the binding looks for it."""


def _candidates(path):
    """The places to try, in order, each with where it comes from."""
    if path is not None:
        yield os.fspath(path), "the path given"
        return
    env = os.environ.get(ENV)
    if env:
        yield env, "$" + ENV
        return
    here = os.path.dirname(os.path.abspath(__file__))
    for name in (SONAME, "libtensegrity.so"):
        p = os.path.join(here, name)
        if os.path.exists(p):
            yield p, "the package's directory"
    found = ctypes.util.find_library("tensegrity")
    if found:
        yield found, "ctypes.util.find_library"
    yield SONAME, "the system's library search path"


def _prototype(lib):
    for name, (restype, argtypes) in _PROTOTYPES.items():
        f = getattr(lib, name)
        f.restype = restype
        f.argtypes = argtypes
    # GSL's default error handler aborts the process; the library's
    # callers turn it off (include/tsg_explore.h), as the CLI does.  GSL is
    # a dependency of the shared library, so dlsym on its handle finds it.
    try:
        lib.gsl_set_error_handler_off.restype = P
        lib.gsl_set_error_handler_off.argtypes = []
        lib.gsl_set_error_handler_off()
    except AttributeError:
        pass


def load_library(path=None):
    """Loads libtensegrity once per process and returns it (a ctypes.CDLL).

    Looked for in turn: `path` if given, else $TENSEGRITY_LIB, else the
    package's own directory, else ctypes.util.find_library("tensegrity"),
    else libtensegrity.so.0 on the system's search path.  A second call
    returns the library already loaded; asking then for another file is an
    error (two copies of the library in one process would not share their
    Ipopt lock)."""
    global _LIB, _LIB_PATH
    with _LOCK:
        if _LIB is not None:
            if path is not None and not _same_file(path, _LIB_PATH):
                raise LibraryNotFound(
                    "tensegrity: the library is already loaded from %s; cannot load %s too"
                    % (_LIB_PATH, os.fspath(path)))
            return _LIB
        tried = []
        for candidate, where in _candidates(path):
            try:
                lib = ctypes.CDLL(candidate)
            except OSError as e:
                tried.append("%s (%s): %s" % (candidate, where, e))
                continue
            try:
                _prototype(lib)
            except AttributeError as e:
                tried.append("%s (%s): not this library's version: %s" % (candidate, where, e))
                continue
            _LIB, _LIB_PATH = lib, candidate
            return lib
        raise LibraryNotFound(
            "tensegrity: cannot load the shared library libtensegrity.so.0; tried:\n  "
            + "\n  ".join(tried)
            + "\nBuild it with `make` (build/libtensegrity.so.0) and set %s to its path,"
            " install it with `make install`, or install the package with `make python`" % ENV)


def library_path():
    """The file the library was loaded from (loading it if needed)."""
    load_library()
    return _LIB_PATH


def _same_file(a, b):
    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.fspath(a) == os.fspath(b)


# ------------------------------------------------------ in-memory streams

_libc = None


def _c():
    global _libc
    if _libc is None:
        # the process's global symbols: the free() that goes with the
        # malloc() open_memstream uses, also when another allocator is
        # interposed (a sanitizer's runtime preloaded)
        libc = ctypes.CDLL(None)
        libc.open_memstream.restype = P
        libc.open_memstream.argtypes = [ctypes.POINTER(P), ctypes.POINTER(ctypes.c_size_t)]
        libc.fclose.restype = ctypes.c_int
        libc.fclose.argtypes = [P]
        libc.free.restype = None
        libc.free.argtypes = [P]
        _libc = libc
    return _libc


def write_to_string(writer, *args):
    """Calls writer(FILE *out, *args) on an open_memstream stream and returns
    (status, the bytes it wrote)."""
    libc = _c()
    buf = P()
    size = ctypes.c_size_t()
    stream = libc.open_memstream(ctypes.byref(buf), ctypes.byref(size))
    if not stream:
        raise MemoryError("tensegrity: open_memstream failed")
    try:
        status = writer(stream, *args)
    finally:
        closed = libc.fclose(stream)
        try:
            data = ctypes.string_at(buf.value, size.value) if buf.value else b""
        finally:
            libc.free(buf)
    if status == 0 and closed != 0:
        status = TSG_EIO  # noqa: F821 (defined from STATUS_NAMES above)
    return status, data
