# SPDX-License-Identifier: MIT
"""Problems, and solve, path and explore over the library (include/tsg_io.h,
tsg_solve.h, tsg_path.h, tsg_explore.h).  Results come from the library's
own JSON writers (docs/output.md, docs/path.md, docs/explore.md), parsed with
json.loads; their per-state arrays become numpy arrays."""

import ctypes
import json
import os

import numpy as np

from . import _lib
from .errors import BY_STATUS, InputError, TensegrityError

MESSAGE_SIZE = 1024

# Handles alive, by kind: every handle the binding takes is counted here and
# released by the library's _free function (tests/python: test_handles).
_live = {"problem": 0, "result": 0, "path": 0, "catalogue": 0}


def live_handles():
    """The number of library objects the binding holds, by kind."""
    return dict(_live)


def _status_name(code):
    return _lib.STATUS_NAMES[code] if 0 <= code < len(_lib.STATUS_NAMES) else "TSG_%d" % code


def _error(code, message, result=None):
    cls = BY_STATUS.get(_status_name(code), TensegrityError)
    return cls(_status_name(code), message, code, result)


def _strerror(code):
    return _lib.load_library().tsg_strerror(code).decode()


# ------------------------------------------------------------ the results

# The keys whose arrays of numbers become float64 numpy arrays (null, the
# library's non-finite number, becomes NaN): coordinates, points, loads,
# reactions, line coordinates, eigenvalues and eigenvectors.
ARRAY_KEYS = frozenset(("q", "E", "A", "start_q", "top_z", "tie_length", "tie_tension",
                        "eigenvalues", "eigenvector", "plucker", "force", "moment",
                        "moment_arm_force", "slot_force"))


def _arrays(x):
    if isinstance(x, dict):
        for k, v in x.items():
            if k in ARRAY_KEYS and isinstance(v, list):
                try:
                    x[k] = np.array(v, dtype=float)
                except (TypeError, ValueError):
                    x[k] = _arrays(v)
            else:
                _arrays(v)
    elif isinstance(x, list):
        for v in x:
            _arrays(v)
    return x


def _document(writer, *args):
    status, data = _lib.write_to_string(writer, *args)
    if status != 0:
        raise _error(status, "writing the JSON document: " + _strerror(status))
    return json.loads(data.decode("utf-8"))


# ------------------------------------------------------------ the problem

