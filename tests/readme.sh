#!/bin/sh
# SPDX-License-Identifier: MIT
# The README's excerpts against the real output, so that they cannot go
# stale.  A fenced block preceded by the line
#   <!-- output of: COMMAND -->
# is compared with what COMMAND prints (run from the top of the tree, with
# build/ read as BUILD): its lines must be lines of the output, in order and
# adjacent, except where a line "  ..." stands for lines left out.  A block
# preceded by
#   <!-- part of: FILE -->
# is JSON whose every key must be in FILE with the same value.
GROUP=readme
. "$(dirname "$0")/lib.sh"
need_built "$BIN"

# The README's marked blocks, one file each: $TMP/block.N (the block) and
# $TMP/block.N.how ("output COMMAND" or "part FILE").
awk -v dir="$TMP" '
    /^<!-- output of: .* -->$/ { how = "output " substr($0, 17, length($0) - 20); next }
    /^<!-- part of: .* -->$/   { how = "part " substr($0, 15, length($0) - 18); next }
    /^```/ {
        if (inblock) { inblock = 0; close(f); next }
        if (how != "") { n++; f = dir "/block." n; print how > (f ".how"); close(f ".how");
                         printf "" > f; inblock = 1; how = ""; next }
    }
    inblock { print > f; next }
    NF { how = "" }
' README.md

nblocks=0
for how in "$TMP"/block.*.how; do
    [ -f "$how" ] || continue
    nblocks=$((nblocks + 1))
    block=${how%.how}
    kind=$(cut -d' ' -f1 "$how")
    what=$(cut -d' ' -f2- "$how")
    case $kind in
    output)
        cmd=$(printf '%s' "$what" | sed "s|build/|$BUILD/|g")
        sh -c "$cmd" >"$TMP/real" 2>&1
        # each run of excerpt lines between "..." lines must be adjacent lines
        # of the output, the runs in order
        awk -v excerpt="$block" '
            BEGIN {
                while ((getline l < excerpt) > 0) { sub(/[ \t]+$/, "", l); e[++ne] = l }
            }
            { sub(/[ \t]+$/, "", $0); o[++no] = $0 }
            END {
                i = 1; at = 1
                while (i <= ne) {
                    if (e[i] ~ /^ *\.\.\. *$/) { i++; continue }
                    j = i; while (j <= ne && e[j] !~ /^ *\.\.\. *$/) j++
                    found = 0
                    for (s = at; s + (j - i) - 1 <= no && !found; s++) {
                        ok = 1
                        for (k = i; k < j; k++) if (o[s + k - i] != e[k]) { ok = 0; break }
                        if (ok) { found = 1; at = s + (j - i) }
                    }
                    if (!found) { print "not in the output (in this place): " e[i]; exit 1 }
                    i = j
                }
            }' "$TMP/real" >"$TMP/why"
        if [ $? -eq 0 ]; then
            pass "README excerpt $nblocks, the output of '$what': every line in the real output, in order ($(wc -l <"$block" | tr -d ' ') lines)"
        else
            fail "README excerpt $nblocks, the output of '$what', is stale: $(cat "$TMP/why")"
        fi
        ;;
    part)
        if [ "$have_python" = 1 ]; then
            python3 - "$block" "$what" >"$TMP/why" 2>&1 <<'PY'
import json, sys
part, whole = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
bad = [k for k in part if k not in whole or whole[k] != part[k]]
print("differ: " + ", ".join(bad) if bad else "ok")
sys.exit(1 if bad else 0)
PY
            if [ $? -eq 0 ]; then
                pass "README excerpt $nblocks: part of $what (every key with the file's value)"
            else
                fail "README excerpt $nblocks is not part of $what: $(cat "$TMP/why")"
            fi
        else
            skip "README excerpt of $what" "python3 not found (apt-get install python3)"
        fi
        ;;
    esac
done
# the README has excerpts: a marker lost in an edit would silently test nothing
if [ "$nblocks" -ge 2 ]; then
    pass "README excerpts checked (observed $nblocks, expected at least 2)"
else
    fail "README excerpts checked (observed $nblocks, expected at least 2: a marker was lost)"
fi
summary
