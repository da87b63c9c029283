#!/bin/sh
# SPDX-License-Identifier: MIT
# The statics commands (docs/statics.md, "The commands"): analyse, formfind,
# design and inverse on structures of nodes, each checked against a
# closed form or an independent run, and the round trips that the issue
# asks for: what design, formfind and inverse write with --write-problem,
# solve holds where they found it; and bad input (message and exit code).
#
#   sh tests/cli_statics.sh [BUILD]       (run by tests/run.sh)

GROUP=cli-statics
. "$(dirname "$0")/lib.sh"
need_built "$BIN"
need python3 python3 "the statics commands' JSON checks" || summary

# The largest distance of a node of solve's final state ($1, solve --json)
# from its place in the problem ($2): solve starts at the problem's nodes
# ("start": "nodes"), so this is how far it moved.
moved() {
    python3 - "$1" "$2" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["steps"][-1]["nodes"]
p = json.load(open(sys.argv[2]))["nodes"]
print("%.3g" % max(abs(a - b) for u, v in zip(s, p) for a, b in zip(u, v)))
PY
}

# PASS if the number OBSERVED is at most BOUND (both printed).
check_le() { # LABEL OBSERVED BOUND
    if python3 -c "import sys; sys.exit(0 if float('$2') <= float('$3') else 1)" 2>/dev/null; then
        pass "$1 (observed $2, bound $3)"
    else
        fail "$1 (observed $2, bound $3)"
    fi
}

# The tolerance of the round trips: 1e-10 mm on structures 100 mm across
# (1e-12 relative).  The problems written hold the nodes to 17 digits
# (1e-14 mm) and the designed or found forces balance to 1e-15 relative;
# solve starts at those nodes, where Newton's residual already meets its
# ftol, so it should not move at all; a move of 1e-10 mm would be the
# solver leaving an equilibrium by a hundred times its own round-off.
TOL=1e-10

# ------------------------------------------------------------- analyse
cli analyse tests/statics/prism_design.json --json </dev/null
expect 0 out "" "analyse the unloaded prism: exit 0"
cp "$TMP/stdout" "$TMP/analyse.json"
# Maxwell-Calladine for the free 3-prism: j = 6, b = 12, c = 0, r = 6, so
# b - 3j + c + r = 0 = s - m, and s = 1 (the minimal prism's unique
# self-stress, tnsgrt; docs/statics.md's table): m = 1
check_eq "analyse: the 3-prism's counts rank, s, m, r, b - 3j + c + r" \
    "$(python3 -c "import json; c = json.load(open('$TMP/analyse.json'))['counts']; print(c['rank'], c['selfstress'], c['mechanisms'], c['rigid'], c['maxwell'])")" \
    "11 1 1 6 0"
# every minimal prism is super stable (Connelly and Terrell 1995): Omega
# positive semidefinite with nullity 4; prestress stable on its mechanism
check_eq "analyse: the prism is prestress stable and super stable (Connelly and Terrell 1995)" \
    "$(python3 -c "import json; d = json.load(open('$TMP/analyse.json')); s = d['super_stability']; print(d['prestress_stability']['stable'], s['super_stable'], s['nzero'], s['nneg'])")" \
    "yes True 4 0"
cli analyse tests/statics/prism_design.json </dev/null
check_grep "analyse's report: Maxwell's rule holds" "Maxwell-Calladine: b - 3j + c + r = 0 = s - m (holds)" "$TMP/stdout"
cli analyse tests/statics/prism_design.json -q --csv "$TMP/an" </dev/null
expect 0 empty "" "analyse -q --csv: exit 0, nothing on standard output"
check_eq "analyse --csv: the three tables" \
    "$(ls "$TMP" | grep '^an-' | tr '\n' ' ')" "an-mechanisms.csv an-members.csv an-selfstress.csv "

# -------------------------------------------------------------- design
# the prism's own self-stress scaled to a largest tie tension of 5 N: the
# ratio of the tensions is the thesis' unloaded state's (Yin's, eqs.
# 3.11-3.25: T 0.5 (39.5638 - 35), L 1 (85.9319 - 80)), so T1 = 5 times
# that ratio
cli design tests/statics/prism_design.json --json --write-problem "$TMP/designed.json" </dev/null
expect 0 out "" "design the prism's prestress: exit 0"
cp "$TMP/stdout" "$TMP/design.json"
check_le "design: T1's tension against Yin's ratio 5 (0.5 (w - 35)) / (w_L - 80), relative" \
    "$(python3 -c "
