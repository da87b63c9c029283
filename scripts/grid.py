#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""A tensegrity grid in the node format (docs/problem-format.md), on standard
output: N x N modules, each the 3-strut prism of Example 1 (Correa 2001,
Section 4.3: struts 100 mm, ties T k 0.5 free 35, B k 0.3 free 52, L k 1
free 80) at Yin's unloaded state (eqs. 3.11-3.25) with its three bases
pinned to the ground, at a spacing of 80 mm; each top node is tied to the
same top node of the neighbouring modules along x and y (three parallel
ties per pair of neighbours, so that a module's turn about its axis is
resisted, not driven, by their tension) of stiffness 0.2 and free length
0.98 of their start length (taut); 1 N down at every top, in 5 steps.
N = 8 (the default) gives 64 x 12 + 112 x 3 = 1104 members.

usage: scripts/grid.py [N] > grid.json"""
import json
import math
import sys

n = int(sys.argv[1]) if len(sys.argv) > 1 else 8
# Example 1's prism at Yin's state (tests/nodes/example1_nodes.json)
prism = [[33.05677759181935, 0, 0], [-19.781921963836496, 11.421097970909171, 84.12865356349184],
         [-16.528388795909667, 28.628009161767736, 0], [0, -22.84219594181834, 84.12865356349185],
         [-16.528388795909688, -28.628009161767725, 0], [19.7819219638365, 11.421097970909177, 84.12865356349185]]
ties = [(2, 4, 0.5, 35), (4, 6, 0.5, 35), (6, 2, 0.5, 35), (1, 3, 0.3, 52), (3, 5, 0.3, 52),
        (5, 1, 0.3, 52), (2, 3, 1, 80), (4, 5, 1, 80), (6, 1, 1, 80)]
nodes, struts, tl, supports, loads = [], [], [], [], []
for i in range(n):
    for j in range(n):
        o = len(nodes)
        nodes += [[p[0] + 80 * i, p[1] + 80 * j, p[2]] for p in prism]
        struts += [{"nodes": [o + 1, o + 2]}, {"nodes": [o + 3, o + 4]}, {"nodes": [o + 5, o + 6]}]
        tl += [{"nodes": [o + a, o + b], "k": k, "free_length": w} for a, b, k, w in ties]
        supports += [{"node": o + a, "fix": ["x", "y", "z"]} for a in (1, 3, 5)]
        loads += [{"node": o + a, "force": [0, 0, -1]} for a in (2, 4, 6)]
for i in range(n):
    for j in range(n):
        o = 6 * (n * i + j)
        for di, dj in ((1, 0), (0, 1)):
            if i + di < n and j + dj < n:
                p = 6 * (n * (i + di) + j + dj)
                for t in (2, 4, 6):
                    a, b = o + t, p + t
                    tl.append({"nodes": [a, b], "k": 0.2,
                               "free_length": 0.98 * math.dist(nodes[a - 1], nodes[b - 1])})
doc = {"source": "scripts/grid.py %d: a grid of Example 1's prism (Correa 2001, Section 4.3) at "
                 "Yin's unloaded state; the connecting ties and the loads are the script's" % n,
       "description": "A tensegrity grid of %d x %d prisms pinned to the ground and joined at their tops, "
                      "%d members, 1 N down at every top" % (n, n, len(struts) + len(tl)),
       "nodes": nodes, "struts": struts, "ties": tl, "supports": supports, "loads": loads,
       "steps": 5}
json.dump(doc, sys.stdout)
sys.stdout.write("\n")
