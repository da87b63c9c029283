#!/bin/sh
# SPDX-License-Identifier: MIT
# The pictures from the command line (docs/render.md): `tensegrity render` on
# every result of tests/cli/, `solve --render`, bad arguments and bad result
# files with their messages and exit codes, every SVG through python3's XML
# parser, and the viewer in headless Chromium: its self-test (#selftest)
# drives the slider, the drag, the wheel, the hover and the play button and
# writes PASS/FAIL lines into the page, which --dump-dom shows; a screenshot
# is decoded (tests/png_stats.py) and must not be blank.  Prints one PASS or
# FAIL line per check and "# render-cli: X passed, Y failed"; run by
# tests/run.sh.
#
#   sh tests/render.sh [BUILD]
#   VALGRIND=1      runs the CLI under valgrind (not the browser)
#   CHROMIUM=PATH   the browser (default /usr/bin/chromium).  If it is missing
#                   the browser checks are skipped with a SKIP line, except
#                   under CI=true, where a missing browser is a failure.

GROUP=render-cli
. "$(dirname "$0")/lib.sh"
CHROMIUM=${CHROMIUM:-/usr/bin/chromium}
# Chromium's log without the noise of a machine with no D-Bus.
show_log() { grep -v 'dbus\|bluez\|unexpected operator' "$1" | sed -n '1,20s/^/    /p'; }

# Checks every SVG of DIR with python3's XML parser, and the number of
# struts drawn in the state drawings.  Prints what is wrong.
svg_check() { # DIR STRUTS
    [ "$have_python" = 1 ] || return 0
    python3 - "$1" "$2" <<'EOF'
import glob, sys
import xml.etree.ElementTree as ET
d, n = sys.argv[1], int(sys.argv[2])
ns = "{http://www.w3.org/2000/svg}"
for f in sorted(glob.glob(d + "/*.svg")):
    try:
        root = ET.parse(f).getroot()
    except ET.ParseError as e:
        print("%s: not well-formed XML: %s" % (f, e))
        continue
    if root.tag != ns + "svg":
        print("%s: the root is %s, not svg" % (f, root.tag))
    if "/state-" in f:
        struts = [e for e in root.iter(ns + "line") if "strut" in e.get("class", "").split()]
        if len(struts) != n:
            print("%s: %d struts drawn, expected %d" % (f, len(struts), n))
EOF
}

need_built "$BIN"
need python3 python3 "the SVGs' XML and the screenshots' pixels (python3)" || :