import json, math
d = json.load(open('$TMP/design.json'))
m = {x['member']: x for x in d['members']}
n = json.load(open('tests/statics/prism_design.json'))['nodes']
def dist(i, j): return math.dist(n[i - 1], n[j - 1])
want = 5 * 0.5 * (dist(2, 4) - 35) / (1 * (dist(2, 3) - 80))
print('%.3g' % abs(m['tie T1']['force'] / want - 1))")" 1e-12
cli solve "$TMP/designed.json" --json </dev/null
expect 0 out "" "solve the designed problem (no load): exit 0"
check_le "design then solve with no load: the largest node move (mm)" \
    "$(moved "$TMP/stdout" "$TMP/designed.json")" $TOL

# ------------------------------------------------------------ formfind
# free-standing prism: the family's positive semidefinite x is 2 sin(pi/3)
# (docs/statics.md: the closed-form spectrum of the prism's Omega)
cli formfind tests/statics/prism_formfind.json --json --write-problem "$TMP/ff.json" </dev/null
expect 0 out "" "formfind the free-standing prism: exit 0"
cp "$TMP/stdout" "$TMP/formfind.json"
check_le "formfind: x against 2 sin(pi/3)" \
    "$(python3 -c "import json, math; print('%.3g' % abs(json.load(open('$TMP/formfind.json'))['x'] - 2 * math.sin(math.pi / 3)))")" 1e-12
cli solve "$TMP/ff.json" --json </dev/null
expect 0 out "" "solve the form-found prism: exit 0"
check_le "formfind --write-problem then solve: the largest node move (mm)" \
    "$(moved "$TMP/stdout" "$TMP/ff.json")" $TOL
# the cable net with a fixed boundary: by the symmetry of its corners the
# junctions sit at x = y = 50; their heights solve the 2 x 2 system
# (2 qc + 2 qd + qj) z5 - qj z6 = qd (z2 + z4) + qc (z1 + z3) and its twin
cli formfind tests/statics/net_formfind.json --json --write-problem "$TMP/net.json" </dev/null
expect 0 out "" "formfind the cable net: exit 0"
cp "$TMP/stdout" "$TMP/netff.json"
check_le "formfind: the cable net's junctions against the 2 x 2 closed form (mm)" \
    "$(python3 -c "
import json
d = json.load(open('$TMP/netff.json'))['nodes']
qc, qd, qj = 0.1, 0.05, 0.1
z = [p[2] for p in d]
a = 2 * qc + 2 * qd + qj
r5 = qc * (z[0] + z[2]) + qd * (z[1] + z[3])
r6 = qd * (z[0] + z[2]) + qc * (z[1] + z[3])
det = a * a - qj * qj
z5, z6 = (a * r5 + qj * r6) / det, (a * r6 + qj * r5) / det
print('%.3g' % max(abs(d[4][0] - 50), abs(d[4][1] - 50), abs(d[5][0] - 50), abs(d[5][1] - 50), abs(d[4][2] - z5), abs(d[5][2] - z6)))")" 1e-12
cli solve "$TMP/net.json" --json </dev/null
expect 0 out "" "solve the form-found cable net: exit 0"
check_le "formfind (fixed nodes) --write-problem then solve: the largest node move (mm)" \
    "$(moved "$TMP/stdout" "$TMP/net.json")" $TOL

# ------------------------------------------------------------- inverse
# solve Example 1 as nodes (10 N down at each top), give its final nodes to
# inverse with a vertical load allowed at each top: the loads come back
cli solve tests/nodes/example1_nodes.json --json </dev/null
expect 0 out "" "solve Example 1 as nodes: exit 0"
python3 - "$TMP/stdout" tests/nodes/example1_nodes.json "$TMP/wanted.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["steps"][-1]
p = json.load(open(sys.argv[2]))
w = {k: p[k] for k in ("source", "nodes", "struts", "ties", "supports")}
w["nodes"] = s["nodes"]
w["inverse"] = {"loads": [{"node": n, "direction": [0, 0, 1]} for n in (2, 4, 6)]}
json.dump(w, open(sys.argv[3], "w"), indent=1)
PY
cli inverse "$TMP/wanted.json" --json --write-problem "$TMP/held.json" </dev/null
expect 0 out "" "inverse of Example 1's final state: exit 0 (exact)"
cp "$TMP/stdout" "$TMP/inverse.json"
check_le "inverse: the loads back, against the applied (0, 0, -10) N, relative" \
    "$(python3 -c "
