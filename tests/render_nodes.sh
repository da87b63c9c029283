#!/bin/sh
# SPDX-License-Identifier: MIT
# The pictures of a structure of nodes (docs/render.md, "A structure of
# nodes"), for every tests/nodes/*.json solved with --json and drawn by
# `render --labels --forces --node 1`:
# - each state drawing (3D and plan) holds one line.strut per strut, one
#   line.tie per tie (dashed .slack exactly where the JSON's tension is <= 0),
#   one circle.node per node, one g.support per supported node with the
#   components the problem file fixes, one g.load-arrow per node whose load
#   is not zero in that state and one g.reaction-arrow per support whose
#   reaction is not zero: counted from the problem file and the JSON;
# - in the plan view every strut and tie is drawn between its nodes'
#   positions (x right, y up: X = data-offset-x + data-scale x, Y =
#   data-offset-y - data-scale y) to 2e-3 px (the drawing prints 3
#   decimals), and each load arrow carries the JSON's force;
# - the tension plot has one series per tie, the node plot one point per
#   state at the node's displacement;
# - in headless Chromium: the viewer's self-test passes, and no two force
#   or node labels overlap (tests/label_boxes.js);
# - --node with a strut end on a structure of nodes, and a node number on
#   a thesis result, are refused with exit 2 and a message.

GROUP=render-nodes
. "$(dirname "$0")/lib.sh"

CHROMIUM=${CHROMIUM:-/usr/bin/chromium}
need_built "$BIN" || summary
need python3 python3 "the pictures' elements against the problem and the result (python3)" || summary

have_chromium=0
need "$CHROMIUM" "chromium, or CHROMIUM=PATH" "the viewer and the labels in headless Chromium" &&
    have_chromium=1

