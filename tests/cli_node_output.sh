#!/bin/sh
# SPDX-License-Identifier: MIT
# The output of a structure of nodes (docs/output.md, "States of a structure
# of nodes" and "The CSV tables of a structure of nodes"), for every
# tests/nodes/*.json: `solve --csv PREFIX` writes the five tables of a
# structure of nodes (steps, nodes, members, reactions, strut loads) and
# nothing else, with the documented columns and one row per state and node,
# member, supported node, load on a strut; every number of the tables is the JSON's (both print
# %.17g, so they agree exactly); dx, dy, dz are the node's move from state 0
# (to 1e-12 of the structure's size); the reactions with the JSON's loads
# and the forces of the loads on struts sum to zero (to 1e-9 of the largest
# force: the statics of the whole structure, which the solver's nodal
# balance need not be right for); `--csv -` prints the same five tables; the
# report's node, member, load, strut-load and reaction tables show the
# JSON's numbers to their 6 printed digits; and Examples 2 and 3 as nodes
# list their loads on struts as the problem files give them times the load
# factor, Example 3's turning forces as the thesis format's solve applies
# them.

GROUP=cli-node-output
. "$(dirname "$0")/lib.sh"

need_built "$BIN" || summary
need python3 python3 "the CSV tables against the JSON (python3)" || summary

H_STEPS='step,load_factor,converged,iterations,pi,residual_max,newton3_max,nodal_imbalance,reaction_balance,constraint_max,stability,index,min_eigenvalue,snap_through'
H_NODES='step,load_factor,node,x,y,z,dx,dy,dz'
H_MEMBERS='step,load_factor,kind,member,name,node1,node2,length,free_length,force,tension,slack'
H_REACTIONS='step,load_factor,node,fix,fx,fy,fz'
H_STRUT_LOADS='step,load_factor,load,strut,kind,at,fx,fy,fz,direction_deg,moment_eps,moment_beta'

