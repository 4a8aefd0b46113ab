"""A run's figures: the deposit, the camera's velocity and force fields, the front and the dead zone; runs compared."""
import csv
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.collections import PolyCollection
import numpy as np
from .common import DPI, RunFolder, columns, fail, draw_ground, cell_polygons, edges, save


def deposition(run, out, geo):
    """deposition.png of a RunFolder's deposition_profile.csv and deposition_map.csv."""
    prof, dmap = columns(run.profile), columns(run.map)
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 6.5), dpi=DPI, gridspec_kw={"height_ratios": [1, 1]})
    x = prof["x_m"]
    a.fill_between(x, 0, prof["max_height_m"], color="0.85", label="highest across the flume")
    a.plot(x, prof["mean_height_m"], color="C0", lw=1.8, label="mean across the flume")
    a.axhline(0, color="0.25", lw=1.2)
    a.axvline(0, color="0.6", lw=0.6, ls=":")
    summ = run.summary or {}
    if summ.get("runout_m") is not None:
        a.axvline(summ["runout_m"], color="C3", lw=1, ls="--", label=f"runout {summ['runout_m']:.3f} m")
    a.set_xlabel("x from the toe along the ground (m; the slope at x < 0)")
    a.set_ylabel("deposit height (m)")
    a.set_title("Final deposition, side view")
    a.legend(loc="upper right", fontsize=8)
    xs, ys = np.unique(dmap["x_m"]), np.unique(dmap["y_m"])
    grid = np.zeros((len(ys), len(xs)))
    ix = np.searchsorted(xs, dmap["x_m"])
    iy = np.searchsorted(ys, dmap["y_m"])
    grid[iy, ix] = dmap["layers"]
    pc = b.pcolormesh(edges(xs), edges(ys), grid, cmap="viridis", shading="flat")
    fig.colorbar(pc, ax=b, label="thickness (layers of the mean particle size)")
    b.axvline(0, color="w", lw=0.6, ls=":")
    b.set_aspect("equal")
    b.set_xlabel("x from the toe (m)")
    b.set_ylabel("y across (m)")
    b.set_title("Final deposition, plan view")
    fig.tight_layout()
    save(fig, out, "deposition.png")


def camera_frames(run):
    if run.camera is None or run.camera_setup is None:
        return None, None
    return run.camera_setup, columns(run.camera)


def frame_at(cols, t):
    times = np.unique(cols["t_s"])
    return times[np.argmin(np.abs(times - t))]


def field_panel(ax, cam, cols, t, key, geo, norm_, cmap, h_key):
    sel = cols["t_s"] == t
    if key.startswith("fn"):
        sel &= cols["contacts"] > 0
    else:
        sel &= cols["count"] > 0
    s0 = cam["s_min_m"] + cols["i_s"][sel] * cam["cell_m"]
    h0 = cam.get("h_min_m", 0.0) + cols[h_key][sel] * cam["cell_m"]
    polys = cell_polygons(s0, h0, cam["cell_m"], cam["slope_angle_deg"])
    pc = PolyCollection(polys, array=cols[key][sel], cmap=cmap, norm=norm_, edgecolors="none")
    ax.add_collection(pc)
    draw_ground(ax, geo)
    ax.set_aspect("equal")
    ax.set_title(f"t = {t:.3f} s after the release", fontsize=9)
    return pc


def frame_limits(ax, geo, cam):
    th = math.radians(geo["slope_angle_deg"])
    L = geo["slope_length_m"]
    ax.set_xlim(-L * math.cos(th) - 0.05, min(geo["floor_length_m"], 2.0) + 0.05)
    ax.set_ylim(-0.05, L * math.sin(th) + 0.2)


