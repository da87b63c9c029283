#!/bin/sh
# SPDX-License-Identifier: MIT
# `make install` and linking against the installed library (docs/library.md).
# `make check` has installed the build twice before this script runs:
# into BUILD/prefix (PREFIX=that directory) and into BUILD/stage with
# DESTDIR=BUILD/stage PREFIX=/usr, logging to BUILD/install*.log and leaving
# the exit statuses in BUILD/install*.rc.  The checks: every file in its
# place, the shared library's soname and exported symbols (exactly the
# functions the public headers declare, scripts/exports.sh), a program built
# with pkg-config against the shared and against the static library giving
# the CLI's numbers, the version API, the man page.
GROUP=install
. "$(dirname "$0")/lib.sh"

P=$(cd "$BUILD" && pwd)/prefix
S=$BUILD/stage
VERSION=$(sed -n 's/^#define TSG_VERSION "\(.*\)"/\1/p' include/tsg_version.h)
MAJOR=$(sed -n 's/^#define TSG_VERSION_MAJOR //p' include/tsg_version.h)

for w in install install-destdir; do
    rc=$(cat "$BUILD/$w.rc" 2>/dev/null || echo missing)
    if [ "$rc" = 0 ]; then
        pass "make $w: exit 0"
    else
        fail "make $w: exit $rc (expected 0); its log:"
        show "$BUILD/$w.log"
    fi
done

# ------------------------------------------------------------- the files
for f in bin/tensegrity lib/libtensegrity.a lib/libtensegrity.so.$VERSION \
    lib/libtensegrity.so.$MAJOR lib/libtensegrity.so lib/pkgconfig/tensegrity.pc \
    share/man/man1/tensegrity.1; do
    check "installed: PREFIX/$f" test -e "$P/$f"
    check "installed with DESTDIR: DESTDIR/usr/$f" test -e "$S/usr/$f"
done
for h in include/*.h; do
    check "installed: PREFIX/include/tensegrity/$(basename "$h")" cmp -s "$h" "$P/include/tensegrity/$(basename "$h")"
done
check_eq "the staged tensegrity.pc names the prefix /usr, not DESTDIR" \
    "$(sed -n 's/^prefix=//p' "$S/usr/lib/pkgconfig/tensegrity.pc")" /usr

# ------------------------------------------------------ the shared library
SO=$P/lib/libtensegrity.so.$VERSION
if command -v readelf >/dev/null 2>&1; then
    check_eq "soname" "$(readelf -d "$SO" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')" "libtensegrity.so.$MAJOR"
else
    skip "soname" "readelf not found (apt-get install binutils)"
fi
if command -v nm >/dev/null 2>&1; then
    nm -D --defined-only "$SO" | awk '$2 == "T" || $2 == "D" || $2 == "B" || $2 == "R" {print $3}' |
        sed 's/@.*//' | LC_ALL=C sort -u >"$TMP/exported"
    sh scripts/exports.sh "${CC:-cc}" include >"$TMP/declared"
    if cmp -s "$TMP/exported" "$TMP/declared"; then
        pass "exported symbols: exactly the $(wc -l <"$TMP/declared") functions of include/*.h (observed $(wc -l <"$TMP/exported"))"
    else
        fail "exported symbols differ from the functions of include/*.h (< exported, > declared):"
        diff "$TMP/exported" "$TMP/declared" | sed -n '1,20s/^/    /p'
    fi
else
    skip "exported symbols" "nm not found (apt-get install binutils)"
fi

# --------------------------------------------- a program built with pkg-config
export PKG_CONFIG_PATH="$P/lib/pkgconfig"
flags=$(pkg-config --cflags --libs tensegrity 2>"$TMP/pc.err")
check "pkg-config --cflags --libs tensegrity: $flags" test -n "$flags"
# the static archive by its path (-ltensegrity would take the shared one),
# with the libraries pkg-config --static adds for it
sflags=$(pkg-config --static --cflags --libs tensegrity 2>>"$TMP/pc.err" | sed "s|-ltensegrity|$P/lib/libtensegrity.a|")
CC=${CC:-cc}
# the build's own sanitizer flags, so that an ASan build links its runtime
SAN=$(sed -n 's/.*\(-fsanitize=[^ ]*\).*/\1/p' "$BUILD/flags" | head -n 1)
# shellcheck disable=SC2086
if $CC $SAN examples/embed.c $flags -o "$TMP/embed" 2>"$TMP/cc.err"; then
    pass "examples/embed.c builds against the installed shared library"