import json
d = json.load(open('$TMP/inverse.json'))
print('%.3g' % max(abs(f - g) / 10 for l in d['loads'] for f, g in zip(l['force'], (0, 0, -10))))")" 1e-9
cli solve "$TMP/held.json" --json </dev/null
expect 0 out "" "solve the problem inverse wrote: exit 0"
check_le "inverse --write-problem then solve: the largest node move from the wanted nodes (mm)" \
    "$(moved "$TMP/stdout" "$TMP/wanted.json")" $TOL
# only a horizontal load at one top: no equilibrium; the least-squares one,
# exit 1, said
python3 -c "
import json
w = json.load(open('$TMP/wanted.json'))
w['inverse'] = {'loads': [{'node': 2, 'direction': [1, 0, 0]}]}
json.dump(w, open('$TMP/ls.json', 'w'))"
cli inverse "$TMP/ls.json" </dev/null
expect 1 out "" "inverse with too few loads: exit 1 (least squares)"
check_grep "inverse with too few loads: the report says it is not exact" "^NOT exact" "$TMP/stdout"

# ------------------------------------------------ design, elastic struts
# struts 1 and 2 elastic (k = 50): design gives them the free lengths that
# make their designed forces, w0 = L - t / k, here L + |t| / 50 with the
# same self-stress as the rigid prism (the state depends on the geometry
# only: strut forces -5.81856 N at a largest tie tension of 5 N)
cli design tests/statics/prism_elastic.json --json --write-problem "$TMP/el.json" </dev/null
expect 0 out "" "design the prism with two elastic struts: exit 0"
cp "$TMP/stdout" "$TMP/eldesign.json"
check_le "design: the elastic struts' free lengths against L - t / k (mm)" \
    "$(python3 -c "
import json, math
d = json.load(open('$TMP/eldesign.json'))
r = json.load(open('$TMP/design.json'))
n = json.load(open('tests/statics/prism_elastic.json'))['nodes']
rigid = {x['member']: x['force'] for x in r['members']}
err = 0
for x in d['members'][:2]:
    L = math.dist(n[x['nodes'][0] - 1], n[x['nodes'][1] - 1])
    err = max(err, abs(x['free_length'] - (L - rigid[x['member']] / 50)))
print('%.3g' % err)")" 1e-12
check_eq "design: strut 3 (rigid) has no free length, struts 1 and 2 are elastic" \
    "$(python3 -c "
import json
d = json.load(open('$TMP/eldesign.json'))['members']
print([('free_length' in x, x.get('elastic', False)) for x in d[:3]])")" \
    "[(True, True), (True, True), (False, False)]"
cli solve "$TMP/el.json" --json </dev/null
expect 0 out "" "solve the designed problem with elastic struts (no load): exit 0"
check_le "design (elastic struts) then solve with no load: the largest node move (mm)" \
    "$(moved "$TMP/stdout" "$TMP/el.json")" $TOL
# the same problem with the bars' placeholder free lengths (100 mm, the
# designed ties kept): solve moves, so the check above can fail
python3 -c "
import json
d = json.load(open('$TMP/el.json'))
for s in d['struts'][:2]: s['free_length'] = 100
json.dump(d, open('$TMP/el100.json', 'w'))"
cli solve "$TMP/el100.json" --json </dev/null
check "design (elastic struts): without the bars' designed free lengths solve moves (> 1e-3 mm)" \
    python3 -c "import sys; sys.exit(0 if float('$(moved "$TMP/stdout" "$TMP/el100.json")') > 1e-3 else 1)"

