#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Plot of scripts/bench_pareto.c's CSV (docs/benchmarks.md): one log-log
panel per problem, the error of the final state (rel_distance, clamped at
FLOOR) across, the median in-process time up, one colour and marker per
backend (filled with the Newton polish, hollow without), and a line through
each backend's Pareto front (no faster setting is more accurate).  Points
that reached a different equilibrium, stopped or were refused are left out
and counted under the panel.  With --table, prints the fronts as Markdown.

Usage: pareto_svg.py PARETO.csv OUT.svg [--table]   (standard library only)"""
import csv
import math
import sys

FLOOR = 1e-17  # rel_distance 0 (the reference itself) is drawn here
STYLE = {  # backend: (colour, marker)
    "newton": ("#000000", "circle"),
    "slsqp": ("#1f77b4", "square"),
    "mma": ("#ff7f0e", "triangle"),
    "ccsaq": ("#2ca02c", "diamond"),
    "lbfgs": ("#9467bd", "down"),
    "ipopt": ("#d62728", "cross"),
}
PW, PH, ML, MR, MT, MB = 330, 250, 60, 12, 28, 58  # panel size and margins
COLS = 3
THRESHOLDS = (1e-4, 1e-8, 1e-12)


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r["ms"] = float(r["median_ms"])
        d = float(r["rel_distance"])
        r["err"] = max(d, FLOOR) if math.isfinite(d) else float("nan")
    return rows


def series_key(r):
    return (r["backend"], r["polish"])


def front(points):
    """The Pareto front of (time, error) points, fastest first."""
    best, out = math.inf, []
    for p in sorted(points, key=lambda p: (p["ms"], p["err"])):
        if p["err"] < best:
            best = p["err"]
            out.append(p)
    return out


def marker(shape, x, y, colour, filled):
    fill = colour if filled else "none"
    a = 'fill="%s" stroke="%s" stroke-width="1.2"' % (fill, colour)
    if shape == "circle":
        return '<circle cx="%.1f" cy="%.1f" r="3.5" %s/>' % (x, y, a)
    if shape == "square":
        return '<rect x="%.1f" y="%.1f" width="7" height="7" %s/>' % (x - 3.5, y - 3.5, a)
    if shape == "cross":
        return ('<path d="M%.1f %.1fl7 7m0 -7l-7 7" stroke="%s" stroke-width="%s" fill="none"/>'
                % (x - 3.5, y - 3.5, colour, 2 if filled else 1))
    pts = {
        "triangle": [(0, -4.5), (4, 3), (-4, 3)],
        "down": [(0, 4.5), (4, -3), (-4, -3)],
        "diamond": [(0, -4.5), (4, 0), (0, 4.5), (-4, 0)],
    }[shape]
    return '<polygon points="%s" %s/>' % (" ".join("%.1f,%.1f" % (x + u, y + v) for u, v in pts), a)


def decades(lo, hi):
    return range(int(math.floor(math.log10(lo))), int(math.ceil(math.log10(hi))) + 1)


def panel(out, rows, name, ox, oy):
    same = [r for r in rows if r["equilibrium"] == "same"]
    left = len(rows) - len(same)
    if not same:
        return
    ex = [math.log10(r["err"]) for r in same]
    ey = [math.log10(r["ms"]) for r in same]
    x0, x1 = math.floor(min(ex)), math.ceil(max(ex))
    y0, y1 = math.floor(min(ey)), math.ceil(max(ey))
    x1, y1 = max(x1, x0 + 1), max(y1, y0 + 1)
    w, h = PW - ML - MR, PH - MT - MB

    def X(e):
        return ox + ML + (math.log10(e) - x0) / (x1 - x0) * w

    def Y(t):
        return oy + MT + h - (math.log10(t) - y0) / (y1 - y0) * h

    out.append('<rect x="%d" y="%d" width="%d" height="%d" fill="none" stroke="#888"/>'
               % (ox + ML, oy + MT, w, h))
    step = 2 if x1 - x0 > 8 else 1
    for k in range(x0, x1 + 1, step):
        x = ox + ML + (k - x0) / (x1 - x0) * w
        out.append('<line x1="%.1f" y1="%d" x2="%.1f" y2="%d" stroke="#ddd"/>' % (x, oy + MT, x, oy + MT + h))
        out.append('<text x="%.1f" y="%d" font-size="10" text-anchor="middle">1e%d</text>' % (x, oy + MT + h + 13, k))
    for k in range(y0, y1 + 1):
        y = oy + MT + h - (k - y0) / (y1 - y0) * h
        out.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#ddd"/>' % (ox + ML, y, ox + ML + w, y))
        out.append('<text x="%d" y="%.1f" font-size="10" text-anchor="end">%g</text>' % (ox + ML - 4, y + 3, 10.0 ** k))
    out.append('<text x="%d" y="%d" font-size="13" font-weight="bold">%s</text>' % (ox + ML, oy + MT - 8, name))
    out.append('<text x="%.1f" y="%d" font-size="10" text-anchor="middle">error: largest coordinate '
               'difference / longest strut</text>' % (ox + ML + w / 2, oy + MT + h + 27))
    if left:
        out.append('<text x="%.1f" y="%d" font-size="10" text-anchor="middle" fill="#a00">%d settings '
                   'left out: different equilibrium or stopped</text>' % (ox + ML + w / 2, oy + MT + h + 41, left))
    out.append('<text transform="translate(%d %.1f) rotate(-90)" font-size="10" text-anchor="middle">'
               'median time (ms)</text>' % (ox + 14, oy + MT + h / 2))
    keys = sorted({series_key(r) for r in same}, key=lambda k: (list(STYLE).index(k[0]), k[1]))
    for key in keys:
        pts = [r for r in same if series_key(r) == key]
        colour, shape = STYLE.get(key[0], ("#555", "circle"))
        filled = key[0] == "newton" or key[1] == "1"
        fr = front(pts)
        out.append('<polyline points="%s" fill="none" stroke="%s" stroke-width="1.3"%s/>'
                   % (" ".join("%.1f,%.1f" % (X(p["err"]), Y(p["ms"])) for p in fr), colour,
                      "" if filled else ' stroke-dasharray="4 3"'))
        for p in pts:
            out.append(marker(shape, X(p["err"]), Y(p["ms"]), colour, filled))


def svg(rows, path):
    problems = list(dict.fromkeys(r["problem"] for r in rows))
    nrow = (len(problems) + COLS - 1) // COLS
    legend_h = 40
    W, H = COLS * PW, nrow * PH + legend_h
    out = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" viewBox="0 0 %d %d" '
           'font-family="sans-serif">' % (W, H, W, H),
           '<rect width="100%" height="100%" fill="white"/>']
    for i, name in enumerate(problems):
        panel(out, [r for r in rows if r["problem"] == name], name, (i % COLS) * PW, (i // COLS) * PH)
    y = nrow * PH + 14
    x = 10
    for b, (colour, shape) in STYLE.items():
        out.append(marker(shape, x + 4, y - 4, colour, True))
        out.append('<text x="%d" y="%d" font-size="11">%s</text>' % (x + 12, y, b))
        x += 80
    out.append('<text x="10" y="%d" font-size="11">filled, solid front: with the Newton polish '
               '(Newton itself); hollow, dashed front: minimiser without the polish. Each point is '
               'one tolerance of 1e-2 ... 1e-14.</text>' % (y + 18))
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def table(rows):
    """Per problem and backend: the fastest median time (ms) at which the
    error is at most each threshold, and the smallest error reached."""
    print("| problem | backend | polish | " + " | ".join("err <= %.0e" % t for t in THRESHOLDS)
          + " | smallest error (ms) | left out |")
    print("| --- | --- | --- |" + " --- |" * (len(THRESHOLDS) + 2))
    for name in dict.fromkeys(r["problem"] for r in rows):
        pr = [r for r in rows if r["problem"] == name]
        for key in dict.fromkeys(series_key(r) for r in pr):
            pts = [r for r in pr if series_key(r) == key]
            same = [r for r in pts if r["equilibrium"] == "same"]
            cells = []
            for t in THRESHOLDS:
                ok = [r["ms"] for r in same if r["err"] <= t]
                cells.append("%.3g" % min(ok) if ok else "-")
            if same:
                b = min(same, key=lambda r: (r["err"], r["ms"]))
                best = "%.1e (%.3g)" % (b["err"], b["ms"])
            else:
                best = "-"
            gone = {}
            for r in pts:
                if r["equilibrium"] != "same":
                    gone[r["equilibrium"]] = gone.get(r["equilibrium"], 0) + 1
            print("| %s | %s | %s | %s | %s | %s |" % (
                name, key[0], "-" if key[0] == "newton" else ("on" if key[1] == "1" else "off"),
                " | ".join(cells), best, ", ".join("%d %s" % (v, k) for k, v in gone.items()) or "-"))


def main():
    if len(sys.argv) < 3:
        sys.stderr.write("usage: pareto_svg.py PARETO.csv OUT.svg [--table]\n")
        return 2
    rows = read(sys.argv[1])
    svg(rows, sys.argv[2])
    if "--table" in sys.argv[3:]:
        table(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