else
    fail "examples/embed.c does not build against the installed shared library:"
    show "$TMP/cc.err"
fi
# shellcheck disable=SC2086
if $CC $SAN examples/embed.c $sflags -o "$TMP/embed-static" 2>"$TMP/cc.err" &&
    ! LD_LIBRARY_PATH= ldd "$TMP/embed-static" 2>/dev/null | grep -q libtensegrity; then
    pass "examples/embed.c builds against the installed static library (pkg-config --static)"
else
    fail "examples/embed.c does not build against the static library alone:"
    show "$TMP/cc.err"
fi
printf '#include <tsg.h>\n#include <string.h>\nint main(void) { return tsg_version_number() != TSG_VERSION_NUMBER || strcmp(tsg_version(), TSG_VERSION) != 0; }\n' >"$TMP/version.c"
# shellcheck disable=SC2086
if $CC $SAN "$TMP/version.c" $flags -o "$TMP/version" 2>"$TMP/cc.err" && LD_LIBRARY_PATH="$P/lib" "$TMP/version"; then
    pass "tsg_version() and tsg_version_number() equal the header's TSG_VERSION and TSG_VERSION_NUMBER"
else
    fail "the version API disagrees with the header (or the program did not build):"
    show "$TMP/cc.err"
fi

if [ -x "$TMP/embed" ]; then
    LD_LIBRARY_PATH="$P/lib" $VG "$TMP/embed" problems/example1.json >"$TMP/embed.out" 2>&1
    check_eq "the embedding program on Example 1: exit" "$?" 0
    check "it loaded the installed shared library" \
        sh -c "LD_LIBRARY_PATH='$P/lib' ldd '$TMP/embed' | grep -q '$P/lib/libtensegrity.so.$MAJOR'"
    check_grep "it reports library $VERSION" "^library $VERSION, status " "$TMP/embed.out"
    if [ -x "$TMP/embed-static" ]; then
        "$TMP/embed-static" problems/example1.json >"$TMP/embed-static.out" 2>&1
        # the same code, in one library or the other: the same numbers to the bit
        check "the shared and the static library print the same numbers" cmp -s "$TMP/embed.out" "$TMP/embed-static.out"
    fi
    if [ "$have_python" = 1 ]; then
        "$BIN" solve problems/example1.json --json >"$TMP/cli.json"
        # the CLI's final tops, from its JSON, against the program's to 1e-12
        python3 - "$TMP/cli.json" "$TMP/embed.out" >"$TMP/cmp.out" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
tops = d["steps"][-1]["A"]
got = [list(map(float, l.split(":")[1].split())) for l in open(sys.argv[2]) if l.startswith("top ")]
err = max(abs(a - b) / max(1.0, abs(b)) for t, g in zip(tops, got) for a, b in zip(g, t))
ok = len(got) == len(tops) and err <= 1e-12
print("%s: the program's final tops against the CLI's solve --json (observed relative difference %.3g, %d tops; expected <= 1e-12)"
      % ("PASS" if ok else "FAIL", err, len(got)))
PY
        adopt "tops against the CLI" "$TMP/cmp.out"
    else
        skip "tops against the CLI" "python3 not found (apt-get install python3)"
    fi
fi

# --------------------------------------------------- the CLI and its man page
"$P/bin/tensegrity" --version >"$TMP/version.out" 2>&1
check_grep "the installed CLI's --version: tensegrity $VERSION" "^tensegrity $VERSION " "$TMP/version.out"
check_grep "--version lists the backends built in, Newton first" "^backends: newton" "$TMP/version.out"
M=$P/share/man/man1/tensegrity.1
check_grep "the man page has its title" '^\.TH TENSEGRITY 1 ' "$M"
# every option of --help is in the man page (the one made from the other)
"$BIN" --help | sed -n 's/^  \(-[-a-zA-Z]*\).*/\1/p' | sed 's/,$//' | while read -r opt; do
    grep -q -- "$(printf '%s' "$opt" | sed 's/-/\\\\-/g; s/\\\\-/-/')" "$M" || grep -q -- "$opt" "$M" || echo "$opt"
done >"$TMP/missing"
check_eq "options of --help missing from the man page" "$(wc -l <"$TMP/missing" | tr -d ' ')" 0
if command -v groff >/dev/null 2>&1; then
    groff -man -Tutf8 -ww -z "$M" 2>"$TMP/groff.err"
    check_eq "groff renders the man page without a warning" "$(wc -l <"$TMP/groff.err" | tr -d ' ')" 0
else
    skip "man page rendering" "groff not found (apt-get install groff-base)"
fi

summary