for p in tests/nodes/*.json; do
    name=$(basename "$p" .json)
    cli solve "$p" --json </dev/null
    if [ "$rc" -gt 1 ]; then
        fail "solve $p --json: exit status $rc"
        show "$TMP/stderr"
        continue
    fi
    cp "$TMP/stdout" "$TMP/$name.json"
    cli render "$TMP/$name.json" --out "$TMP/$name" --all --labels --forces --node 1 </dev/null
    if [ "$rc" -ne 0 ]; then
        fail "render $name.json: exit status $rc"
        show "$TMP/stderr"
        continue
    fi
    python3 - "$p" "$TMP/$name.json" "$TMP/$name" >"$TMP/check.out" 2>&1 <<'PY'
import json, sys, xml.etree.ElementTree as ET
prob = json.load(open(sys.argv[1]))
doc = json.load(open(sys.argv[2]))
d = sys.argv[3]
NS = "{http://www.w3.org/2000/svg}"
nn = len(prob["nodes"])
ns = len(prob.get("struts", []))
nt = len(prob.get("ties", []))
fix = {}
for s in prob.get("supports", []):
    fix.setdefault(s["node"], set()).update(s["fix"])
bad = []
def classes(e):
    return e.get("class", "").split()
def find(root, tag, cls):
    return [e for e in root.iter(NS + tag) if cls in classes(e)]
counted = 0
for i, st in enumerate(doc["steps"]):
    loaded = [l["node"] for l in st["loads"] if any(c != 0 for c in l["force"])]
    reacting = [r["node"] for r in st["reactions"] if any(c != 0 for c in r["force"])]
    slack = sorted(t["name"] for t in st["ties"] if not t["tension"] > 0)
    for view in ("3d", "plan"):
        f = "%s/state-%03d-%s.svg" % (d, i, view)
        root = ET.parse(f).getroot()
        got = {
            "struts": len(find(root, "line", "strut")),
            "ties": len(find(root, "line", "tie")),
            "nodes": len(find(root, "circle", "node")),
            "supports": sorted((int(g.get("data-node")), g.get("data-fix")) for g in find(root, "g", "support")),
            "loads": sorted(int(g.get("data-node")) for g in find(root, "g", "load-arrow")),
            "reactions": sorted(int(g.get("data-node")) for g in find(root, "g", "reaction-arrow")),
            "slack": sorted(e.get("data-tie") for e in find(root, "line", "slack")),
        }
        want = {
            "struts": ns, "ties": nt, "nodes": nn,
            "supports": sorted((k, "".join(sorted(v))) for k, v in fix.items()),
            "loads": sorted(loaded), "reactions": sorted(reacting), "slack": slack,
        }
        for k in want:
            if got[k] != want[k]:
                bad.append("%s: %s %r, expected %r" % (f, k, got[k], want[k]))
        counted += 1
        if view != "plan":
            continue
        s, ox, oy = (float(root.get(a)) for a in ("data-scale", "data-offset-x", "data-offset-y"))
        X = [(ox + s * x[0], oy - s * x[1]) for x in st["nodes"]]
        dev = 0.0
        members = [(e, st["struts"][int(e.get("data-strut")) - 1]) for e in find(root, "line", "strut")]
        by_name = {t["name"]: t for t in st["ties"]}
        members += [(e, by_name[e.get("data-tie")]) for e in find(root, "line", "tie")]
        for e, m in members:
            a, b = X[m["nodes"][0] - 1], X[m["nodes"][1] - 1]
            if e.get("data-nodes") != "%d %d" % tuple(m["nodes"]):
                bad.append("%s: data-nodes %s, expected %r" % (f, e.get("data-nodes"), m["nodes"]))
            for got_, want_ in zip((float(e.get(k)) for k in ("x1", "y1", "x2", "y2")), a + b):
                dev = max(dev, abs(got_ - want_))
        if dev > 2e-3:
            bad.append("%s: a member drawn %.3g px from its nodes" % (f, dev))
        loads = {l["node"]: l["force"] for l in st["loads"]}
        for g in find(root, "g", "load-arrow"):
            F = [float(g.get("data-f" + c)) for c in "xyz"]
            if F != loads[int(g.get("data-node"))]:
                bad.append("%s: load arrow at node %s: %r, JSON %r" % (f, g.get("data-node"), F, loads[int(g.get("data-node"))]))
# the tension plot: a series per tie; the node plot: one point per state
root = ET.parse(d + "/plot-tensions.svg").getroot()
series = set(e.get("data-series") for e in root.iter(NS + "polyline") if "series" in classes(e))
if nt and len(series) != nt:
    bad.append("plot-tensions.svg: %d series, expected %d ties" % (len(series), nt))
root = ET.parse(d + "/plot-node-1-z.svg").getroot()
pts = sum(len(e.get("points").split()) for e in root.iter(NS + "polyline") if "series" in classes(e))
if pts != len(doc["steps"]):
    bad.append("plot-node-1-z.svg: %d points, expected %d states" % (pts, len(doc["steps"])))
for b in bad[:20]:
    print(b)
print("%d drawings: %d nodes, %d struts, %d ties, %d supports; members on their nodes"
      % (counted, nn, ns, nt, len(fix)))
sys.exit(1 if bad else 0)
PY
    if [ $? -eq 0 ]; then
        pass "render $name.json: $(tail -n 1 "$TMP/check.out")"
    else
        fail "render $name.json: the drawings against the problem and the result"
        show "$TMP/check.out"
    fi

    [ "$have_chromium" = 1 ] || continue
    # the viewer's self-test
    browser --dump-dom "file://$(cd "$TMP/$name" && pwd)/viewer.html#selftest" \
        >"$TMP/dom.html" 2>"$TMP/browser.err"
    page_lines selftest-result "$TMP/dom.html" >"$TMP/selftest"
    passes=$(grep -c '^PASS' "$TMP/selftest")
    if grep -q 'data-fail="0"' "$TMP/dom.html" && [ "$passes" -ge 10 ] &&
        ! grep -q 'Uncaught\|CONSOLE.*[Ee]rror' "$TMP/browser.err"; then
        pass "$name viewer (Chromium): its self-test, $passes checks ($(grep '^PASS: the drawing has .* nodes and' "$TMP/selftest" | sed 's/^PASS: //'))"
    else
        fail "$name viewer (Chromium): the self-test ($passes passed)"
        grep '^FAIL' "$TMP/selftest" | sed -n '1,10s/^/    /p'
        grep 'Uncaught\|CONSOLE' "$TMP/browser.err" | sed -n '1,5s/^/    /p'
    fi
    # the labels of the final 3D drawing, measured by the browser
    last=$(ls "$TMP/$name"/state-*-3d.svg | tail -n 1)
    {
        printf '<!DOCTYPE html><html><head><meta charset="utf-8"><title>%s</title></head><body>\n' "$name"
        sed '1{/^<?xml/d}' "$last"
        printf '<script>\n'
        cat tests/label_boxes.js
        printf '</script></body></html>\n'
    } >"$TMP/labels.html"
    browser --dump-dom "file://$TMP/labels.html" >"$TMP/labels.dom" 2>"$TMP/browser.err"
    page_lines label-result "$TMP/labels.dom" >"$TMP/labels.txt"
    if grep -q '^PASS' "$TMP/labels.txt" && ! grep -q '^FAIL' "$TMP/labels.txt"; then
        pass "$name: labels of $(basename "$last") (Chromium): $(grep '^PASS' "$TMP/labels.txt" | sed 's/^PASS: //' | paste -sd ';' -)"
    else
        fail "$name: labels of $(basename "$last") (Chromium)"
        sed -n '1,10s/^/    /p' "$TMP/labels.txt"
    fi
done

# A path and a catalogue of a structure of nodes carry the node state's keys
# per point and per equilibrium (docs/render.md): documents made of the
# class2 result's states are drawn as the result is -- the structure, the
# supports and the nodes of the path's last point byte for byte as the
# result's last state (the same states, so the same frame) -- and the
# catalogue's grid holds each equilibrium's struts, ties and supports.
python3 - "$TMP/class2.json" "$TMP/path.json" "$TMP/cat.json" <<'PY'
import json, sys
doc = json.load(open(sys.argv[1]))
keys = ("nodes", "struts", "ties", "reactions", "loads")
points = []
for s in doc["steps"]:
    p = {k: s[k] for k in keys}
    p.update(load_factor=s["load_factor"], pi=s["pi"], residual_max=s["residual_max"],
             min_eigenvalue=min(s["stability"]["eigenvalues"]), index=s["stability"]["index"])
    points.append(p)
json.dump({"source": doc["source"], "status": "converged", "struts": doc["struts"],
           "points": points, "events": [{"kind": "slack", "load_factor": 0.25}]},
          open(sys.argv[2], "w"))
eqs = []
for s in doc["steps"][1:]:
    e = {k: s[k] for k in keys}
    e.update(pi=s["pi"], residual_max=s["residual_max"], stability=s["stability"]["class"],
             negative_eigenvalues=s["stability"]["index"], valid=True, starts=1)
    eqs.append(e)
json.dump({"source": doc["source"], "struts": doc["struts"], "load_factor": 1, "equilibria": eqs},
          open(sys.argv[3], "w"))
PY
cli render "$TMP/path.json" --out "$TMP/path" --all </dev/null
path_rc=$rc
cli render "$TMP/class2.json" --out "$TMP/class2-plain" --all </dev/null
cli render "$TMP/cat.json" --out "$TMP/cat" </dev/null
cat_rc=$rc
python3 - "$TMP" "$path_rc" "$cat_rc" >"$TMP/pc.out" 2>&1 <<'PY'
import json, re, sys, xml.etree.ElementTree as ET
d, path_rc, cat_rc = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
bad = []
if path_rc != 0 or cat_rc != 0:
    bad.append("render exit status: path %d, catalogue %d" % (path_rc, cat_rc))
else:
    doc = json.load(open(d + "/class2.json"))
    last = len(doc["steps"]) - 1
    def groups(f):
        t = open(f).read()
        return [re.search(r'<g class="%s">.*?\n</g>\n' % g, t, re.S).group(0)
                for g in ("supports", "structure", "nodes")]
    for view in ("plan", "3d"):
        a = groups("%s/path/state-%03d-%s.svg" % (d, last, view))
        b = groups("%s/class2-plain/state-%03d-%s.svg" % (d, last, view))
        if a != b:
            bad.append("the path's last point (%s) is not drawn as the result's last state" % view)
    NS = "{http://www.w3.org/2000/svg}"
    root = ET.parse(d + "/cat/catalogue.svg").getroot()
    cells = [g for g in root.iter(NS + "g") if g.get("class") == "equilibrium"]
    if len(cells) != len(doc["steps"]) - 1:
        bad.append("catalogue: %d cells, expected %d" % (len(cells), len(doc["steps"]) - 1))
    for g in cells:
        n = [e.get("class") for e in g.iter(NS + "line")]
        sup = [e for e in g.iter(NS + "path") if e.get("class") == "support"]
        if n.count("strut") != 2 or n.count("tie") + n.count("tie slack") + n.count("below-floor") < 5 or len(sup) != 4:
            bad.append("catalogue cell %s: %d struts, %d ties, %d supports" % (g.get("data-index"), n.count("strut"), n.count("tie"), len(sup)))
for b in bad:
    print(b)
print("the path's last point drawn as the result's last state; %s" % ("catalogue cells with 2 struts, 5 ties, 4 supports" if not bad else ""))
sys.exit(1 if bad else 0)
PY
if [ $? -eq 0 ]; then
    pass "a path and a catalogue of a structure of nodes: $(tail -n 1 "$TMP/pc.out")"
else
    fail "a path and a catalogue of a structure of nodes"
    show "$TMP/pc.out"
    show "$TMP/stderr"
fi

# --node: a node number for a structure of nodes, a strut end for the thesis' model
cli render "$TMP/class2.json" --out "$TMP/bad1" --node A1 </dev/null
if [ "$rc" -eq 2 ] && grep -q 'a structure of nodes: give a node number' "$TMP/stderr" &&
    [ ! -e "$TMP/bad1" ]; then
    pass "render of a structure of nodes --node A1: exit 2, $(cat "$TMP/stderr")"
else
    fail "render of a structure of nodes --node A1: exit $rc"
    show "$TMP/stderr"
fi
cli render "$TMP/class2.json" --out "$TMP/bad1" --node 7 </dev/null
if [ "$rc" -eq 2 ] && grep -q -- '--node 7: the result has 6 nodes' "$TMP/stderr"; then
    pass "render --node 7 of 6 nodes: exit 2, $(cat "$TMP/stderr")"
else
    fail "render --node 7 of 6 nodes: exit $rc"
    show "$TMP/stderr"
fi
cli solve problems/example1.json --json </dev/null
cp "$TMP/stdout" "$TMP/example1.json"
cli render "$TMP/example1.json" --out "$TMP/bad2" --node 2 </dev/null
if [ "$rc" -eq 2 ] && grep -q 'a node number is for a structure of nodes' "$TMP/stderr"; then
    pass "render of a thesis result --node 2: exit 2, $(cat "$TMP/stderr")"
else
    fail "render of a thesis result --node 2: exit $rc"
    show "$TMP/stderr"
fi

summary
