#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Decodes a PNG (8-bit RGB or RGBA, not interlaced, as Chromium's
--screenshot writes) with zlib alone and prints one line:

    WIDTH HEIGHT DISTINCT_COLOURS NON_BACKGROUND_PERCENT

where the background is the most common colour.  tests/render.sh uses it to
check that a screenshot is not blank.  Exit status 2 if the file is not a PNG
this script can read.

    python3 tests/png_stats.py FILE.png
"""
import struct
import sys
import zlib
from collections import Counter


def decode(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG file")
    pos, idat, header = 8, [], None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
        pos += 12 + length
    if header is None:
        raise ValueError("no IHDR chunk")
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in (2, 6) or interlace != 0:
        raise ValueError("unsupported PNG: depth %d, colour type %d, interlace %d"
                         % (depth, colour, interlace))
    bpp = 3 if colour == 2 else 4
    raw = zlib.decompress(b"".join(idat))
    stride = width * bpp
    rows, prev, i = [], bytearray(stride), 0
    for _ in range(height):
        kind = raw[i]
        line = bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if kind == 1:
                line[x] = (line[x] + a) & 255
            elif kind == 2:
                line[x] = (line[x] + b) & 255
            elif kind == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[x] = (line[x] + pred) & 255
            elif kind != 0:
                raise ValueError("bad filter type %d" % kind)
        rows.append(bytes(line))
        prev = line
    return width, height, bpp, rows


def main():
    if len(sys.argv) != 2:
        sys.stderr.write("usage: png_stats.py FILE.png\n")
        return 2
    try:
        width, height, bpp, rows = decode(sys.argv[1])
    except (OSError, ValueError, zlib.error, struct.error) as e:
        sys.stderr.write("png_stats.py: %s: %s\n" % (sys.argv[1], e))
        return 2
    counts = Counter()
    for row in rows:
        for x in range(0, len(row), bpp):
            counts[row[x:x + 3]] += 1
    total = width * height
    background = counts.most_common(1)[0][1] if counts else 0
    print("%d %d %d %.2f" % (width, height, len(counts),
                             100.0 * (total - background) / total if total else 0))
    return 0


if __name__ == "__main__":
    sys.exit(main())
