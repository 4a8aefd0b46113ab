"""What every figure needs: the folders read (through folders.py, the Python module's reader), the flume's geometry as the run built it, the ground drawn, an atomic save."""
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from .folders import RunFolder, StudyFolder, read_csv  # noqa: F401 (the module's own reader)

DPI = 110


def fail(msg):
    sys.exit(f"talus plot: {msg}")


def columns(table):
    """A DataFrame as a dict of numpy columns (what the figures index), or None."""
    return None if table is None else {c: table[c].to_numpy() for c in table.columns}


def read_table(path):
    """A CSV (not of a run folder: a calibration's) as a dict of numpy columns."""
    t = read_csv(path)
    if t.columns.empty:
        fail(f"{path}: empty")
    return columns(t)


def flume_geometry(run):
    """Slope angle, slope length and floor length of a RunFolder: from its manifest.json (the
    flume as the run built it); for a folder of an older talus, from camera.json or scenario.toml."""
    f = run.manifest.get("flume")
    if f:
        return {k: float(f[k]) for k in ("slope_angle_deg", "slope_length_m", "floor_length_m")}
    geo = {"slope_angle_deg": 45.0, "slope_length_m": 2.0, "floor_length_m": 3.0}
    if run.camera_setup:
        j = run.camera_setup
        geo.update(slope_angle_deg=j["slope_angle_deg"], slope_length_m=-j["s_min_m"], floor_length_m=j["s_max_m"])
        return geo
    section = ""
    for line in open(os.path.join(run.path, "scenario.toml")):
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


def save(fig, out, name):
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, name)
    fig.savefig(path + ".tmp.png")
    os.replace(path + ".tmp.png", path)  # never a half-written PNG
    plt.close(fig)
    print(path)
