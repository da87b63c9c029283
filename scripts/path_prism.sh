#!/bin/sh
# SPDX-License-Identifier: MIT
# Writes the problem of the path's scaling benchmark (docs/path.md, "Large
# structures") on standard output: Example 1's prism with N struts, its
# rings scaled as in scripts/bench_scale.c (free lengths times
# sin(pi/N)/sin(pi/3), stiffnesses divided by that, so that Yin's unloaded
# prism exists at every N), TOTAL newtons down shared among the tops (default
# 40: past the fold of this family, which `tensegrity path` then locates),
# bases free on the floor.  Usage: path_prism.sh N [TOTAL [CONTACT_RADIUS]]
n=${1:?usage: path_prism.sh N [TOTAL [CONTACT_RADIUS]]}
total=${2:-40}
radius=${3:-0}
awk -v n="$n" -v total="$total" -v radius="$radius" 'BEGIN {
    pi = atan2(0, -1); s = sin(pi / 3) / sin(pi / n)
    printf "{\n  \"source\": \"scripts/path_prism.sh %d %s\",\n", n, total
    printf "  \"prism\": {\n    \"n\": %d,\n    \"strut_length\": 100,\n", n
    printf "    \"top\": { \"k\": %.17g, \"free_length\": %.17g },\n", 0.5 * s, 35 / s
    printf "    \"bottom\": { \"k\": %.17g, \"free_length\": %.17g },\n", 0.3 * s, 52 / s
    printf "    \"lateral\": { \"k\": 1, \"free_length\": 80 }\n  },\n"
    printf "  \"loads\": [ { \"strut\": \"all\", \"force\": [0, 0, %.17g], \"at\": 100 } ],\n", -total / n
    printf "  \"solver\": { \"ftol\": 1e-9, \"contact_radius\": %s },\n", radius
    printf "  \"steps\": 10,\n  \"start\": \"unloaded\"\n}\n"
}'
