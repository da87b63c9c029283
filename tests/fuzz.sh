#!/bin/sh
# SPDX-License-Identifier: MIT
# The fuzzing harness of the problem-file reader (tests/fuzz_read.c,
# docs/testing.md), without fuzzing: it compiles against the public headers,
# and, where clang and its libFuzzer runtime are installed, it is linked
# with libFuzzer against the library of this build and run once on every
# seed input of `make fuzz` (problems/, tests/bad/, tests/cli/*.json,
# tests/fuzz-regress/), each of which must keep the property of
# tests/fuzz_check.h.  So `make check` catches a harness that no longer
# builds, which only `make fuzz` would otherwise meet.  The fuzzing itself
# is `make fuzz`.
#
#   sh tests/fuzz.sh [BUILD]           (run by tests/run.sh)
#   TSG_LDLIBS=...   the libraries the library links with (make check
#                    passes the Makefile's LDLIBS)
#   FUZZ_CC=clang    the compiler with libFuzzer

GROUP=fuzz
. "$(dirname "$0")/lib.sh"
FUZZ_CC=${FUZZ_CC:-clang}
LIBS=${TSG_LDLIBS:-$(for p in gsl libcjson nlopt lapack; do pkg-config --libs $p 2>/dev/null; done) -ldl -lm -pthread}

if cc -std=c11 -Wall -Wextra -Werror -Iinclude -Itests -fsyntax-only tests/fuzz_read.c \
    2>"$TMP/cc.err"; then
    pass "tests/fuzz_read.c compiles against the public headers (cc -Wall -Wextra -Werror)"
else
    fail "tests/fuzz_read.c does not compile against the public headers"
    show "$TMP/cc.err"
fi

need_built "$BUILD/libtensegrity.a"
seeds=$(ls problems/*.json tests/bad/*.json tests/cli/*.json tests/fuzz-regress/*.json 2>/dev/null)
nseeds=$(echo "$seeds" | wc -l)
if ! need "$FUZZ_CC" "clang libclang-rt-14-dev" "the libFuzzer harness on the seed inputs"; then
    :
elif ! ls "$($FUZZ_CC --print-runtime-dir 2>/dev/null)"/libclang_rt.fuzzer-*.a >/dev/null 2>&1; then
    skip "the libFuzzer harness on the seed inputs" \
        "the libFuzzer runtime of $FUZZ_CC not found (apt-get install libclang-rt-14-dev)"
elif nm "$BUILD/libtensegrity.a" 2>/dev/null | grep -q __asan_; then
    skip "the libFuzzer harness on the seed inputs" \
        "not in a sanitized build (make fuzz builds its own with $FUZZ_CC)"
elif ! $FUZZ_CC -O1 -g -fsanitize=fuzzer -Iinclude -Itests -o "$TMP/fuzz_read" tests/fuzz_read.c \
    "$BUILD/libtensegrity.a" $LIBS 2>"$TMP/cc.err"; then
    fail "tests/fuzz_read.c does not link with libFuzzer ($FUZZ_CC -fsanitize=fuzzer)"
    show "$TMP/cc.err"
else
    # shellcheck disable=SC2086
    "$TMP/fuzz_read" $seeds >"$TMP/run.out" 2>&1
    rc=$?
    ran=$(grep -c '^Executed ' "$TMP/run.out")
    if [ "$rc" -eq 0 ] && [ "$ran" -eq "$nseeds" ]; then
        pass "the libFuzzer harness runs every seed input cleanly (observed exit 0, $ran inputs; expected exit 0, $nseeds inputs)"
    else
        fail "the libFuzzer harness on the seed inputs (observed exit $rc, $ran inputs; expected exit 0, $nseeds inputs)"
        grep -v '^Executed \|^Running: ' "$TMP/run.out" | sed -n '1,20s/^/    /p'
    fi
fi

summary
