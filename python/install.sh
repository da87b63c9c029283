#!/bin/sh
# SPDX-License-Identifier: MIT
# `make python` (docs/python.md): installs the Python package with a copy of
# the shared library beside it, offline (pip --no-build-isolation --no-index,
# setuptools and numpy from Debian's python3-setuptools and python3-numpy).
#
#   sh python/install.sh BUILD SHARED_LIBRARY
#
# Into the active virtual environment ($VIRTUAL_ENV) if there is one; else
# into the environment $VENV (default ~/.local/share/tensegrity/venv),
# made with --system-site-packages so that it sees Debian's numpy: Debian
# 12's pip refuses to install into the system's Python or with --user
# (PEP 668).  The Python is $PYTHON, else the first of python3 and
# /usr/bin/python3 that has numpy.
BUILD=${1:?usage: install.sh BUILD SHARED_LIBRARY}
SO=${2:?usage: install.sh BUILD SHARED_LIBRARY}
cd "$(dirname "$0")/.." || exit 2

say() { echo "make python: $*" >&2; }

if [ -n "${VIRTUAL_ENV:-}" ]; then
    PY=$VIRTUAL_ENV/bin/python
elif [ -z "${PYTHON:-}" ]; then
    for p in python3 /usr/bin/python3; do
        if command -v "$p" >/dev/null 2>&1 && "$p" -c 'import numpy' 2>/dev/null; then
            PYTHON=$p
            break
        fi
    done
    if [ -z "${PYTHON:-}" ]; then
        say "no python3 with numpy found (apt-get install python3 python3-numpy python3-setuptools python3-pip)"
        exit 2
    fi
fi
for m in numpy setuptools pip; do
    if ! "${PY:-$PYTHON}" -c "import $m" 2>/dev/null; then
        say "${PY:-$PYTHON} has no $m (apt-get install python3-$m)"
        exit 2
    fi
done

# the package as installed: python/ with the library beside tensegrity/
STAGE=$BUILD/python
rm -rf "$STAGE" && mkdir -p "$STAGE" || exit 2
cp -R python/pyproject.toml python/README.md python/tensegrity "$STAGE"/ || exit 2
rm -rf "$STAGE/tensegrity/__pycache__"
cp "$SO" "$STAGE/tensegrity/libtensegrity.so.0" || exit 2

if [ -z "${PY:-}" ]; then
    VENV=${VENV:-$HOME/.local/share/tensegrity/venv}
    if [ ! -x "$VENV/bin/python" ]; then
        # --without-pip: the venv uses the system's pip through
        # --system-site-packages (python3-venv is not needed)
        "$PYTHON" -m venv --system-site-packages --without-pip "$VENV" || {
            say "cannot make the virtual environment $VENV"
            exit 2
        }
    fi
    PY=$VENV/bin/python
fi
"$PY" -m pip install --no-build-isolation --no-index --no-warn-script-location --quiet \
    --force-reinstall --no-deps "$STAGE" || exit 1
# the check: the installed package finds its own copy of the library
(cd / && "$PY" -c 'import tensegrity; print("make python: tensegrity", tensegrity.version()["version"], "installed for", __import__("sys").executable, "with", tensegrity.library_path())') || exit 1
[ -n "${VIRTUAL_ENV:-}" ] || say "use it with $PY, or after: . $(dirname "$PY")/activate"
