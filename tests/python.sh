#!/bin/sh
# SPDX-License-Identifier: MIT
# The Python package (python/, docs/python.md): its pytest tests
# (python/tests: Example 1, its path and a seeded exploration against the
# CLI's JSON, bad dicts with the CLI's messages, a result that did not
# converge, the library loaded once, every handle freed, the notebook
# examples/example1.ipynb run headless), then `make python`'s install into a
# temporary virtual environment, offline, and the installed package finding
# its own copy of the library.  Under `make asan` the tests run against the
# sanitized library (libasan preloaded into the Python).
#
#   sh tests/python.sh [BUILD]      (run by tests/run.sh)
#
# The Python is the first of python3 and /usr/bin/python3 that has numpy
# and pytest (the one on PATH may be another installation without them).

GROUP=python
. "$(dirname "$0")/lib.sh"
SO=$BUILD/libtensegrity.so.0
need_built "$BIN" "$SO"

PY=
for p in python3 /usr/bin/python3; do
    if command -v "$p" >/dev/null 2>&1 && "$p" -c 'import numpy, pytest' 2>/dev/null; then
        PY=$p
        break
    fi
done
if [ -z "$PY" ]; then
    why="no python3 with numpy and pytest (tried python3, /usr/bin/python3)"
    if [ "${CI:-}" = true ]; then
        fail "$GROUP: $why, and CI=true (apt-get install python3 python3-numpy python3-pytest python3-matplotlib)"
    else
        skip "the Python package" "$why (apt-get install python3-numpy python3-pytest python3-matplotlib)"
    fi
    summary
fi
echo "# python: $(command -v "$PY") ($("$PY" -c 'import sys, numpy, pytest; print("Python %d.%d.%d, numpy %s, pytest %s" % (sys.version_info[:3] + (numpy.__version__, pytest.__version__)))'))"

# The sanitized library needs the sanitizer's runtime first in the process;
# Python's own allocations are not the library's leaks: leaks are not
# checked there (the binding's handles are counted by test_handles_freed).
PRELOAD=
if sanitized "$SO"; then
    PRELOAD=$(${CC:-cc} -print-file-name=libasan.so)
    UBSAN=$(${CC:-cc} -print-file-name=libubsan.so)
    [ -f "$UBSAN" ] && PRELOAD="$PRELOAD $UBSAN"
fi

run_py() {
    env ${PRELOAD:+LD_PRELOAD="$PRELOAD"} ${PRELOAD:+ASAN_OPTIONS=detect_leaks=0} \
        TENSEGRITY_LIB="$(cd "$(dirname "$SO")" && pwd)/$(basename "$SO")" TSG_BUILD="$BUILD" \
        MPLBACKEND=Agg "$PY" "$@"
}

# ------------------------------------------------------------ pytest
NEED_MPL=
"$PY" -c 'import matplotlib' 2>/dev/null || NEED_MPL=1
if [ -n "$NEED_MPL" ]; then
    skip "the notebook examples/example1.ipynb" "matplotlib not found (apt-get install python3-matplotlib)"
    DESELECT="--deselect python/tests/test_notebook.py::test_notebook"
fi
run_py -m pytest -p no:cacheprovider -q -o junit_logging=system-out --junitxml="$TMP/junit.xml" \
    ${DESELECT:-} python/tests >"$TMP/pytest.out" 2>&1
prc=$?
# one PASS or FAIL line per test, with what it printed (observed against
# expected) indented under it
"$PY" - "$TMP/junit.xml" >"$TMP/checks" 2>&1 <<'PYEOF'
import sys
import xml.etree.ElementTree as ET
for case in ET.parse(sys.argv[1]).iter("testcase"):
    name = "%s::%s" % (case.get("classname", "").rsplit(".", 1)[-1], case.get("name"))
    bad = case.find("failure")
    if bad is None:
        bad = case.find("error")
    if case.find("skipped") is not None:
        continue
    out = case.findtext("system-out") or ""
    print("%s: python: %s" % ("PASS" if bad is None else "FAIL", name))
    for line in [l for l in out.strip().splitlines() if "Captured Out" not in l][:40]:
        print("    " + line)
    if bad is not None:
        for line in (bad.get("message") or "").splitlines()[:10]:
            print("    " + line)
PYEOF
adopt "pytest python/tests (exit $prc)" "$TMP/checks"
if [ "$prc" -ne 0 ] && ! grep -q '^FAIL: ' "$TMP/checks"; then
    fail "pytest python/tests: exit $prc:"
    show "$TMP/pytest.out"
fi

# -------------------------------------------------------- make python
# python/install.sh as `make python` runs it, into a temporary virtual
# environment, with no network (pip --no-index); then the installed
# package, from another directory and without TENSEGRITY_LIB, finds the
# copy of the library beside it and solves Example 1 to the CLI's Pi
if [ -n "$PRELOAD" ]; then
    skip "make python into a virtual environment" "not with the sanitized library (make asan)"
else
    if env -u VIRTUAL_ENV PYTHON="$PY" VENV="$TMP/venv" sh python/install.sh "$TMP/stage" \
        "$SO" >"$TMP/install.out" 2>&1; then
        pass "make python: installed into a virtual environment offline ($(sed -n 's/^make python: tensegrity \([^ ]*\) .*/version \1/p' "$TMP/install.out"))"
    else
        fail "make python (python/install.sh) failed:"
        show "$TMP/install.out"
    fi
    "$BIN" solve problems/example1.json --json >"$TMP/ref.json" 2>/dev/null
    (cd "$TMP" && env -u TENSEGRITY_LIB -u PYTHONPATH "$TMP/venv/bin/python" - \
        "$(cd "$OLDPWD" && pwd)/problems/example1.json" "$TMP/ref.json" >"$TMP/venv.out" 2>&1 <<'PYEOF'
import json, sys
import tensegrity
r = tensegrity.solve(sys.argv[1])
ref = json.load(open(sys.argv[2]))
pi, want = r["steps"][-1]["pi"], ref["steps"][-1]["pi"]
print(tensegrity.library_path())
print("%.17g %.17g %s" % (pi, want, abs(pi - want) <= 1e-12 * abs(want)))
PYEOF
    )
    if grep -q '/site-packages/tensegrity/libtensegrity.so.0$' "$TMP/venv.out" &&
        grep -q ' True$' "$TMP/venv.out"; then
        pass "the installed package loads its own copy of the library and solves Example 1 (Pi observed and expected, to 1e-12: $(tail -n 1 "$TMP/venv.out" | cut -d' ' -f1-2))"
    else
        fail "the installed package:"
        show "$TMP/venv.out"
    fi
fi

summary