# ----------------------------------------------------- --csv - and -v
# --csv -: the tables on standard output, each after "# NAME", instead of
# the report; the same bytes as the files of --csv PREFIX
for cmd in analyse formfind design inverse; do
    case $cmd in
    analyse | design) SP=tests/statics/prism_design.json ;;
    formfind) SP=tests/statics/prism_formfind.json ;;
    inverse) SP=tests/statics/prism_inverse.json ;;
    esac
    rm -f "$TMP"/cs-*
    "$BIN" "$cmd" "$SP" -q --csv "$TMP/cs" >/dev/null 2>&1
    cli "$cmd" "$SP" --csv - </dev/null
    expect 0 out "" "$cmd --csv -: exit 0"
    for f in "$TMP"/cs-*; do
        name=${f#"$TMP"/cs-}
        python3 - "$TMP/stdout" "$name" "$f" >"$TMP/cmp" <<'PY'
import sys
text = open(sys.argv[1]).read()
head = "# %s\n" % sys.argv[2]
i = text.find(head)
want = open(sys.argv[3]).read()
print("same" if i >= 0 and text[i + len(head):].startswith(want + "\n") else "differs")
PY
        check_eq "$cmd --csv -: the table $name as the file writes it" "$(cat "$TMP/cmp")" same
    done
    check "$cmd --csv -: no report on standard output" sh -c "! grep -q '^tensegrity $cmd:' '$TMP/stdout'"
    cli "$cmd" "$SP" --csv - --json </dev/null
    expect 2 empty "--csv - and --json both write to standard output" "$cmd --csv - --json: a usage error"
    cli "$cmd" "$SP" -v </dev/null
    expect 0 out "" "$cmd -v: exit 0"
    check_grep "$cmd -v: the members' force densities" " force density" "$TMP/stdout"
    cli "$cmd" "$SP" -q -v </dev/null
    expect 2 empty "-q and -v" "$cmd -q -v: a usage error"
done
cli analyse tests/statics/prism_design.json -v </dev/null
# 12 singular values of the 18 x 12 matrix, the last one zero (s = 1)
check_eq "analyse -v: every singular value (12 of the 18 x 12 matrix)" \
    "$(grep '^  every singular value:' "$TMP/stdout" | wc -w)" 15

# ------------------------------------------------------------- actuate
# "inverse": {"actuate": ...}: the free lengths of chosen ties.  Nodes:
# Example 1's final state (10 N down at each top, solved above as nodes)
# wanted, with T1 and L3 mistuned to 36 and 81 mm: the free lengths that
# hold it come back as the ones solve used, 35 and 80 mm
python3 - tests/nodes/example1_nodes.json "$TMP/wanted.json" "$TMP/act.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
p["nodes"] = json.load(open(sys.argv[2]))["nodes"]
for t in p["ties"]:
    t["free_length"] += {"T1": 1, "L3": 1}.get(t["name"], 0)
p["inverse"] = {"actuate": {"ties": ["T1", "L3"]}}
json.dump(p, open(sys.argv[3], "w"), indent=1)
PY
cli inverse "$TMP/act.json" --json --write-problem "$TMP/act_w.json" </dev/null
expect 0 out "" "actuate Example 1's final nodes by T1 and L3: exit 0 (exact)"
cp "$TMP/stdout" "$TMP/actuate.json"
check_le "actuate (nodes): T1, L3 back as 35, 80 mm, relative" \
    "$(python3 -c "
import json
d = json.load(open('$TMP/actuate.json'))['free_lengths']
print('%.3g' % max(abs(x['free_length'] / w - 1) for x, w in zip(d, (35, 80))))")" 1e-9
cli solve "$TMP/act_w.json" --json </dev/null
expect 0 out "" "solve the problem actuate wrote (nodes): exit 0"
check_le "actuate (nodes) --write-problem then solve: the largest node move over the strut (100 mm)" \
    "$(python3 -c "print('%.3g' % (float('$(moved "$TMP/stdout" "$TMP/act.json")') / 100))")" 1e-9
# the sensitivity against central differences of solve (h = 1e-3 mm) on the
# same prism with its bases pinned (no rigid motion left: the sensitivity
# is unique): central differences err by O(h^2), measured 3.2e-7 at h =
# 1e-2 and 3.2e-9 at 1e-3 for entries up to 1.67, so 1e-7 bounds it
python3 - tests/nodes/example1_nodes.json "$TMP" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
p["supports"] = [{"node": n, "fix": ["x", "y", "z"]} for n in (1, 3, 5)]
json.dump(p, open(sys.argv[2] + "/pin.json", "w"))
PY
cli solve "$TMP/pin.json" --json </dev/null
cp "$TMP/stdout" "$TMP/pin_s.json"
python3 - "$TMP" <<'PY'
import json, sys
d = sys.argv[1]
p = json.load(open(d + "/pin.json"))
p["nodes"] = json.load(open(d + "/pin_s.json"))["steps"][-1]["nodes"]
json.dump(p, open(d + "/pin0.json", "w"))
for name in ("T1", "L3"):
    for sign, tag in ((1, "p"), (-1, "m")):
        q = json.loads(json.dumps(p))
        for t in q["ties"]:
            if t["name"] == name:
                t["free_length"] += sign * 1e-3
        json.dump(q, open("%s/fd_%s%s.json" % (d, name, tag), "w"))
p["inverse"] = {"actuate": {"ties": ["T1", "L3"]}}
json.dump(p, open(d + "/pin_act.json", "w"))
PY
for f in T1p T1m L3p L3m; do
    "$BIN" solve "$TMP/fd_$f.json" --json >"$TMP/fd_$f.out" 2>/dev/null
done
cli inverse "$TMP/pin_act.json" --json </dev/null
expect 0 out "" "actuate the pinned prism: exit 0"
cp "$TMP/stdout" "$TMP/pin_act.out"
check_le "actuate (nodes): the sensitivity against central differences of solve" \
    "$(python3 -c "
import json
S = json.load(open('$TMP/pin_act.out'))['sensitivity']['matrix']
err = 0
for c, name in enumerate(('T1', 'L3')):
    xp = json.load(open('$TMP/fd_%sp.out' % name))['steps'][-1]['nodes']
    xm = json.load(open('$TMP/fd_%sm.out' % name))['steps'][-1]['nodes']
    for i in range(6):
        for a in range(3):
            err = max(err, abs((xp[i][a] - xm[i][a]) / 2e-3 - S[3 * i + a][c]))
print('%.3g' % err)")" 1e-7
check_eq "actuate (nodes): the pinned prism's sensitivity has no null mode" \
    "$(python3 -c "import json; print(json.load(open('$TMP/pin_act.out'))['sensitivity']['nnull'])")" 0
cli inverse "$TMP/pin_act.json" -v </dev/null
check_eq "actuate -v: the whole sensitivity, a row per node component" \
    "$(grep -c '^  node [1-6] [xyz] ' "$TMP/stdout")" 18
# L3 mistuned but only T1 chosen: no free length of T1 holds the nodes
python3 -c "
import json
d = json.load(open('$TMP/act.json'))
d['inverse'] = {'actuate': {'ties': ['T1']}}
json.dump(d, open('$TMP/act1.json', 'w'))"
cli inverse "$TMP/act1.json" </dev/null
expect 1 out "" "actuate by T1 alone with L3 mistuned: exit 1 (did not get there)"
check_grep "actuate by T1 alone: the report says so, with the residual" "^NOT reached: .* leave a residual of " "$TMP/stdout"

# Thesis format: Example 2 with T1 = 38 and L3 = 42 mm solved forward (its
# ties written out, from the same unloaded start); its tops wanted of
# Example 2 as the thesis gives it (40 mm), T1 and L3 chosen: Newton on the
# free lengths finds 38 and 42, and the problem written, solved along its
# load path from that start, puts the tops there
cli solve problems/example2.json --json </dev/null
cp "$TMP/stdout" "$TMP/e2.json"
python3 - problems/example2.json "$TMP/e2.json" "$TMP/e2fwd.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
q0 = json.load(open(sys.argv[2]))["steps"][0]["q"]
n, ties = 4, []
for fam, key, e1, e2 in (("T", "top", "A", "A"), ("B", "bottom", "E", "E"), ("L", "lateral", "A", "E")):
    for j in range(1, n + 1):
        name = "%s%d" % (fam, j)
        w = {"T1": 38, "L3": 42}.get(name, p["prism"][key]["free_length"])
        ties.append({"name": name, "ends": ["%s%d" % (e1, j), "%s%d" % (e2, j % n + 1)],
                     "k": p["prism"][key]["k"], "free_length": w})
f = {k: v for k, v in p.items() if k != "prism"}
f.update(struts=[{"length": 100}] * n, ties=ties, start={"q": q0})
json.dump(f, open(sys.argv[3], "w"), indent=1)
PY
cli solve "$TMP/e2fwd.json" --json </dev/null
expect 0 out "" "solve Example 2 with T1 = 38, L3 = 42 mm: exit 0"
python3 - problems/example2.json "$TMP/stdout" "$TMP/e2act.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
A = json.load(open(sys.argv[2]))["steps"][-1]["A"]
p["inverse"] = {"actuate": {"ties": ["T1", "L3"],
                            "targets": [{"strut": j + 1, "end": "top", "at": a} for j, a in enumerate(A)]}}
json.dump(p, open(sys.argv[3], "w"), indent=1)
PY
cli inverse "$TMP/e2act.json" --json --write-problem "$TMP/e2w.json" </dev/null
expect 0 out "" "actuate Example 2's tops by T1 and L3 (thesis format): exit 0 (reached)"
cp "$TMP/stdout" "$TMP/e2act.out"
check_le "actuate (thesis): T1, L3 back as 38, 42 mm, relative" \
    "$(python3 -c "
import json
d = json.load(open('$TMP/e2act.out'))['free_lengths']
print('%.3g' % max(abs(x['free_length'] / w - 1) for x, w in zip(d, (38, 42))))")" 1e-9
cli solve "$TMP/e2w.json" --json </dev/null
expect 0 out "" "solve the problem actuate wrote (thesis format): exit 0"
check_le "actuate (thesis) --write-problem then solve: the tops' largest distance from the wanted over the strut (100 mm)" \
    "$(python3 -c "
import json
A = json.load(open('$TMP/stdout'))['steps'][-1]['A']
T = [t['at'] for t in json.load(open('$TMP/e2act.json'))['inverse']['actuate']['targets']]
print('%.3g' % (max(abs(a - b) for u, v in zip(A, T) for a, b in zip(u, v)) / 100))")" 1e-9
# the four tops by T1 alone: not reachable (docs/statics.md: a least-squares
# point about 1 mm away), exit 1, said with the distance reached
python3 -c "
import json
d = json.load(open('$TMP/e2act.json'))
d['inverse']['actuate']['ties'] = ['T1']
json.dump(d, open('$TMP/e2act1.json', 'w'))"
cli inverse "$TMP/e2act1.json" </dev/null
expect 1 out "" "actuate Example 2's tops by T1 alone: exit 1 (not reached)"
check_grep "actuate by T1 alone (thesis): the report says so, with the distance" "^NOT reached after .* no nearer than " "$TMP/stdout"

# ----------------------------------------------------------- bad input
bad() { # RC PATTERN LABEL JSON-EDIT(python on d) COMMAND [SOURCE]
    python3 -c "
import json
d = json.load(open('${6:-tests/statics/prism_design.json}'))
$4
json.dump(d, open('$TMP/bad.json', 'w'))"
    cli "$5" "$TMP/bad.json" --csv "$TMP/badout" </dev/null
    expect "$1" empty "$2" "$3"
    check "$3: no file written" test ! -e "$TMP/badout-members.csv"
}
bad 3 "bad.json: prestress: the configuration has no self-stress state" \
    "design of a prism without tie L3 (s = 0): exit 3" "d['ties'].pop()" design
bad 3 "bad.json: struts\[0\]: wanted positions violate a strut length" \
    "design with strut 1 given 90 long between nodes 100 apart: exit 3" \
    "d['struts'][0]['length'] = 90" design
bad 3 "bad.json: prestress.level: expected a number > 0, got -1" \
    "design with a negative level: exit 3" "d['prestress'] = {'level': -1}" design
bad 3 'bad.json: prestress.tensions.X9: no tie is named "X9"' \
    "design matching a tie that does not exist: exit 3" "d['prestress'] = {'tensions': {'X9': 1}}" design
bad 3 "bad.json: prestress.state: state 2 does not exist (the configuration has 1 self-stress state)" \
    "design with state 2 of 1: exit 3" "d['prestress'] = {'level': 1, 'state': 2}" design
bad 3 "a tie would be compressed by this prestress (tie T1, " \
    "design matching a compressed tie: exit 3, the tie named" \
    "d['prestress'] = {'tensions': {'T1': -1}}" design
bad 3 "bad.json: formfind: missing" "formfind without densities: exit 3" "" formfind
bad 3 "bad.json: formfind.ties\[0\]: expected a number >= 0, got -1" \
    "formfind with a tie pushing: exit 3" "d['formfind'] = {'ties': [-1] + [1] * 8, 'struts': -1}" formfind
bad 3 "bad.json: inverse: missing: no allowed load" "inverse without \"inverse\": exit 3" "" inverse
bad 3 "bad.json: inverse.loads: no allowed load" "inverse with no allowed load: exit 3" \
    "d['inverse'] = {'loads': []}" inverse
bad 3 "bad.json: inverse.loads\[0\].node: node 9 does not exist (the structure has 6 nodes)" \
    "inverse with a load on node 9 of 6: exit 3" \
    "d['inverse'] = {'loads': [{'node': 9}]}" inverse
bad 3 "bad.json: inverse.loads\[0\].direction: a direction cannot be zero" \
    "inverse with a zero direction: exit 3" "d['inverse'] = {'loads': [{'node': 2, 'direction': [0, 0, 0]}]}" inverse
bad 3 "bad.json: struts\[1\]: wanted positions violate a strut length" \
    "inverse with strut 2 given 101 long (a wanted position off its sphere): exit 3" \
    "d['struts'][1]['length'] = 101; d['inverse'] = {'loads': [{'node': 2}]}" inverse
bad 3 'bad.json: inverse.actuate.ties\[1\]: no tie is named "X9"' \
    "actuate a tie that does not exist: exit 3" \
    "d['inverse'] = {'actuate': {'ties': ['T1', 'X9']}}" inverse
bad 3 "bad.json: inverse.actuate.ties\[0\]: tie 10 does not exist (the structure has 9 ties)" \
    "actuate tie 10 of 9: exit 3" "d['inverse'] = {'actuate': {'ties': [10]}}" inverse
bad 3 "bad.json: inverse.actuate.ties: no tie chosen" \
    "actuate with no tie chosen: exit 3" "d['inverse'] = {'actuate': {'ties': []}}" inverse
bad 3 "bad.json: inverse.actuate.ties\[1\]: tie T1 chosen twice" \
    "actuate with T1 chosen twice: exit 3" "d['inverse'] = {'actuate': {'ties': ['T1', 1]}}" inverse
bad 3 "bad.json: inverse.actuate.targets: a structure of nodes is wanted at its \"nodes\"" \
    "actuate a structure of nodes with targets: exit 3" \
    "d['inverse'] = {'actuate': {'ties': ['T1'], 'targets': []}}" inverse
bad 3 "bad.json: inverse: give \"loads\" .* or \"actuate\" .*, not both" \
    "inverse with loads and actuate: exit 3" \
    "d['inverse'] = {'actuate': {'ties': ['T1']}, 'loads': [{'node': 2}]}" inverse
bad 3 "bad.json: inverse.actuate: missing: \"targets\"" \
    "actuate of the thesis format without targets: exit 3" \
    "d['inverse'] = {'actuate': {'ties': ['T1']}}" inverse problems/example2.json
bad 3 "bad.json: inverse.actuate.targets\[0\].strut: strut 5 does not exist (the structure has 4 struts)" \
    "actuate a point of strut 5 of 4: exit 3" \
    "d['inverse'] = {'actuate': {'ties': ['T1'], 'targets': [{'strut': 5, 'at': [0, 0, 100]}]}}" inverse problems/example2.json
bad 3 "wanted positions violate a strut length" \
    "actuate a top 101 mm from its fixed base: exit 3" \
    "d['inverse'] = {'actuate': {'ties': ['T1'], 'targets': [{'strut': 1, 'at': [0, 0, 101]}]}}" inverse problems/example2.json
bad 3 "bad.json: inverse: the thesis format takes" \
    "inverse loads on the thesis format: exit 3" \
    "d['inverse'] = {'loads': [{'node': 2}]}" inverse problems/example2.json
cli analyse problems/example1.json </dev/null
expect 3 empty "analyse reads the node format" "analyse of a thesis-format file: exit 3"
cli design tests/statics/prism_design.json --bogus </dev/null
expect 2 empty "unknown option '--bogus'" "design --bogus: a usage error"
cli analyse tests/statics/prism_design.json --write-problem "$TMP/x.json" </dev/null
expect 2 empty "unknown option '--write-problem'" "analyse has no --write-problem: a usage error"
# solve reads the files with the statics keys (they are ignored there)
cli solve tests/statics/prism_formfind.json </dev/null
expect 0 out "" "solve reads a problem with \"formfind\": exit 0"
summary