def velocity_frames(run, out, geo, times):
    cam, cols = camera_frames(run)
    if cam is None:
        return False
    if cam["view"] != "side":
        print("talus plot: the camera looked from above; the side-view frames are skipped", file=sys.stderr)
        return False
    ts = [frame_at(cols, t) for t in times]
    vmax = max(1e-9, max(cols["speed_mps"][cols["t_s"] == t].max(initial=0.0) for t in ts))
    norm_ = matplotlib.colors.Normalize(0.0, vmax)
    n = len(ts)
    ncol = 2 if n > 1 else 1
    nrow = math.ceil(n / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.2 * ncol, 3.4 * nrow), dpi=DPI, squeeze=False)
    for k, t in enumerate(ts):
        ax = axes[k // ncol][k % ncol]
        pc = field_panel(ax, cam, cols, t, "speed_mps", geo, norm_, "turbo", "i_h")
        frame_limits(ax, geo, cam)
        ax.set_xlabel("x (m)", fontsize=8)
        ax.set_ylabel("z (m)", fontsize=8)
    for k in range(n, nrow * ncol):
        axes[k // ncol][k % ncol].axis("off")
    fig.colorbar(pc, ax=axes, label="speed (m/s, mass-weighted per cell)", shrink=0.8)
    seen = {"wall": "through the side wall", "width": "averaged over the width"}.get(cam["depth"], "")
    fig.suptitle(f"Velocity field {seen}: {os.path.basename(os.path.abspath(run.path))}")
    save(fig, out, "velocity_frames.png")
    # Contact force beside velocity, at three of the times (Fig. 13-14).
    # The middle three of the times: the flow reaching and crossing the toe, where the paper looks.
    pick = [ts[len(ts) // 3], ts[len(ts) // 2], ts[(2 * len(ts)) // 3]] if len(ts) >= 3 else ts
    pick = list(dict.fromkeys(pick))
    forces = np.concatenate([cols["fn_mean_n"][(cols["t_s"] == t) & (cols["contacts"] > 0)] for t in pick])
    # A few impacts would set the scale alone: it ends at the 99th percentile (higher cells saturate).
    fmax = max(1e-9, float(np.percentile(forces, 99)) if forces.size else 1.0)
    fnorm = matplotlib.colors.Normalize(0.0, fmax)
    fig, axes = plt.subplots(len(pick), 2, figsize=(12.4, 3.4 * len(pick)), dpi=DPI, squeeze=False)
    for k, t in enumerate(pick):
        pf = field_panel(axes[k][0], cam, cols, t, "fn_mean_n", geo, fnorm, "magma_r", "i_h")
        pv = field_panel(axes[k][1], cam, cols, t, "speed_mps", geo, norm_, "turbo", "i_h")
        for ax in axes[k]:
            frame_limits(ax, geo, cam)
    fig.colorbar(pf, ax=axes[:, 0], label="mean normal contact force per cell (N; scale to the 99th percentile)",
                 shrink=0.8, extend="max")
    fig.colorbar(pv, ax=axes[:, 1], label="speed (m/s)", shrink=0.8)
    fig.suptitle(f"Contact force (left) and flow velocity (right): {os.path.basename(os.path.abspath(run.path))}")
    save(fig, out, "forces_velocity.png")
    return True


def front_and_dead_zone(run, out):
    fr = columns(run.front)
    if fr is None:
        return
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 6), dpi=DPI, sharex=True)
    a.plot(fr["t_s"], fr["farthest_s_m"], label="farthest particle", color="C1")
    a.plot(fr["t_s"], fr["mass_front_s_m"], label="front of the continuous mass", color="C0")
    a.axhline(0, color="0.6", lw=0.6, ls=":")
    a.set_ylabel("s along the ground from the toe (m)")
    a.legend(fontsize=8)
    a.set_title("Flow front")
    sp = fr["front_speed_mps"]
    k = max(1, len(sp) // 100)  # a running mean over ~1 % of the frames: the raw difference is noisy
    smooth = np.convolve(np.nan_to_num(sp), np.ones(k) / k, mode="same")
    b.plot(fr["t_s"], smooth, color="C0")
    b.set_ylabel("front speed (m/s)")
    b.set_xlabel("t after the release (s)")
    fig.tight_layout()
    save(fig, out, "front.png")
    d = columns(run.dead_zone)
    if d is None:
        return
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 6), dpi=DPI, sharex=True)
    a.plot(d["t_s"], d["mass_kg"], color="C3")
    onset = (run.summary or {}).get("dead_zone_onset_s")
    if onset is not None:
        a.axvline(onset, color="C3", ls="--", lw=0.8, label=f"onset {onset:.3f} s")
        a.legend(fontsize=8)
    a.set_ylabel("dead-zone mass (kg)")
    a.set_title("Dead zone near the toe")
    w = columns(run.wall_loads)
    if w is not None:
        for name in dict.fromkeys(w["surface"]):
            sel = w["surface"] == name
            if np.nanmax(np.abs(w["normal_n"][sel]), initial=0.0) > 0:
                b.plot(w["t_s"][sel], w["normal_n"][sel], label=name, lw=1)
        b.set_ylabel("normal load on the surface (N)")
        b.legend(fontsize=8)
    b.set_xlabel("t after the release (s)")
    fig.tight_layout()
    save(fig, out, "dead_zone.png")


def compare(dirs, measured, out):
    fig, ax = plt.subplots(figsize=(9, 4), dpi=DPI)
    for d in dirs:
        p = columns(RunFolder(d).profile)
        ax.plot(p["x_m"], p["mean_height_m"], lw=1.5, label=os.path.basename(os.path.abspath(d)))
    for m in measured:
        path, _, label = m.partition(":")
        rows = [r for r in csv.reader(open(path)) if r and not r[0].startswith("#")]
        try:
            xy = np.array([[float(r[0]), float(r[1])] for r in rows if r[0].strip() not in ("x", "x_m")])
        except (ValueError, IndexError):
            fail(f"{path}: a measured profile is two columns, x and height in metres")
        ax.plot(xy[:, 0], xy[:, 1], "k--", lw=1.2, label=label or os.path.basename(path))
    ax.axhline(0, color="0.25", lw=1.2)
    ax.axvline(0, color="0.6", lw=0.6, ls=":")
    ax.set_xlabel("x from the toe along the ground (m)")
    ax.set_ylabel("deposit height, mean across (m)")
    ax.set_title("Final deposition profiles")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, out, "compare.png")