for p in tests/nodes/*.json; do
    name=$(basename "$p" .json)
    cli solve "$p" --json </dev/null
    json_rc=$rc
    cp "$TMP/stdout" "$TMP/$name.json"
    if [ "$json_rc" -gt 1 ]; then
        fail "solve $p --json: exit status $json_rc"
        show "$TMP/stderr"
        continue
    fi

    rm -rf "$TMP/csv"
    mkdir "$TMP/csv"
    cli solve "$p" --csv "$TMP/csv/$name" </dev/null
    {
        [ "$rc" -eq "$json_rc" ] || echo "exit status $rc, expected $json_rc"
        for f in "$TMP/csv"/*; do
            case $f in
            "$TMP/csv/$name-steps.csv" | "$TMP/csv/$name-nodes.csv" | \
                "$TMP/csv/$name-members.csv" | "$TMP/csv/$name-reactions.csv" | \
                "$TMP/csv/$name-strut_loads.csv") ;;
            *) echo "unexpected file: $f" ;;
            esac
        done
        for t in steps nodes members reactions strut_loads; do
            [ -f "$TMP/csv/$name-$t.csv" ] || echo "missing: $name-$t.csv"
        done
        [ "$(head -n 1 "$TMP/csv/$name-steps.csv")" = "$H_STEPS" ] || echo "steps header"
        [ "$(head -n 1 "$TMP/csv/$name-nodes.csv")" = "$H_NODES" ] || echo "nodes header"
        [ "$(head -n 1 "$TMP/csv/$name-members.csv")" = "$H_MEMBERS" ] || echo "members header"
        [ "$(head -n 1 "$TMP/csv/$name-reactions.csv")" = "$H_REACTIONS" ] || echo "reactions header"
        [ "$(head -n 1 "$TMP/csv/$name-strut_loads.csv")" = "$H_STRUT_LOADS" ] ||
            echo "strut_loads header"
    } >"$TMP/why"
    judge "solve $p --csv PREFIX: the five tables of a structure of nodes with their headers, nothing else"

    # every number of the tables against the JSON
    python3 - "$TMP/$name.json" "$TMP/csv/$name" >"$TMP/cmp.out" 2>&1 <<'PY'
import csv, json, math, sys
doc = json.load(open(sys.argv[1]))
pre = sys.argv[2]
def rows(t):
    with open(pre + "-" + t + ".csv", newline="") as f:
        return list(csv.DictReader(f))
def num(s):
    return float(s) if s != "" else None
def same(a, b):
    return (a is None and b is None) or (a is not None and b is not None and a == b)
bad = []
steps = doc["steps"]
nn = len(steps[0]["nodes"])
nst = len(steps[0]["struts"])
nti = len(steps[0]["ties"])
nsup = len(steps[0]["reactions"])
nsl = len(steps[0]["strut_loads"])
R = {t: rows(t) for t in ("steps", "nodes", "members", "reactions", "strut_loads")}
want = {"steps": len(steps), "nodes": len(steps) * nn, "members": len(steps) * (nst + nti),
        "reactions": len(steps) * nsup, "strut_loads": len(steps) * nsl}
for t in R:
    if len(R[t]) != want[t]:
        bad.append("%s: %d rows, expected %d" % (t, len(R[t]), want[t]))
x0 = steps[0]["nodes"]
size = max(1.0, max(abs(c) for x in x0 for c in x))
dmax = 0.0
balance = 0.0
checked = 0
# the document's largest force: the yardstick of the balance
big = max([1e-300] + [abs(c) for s in steps
                      for r in s["reactions"] + s["loads"] + s["strut_loads"]
                      for c in r["force"]])
for i, s in enumerate(steps):
    st = R["steps"][i]
    for k in ("residual_max", "newton3_max", "nodal_imbalance", "reaction_balance",
              "constraint_max", "pi"):
        checked += 1
        if not same(num(st[k]), s.get(k)):
            bad.append("steps %d %s: %s, JSON %r" % (i, k, st[k], s[k]))
    if st["stability"] != s["stability"]["class"] or int(st["index"]) != s["stability"]["index"]:
        bad.append("steps %d: stability %s %s" % (i, st["stability"], st["index"]))
    for j in range(nn):
        r = R["nodes"][i * nn + j]
        if int(r["step"]) != i or int(r["node"]) != j + 1:
            bad.append("nodes row %d: step %s node %s" % (i * nn + j, r["step"], r["node"]))
            continue
        for k, c in enumerate("xyz"):
            checked += 1
            if num(r[c]) != s["nodes"][j][k]:
                bad.append("nodes %d %d %s: %s, JSON %r" % (i, j + 1, c, r[c], s["nodes"][j][k]))
            d = num(r["d" + c]) - (s["nodes"][j][k] - x0[j][k])
            dmax = max(dmax, abs(d))
    for j in range(nst + nti):
        r = R["members"][i * (nst + nti) + j]
        if j < nst:
            m = s["struts"][j]
            if r["kind"] != "strut" or int(r["member"]) != j + 1:
                bad.append("members %d %d: %s %s" % (i, j, r["kind"], r["member"]))
            pairs = (("length", m["length"]), ("force", m["force"]), ("tension", None),
                     ("free_length", None))
        else:
            m = s["ties"][j - nst]
            if r["kind"] != "tie" or int(r["member"]) != j - nst + 1 or r["name"] != m["name"]:
                bad.append("members %d %d: %s %s %s" % (i, j, r["kind"], r["member"], r["name"]))
            if r["slack"] != ("1" if m["slack"] else "0"):
                bad.append("members %d tie %s: slack %s" % (i, m["name"], r["slack"]))
            pairs = (("length", m["length"]), ("free_length", m["free_length"]),
                     ("tension", m["tension"]), ("force", None))
        if [int(r["node1"]), int(r["node2"])] != m["nodes"]:
            bad.append("members %d %d: nodes %s %s" % (i, j, r["node1"], r["node2"]))
        for k, v in pairs:
            checked += 1
            if not same(num(r[k]), v):
                bad.append("members %d %d %s: %s, JSON %r" % (i, j, k, r[k], v))
    net = [0.0, 0.0, 0.0]
    for j, rj in enumerate(s["reactions"]):
        r = R["reactions"][i * nsup + j]
        if int(r["node"]) != rj["node"] or list(r["fix"]) != rj["fix"]:
            bad.append("reactions %d %d: node %s fix %s" % (i, j, r["node"], r["fix"]))
        for k, c in enumerate("xyz"):
            checked += 1
            if num(r["f" + c]) != rj["force"][k]:
                bad.append("reactions %d %d f%s: %s, JSON %r" % (i, j, c, r["f" + c], rj["force"][k]))
            net[k] += rj["force"][k]
    for l in s["loads"]:
        for k in range(3):
            net[k] += l["force"][k]
    for j, l in enumerate(s["strut_loads"]):
        r = R["strut_loads"][i * nsl + j]
        if int(r["step"]) != i or int(r["load"]) != l["load"] or int(r["strut"]) != l["strut"] \
           or r["kind"] != l["kind"]:
            bad.append("strut_loads row %d: %r, JSON %r" % (i * nsl + j, r, l))
        pairs = [("at", l["at"]), ("direction_deg", l["direction_deg"]),
                 ("moment_eps", l["moment_eps"]), ("moment_beta", l["moment_beta"])]
        pairs += [("f" + c, l["force"][k]) for k, c in enumerate("xyz")]
        for k, v in pairs:
            checked += 1
            if not same(num(r[k]), v):
                bad.append("strut_loads %d %d %s: %s, JSON %r" % (i, j, k, r[k], v))
        for k in range(3):
            net[k] += l["force"][k]
    if s["converged"]:
        balance = max(balance, max(abs(v) for v in net) / big)
if dmax > 1e-12 * size:
    bad.append("dx, dy, dz differ from x - x(state 0) by %.3g" % dmax)
if balance > 1e-9:
    bad.append("the reactions and the loads of a converged state sum to %.3g of the largest force" % balance)
for b in bad[:20]:
    print(b)
print("checked %d numbers; displacement off by %.3g; reactions + loads %.3g of the largest force"
      % (checked, dmax, balance))
sys.exit(1 if bad else 0)
PY
    py_rc=$?
    if [ "$py_rc" -eq 0 ]; then
        pass "solve $p --csv: $(tail -n 1 "$TMP/cmp.out") (expected: exact, 1e-12, 1e-9)"
    else
        fail "solve $p --csv: the tables against the JSON"
        show "$TMP/cmp.out"
    fi

    # --csv -: the same five tables on standard output
    cli solve "$p" --csv - </dev/null
    {
        for t in steps nodes members reactions strut_loads; do
            printf '# %s.csv\n' "$t"
            cat "$TMP/csv/$name-$t.csv"
            echo
        done
    } >"$TMP/expect-stdout"
    if [ "$rc" -eq "$json_rc" ] && cmp -s "$TMP/stdout" "$TMP/expect-stdout"; then
        pass "solve $p --csv -: the five tables on standard output, as the files"
    else
        fail "solve $p --csv -: exit status $rc (expected $json_rc), or not the files' tables"
        diff "$TMP/expect-stdout" "$TMP/stdout" | sed -n 1,10p
    fi

    # the report's tables of the final state against the JSON's, to the
    # printed 6 digits
    cli solve "$p" </dev/null
    python3 - "$TMP/$name.json" "$TMP/stdout" >"$TMP/rep.out" 2>&1 <<'PY'
import json, sys
doc = json.load(open(sys.argv[1]))
s = doc["steps"][-1]
x0 = doc["steps"][0]["nodes"]
text = open(sys.argv[2]).read().split("\n")
def table(title):
    for i, l in enumerate(text):
        if l.strip().startswith(title):
            out = []
            for m in text[i + 2:]:
                if not m.strip():
                    break
                out.append(m.split())
            return out
    return None
bad = []
def close(a, b, scale):
    # 6 significant digits, and entries below 1e-10 of the table print as 0
    return abs(float(a) - b) <= 5e-6 * abs(b) + 1e-10 * scale + 1e-300
nodes = table("Nodes")
if nodes is None or len(nodes) != len(s["nodes"]):
    bad.append("the Nodes table: %s rows, expected %d" % (None if nodes is None else len(nodes), len(s["nodes"])))
else:
    scale = max(abs(c) for x in s["nodes"] for c in x)
    for j, row in enumerate(nodes):
        want = s["nodes"][j] + [s["nodes"][j][k] - x0[j][k] for k in range(3)]
        for a, b in zip(row[1:], want):
            if not close(a, b, scale):
                bad.append("node %d: %s, JSON %r" % (j + 1, a, b))
struts = table("Struts")
if s["struts"]:
    if struts is None or len(struts) != len(s["struts"]):
        bad.append("the Struts table")
    else:
        for row, m in zip(struts, s["struts"]):
            if not close(row[3], m["force"], 1):
                bad.append("strut %s: force %s, JSON %r" % (row[0], row[3], m["force"]))
ties = table("Ties")
if s["ties"]:
    if ties is None or len(ties) != len(s["ties"]):
        bad.append("the Ties table")
    else:
        for row, t in zip(ties, s["ties"]):
            if not close(row[4], t["tension"], max(abs(u["tension"]) for u in s["ties"])):
                bad.append("tie %s: tension %s, JSON %r" % (row[0], row[4], t["tension"]))
loads = table("Applied loads at the nodes")
if s["loads"]:
    if loads is None or len(loads) != len(s["loads"]):
        bad.append("the loads table")
    else:
        for row, l in zip(loads, s["loads"]):
            big = max(abs(c) for c in l["force"])
            if int(row[0]) != l["node"] or not all(close(a, b, big) for a, b in zip(row[1:], l["force"])):
                bad.append("load at node %s: %s, JSON %r" % (row[0], row[1:], l["force"]))
sl = table("Applied loads on struts")
if s["strut_loads"]:
    if sl is None or len(sl) != len(s["strut_loads"]):
        bad.append("the strut loads table")
    else:
        for row, l in zip(sl, s["strut_loads"]):
            big = max(abs(c) for c in l["force"])
            d = l["direction_deg"]
            ok = int(row[0]) == l["strut"] and row[1] == l["kind"] and close(row[2], l["at"], 1)
            ok = ok and all(close(a, b, big) for a, b in zip(row[3:6], l["force"]))
            ok = ok and (row[6] == "-" if d is None else close(row[6], d, 1))
            ok = ok and close(row[7], l["moment_eps"], 1) and close(row[8], l["moment_beta"], 1)
            if not ok:
                bad.append("load on strut %s: %s, JSON %r" % (row[0], row[1:], l))
elif sl is not None:
    bad.append("a strut loads table without loads on struts")
react = table("Reactions at the supported nodes")
if s["reactions"]:
    if react is None or len(react) != len(s["reactions"]):
        bad.append("the Reactions table")
    else:
        big = max(abs(c) for r in s["reactions"] for c in r["force"])
        for row, r in zip(react, s["reactions"]):
            if int(row[0]) != r["node"] or row[1] != "".join(r["fix"]) or \
               not all(close(a, b, big) for a, b in zip(row[2:], r["force"])):
                bad.append("reaction at node %s: %s, JSON %r" % (row[0], row[1:], r["force"]))
for b in bad[:20]:
    print(b)
print("%d nodes, %d struts, %d ties, %d loads, %d strut loads, %d reactions" % (len(s["nodes"]), len(s["struts"]), len(s["ties"]), len(s["loads"]), len(s["strut_loads"]), len(s["reactions"])))
sys.exit(1 if bad else 0)
PY
    if [ $? -eq 0 ]; then
        pass "solve $p: the report's tables show the JSON's final state to 6 digits ($(tail -n 1 "$TMP/rep.out"))"
    else
        fail "solve $p: the report's tables against the JSON"
        show "$TMP/rep.out"
    fi
done

# Examples 2 and 3 as nodes: each load on a strut of the JSON is the problem
# file's times the state's load factor (Example 2's joint moments, such as
# strut 2's moment_eps -900 at full load: -450 at 0.5; exact, both are one
# product of the same doubles), Example 3's turning force 16 lambda at 270
# degrees past the polar angle of its strut's top (second node) at the state
# before (docs/model.md, "Loads on struts"; 1e-12 of the magnitude), and the
# same forces as the thesis format's solve of problems/example3.json applies
# at each state (its "loads", one per strut: an independent path to the same
# equilibria, so to the solver's accuracy, 1e-8 of the magnitude).
cli solve tests/nodes/example2_nodes.json --json </dev/null
cp "$TMP/stdout" "$TMP/e2.json"
cli solve tests/nodes/example3_nodes.json --json </dev/null
cp "$TMP/stdout" "$TMP/e3.json"
cli solve problems/example3.json --json </dev/null
cp "$TMP/stdout" "$TMP/t3.json"
python3 - tests/nodes/example2_nodes.json "$TMP/e2.json" tests/nodes/example3_nodes.json \
    "$TMP/e3.json" "$TMP/t3.json" >"$TMP/ex.out" 2>&1 <<'PY'
import json, math, sys
p2, e2, p3, e3, t3 = (json.load(open(f)) for f in sys.argv[1:6])
bad = []
half = None
for s in e2["steps"]:
    lf = s["load_factor"]
    sl = s["strut_loads"]
    if len(sl) != len(p2["loads"]):
        bad.append("example 2 at %g: %d strut loads, expected %d" % (lf, len(sl), len(p2["loads"])))
        continue
    for l, want in zip(sl, p2["loads"]):
        exp = {"strut": want["strut"], "kind": "dead", "at": 100, "force": [0, 0, 0],
               "direction_deg": None, "moment_eps": lf * want["moment_eps"],
               "moment_beta": lf * want["moment_beta"]}
        got = {k: l[k] for k in exp}
        if got != exp:
            bad.append("example 2 at %g: %r, expected %r" % (lf, got, exp))
    if lf == 0.5:
        half = sl[1]["moment_eps"]
print("example 2: strut 2 moment_eps at 0.5 %r (expected -450), at 1 %r (expected -900)"
      % (half, e2["steps"][-1]["strut_loads"][1]["moment_eps"]))
if half != -450 or e2["steps"][-1]["strut_loads"][1]["moment_eps"] != -900:
    bad.append("example 2: strut 2's moment_eps")
tf = p3["loads"][0]["turning_force"]
dev = dev_t = 0.0
st3 = e3["steps"]
for i, s in enumerate(st3):
    lf = s["load_factor"]
    ref = st3[max(i - 1, 0)]
    for j, l in enumerate(s["strut_loads"]):
        top = ref["nodes"][ref["struts"][j]["nodes"][1] - 1]
        th = math.atan2(top[1], top[0]) + math.radians(tf["offset_deg"])
        F = [lf * tf["magnitude"] * math.cos(th), lf * tf["magnitude"] * math.sin(th), 0]
        if l["kind"] != "turning" or l["strut"] != j + 1 or l["at"] != 80:
            bad.append("example 3 at %g: %r" % (lf, l))
        dev = max(dev, max(abs(a - b) for a, b in zip(l["force"], F)) / tf["magnitude"])
        dd = (l["direction_deg"] - math.degrees(th)) % 360
        dev = max(dev, min(dd, 360 - dd) / 360)
        Ft = t3["steps"][i]["loads"][j]["force"]
        dev_t = max(dev_t, max(abs(a - b) for a, b in zip(l["force"], Ft)) / tf["magnitude"])
print("example 3: turning forces off by %.3g of the magnitude (expected 1e-12), "
      "off the thesis format's by %.3g (expected 1e-8); %d states"
      % (dev, dev_t, len(st3)))
if dev > 1e-12 or dev_t > 1e-8 or len(st3) != len(t3["steps"]):
    bad.append("example 3's turning forces")
for b in bad[:20]:
    print(b)
sys.exit(1 if bad else 0)
PY
if [ $? -eq 0 ]; then
    pass "Examples 2 and 3 as nodes: the loads on struts at each state ($(tr '\n' ' ' <"$TMP/ex.out"))"
else
    fail "Examples 2 and 3 as nodes: the loads on struts against the problem files"
    show "$TMP/ex.out"
fi

summary
