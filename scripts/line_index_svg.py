#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Plot of scripts/line_index.c's CSV (docs/statics.md, A stability index
from the tie lines): one panel per problem, against the load factor, each
series over its largest value along the path (the platform index's
normalisation by its best in the workspace, here the states of the path):
  - the least eigenvalue of the Hessian in the metric of the motions (path
    points; over its largest |value|; black),
  - the ties' index sigma_min (blue; tsg_solve's states as circles),
  - the ties' geometric-mean index det_root (green),
  - the legs' determinant, struts and lateral ties as a platform (orange),
and the path's events as dashed vertical lines.

Usage: line_index_svg.py LINE_INDEX.csv OUT.svg   (standard library only)"""
import csv
import math
import sys

SERIES = [  # column, colour, label, dashed
    ("min_eig", "#000000", "least eigenvalue of the Hessian (metric of the motions)", False),
    ("ties_smin", "#1f77b4", "ties' index: sigma_min", False),
    ("ties_root", "#2ca02c", "ties' index: geometric mean of the singular values", True),
    ("legs_det", "#ff7f0e", "platform index: struts and lateral ties (product of 6 singular values)", True),
]
EVENT_COLOUR = {"bifurcation": "#d62728", "fold": "#9467bd", "slack": "#8c564b",
                "strut contact": "#7f7f7f", "tie contact": "#7f7f7f"}
TITLES = {"example1": "Example 1 (free bases, 10 N down at each top)",
          "example2": "Example 2 (fixed bases, joint moments)",
          "example3": "Example 3 (fixed bases, turning forces)",
          "cable_slack": "cable_slack.json (cables, pinned, 20 N sideways)"}
PW, PH, ML, MR, MT, MB = 470, 280, 46, 14, 30, 36
COLS = 2


def read(path):
    points, events = [], []
    with open(path, newline="") as f:
        for r in csv.reader(f):
            if not r or r[0] == "problem":
                continue
            if r[1] == "event":
                events.append({"problem": r[0], "load_factor": float(r[2]), "kind": r[3]})
                continue
            keys = ["problem", "source", "load_factor", "ties_smin", "ties_root", "legs_det",
                    "min_eig", "neg", "lines"]
            d = dict(zip(keys, r))
            for k in keys[2:]:
                d[k] = float(d[k]) if d[k] not in ("", None) else float("nan")
            points.append(d)
    return points, events


def panel(out, pts, evs, name, ox, oy):
    path = [p for p in pts if p["source"] == "path"]
    solve = [p for p in pts if p["source"] == "solve"]
    w, h = PW - ML - MR, PH - MT - MB
    x1 = max(p["load_factor"] for p in pts)
    x1 = max(x1, max((e["load_factor"] for e in evs), default=0))
    scale = {}
    for col, _, _, _ in SERIES:
        vals = [abs(p[col]) for p in path if math.isfinite(p[col])]
        scale[col] = max(vals) if vals and max(vals) > 0 else 1
    lo = min([p["min_eig"] / scale["min_eig"] for p in path if math.isfinite(p["min_eig"])] + [0])
    y0, y1 = min(-0.1, math.floor(lo * 5) / 5), 1.05

    def X(v):
        return ox + ML + v / x1 * w

    def Y(v):
        return oy + MT + h - (v - y0) / (y1 - y0) * h

    out.append('<rect x="%d" y="%d" width="%d" height="%d" fill="none" stroke="#888"/>'
               % (ox + ML, oy + MT, w, h))
    k = 0.0
    while k <= x1 + 1e-9:
        out.append('<line x1="%.1f" y1="%d" x2="%.1f" y2="%d" stroke="#eee"/>'
                   % (X(k), oy + MT, X(k), oy + MT + h))
        out.append('<text x="%.1f" y="%d" font-size="10" text-anchor="middle">%g</text>'
                   % (X(k), oy + MT + h + 12, round(k, 2)))
        k += 0.1 if x1 <= 1.1 else 0.25
    v = math.ceil(y0 * 5) / 5
    while v <= y1:
        out.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="%s"/>'
                   % (ox + ML, Y(v), ox + ML + w, Y(v), "#bbb" if abs(v) < 1e-9 else "#eee"))
        out.append('<text x="%d" y="%.1f" font-size="10" text-anchor="end">%.1f</text>'
                   % (ox + ML - 4, Y(v) + 3, v))
        v += 0.2
    out.append('<text x="%d" y="%d" font-size="12" font-weight="bold">%s</text>'
               % (ox + ML, oy + MT - 10, TITLES.get(name, name)))
    out.append('<text x="%.1f" y="%d" font-size="10" text-anchor="middle">load factor</text>'
               % (ox + ML + w / 2, oy + MT + h + 26))
    seen, last_x, side = set(), -1e9, 0
    for e in sorted(evs, key=lambda e: e["load_factor"]):
        key = (e["kind"], round(e["load_factor"], 6))
        if key in seen:
            continue
        seen.add(key)
        c = EVENT_COLOUR.get(e["kind"], "#555")
        x = X(e["load_factor"])
        side = 1 - side if x - last_x < 12 else 0  # labels of close events top and bottom
        last_x = x
        out.append('<line x1="%.1f" y1="%d" x2="%.1f" y2="%d" stroke="%s" stroke-dasharray="3 3"/>'
                   % (x, oy + MT, x, oy + MT + h, c))
        if side == 0:
            out.append('<text transform="translate(%.1f %d) rotate(-90)" font-size="9" fill="%s" '
                       'text-anchor="end">%s %.5g</text>' % (x - 2, oy + MT + 4, c, e["kind"], e["load_factor"]))
        else:
            out.append('<text transform="translate(%.1f %d) rotate(-90)" font-size="9" fill="%s" '
                       'text-anchor="start">%s %.5g</text>' % (x + 9, oy + MT + h - 4, c, e["kind"], e["load_factor"]))
    for col, colour, _, dashed in SERIES:
        seg = [p for p in path if math.isfinite(p[col])]
        if seg:
            out.append('<polyline points="%s" fill="none" stroke="%s" stroke-width="1.4"%s/>'
                       % (" ".join("%.1f,%.1f" % (X(p["load_factor"]), Y(p[col] / scale[col]))
                                   for p in seg), colour, ' stroke-dasharray="5 3"' if dashed else ""))
    for p in solve:
        if math.isfinite(p["ties_smin"]):
            out.append('<circle cx="%.1f" cy="%.1f" r="2.8" fill="none" stroke="#1f77b4"/>'
                       % (X(p["load_factor"]), Y(p["ties_smin"] / scale["ties_smin"])))


def svg(points, events, path):
    problems = list(dict.fromkeys(p["problem"] for p in points))
    nrow = (len(problems) + COLS - 1) // COLS
    legend_h = 70
    W, H = COLS * PW, nrow * PH + legend_h
    out = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" viewBox="0 0 %d %d" '
           'font-family="sans-serif">' % (W, H, W, H),
           '<rect width="100%" height="100%" fill="white"/>']
    for i, name in enumerate(problems):
        panel(out, [p for p in points if p["problem"] == name],
              [e for e in events if e["problem"] == name], name, (i % COLS) * PW, (i // COLS) * PH)
    y = nrow * PH + 12
    for i, (col, colour, label, dashed) in enumerate(SERIES):
        x = 10 + (i % 2) * 470
        yy = y + (i // 2) * 16
        out.append('<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="%s" stroke-width="1.6"%s/>'
                   % (x, yy - 4, x + 22, yy - 4, colour, ' stroke-dasharray="5 3"' if dashed else ""))
        out.append('<text x="%d" y="%d" font-size="11">%s</text>' % (x + 28, yy, label))
    out.append('<text x="10" y="%d" font-size="11">Each series over its largest |value| along the '
               'path; circles: the ties\' sigma_min at tsg_solve\'s states; dashed verticals: the '
               'path\'s events.</text>' % (y + 40))
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def main():
    if len(sys.argv) != 3:
        sys.stderr.write("usage: line_index_svg.py LINE_INDEX.csv OUT.svg\n")
        return 2
    points, events = read(sys.argv[1])
    svg(points, events, sys.argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main())
