#!/usr/bin/env python3
"""Writes the sample shapes into examples/shapes/: for each, a plan request (polygon in mm) and a
grayscale PNG of the filled outline (a dark object on a light background, PX_PER_MM pixels per mm).

Python 3 standard library only (PNG written with zlib + struct). Re-run after changing a shape:
    python3 examples/make_examples.py
"""

import json
import math
import struct
import zlib
from pathlib import Path

PX_PER_MM = 4          # the PNGs' scale: plan them with --pixels-per-mm 4 (or ?pixels_per_mm=4)
MARGIN_MM = 10         # background border around the object
STEP_DEG = 5           # the requests' search step: a quick sweep


def disc(d=60, n=64):
    return [[d / 2 * math.cos(2 * math.pi * k / n), d / 2 * math.sin(2 * math.pi * k / n)] for k in range(n)]


def half_disc(d=70, n=32):
    return [[d / 2 * math.cos(math.pi * k / n), d / 2 * math.sin(math.pi * k / n)] for k in range(n + 1)]


def ellipse(a=80, b=50, n=64):
    return [[a / 2 * math.cos(2 * math.pi * k / n), b / 2 * math.sin(2 * math.pi * k / n)] for k in range(n)]


SHAPES = {
    "disc": disc(),
    "half_disc": half_disc(),
    "rectangle": [[0, 0], [70, 0], [70, 50], [0, 50]],
    "ellipse": ellipse(),
    "triangle": [[0, 0], [70, 0], [35, 55]],
    "l_shape": [[0, 0], [60, 0], [60, 25], [25, 25], [25, 60], [0, 60]],
}


def inside(poly, x, y):
    """Even-odd rule."""
    c = False
    for i in range(len(poly)):
        (x1, y1), (x2, y2) = poly[i], poly[i - 1]
        if (y1 > y) != (y2 > y) and x < (x2 - x1) * (y - y1) / (y2 - y1) + x1:
            c = not c
    return c


def png_gray(width, height, rows):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def picture(poly):
    xs, ys = [p[0] for p in poly], [p[1] for p in poly]
    x0, y0 = min(xs) - MARGIN_MM, min(ys) - MARGIN_MM
    w = int(math.ceil((max(xs) - min(xs) + 2 * MARGIN_MM) * PX_PER_MM))
    h = int(math.ceil((max(ys) - min(ys) + 2 * MARGIN_MM) * PX_PER_MM))
    rows = []
    for j in range(h):
        y = y0 + (j + 0.5) / PX_PER_MM
        rows.append([30 if inside(poly, x0 + (i + 0.5) / PX_PER_MM, y) else 230 for i in range(w)])
    return png_gray(w, h, rows)


def main():
    out = Path(__file__).resolve().parent / "shapes"
    out.mkdir(exist_ok=True)
    for name, poly in SHAPES.items():
        poly = [[round(x, 3), round(y, 3)] for x, y in poly]
        request = {"object": {"polygon": poly}, "search": {"from_deg": 0, "to_deg": 359, "step_deg": STEP_DEG}}
        (out / f"{name}.json").write_text(json.dumps(request) + "\n")
        (out / f"{name}.png").write_bytes(picture(poly))
        print(out / f"{name}.json", out / f"{name}.png")


if __name__ == "__main__":
    main()