class Problem:
    """A problem read by the library's reader (docs/problem-format.md).

    Make one with Problem.from_file(path), Problem.from_dict(d) or
    Problem.from_json(text) (or tensegrity.load / loads).  It holds a
    library handle, freed by close(), by the end of a `with` block or when
    the object is collected."""

    def __init__(self, text, name):
        """Reads `text` (str or bytes, a JSON problem) named `name` in
        messages; raises InputError with the reader's message."""
        self._lib = _lib.load_library()
        self._handle = None
        if isinstance(text, str):
            text = text.encode("utf-8")
        self.text = text
        self.name = name
        self._handle = self._read(text)

    def _read(self, text):
        handle = ctypes.c_void_p()
        err = ctypes.create_string_buffer(MESSAGE_SIZE)
        st = self._lib.tsg_read_problem_string(text, len(text), self.name.encode("utf-8"),
                                               ctypes.byref(handle), err, MESSAGE_SIZE)
        if st != 0:
            raise _error(st, err.value.decode("utf-8", "replace"))
        _live["problem"] += 1
        return handle

    @classmethod
    def from_file(cls, path):
        """Reads the problem file at `path`; messages name it as given."""
        with open(path, "rb") as f:
            return cls(f.read(), os.fspath(path))

    @classmethod
    def from_json(cls, text, name="<string>"):
        return cls(text, name)

    @classmethod
    def from_dict(cls, d, name="<dict>"):
        """Serialises `d` to JSON and reads it: the library checks every
        field, and its messages name the field (and `name`)."""
        try:
            text = json.dumps(d, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise InputError("TSG_EPARSE", "%s: (top level): cannot be written as JSON: %s"
                             % (name, e), _lib.TSG_EPARSE) from None
        return cls(text, name)

    @classmethod
    def from_arrays(cls, nodes, struts, ties, k=None, free_length=None, supports=None,
                    loads=None, name="<arrays>", **keys):
        """A structure of nodes and members from arrays (docs/python.md):
        `nodes` (N x 3 positions), `struts` (S x 2 node indices), `ties`
        (T x 2 node indices) with `k` and `free_length` (one number each, or
        one per tie), `supports` ({node: "xyz"}: the components held) and
        `loads` (N x 3 forces, or {node: (fx, fy, fz)}).  Node indices are
        0-based here, as in numpy; the problem file's are 1-based.  Other
        keys of the node format (tie_model, steps, start, solver, source,
        description, units) pass through `keys`.  The library reads the
        result as a node-format problem, with every check of the reader."""
        def rows(a, width, what):
            out = [list(map(float, r)) if width == 3 else [int(x) for x in r] for r in a]
            if any(len(r) != width for r in out):
                raise InputError("TSG_EPARSE", "%s: %s: expected rows of %d numbers"
                                 % (name, what, width), _lib.TSG_EPARSE)
            return out
        def per_tie(v, what, n):
            if v is None:
                raise InputError("TSG_EPARSE", "%s: %s: missing (one number, or one per tie)"
                                 % (name, what), _lib.TSG_EPARSE)
            try:
                vals = [float(x) for x in v]
            except TypeError:
                vals = [float(v)] * n
            if len(vals) != n:
                raise InputError("TSG_EPARSE", "%s: %s: %d numbers for %d ties"
                                 % (name, what, len(vals), n), _lib.TSG_EPARSE)
            return vals
        pts = rows(nodes, 3, "nodes")
        pairs = rows(ties, 2, "ties")
        kk, w0 = per_tie(k, "k", len(pairs)), per_tie(free_length, "free_length", len(pairs))
        d = {"nodes": pts,
             "struts": [{"nodes": [i + 1, j + 1]} for i, j in rows(struts, 2, "struts")],
             "ties": [{"nodes": [i + 1, j + 1], "k": a, "free_length": b}
                      for (i, j), a, b in zip(pairs, kk, w0)]}
        if supports:
            d["supports"] = [{"node": int(n) + 1, "fix": list(c)} for n, c in supports.items()]
        if loads is not None:
            items = loads.items() if isinstance(loads, dict) else enumerate(loads)
            d["loads"] = [{"node": int(n) + 1, "force": [float(x) for x in f]}
                          for n, f in items if any(float(x) != 0 for x in f)]
        d.update(keys)
        return cls.from_dict(d, name)

    def close(self):
        """Frees the library's problem (again: nothing)."""
        if getattr(self, "_handle", None) is not None:
            self._lib.tsg_problem_free(self._handle)
            self._handle = None
            _live["problem"] -= 1

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        self.close()

    def _ptr(self):
        if self._handle is None:
            raise ValueError("tensegrity: the problem is closed")
        return self._handle

    def as_dict(self):
        """The problem as read (its JSON)."""
        return json.loads(self.text)

    def _variant(self, changes):
        """A new problem: this one's JSON with the top-level keys and the
        "solver" keys in `changes` replaced (read again by the library,
        which checks them and names them in its messages)."""
        d = self.as_dict()
        for key, value in changes.items():
            if key.startswith("solver."):
                d.setdefault("solver", {})[key[len("solver."):]] = value
            else:
                d[key] = value
        return Problem(json.dumps(d, allow_nan=False), self.name)

    # ----------------------------------------------------------- solve

    def solve(self, method=None, steps=None, raise_on_failure=False):
        """tsg_solve: the load path in the problem's steps (or `steps`), by
        its solver.method (or `method`: "newton", "slsqp", ...), with the
        problem's options.  Returns the document of `tensegrity solve
        --json` (docs/output.md) as a dict, its arrays numpy arrays, and in
        each state also "tie_length" and "tie_tension" (arrays over the
        ties).  A path that did not converge is returned with "status":
        "not converged" (raise_on_failure=True: NotConvergedError, with the
        document as its .result)."""
        changes = {}
        if method is not None:
            changes["solver.method"] = method
        if steps is not None:
            changes["steps"] = steps
        if changes:
            with self._variant(changes) as p:
                return p.solve(raise_on_failure=raise_on_failure)
        lib = self._lib
        res = ctypes.c_void_p()
        msg = ctypes.create_string_buffer(MESSAGE_SIZE)
        st = lib.tsg_solve(self._ptr(), ctypes.byref(res), msg, MESSAGE_SIZE)
        status, doc = self._take("result", st, res, msg, lib.tsg_result_status,
                                 lib.tsg_write_json, lib.tsg_result_free)
        for s in doc.get("steps", []):
            ties = s.get("ties", [])
            s["tie_length"] = [t.get("length") for t in ties]
            s["tie_tension"] = [t.get("tension") for t in ties]
        return _finish(_arrays(doc), status, self.name, raise_on_failure)

    # ------------------------------------------------------------ path

    def path(self, to=None, raise_on_failure=False, **options):
        """tsg_path: the continuation from the start up to load factor `to`
        (default 1) with tsg_path_options_default's options; other fields
        of tsg_path_options by name (h_max=..., branch_new=1, after_fold=1).
        Returns the document of `tensegrity path --json` (docs/path.md); a
        path that ended early has "status": "ended early"."""
        lib = self._lib
        po = ctypes.create_string_buffer(lib.tsg_path_options_size())
        lib.tsg_path_options_default(po)
        if to is not None:
            options = dict(options, lambda_end=to)
        msg = ctypes.create_string_buffer(MESSAGE_SIZE)
        for key, value in options.items():
            st = lib.tsg_path_options_set(po, key.encode(), float(value), msg, MESSAGE_SIZE)
            if st != 0:
                raise _error(st, msg.value.decode())
        res = ctypes.c_void_p()
        st = lib.tsg_path(self._ptr(), po, ctypes.byref(res), msg, MESSAGE_SIZE)
        status, doc = self._take("path", st, res, msg, lib.tsg_path_status,
                                 lib.tsg_write_path_json, lib.tsg_path_result_free)
        return _finish(_arrays(doc), status, self.name, raise_on_failure)

    # --------------------------------------------------------- explore

    def explore(self, starts=None, seed=None, threads=None, method=None, **options):
        """tsg_explore: the distinct equilibria at the full load from
        `starts` seeded starts (tsg_explore_options_default's options:
        1000 starts, seed 1, every core), each solved by the problem's
        method or `method`; other fields by name (max_iter, tol, radius,
        base_radius).  Returns the document of `tensegrity explore --json`
        (docs/explore.md): "equilibria" sorted by Pi."""
        lib = self._lib
        eo = ctypes.create_string_buffer(lib.tsg_explore_options_size())
        lib.tsg_explore_options_default(eo)
        given = dict(starts=starts, seed=seed, threads=threads)
        if method is not None:
            m = ctypes.c_int()
            if lib.tsg_method_from_name(method.encode(), ctypes.byref(m)) != 0:
                raise InputError("TSG_EINVAL", "unknown method '%s'; known methods: %s"
                                 % (method, lib.tsg_method_list().decode()), _lib.TSG_EINVAL)
            given["method"] = m.value
        given.update(options)
        msg = ctypes.create_string_buffer(MESSAGE_SIZE)
        for key, value in given.items():
            if value is None:
                continue
            st = lib.tsg_explore_options_set(eo, key.encode(), float(value), msg, MESSAGE_SIZE)
            if st != 0:
                raise _error(st, msg.value.decode())
        cat = ctypes.c_void_p()
        st = lib.tsg_explore(self._ptr(), eo, None, None, ctypes.byref(cat), msg, MESSAGE_SIZE)
        _, doc = self._take("catalogue", st, cat, msg, None, lib.tsg_write_catalogue_json,
                            lib.tsg_catalogue_free)
        return _arrays(doc)

    def _take(self, kind, st, handle, msg, status_of, writer, free):
        """(status, document) of the object `handle` a library call made,
        written by `writer` and freed by `free`; the error of status st
        with the call's message if it made none."""
        if not handle:
            raise _error(st, "%s: %s" % (self.name, msg.value.decode() or _strerror(st)))
        _live[kind] += 1
        try:
            status = status_of(handle) if status_of else st
            return status, _document(writer, self._handle, handle)
        finally:
            free(handle)
            _live[kind] -= 1


def _finish(doc, status, name, raise_on_failure):
    doc["status_code"] = _status_name(status)
    if status != 0 and raise_on_failure:
        raise _error(status, "%s: %s" % (name, doc.get("message", _strerror(status))), doc)
    return doc


# ------------------------------------------------------- module functions

def load(source, name=None):
    """A Problem from a dict (serialised to JSON and read by the library),
    from a Problem (returned as is) or from a path to a problem file."""
    if isinstance(source, Problem):
        return source
    if isinstance(source, dict):
        return Problem.from_dict(source, name or "<dict>")
    if isinstance(source, (str, bytes, os.PathLike)):
        return Problem.from_file(source)
    raise TypeError("tensegrity.load: expected a dict, a path or a Problem, got %s"
                    % type(source).__name__)


def loads(text, name="<string>"):
    """A Problem from a JSON string."""
    return Problem.from_json(text, name)


def _with_problem(source, f):
    if isinstance(source, Problem):
        return f(source)
    with load(source) as p:
        return f(p)


def solve(source, **kw):
    """load(source).solve(**kw), freeing the problem after."""
    return _with_problem(source, lambda p: p.solve(**kw))


def path(source, **kw):
    """load(source).path(**kw), freeing the problem after."""
    return _with_problem(source, lambda p: p.path(**kw))


def explore(source, **kw):
    """load(source).explore(**kw), freeing the problem after."""
    return _with_problem(source, lambda p: p.explore(**kw))


def version():
    """The loaded library's version string, number and built-in backends."""
    lib = _lib.load_library()
    return {"version": lib.tsg_version().decode(), "number": lib.tsg_version_number(),
            "backends": lib.tsg_backends().decode()}
