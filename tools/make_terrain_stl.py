#!/usr/bin/python3
"""Writes examples/05_terrain_stl/terrain.stl: a synthetic surveyed slope, as a user's STL
terrain would come (binary STL, metres). A 40° slope curving into a flat runout, with a shallow
valley across it whose axis bends (y shifts by 0.3 m over the runout), so the flow line is not
a straight line.

Usage: /usr/bin/python3 tools/make_terrain_stl.py [OUT]
"""
import math
import struct
import sys

out = sys.argv[1] if len(sys.argv) > 1 else "examples/05_terrain_stl/terrain.stl"
theta = math.radians(40.0)
dx, dy = 0.05, 0.05
xs = [-1.6 + dx * i for i in range(int(round(5.2 / dx)) + 1)]   # -1.6 .. 3.6
ys = [-0.6 + dy * j for j in range(int(round(1.2 / dy)) + 1)]   # -0.6 .. 0.6


def axis_y(x):
    """The valley's axis: straight on the slope, bending over the runout."""
    return 0.0 if x <= 0 else 0.3 * (1 - math.cos(math.pi * min(x, 3.0) / 3.0)) / 2


def z(x, y):
    ground = -x * math.tan(theta) if x < 0 else 0.0
    if -0.3 < x < 0.3:  # a smooth toe between the slope and the floor
        t = (x + 0.3) / 0.6
        ground = 0.3 * math.tan(theta) * (1 - t) ** 2  # C1 blend of slope and floor
    return ground + 3.0 * (y - axis_y(x)) ** 2


tris = []
for i in range(len(xs) - 1):
    for j in range(len(ys) - 1):
        p = [(xs[i], ys[j]), (xs[i + 1], ys[j]), (xs[i + 1], ys[j + 1]), (xs[i], ys[j + 1])]
        for tri in ((p[0], p[1], p[2]), (p[0], p[2], p[3])):
            tris.append([(a, b, z(a, b)) for a, b in tri])
with open(out, "wb") as f:
    f.write(b"talus synthetic terrain".ljust(80, b" "))
    f.write(struct.pack("<I", len(tris)))
    for v in tris:
        f.write(struct.pack("<12fH", 0, 0, 0, *v[0], *v[1], *v[2], 0))
print(f"wrote {out}: {len(tris)} triangles")
