# SPDX-License-Identifier: MIT
"""Shared by the binding's tests (run by tests/python.sh, or by hand:
TENSEGRITY_LIB=build/libtensegrity.so.0 TSG_BUILD=build python3 -m pytest python/tests).

The reference values are the CLI's own output (build/tensegrity ... --json)
on the same problem, computed in the test; each check prints the observed
against the expected value and the tolerance."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD = os.path.join(ROOT, os.environ.get("TSG_BUILD", "build"))
CLI = os.path.join(BUILD, "tensegrity")
LIB = os.environ.get("TENSEGRITY_LIB") or os.path.join(BUILD, "libtensegrity.so.0")
os.environ["TENSEGRITY_LIB"] = LIB
sys.path.insert(0, os.path.join(ROOT, "python"))


def problem(name):
    return os.path.join(ROOT, name)


def cli_json(*args, expect_rc=(0, 1)):
    """The document `tensegrity ARGS...` writes on standard output, and its exit status."""
    p = subprocess.run([CLI, *args], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode in expect_rc, "tensegrity %s: exit %d: %s" % (args, p.returncode, p.stderr)
    return json.loads(p.stdout), p.returncode


def cli_error(*args):
    """Exit status and standard error of a CLI run that fails."""
    p = subprocess.run([CLI, *args], cwd=ROOT, capture_output=True, text=True)
    return p.returncode, p.stderr


def close(label, observed, expected, rtol, atol=0.0):
    """Asserts |observed - expected| <= atol + rtol |expected| elementwise and
    prints both (the largest deviation for arrays)."""
    o = np.asarray(observed, dtype=float)
    e = np.asarray(expected, dtype=float)
    assert o.shape == e.shape, "%s: shape %s, expected %s" % (label, o.shape, e.shape)
    dev = np.abs(o - e)
    bound = atol + rtol * np.abs(e)
    worst = float(np.max(dev - bound)) if dev.size else 0.0
    if o.size == 1:
        print("%s: observed %.17g, expected %.17g (tolerance %g relative, %g absolute)"
              % (label, float(o.reshape(-1)[0]), float(e.reshape(-1)[0]), rtol, atol))
    else:
        print("%s: %d numbers, largest deviation %.3g (tolerance %g relative, %g absolute)"
              % (label, o.size, float(np.max(dev)) if dev.size else 0.0, rtol, atol))
    assert worst <= 0, "%s: deviates by more than the tolerance" % label


def same(label, observed, expected):
    print("%s: observed %r, expected %r" % (label, observed, expected))
    assert observed == expected, label


@pytest.fixture(scope="session")
def tsg():
    import tensegrity
    return tensegrity
