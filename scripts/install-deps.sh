#!/bin/sh
# SPDX-License-Identifier: MIT
# Installs the build dependencies from Debian's packages when they are missing.
# Called by `make demo` and `make test`; safe to run again.
set -e
need=""
pkg-config --exists gsl 2>/dev/null || need="$need libgsl-dev"
pkg-config --exists libcjson 2>/dev/null || need="$need libcjson-dev"
pkg-config --exists nlopt 2>/dev/null || need="$need libnlopt-dev"
pkg-config --exists ipopt 2>/dev/null || need="$need coinor-libipopt-dev"
# LAPACK: the SVD and eigenproblems of the statics module (src/linalg/lapack.c)
pkg-config --exists lapack 2>/dev/null || need="$need liblapack-dev"
# OpenBLAS, single-threaded: Debian's alternatives make it the BLAS and LAPACK
# behind liblapack.so.3 (four times the reference BLAS on the statics' SVD:
# docs/statics.md, "Speed"); no rebuild, and the build works without it
case "$(dpkg-query -W -f '${Status}' libopenblas0-serial 2>/dev/null)" in
*"ok installed"*) ;;
*) need="$need libopenblas0-serial" ;;
esac
# CHOLMOD (SuiteSparse): the sparse LDL^T of src/linalg/sparse_cholmod.c
[ -f /usr/include/suitesparse/cholmod.h ] || need="$need libsuitesparse-dev"
command -v pkg-config >/dev/null 2>&1 || need="$need pkg-config"
command -v cc >/dev/null 2>&1 || need="$need gcc"
command -v make >/dev/null 2>&1 || need="$need make"
# Chromium runs the viewer's browser test (tests/render.sh, which skips it
# without a browser); it is large, so it is installed only on request:
# TSG_BROWSER=1 make test.
if [ "${TSG_BROWSER:-0}" = 1 ] && [ ! -x /usr/bin/chromium ]; then
    need="$need chromium"
fi
# Open MPI builds build/tensegrity-mpi (make mpi; docs/explore.md), installed
# only on request: TSG_MPI=1 make test.
if [ "${TSG_MPI:-0}" = 1 ] && ! command -v mpicc >/dev/null 2>&1; then
    need="$need libopenmpi-dev openmpi-bin"
fi
# valgrind for `make check VALGRIND=1`, on request as well
if [ "${VALGRIND:-0}" = 1 ] && ! command -v valgrind >/dev/null 2>&1; then
    need="$need valgrind"
fi
[ -z "$need" ] && exit 0
line="apt-get update && apt-get install -y$need"
if [ "$(id -u)" -eq 0 ]; then
    SUDO=""
elif command -v sudo >/dev/null 2>&1 && { sudo -n true 2>/dev/null || [ -t 0 ]; }; then
    # sudo without a password, or one asked for on this terminal
    SUDO="sudo"
else
    echo "install-deps: these Debian packages are missing:$need" >&2
    echo "install-deps: installing them needs root; ask an administrator to run:" >&2
    echo "    $line" >&2
    exit 2
fi
command -v apt-get >/dev/null 2>&1 || {
    echo "install-deps: apt-get not found (not Debian?); install these packages or their equivalents:$need" >&2
    exit 2
}
echo "install-deps: installing$need" >&2
$SUDO apt-get update -qq || { echo "install-deps: apt-get update failed; run by hand: $line" >&2; exit 2; }
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $need >/dev/null ||
    { echo "install-deps: apt-get install failed; run by hand: $line" >&2; exit 2; }
