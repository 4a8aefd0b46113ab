"""What every figure needs: tables, the run folder's manifest, the flume's geometry as the run built it, the ground drawn, an atomic save."""
import csv
import json
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

DPI = 110


def read_manifest(run):
    """The run folder's manifest.json (run/run_folder.hpp), or None for a folder of an older talus."""
    p = os.path.join(run, "manifest.json")
    return json.load(open(p)) if os.path.exists(p) else None


def fail(msg):
    sys.exit(f"talus plot: {msg}")


def read_table(path, comment="#"):
    """A CSV with a header row as a dict of numpy columns (text columns kept as strings)."""
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith(comment))]
    if not rows:
        fail(f"{path}: empty")
    head, body = rows[0], rows[1:]
    cols = {}
    for k, name in enumerate(head):
        vals = [r[k] if k < len(r) else "" for r in body]
        try:
            cols[name] = np.array([float(v) if v != "" else math.nan for v in vals])
        except ValueError:
            cols[name] = np.array(vals)
    return cols


def flume_geometry(run):
    """Slope angle, slope length and floor length: from the run folder's manifest.json (the
    flume as the run built it); for a folder of an older talus, from camera.json or scenario.toml."""
    man = read_manifest(run)
    if man:
        f = man.get("flume")
        if f:
            return {k: float(f[k]) for k in ("slope_angle_deg", "slope_length_m", "floor_length_m")}
    geo = {"slope_angle_deg": 45.0, "slope_length_m": 2.0, "floor_length_m": 3.0}
    cam = os.path.join(run, "camera.json")
    if os.path.exists(cam):
        j = json.load(open(cam))
        geo.update(slope_angle_deg=j["slope_angle_deg"], slope_length_m=-j["s_min_m"], floor_length_m=j["s_max_m"])
        return geo
    section = ""
    for line in open(os.path.join(run, "scenario.toml")):
        line = line.split("#")[0].strip()
        if line.startswith("["):
            section = line.strip("[]")
        elif section == "flume" and "=" in line:
            k, v = (s.strip() for s in line.split("=", 1))
            if k in geo:
                geo[k] = float(v)
    return geo


def to_xz(s, h, theta_deg):
    """Flume coordinates (s along the ground from the toe, h normal to it) to x, z."""
    th = math.radians(theta_deg)
    s, h = np.asarray(s, float), np.asarray(h, float)
    on_slope = s < 0
    x = np.where(on_slope, s * math.cos(th) + h * math.sin(th), s)
    z = np.where(on_slope, -s * math.sin(th) + h * math.cos(th), h)
    return x, z


def draw_ground(ax, geo):
    th = math.radians(geo["slope_angle_deg"])
    L, F = geo["slope_length_m"], geo["floor_length_m"]
    ax.plot([-L * math.cos(th), 0.0, F], [L * math.sin(th), 0.0, 0.0], color="0.25", lw=1.5)
    ax.axvline(0.0, color="0.6", lw=0.6, ls=":")


def cell_polygons(s0, h0, cell, theta_deg):
    """Each cell (lower corner s0, h0) as its four corners in x, z."""
    corners = [(0, 0), (1, 0), (1, 1), (0, 1)]
    xs, zs = [], []
    for ds, dh in corners:
        x, z = to_xz(s0 + ds * cell, h0 + dh * cell, theta_deg)
        xs.append(x)
        zs.append(z)
    return np.stack([np.stack(xs, axis=1), np.stack(zs, axis=1)], axis=2)


def edges(c):
    if len(c) == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5])
    d = np.diff(c)
    return np.concatenate([[c[0] - d[0] / 2], c[:-1] + d / 2, [c[-1] + d[-1] / 2]])


def load_summary(run):
    p = os.path.join(run, "summary.json")
    return json.load(open(p)) if os.path.exists(p) else {}


def save(fig, out, name):
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, name)
    fig.savefig(path + ".tmp.png")
    os.replace(path + ".tmp.png", path)  # never a half-written PNG
    plt.close(fig)
    print(path)