# ------------------------------------------------ (a) render every result
for f in tests/cli/*.json; do
    [ -f "$f" ] || continue
    name=$(basename "$f" .json)
    nsteps=$(grep -c '^      "load_factor": ' "$f")
    n=$(json_count struts "$f")
    last=$(printf '%03d' $((nsteps - 1)))
    out=$TMP/$name
    cli render "$f" --out "$out"
    want="state-$last-3d.svg state-$last-plan.svg plot-heights.svg plot-ties.svg plot-z.svg plot-eigen.svg plot-tensions.svg viewer.html"
    {
        [ "$rc" -eq 0 ] || { echo "exit status $rc"; cat "$TMP/stderr"; }
        for w in $want; do
            [ -s "$out/$w" ] || echo "missing $out/$w"
            grep -qx "$out/$w" "$TMP/stdout" || echo "stdout does not list $out/$w"
        done
        got=$(ls -A "$out" 2>/dev/null | wc -l)
        [ "$got" -eq 8 ] || echo "$got files in $out, expected 8: $(ls -A "$out" | tr '\n' ' ')"
        svg_check "$out" "$n"
    } >"$TMP/why"
    judge "render $f --out DIR" \
        "render $f --out DIR: the 8 files of state $last, every SVG well-formed XML with $n struts"

    # --all --labels --overlay 0: a 3D and a plan drawing of every state
    cli render "$f" --out "$out-all" --all --labels --overlay 0 --azimuth 20 --elevation 10
    got=$(ls "$out-all" 2>/dev/null | grep -c '^state-[0-9][0-9][0-9]-\(3d\|plan\)\.svg$')
    {
        [ "$rc" -eq 0 ] || echo "exit status $rc"
        [ "$got" -eq $((2 * nsteps)) ] || echo "$got state drawings, expected $((2 * nsteps))"
        grep -q 'data-azimuth="20" data-elevation="10"' "$out-all/state-000-3d.svg" ||
            echo "state-000-3d.svg is not drawn at azimuth 20, elevation 10"
        grep -q 'class="overlay-strut"' "$out-all/state-$last-3d.svg" ||
            echo "state-$last-3d.svg has no overlay"
        grep -q 'class="label"' "$out-all/state-$last-plan.svg" || echo "no labels"
        svg_check "$out-all" "$n"
    } >"$TMP/why"
    judge "render $f --all --labels --overlay 0" \
        "render $f --all --labels --overlay 0 --azimuth 20 --elevation 10: $got state drawings"
done

# ---------------------- (b) solve --render: the same pictures, one code path
p=problems/example1.json
cli solve "$p" --json
cp "$TMP/stdout" "$TMP/ex1.json"
cli solve "$p" --render "$TMP/solved"
cp "$TMP/stdout" "$TMP/report"
solve_rc=$rc
cli render "$TMP/ex1.json" --out "$TMP/rendered"
{
    [ "$solve_rc" -eq 0 ] || echo "solve --render: exit status $solve_rc"
    $VG "$BIN" solve "$p" >"$TMP/plain" 2>/dev/null
    cmp -s "$TMP/plain" "$TMP/report" || echo "solve --render changes the report on stdout"
    for w in $(ls "$TMP/rendered"); do
        cmp -s "$TMP/rendered/$w" "$TMP/solved/$w" || echo "$w differs from render of solve --json"
    done
    [ "$(ls "$TMP/solved" | wc -l)" -eq 8 ] || echo "solve --render wrote $(ls "$TMP/solved" | wc -l) files"
} >"$TMP/why"
judge "solve $p --render DIR" \
    "solve $p --render DIR: the report unchanged, the 8 files identical to render of solve --json"
cli render - --out "$TMP/stdin" <"$TMP/ex1.json"
if [ "$rc" -eq 0 ] && cmp -s "$TMP/stdin/viewer.html" "$TMP/rendered/viewer.html"; then
    pass "render - reads the result from standard input"
else
    fail "render - (exit status $rc)"
fi

# ------------------------------------------- (c) bad arguments and bad files
R=tests/cli/example1.json
cli render "$R"
expect_error 2 "tensegrity: render: no output directory given (--out DIR)
Try 'tensegrity --help'." "render without --out"
cli render --out "$TMP/x"
expect_error 2 "tensegrity: render: no result file given (the output of solve --json)
Try 'tensegrity --help'." "render without a file"
cli render "$TMP/missing.json" --out "$TMP/x"
expect_error 2 "tensegrity: $TMP/missing.json: No such file or directory" "render of a missing file"
cli render "$R" --out "$TMP/x" --json
expect_error 2 "tensegrity: render: --json is an option of solve
Try 'tensegrity --help'." "render --json"
cli render "$R" --out "$TMP/x" --elevation 100
expect_error 2 "tensegrity: --elevation: expected a number of degrees from -90 to 90, got '100'
Try 'tensegrity --help'." "render --elevation 100"
cli render "$R" --out "$TMP/x" --azimuth north
expect_error 2 "tensegrity: --azimuth: expected a number of degrees, got 'north'
Try 'tensegrity --help'." "render --azimuth north"
cli render "$R" --out "$TMP/x" --overlay -1
expect_error 2 "tensegrity: --overlay: expected a state number (0 = the start), got '-1'
Try 'tensegrity --help'." "render --overlay -1"
cli render "$R" --out "$TMP/over" --overlay 11
expect_error 2 "tensegrity: --overlay 11: the result has states 0 to 10" "render --overlay 11 (Example 1 has states 0 to 10)"
if [ -e "$TMP/over" ]; then fail "render --overlay 11 created $TMP/over"; else pass "render --overlay 11 writes nothing"; fi
cli solve problems/example1.json --azimuth 10
expect_error 2 "tensegrity: solve: the drawing options need --render DIR
Try 'tensegrity --help'." "solve --azimuth without --render"
: >"$TMP/afile"
cli render "$R" --out "$TMP/afile"
expect_error 2 "tensegrity: cannot write into $TMP/afile: Not a directory" "render --out onto a file"
# a file that cannot be renamed into place: the files before it are complete,
# and no temporary file is left behind
mkdir -p "$TMP/blocked/viewer.html"
cli render "$R" --out "$TMP/blocked"
left=$(ls -A "$TMP/blocked" | grep -c '\.[A-Za-z0-9]\{6\}$')
{
    [ "$rc" -eq 2 ] || echo "exit status $rc, expected 2"
    grep -q "^tensegrity: cannot write $TMP/blocked/viewer.html: Is a directory\$" "$TMP/stderr" ||
        echo "stderr: $(cat "$TMP/stderr")"
    [ "$left" -eq 0 ] || echo "$left temporary files left: $(ls -A "$TMP/blocked")"
} >"$TMP/why"
judge "render into DIR where viewer.html is a directory" \
    "render into DIR where viewer.html is a directory: exit 2, its message, no temporary file left"
# bad result files
head -n 40 "$R" >"$TMP/cut.json"
cli render "$TMP/cut.json" --out "$TMP/x"
expect_error 3 "tensegrity: $TMP/cut.json:41:1: invalid JSON: unexpected end of input" "render of a truncated result"
# a broken file gets the same message from render as from solve: the JSON
# input toolkit's (src/io/json_in.h, tests/test_json_in.c)
for f in empty syntax_error missing_quote trailing_comma truncated two_values \
    utf8_invalid nul_escape nul_raw control_in_string; do
    cli solve "tests/bad/$f.json"
    cp "$TMP/stderr" "$TMP/solve.err"
    solve_rc=$rc
    cli render "tests/bad/$f.json" --out "$TMP/x"
    if [ "$rc" -eq 3 ] && [ "$solve_rc" -eq 3 ] && [ ! -s "$TMP/stdout" ] &&
        cmp -s "$TMP/solve.err" "$TMP/stderr"; then
        pass "render tests/bad/$f.json: exit 3 and the message of solve, $(cat "$TMP/stderr")"
    else
        fail "render tests/bad/$f.json: exit $rc (solve $solve_rc), not the message of solve"
        echo "    solve:  $(cat "$TMP/solve.err")"
        echo "    render: $(cat "$TMP/stderr")"
    fi
done
cli render problems/example1.json --out "$TMP/x"
expect_error 3 "tensegrity: problems/example1.json: (top level): this is a problem file, not a result: draw the output of tensegrity solve FILE --json (or use solve FILE --render DIR)" "render of a problem file"
cat >"$TMP/rows.json" <<'EOF'
{"struts": 4, "ties_count": 0, "steps": [
  {"load_factor": 0, "converged": true, "status": "success", "ties": [],
   "E": [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]],
   "A": [[0, 0, 1], [1, 0, 1], [2, 0, 1]],
   "stability": {"class": "minimum", "index": 0, "eigenvalues": null}}]}
EOF
cli render "$TMP/rows.json" --out "$TMP/x"
expect_error 3 "tensegrity: $TMP/rows.json: steps[0].A: expected 4 rows [x, y, z] (one per strut), got an array of 3" "render of a result with a missing row"
sed 's/"steps": \[/"stepz": [/' "$R" >"$TMP/nosteps.json"
cli render "$TMP/nosteps.json" --out "$TMP/x"
expect_error 3 "tensegrity: $TMP/nosteps.json: (top level): missing \"steps\"" "render of a result without steps"
if [ -e "$TMP/x" ]; then fail "a bad result created $TMP/x"; else pass "bad results write nothing"; fi
cli --help
check_grep "--help shows the render command" "tensegrity render RESULT.json --out DIR" "$TMP/stdout"

# ------------------------------------- (c2) path results: states, plots, viewer
# Bundled problems that tensegrity path follows, drawn from their
# path --json: the 8 files of the last point, well-formed SVG, in the 3D and
# plan drawings one load arrow per strut whose loads have a nonzero force and
# one moment arrow per strut whose loads have a nonzero moment at that point
# (counted in the JSON), the events marked in the plots, and marker labels that do
# not overprint one another and stay inside the plot (their boxes bounded by
# 6.6 px per character of 11 px type, plot.c's MARK_CHAR_W).
marker_check() { # SVG
    [ "$have_python" = 1 ] || return 0
    python3 - "$1" <<'EOF'
import sys
import xml.etree.ElementTree as ET
ns = "{http://www.w3.org/2000/svg}"
root = ET.parse(sys.argv[1]).getroot()
area = [g for g in root.iter(ns + "g") if g.get("class") == "plot-area"][0]
left, top = float(area.get("data-left")), float(area.get("data-top"))
right, bottom = left + float(area.get("data-width")), top + float(area.get("data-height"))
boxes = []
for t in root.iter(ns + "text"):
    if t.get("class") != "marker-label":
        continue
    x, y, w = float(t.get("x")), float(t.get("y")), 6.6 * len(t.text)
    a = {"end": x - w, "start": x}.get(t.get("text-anchor"), x - w / 2)
    boxes.append((a, a + w, y - 11, y + 3, t.text))
for i, b in enumerate(boxes):
    if b[0] < left or b[1] > right or b[2] < top or b[3] > bottom:
        print("label %r outside the plot area" % b[4])
    for c in boxes[:i]:
        if b[0] < c[1] and c[0] < b[1] and b[2] < c[3] and c[2] < b[3]:
            print("labels %r and %r overlap" % (c[4], b[4]))
EOF
}
sed 's/^  "steps": 10,/  "steps": 10, "units": {"length": "mm", "force": "N"},/' \
    problems/example1.json >"$TMP/units1.json"
for p in problems/example1.json problems/example2.json problems/cable_slack.json "$TMP/units1.json"; do
    name=path-$(basename "$p" .json)
    "$BIN" path "$p" --json >"$TMP/$name.json" </dev/null 2>/dev/null
    npts=$(grep -c '^    {"load_factor": ' "$TMP/$name.json")
    n=$(grep -m1 '^  "struts": ' "$TMP/$name.json" | tr -dc 0-9)
    last=$(printf '%03d' $((npts - 1)))
    out=$TMP/$name
    cli render "$TMP/$name.json" --out "$out"
    {
        [ "$rc" -eq 0 ] || { echo "exit status $rc"; cat "$TMP/stderr"; }
        for w in state-$last-3d.svg state-$last-plan.svg plot-heights.svg plot-ties.svg \
            plot-z.svg plot-eigen.svg plot-tensions.svg viewer.html; do
            [ -s "$out/$w" ] || echo "missing $out/$w"
        done
        svg_check "$out" "$n"
        # the arrows expected, counted in the JSON (python3; without it, one
        # load arrow per strut, which every one of these problems but
        # Example 2 has)
        if [ "$have_python" = 1 ]; then
            counts=$(python3 -c 'import json, sys
p = json.load(open(sys.argv[1]))["points"][-1]["loads"]
print(sum(any(x != 0 for x in l["force"]) for l in p),
      sum(l["moment_eps"] != 0 or l["moment_beta"] != 0 for l in p))' "$TMP/$name.json")
        else
            case $p in *example2*) counts="0 $n" ;; *cable_slack*) counts="1 0" ;; *) counts="$n 0" ;; esac
        fi
        set -- $counts
        for v in 3d plan; do
            a=$(grep -c '<g class="load-arrow"' "$out/state-$last-$v.svg")
            m=$(grep -c '<g class="moment-arrow"' "$out/state-$last-$v.svg")
            [ "$a" -eq "$1" ] || echo "state-$last-$v.svg: $a load arrows, expected $1"
            [ "$m" -eq "$2" ] || echo "state-$last-$v.svg: $m moment arrows, expected $2"
            [ "$(($1 + $2))" -gt 0 ] || echo "the problem has no loads at its last point"
        done
        nev=$(grep -c '{"kind": ' "$TMP/$name.json")
        for pl in heights ties z eigen tensions; do
            if [ "$nev" -gt 0 ] && ! grep -q 'data-kind="event"' "$out/plot-$pl.svg"; then
                echo "plot-$pl.svg: the $nev events are not marked"
            fi
            marker_check "$out/plot-$pl.svg"
        done
    } >"$TMP/why"
    judge "render of path $p" \
        "render of path $p: $npts points, the 8 files of point $last, well-formed SVG, load and moment arrows ($counts) in 3D and plan, events marked, marker labels apart and inside their plots"
done
# Example 1's path: a bifurcation at 0.9595 and three strut contacts at
# 0.98846 (docs/path.md): two markers, the three contacts in one label
check_eq "Example 1 path: one marker per load factor of its events" \
    "$(grep -c 'data-kind="event"' "$TMP/path-example1/plot-ties.svg")" 2
check_grep "Example 1 path: the three contacts at one load factor share one label" \
    'strut contact ×3<' "$TMP/path-example1/plot-ties.svg"
# the units of the file in the axis labels
check_grep "units in the tension plot's axis label" '>tie tension \[N\]<' "$TMP/path-units1/plot-tensions.svg"
check_grep "units in the length plot's axis label" '>tie length \[mm\]<' "$TMP/path-units1/plot-ties.svg"
check_grep "units in the eigenvalue plot's axis label" '>smallest eigenvalue \[N mm\]<' "$TMP/path-units1/plot-eigen.svg"
# solve's result: a reaction arrow per strut, with the axial force in its tooltip
check_eq "solve result: a reaction arrow per strut in the 3D drawing" \
    "$(grep -c '<g class="reaction-arrow"' "$TMP/example1/state-010-3d.svg")" 3

# ------------------------------------- (c3) an explore catalogue, from its file
# explore --json of Example 1 (300 seeded starts) drawn by render: one cell per
# equilibrium, each with its floor, one base, one line.strut per strut and
# one line.tie per tie; one scale for every cell (the <svg>'s data-scale);
# every entry that is not valid says why in its cell, every valid one says
# nothing; an entry with a top below the floor says so and draws the part
# below it (data-below); explore --grid draws the same bytes.
cli explore problems/example1.json --starts 300 --seed 7 --json --grid "$TMP/grid.svg" </dev/null
cp "$TMP/stdout" "$TMP/catalogue.json"
cli render "$TMP/catalogue.json" --out "$TMP/cat"
{
    [ "$rc" -eq 0 ] || { echo "exit status $rc"; cat "$TMP/stderr"; }
    [ "$(cat "$TMP/stdout")" = "$TMP/cat/catalogue.svg" ] || echo "stdout: $(cat "$TMP/stdout")"
    cmp -s "$TMP/cat/catalogue.svg" "$TMP/grid.svg" || echo "explore --grid and render of explore --json differ"
    [ "$have_python" = 1 ] && python3 - "$TMP/catalogue.json" "$TMP/cat/catalogue.svg" <<'EOF'
import json, sys
import xml.etree.ElementTree as ET
cat = json.load(open(sys.argv[1]))
ns = "{http://www.w3.org/2000/svg}"
root = ET.parse(sys.argv[2]).getroot()
cells = [g for g in root if g.tag == ns + "g" and g.get("class") == "equilibrium"]
n, nt = cat["struts"], cat["ties_count"]
if len(cells) != cat["count"]:
    print("%d cells, expected %d" % (len(cells), cat["count"]))
if not root.get("data-scale"):
    print("no data-scale on the svg")
for e, g in zip(cat["equilibria"], cells):
    k = e["index"]
    struts = [x for x in g if x.tag == ns + "line" and x.get("class") == "strut"]
    ties = [x for x in g if x.tag == ns + "line" and x.get("class") == "tie"]
    floors = [x for x in g if x.tag == ns + "path" and x.get("class") == "floor"]
    bases = [x for x in g if x.tag == ns + "path" and x.get("class") == "base"]
    if (len(struts), len(ties), len(floors), len(bases)) != (n, nt, 1, n):
        print("cell %d: %d struts, %d ties, %d floors, %d bases (expected %d, %d, 1, %d)"
              % (k, len(struts), len(ties), len(floors), len(bases), n, nt, n))
    if g.get("data-valid") != ("1" if e["valid"] else "0"):
        print("cell %d: data-valid %s, the catalogue says %s" % (k, g.get("data-valid"), e["valid"]))
    reasons = [x.text for x in g.iter(ns + "text") if "reason" in (x.get("class") or "").split()]
    if e["valid"] and reasons:
        print("cell %d: valid, but reasons %s" % (k, reasons))
    if not e["valid"] and not reasons:
        print("cell %d: not valid and no reason given" % k)
    if not e["taut"] and not any(("tie %s pushes" % e["min_tension_tie"]) in r for r in reasons):
        print("cell %d: tie %s pushes, not said (%s)" % (k, e["min_tension_tie"], reasons))
    below = [x for x in g if x.get("data-below") == "1"]
    if not e["above_ground"]:
        if not any("below the floor" in r for r in reasons):
            print("cell %d: a top below the floor, not said (%s)" % (k, reasons))
        if not below:
            print("cell %d: a top below the floor (z = %g) and nothing drawn below it" % (k, e["min_top_z"]))
    elif e["min_top_z"] > 0 and below:
        print("cell %d: above the floor, yet %d parts drawn below it" % (k, len(below)))
EOF
} >"$TMP/why"
judge "render of an explore catalogue" \
    "render of explore --json (Example 1, 300 starts): catalogue.svg, the bytes of explore --grid, one cell per equilibrium with its floor, bases, struts and ties, one scale, the reasons of every entry that is not valid, what lies below the floor drawn below it"
cli render "$TMP/catalogue.json" --out "$TMP/cat-all" --all
ncat=$(json_count count "$TMP/catalogue.json")
check_eq "render --all of a catalogue: the grid and a 3D and a plan drawing per equilibrium" \
    "$(ls "$TMP/cat-all" | wc -l)" "$((2 * ncat + 1))"

# -------------------------------------------- (c4) member forces on request
cli render tests/cli/example1.json --out "$TMP/forces" --forces
check_eq "--forces: one label per tie and per strut in the 3D drawing" \
    "$(grep -c '<text class="force-label"' "$TMP/forces/state-010-3d.svg")" 12
check_grep "--forces: a strut's axial force (7.359, 10 A.z / L of Example 1)" \
    '<text class="force-label" data-strut="1"[^>]*>7.359 axial<' "$TMP/forces/state-010-3d.svg"
cli solve problems/example1.json --forces </dev/null
expect_error 2 "tensegrity: solve: the drawing options need --render DIR
Try 'tensegrity --help'." "solve --forces without --render"

# ------------------------------------------ (c5) a node's displacement plot
# --node A2 --component z: the load factor against the displacement of A2
# along z since the first point, one dot per point at (A2.z - A2.z of point
# 0, load factor) of the path's JSON through the plot-area axes (to 0.5e-3
# px, the %.3f printing); the events as horizontal markers at their load
# factors; the x axis in the file's length unit.
cli render "$TMP/path-units1.json" --out "$TMP/node" --node A2 --component z
check_grep "--node A2 --component z: plot-node-A2-z.svg written" "plot-node-A2-z.svg" "$TMP/stdout"
if [ "$have_python" = 1 ] && [ -f "$TMP/node/plot-node-A2-z.svg" ]; then
    got=$(python3 - "$TMP/path-units1.json" "$TMP/node/plot-node-A2-z.svg" <<'EOF'
import json, sys
import xml.etree.ElementTree as ET
path = json.load(open(sys.argv[1]))
ns = "{http://www.w3.org/2000/svg}"
root = ET.parse(sys.argv[2]).getroot()
area = [g for g in root.iter(ns + "g") if g.get("class") == "plot-area"][0]
f = {k: float(area.get("data-" + k)) for k in ("left", "top", "width", "height", "x-min", "x-max", "y-min", "y-max")}
pts = path["points"]
z0 = pts[0]["A"][1][2]
want = [(f["left"] + f["width"] * (p["A"][1][2] - z0 - f["x-min"]) / (f["x-max"] - f["x-min"]),
         f["top"] + f["height"] * (f["y-max"] - p["load_factor"]) / (f["y-max"] - f["y-min"])) for p in pts]
dots = [(float(c.get("cx")), float(c.get("cy"))) for g in root.iter(ns + "g") if g.get("class") == "points"
        for c in g.iter(ns + "circle")]
dev = max(max(abs(a - c), abs(b - d)) for (a, b), (c, d) in zip(want, dots)) if len(dots) == len(want) else float("inf")
events = sorted({round(e["load_factor"], 9) for e in path["events"]})
marks = sorted({round(float(g.get("data-from")), 9) for g in root.iter(ns + "g")
                if g.get("class") == "marker" and g.get("data-kind") == "event"})
label = [t.text for t in root.iter(ns + "text") if t.get("class") == "axis-label"]
print("%d dots of %d points, max deviation %.2g px; event markers at %s (events at %s); x label %s"
      % (len(dots), len(want), dev, marks, events, label[0] if label else None))
sys.exit(0 if dev <= 0.5e-3 + 1e-9 and marks == events and label and label[0].endswith("[mm]") else 1)
EOF
)
    if [ $? -eq 0 ]; then pass "--node A2: $got"; else fail "--node A2: $got"; fi
fi
cli render "$TMP/path-units1.json" --out "$TMP/node2" --node A4
expect_error 2 "tensegrity: --node A4: the result has 3 struts" "--node A4 of a 3-strut result"
cli render "$TMP/path-units1.json" --out "$TMP/node2" --node B2
expect_error 2 "tensegrity: --node: expected a strut end such as A2 (the top of strut 2) or E2 (its base), got 'B2'
Try 'tensegrity --help'." "--node B2"
cli render "$TMP/path-units1.json" --out "$TMP/node2" --node A2 --component w
expect_error 2 "tensegrity: --component: expected x, y, z or total, got 'w'
Try 'tensegrity --help'." "--component w"
cli render "$TMP/path-units1.json" --out "$TMP/node2" --component x
expect_error 2 "tensegrity: --component: give the node with --node (such as --node A2)" "--component without --node"
if [ -e "$TMP/node2" ]; then fail "a refused --node created $TMP/node2"; else pass "a refused --node writes nothing"; fi

# -------------------------------------------------- (d) the viewer in Chromium
# page_lines, page_checks, browser: tests/lib.sh
if ! need "$CHROMIUM" "chromium, or CHROMIUM=PATH" "the viewer in headless Chromium"; then
    :
else
    for f in tests/cli/*.json "$TMP"/path-*.json; do
        [ -f "$f" ] || continue
        name=$(basename "$f" .json)
        page=$TMP/$name/viewer.html
        [ -f "$page" ] || continue
        browser --dump-dom "file://$(cd "$TMP/$name" && pwd)/viewer.html#selftest" \
            >"$TMP/dom.html" 2>"$TMP/browser.err"
        brc=$?
        # the self-test's lines, as checks of this script
        page_lines selftest-result "$TMP/dom.html" >"$TMP/selftest"
        fails=$(grep -c '^FAIL' "$TMP/selftest")
        passes=$(grep -c '^PASS' "$TMP/selftest")
        page_checks "$name viewer (Chromium)" "$TMP/selftest"
        if [ "$brc" -ne 0 ] || [ "$passes" -lt 10 ] || ! grep -q 'data-fail="0"' "$TMP/dom.html"; then
            fail "$name viewer: the self-test did not run to the end (Chromium exit $brc, $passes passed, $fails failed)"
            show_log "$TMP/browser.err"
        fi
        # errors the page itself did not catch: Chromium logs them as CONSOLE
        if grep -q 'Uncaught\|CONSOLE.*[Ee]rror' "$TMP/browser.err"; then
            fail "$name viewer: Chromium logged a script error"
            grep 'Uncaught\|CONSOLE' "$TMP/browser.err" | sed -n '1,5s/^/    /p'
        else
            pass "$name viewer: no script error in Chromium's log"
        fi
    done
    # every label of the new pictures measured in the page (getBBox):
    # inside its panel, none overlapping another, no free-length label on a
    # curve (tests/label_boxes.js)
    for svgf in path-example1/plot-ties.svg path-example1/plot-tensions.svg \
        path-example1/plot-heights.svg path-example1/plot-z.svg path-example1/plot-eigen.svg \
        path-units1/plot-ties.svg path-cable_slack/plot-tensions.svg \
        path-cable_slack/plot-ties.svg forces/state-010-3d.svg forces/state-010-plan.svg \
        node/plot-node-A2-z.svg \
        cat/catalogue.svg; do
        [ -f "$TMP/$svgf" ] || { fail "label check: $svgf was not drawn"; continue; }
        {
            printf '<!DOCTYPE html><html><head><meta charset="utf-8"><title>%s</title></head><body>\n' "$svgf"
            sed '1{/^<?xml/d}' "$TMP/$svgf"
            printf '<script>\n'
            cat tests/label_boxes.js
            printf '</script></body></html>\n'
        } >"$TMP/labels.html"
        browser --dump-dom "file://$TMP/labels.html" >"$TMP/labels.dom" 2>"$TMP/browser.err"
        page_lines label-result "$TMP/labels.dom" >"$TMP/labels.txt"
        if ! grep -q '^PASS\|^FAIL' "$TMP/labels.txt"; then
            fail "label check of $svgf: the page did not report"
            show_log "$TMP/browser.err"
        fi
        page_checks "labels (Chromium)" "$TMP/labels.txt"
        if grep -q 'Uncaught\|CONSOLE.*[Ee]rror' "$TMP/browser.err"; then
            fail "label check of $svgf: Chromium logged a script error"
        fi
    done
    # screenshots: the viewer, a 3D drawing and a plot, each not blank
    for shot in "example1/viewer.html 1000,800" "example1/state-010-3d.svg 800,600" \
        "example1/plot-eigen.svg 780,480"; do
        file=${shot% *}
        size=${shot#* }
        rm -f "$TMP/shot.png"
        browser --screenshot="$TMP/shot.png" --window-size="$size" "file://$TMP/$file" \
            >/dev/null 2>"$TMP/browser.err"
        if [ ! -s "$TMP/shot.png" ]; then
            fail "screenshot of $file: no PNG written"
            show_log "$TMP/browser.err"
        elif [ "$have_python" = 1 ]; then
            stats=$(python3 tests/png_stats.py "$TMP/shot.png")
            set -- $stats
            w=${size%,*}
            h=${size#*,}
            # not blank: the drawing has many colours (lines are anti-aliased)
            # and covers a fair part of the window
            if [ "$1" = "$w" ] && [ "$2" = "$h" ] && [ "$3" -ge 64 ] &&
                python3 -c "import sys; sys.exit(not float('$4') >= 3)"; then
                pass "screenshot of $file ($size): $1x$2, $3 colours, $4% not background (>= 64 colours, >= 3%)"
            else
                fail "screenshot of $file ($size): $stats (want ${w}x$h, >= 64 colours, >= 3% not background)"
            fi
        else
            pass "screenshot of $file: written (python3 missing: not decoded)"
        fi
    done
fi

summary
