#!/usr/bin/python3
"""`talus plot`: figures of a run's folder as PNG, like the paper's (docs/analysis.md, "Figures").

  talus plot RUN_DIR [--out DIR] [--times 0.2,0.4,...]
      deposition.png       the final deposit: side view (height along the flume) and plan view
      velocity_frames.png  the camera's speed field at the given times after the release
      forces_velocity.png  contact normal force beside speed, at three of those times
      front.png            front position and speed against time
      dead_zone.png        the dead zone's mass against time, and the load on each surface
  talus plot --compare DIR [DIR ...] [--measured CSV[:LABEL] ...] [--out DIR]
      compare.png          the runs' deposition profiles overlaid, with measured ones (CSV x, height)
  talus plot STUDY_DIR (the --out of `talus study`)
      sweep_N.png          per [[sweep]]: the deposition profiles of each value (mean over seeds,
                           measured dashed) and the runout against the value, the seeds' spread
                           as error bars (the paper's Fig. 9)
      matrix_profiles.png  per case of the [matrix]: every seed's profile, their mean, measured
                           (the paper's Fig. 10); matrix_runout.png: runout per case, mean ± sd
      summary.md           the table of summary.csv (mean ± sd, error measures, ranks)
  talus plot CALIBRATE_DIR (the --out of `talus calibrate`)
      rebound.png          rebound against restitution, each posture and the median
      tilt.png             median tan(onset) against friction, and the onset angles

Axes are the flume's: x from the toe along the floor (the slope at x < 0), z up, in metres;
the slope and the floor are drawn. One colour scale per figure.
"""
import argparse
import csv
import json
import math
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection
    import numpy as np
except ImportError as e:  # the message a user needs, not a traceback
    sys.exit(f"talus plot: needs Debian's python3-matplotlib and python3-numpy for /usr/bin/python3 "
             f"(apt install python3-matplotlib): {e}")

DPI = 110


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
    man = os.path.join(run, "manifest.json")
    if os.path.exists(man):
        f = json.load(open(man)).get("flume")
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


def deposition(run, out, geo):
    prof = read_table(os.path.join(run, "deposition_profile.csv"))
    dmap = read_table(os.path.join(run, "deposition_map.csv"))
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 6.5), dpi=DPI, gridspec_kw={"height_ratios": [1, 1]})
    x = prof["x_m"]
    a.fill_between(x, 0, prof["max_height_m"], color="0.85", label="highest across the flume")
    a.plot(x, prof["mean_height_m"], color="C0", lw=1.8, label="mean across the flume")
    a.axhline(0, color="0.25", lw=1.2)
    a.axvline(0, color="0.6", lw=0.6, ls=":")
    summ = load_summary(run)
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


def edges(c):
    if len(c) == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5])
    d = np.diff(c)
    return np.concatenate([[c[0] - d[0] / 2], c[:-1] + d / 2, [c[-1] + d[-1] / 2]])


def load_summary(run):
    p = os.path.join(run, "summary.json")
    return json.load(open(p)) if os.path.exists(p) else {}


def camera_frames(run):
    path = os.path.join(run, "camera.csv")
    if not os.path.exists(path):
        return None, None
    cam = json.load(open(os.path.join(run, "camera.json")))
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    with open(path) as f:
        head = f.readline().strip().split(",")
    return cam, {name: data[:, k] for k, name in enumerate(head)}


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
    fig.suptitle(f"Velocity field {seen}: {os.path.basename(os.path.abspath(run))}")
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
    fig.suptitle(f"Contact force (left) and flow velocity (right): {os.path.basename(os.path.abspath(run))}")
    save(fig, out, "forces_velocity.png")
    return True


def front_and_dead_zone(run, out):
    fp = os.path.join(run, "front.csv")
    if not os.path.exists(fp):
        return
    fr = read_table(fp)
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
    dz = os.path.join(run, "dead_zone.csv")
    if not os.path.exists(dz):
        return
    d = read_table(dz)
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 6), dpi=DPI, sharex=True)
    a.plot(d["t_s"], d["mass_kg"], color="C3")
    onset = load_summary(run).get("dead_zone_onset_s")
    if onset is not None:
        a.axvline(onset, color="C3", ls="--", lw=0.8, label=f"onset {onset:.3f} s")
        a.legend(fontsize=8)
    a.set_ylabel("dead-zone mass (kg)")
    a.set_title("Dead zone near the toe")
    wl = os.path.join(run, "wall_loads.csv")
    if os.path.exists(wl):
        w = read_table(wl)
        for name in dict.fromkeys(w["surface"]):
            sel = w["surface"] == name
            if np.nanmax(np.abs(w["normal_n"][sel]), initial=0.0) > 0:
                b.plot(w["t_s"][sel], w["normal_n"][sel], label=name, lw=1)
        b.set_ylabel("normal load on the surface (N)")
        b.legend(fontsize=8)
    b.set_xlabel("t after the release (s)")
    fig.tight_layout()
    save(fig, out, "dead_zone.png")


def calibration(run, out):
    """rebound.png and tilt.png from a `talus calibrate` folder; False if it is not one."""
    made = False
    rp = os.path.join(run, "rebound_trials.csv")
    if os.path.exists(rp):
        t = read_table(rp)
        tests = sorted(set(int(x) for x in t["test"]))
        fig, axes = plt.subplots(1, len(tests), figsize=(6 * len(tests), 4.2), dpi=DPI, squeeze=False)
        for ax, k in zip(axes[0], tests):
            sel = t["test"] == k
            e, h = t["restitution"][sel], 1e3 * t["rebound_m"][sel]
            ax.scatter(e, h, s=8, color="0.6", label="each posture")
            es = np.unique(e)
            med = [np.median(h[e == x]) for x in es]
            ax.plot(es, med, "o-", color="C0", label="median")
            tgt = t["target_median_m"][sel]
            if np.isfinite(tgt).any():
                ax.axhline(1e3 * np.nanmax(tgt), color="C3", ls="--", label=f"target {1e3 * np.nanmax(tgt):.1f} mm")
            ax.set_xlabel("restitution e")
            ax.set_ylabel("rebound of the centre of mass (mm)")
            ax.set_title(f"drop test {k}: onto the {t['onto'][sel][0]}")
            ax.set_yscale("symlog", linthresh=1.0)
            ax.set_ylim(bottom=0.0)
            ax.legend(fontsize=8)
        fig.tight_layout()
        save(fig, out, "rebound.png")
        made = True
    tp = os.path.join(run, "tilt_trials.csv")
    if os.path.exists(tp):
        t = read_table(tp)
        last = t["iteration"] == np.nanmax(t["iteration"])
        fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2), dpi=DPI)
        mu = t["friction"]
        its = np.unique(t["iteration"])
        a.plot([mu[t["iteration"] == i][0] for i in its],
               [np.nanmedian(np.tan(np.radians(t["onset_deg"][t["iteration"] == i]))) for i in its], "o", color="C0")
        a.set_xlabel("particle-wall friction μ")
        a.set_ylabel("median tan(onset angle)")
        lim = [0, max(1.0, np.nanmax(mu))]
        a.plot(lim, lim, ":", color="0.5", label="tan θ = μ")
        sf = t["static_friction"]
        if np.isfinite(sf).any():
            a.axhline(np.nanmax(sf), color="C3", ls="--", label=f"measured static friction {np.nanmax(sf):.2f}")
        a.legend(fontsize=8)
        a.set_title("tilt test: onset against friction")
        d = t["onset_deg"][last]
        b.hist(d[np.isfinite(d)], bins=12, color="C1")
        b.set_xlabel("onset angle (°)")
        b.set_ylabel("postures")
        b.set_title(f"onset angles at μ = {mu[last][0]:.3f}")
        fig.tight_layout()
        save(fig, out, "tilt.png")
        made = True
    return made


def study_profile(run, use_max):
    p = os.path.join(run, "deposition_profile.csv")
    if not os.path.exists(p):
        return None
    t = read_table(p)
    return t["x_m"], t["max_height_m" if use_max else "mean_height_m"]


def mean_profile(profiles):
    """The seeds' profiles on the first one's x (they share the flume's bins)."""
    x = profiles[0][0]
    return x, np.mean([np.interp(x, px, ph, left=0, right=0) for px, ph in profiles], axis=0)


def study_rows(d):
    rows = list(csv.DictReader(open(os.path.join(d, "results.csv"))))
    summ = list(csv.DictReader(open(os.path.join(d, "summary.csv"))))
    return rows, summ


def fnum(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def pm(s, k):
    """summary.csv's mean ± sd of k; a point with one complete run has no spread to show."""
    m, sd = fnum(s.get(f"{k}_mean", "")), fnum(s.get(f"{k}_std", ""))  # absent: a study of an older talus
    if not math.isfinite(m):
        return "–"
    return f"{m:.3f} ± {sd:.3f}" if math.isfinite(sd) else f"{m:.3f} (one run)"


def study_figures(d, out):
    info = json.load(open(os.path.join(d, "study.json")))
    rows, summ = study_rows(d)
    measured = info["measured"]
    # Side view: the highest height across when a measurement is a side photograph, else the mean.
    use_max = bool(measured) and all(m["profile_height"] == "max" for m in measured)
    hlabel = "deposit height, highest across (m)" if use_max else "deposit height, mean across (m)"
    # What a complete run is, as the study declared it (an older study's study.json lacks it).
    done = set(info.get("complete_end_reasons", ("at_rest", "end_time", "max_time")))
    complete = [r for r in rows if r["end_reason"] in done]
    runs_of = {}
    for r in complete:
        runs_of.setdefault(int(r["point"]), []).append(r)
    made = 0
    for gi, g in enumerate(info["groups"]):
        pts = g["points"]
        if g["name"] == "matrix":
            made += study_matrix(d, out, info, g, runs_of, summ, use_max, hlabel)
            continue
        if g["name"] == "base":
            continue
        fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.2), dpi=DPI, gridspec_kw={"width_ratios": [1.6, 1]})
        key = g["keys"][0]
        xs, mean, sd, lo, hi, maxr = [], [], [], [], [], []
        for k, p in enumerate(pts):
            value = info["points"][p]["values"].get(key, "")
            profs = [pr for pr in (study_profile(os.path.join(d, "runs", r["run"]), use_max) for r in runs_of.get(p, [])) if pr]
            if profs:
                x, h = mean_profile(profs)
                a.plot(x, h, color=f"C{k}", lw=1.6, label=f"{value} ({len(profs)} run{'s' if len(profs) != 1 else ''})")
            s = summ[p]
            xs.append(fnum(value))
            mean.append(fnum(s["runout_m_mean"]))
            sd.append(fnum(s["runout_m_std"]))
            lo.append(fnum(s["runout_m_min"]))
            hi.append(fnum(s["runout_m_max"]))
            maxr.append(fnum(s["max_runout_m_mean"]))
        shown_measured = set()
        for p in pts:
            mi = info["points"][p]["measured"]
            if mi is None or mi in shown_measured:
                continue
            shown_measured.add(mi)
            m = measured[mi]
            if m["profile_x_m"]:
                a.plot(m["profile_x_m"], m["profile_height_m"], "k--", lw=1.3, label=m["label"])
            if m["runout_m"] is not None:
                b.axhline(m["runout_m"], color="k", ls="--", lw=1, label=f"{m['label']}: runout")
        a.axhline(0, color="0.25", lw=1.2)
        a.axvline(0, color="0.6", lw=0.6, ls=":")
        a.set_xlabel("x from the toe along the ground (m)")
        a.set_ylabel(hlabel)
        a.set_title(f"Final deposition: {g['name']}")
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=8, title=key.split(".")[-1], title_fontsize=8)
        xs, mean, sd, lo, hi, maxr = map(np.array, (xs, mean, sd, lo, hi, maxr))
        numeric = np.all(np.isfinite(xs))
        pos = xs if numeric else np.arange(len(xs))
        ok = np.isfinite(mean)
        if ok.any():
            b.errorbar(pos[ok], mean[ok], yerr=np.nan_to_num(sd[ok]), fmt="o-", color="C0", capsize=4, label="runout, mean ± sd over seeds")
            b.fill_between(pos[ok], lo[ok], hi[ok], color="C0", alpha=0.15, lw=0, label="min to max")
        okm = np.isfinite(maxr)
        if okm.any():
            b.plot(pos[okm], maxr[okm], "s:", color="C3", label="maximum runout, mean")
        if numeric and len(xs) > 2 and np.all(xs > 0) and xs.max() / xs.min() >= 50:
            b.set_xscale("log")
        if not numeric:
            b.set_xticks(pos)
            b.set_xticklabels([info["points"][p]["values"].get(key, "") for p in pts])
        b.set_xlabel(key)
        b.set_ylabel("distance from the toe (m)")
        b.set_title("Runout against the value")
        if b.get_legend_handles_labels()[0]:
            b.legend(fontsize=8)
        fig.tight_layout()
        save(fig, out, f"sweep_{gi}.png")
        made += 1
    study_table(d, out, info, summ)
    return made


def study_matrix(d, out, info, g, runs_of, summ, use_max, hlabel):
    pts = g["points"]
    n = len(pts)
    cols = 2 if n > 1 else 1
    rows_n = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows_n, cols, figsize=(6.2 * cols, 2.6 * rows_n), dpi=DPI, squeeze=False, sharex=True)
    for k, p in enumerate(pts):
        ax = axes[k // cols][k % cols]
        profs = [pr for pr in (study_profile(os.path.join(d, "runs", r["run"]), use_max) for r in runs_of.get(p, [])) if pr]
        for x, h in profs:
            ax.plot(x, h, color="C0", lw=0.6, alpha=0.45)
        if profs:
            x, h = mean_profile(profs)
            ax.plot(x, h, color="C0", lw=1.8, label=f"talus, mean of {len(profs)}")
        mi = info["points"][p]["measured"]
        if mi is not None and info["measured"][mi]["profile_x_m"]:
            m = info["measured"][mi]
            ax.plot(m["profile_x_m"], m["profile_height_m"], "k--", lw=1.2, label=m["label"])
        s = summ[p]
        vals = ", ".join(f"{k.split('.')[-1]} {v}" for k, v in info["points"][p]["values"].items())
        r = fnum(s["runout_m_mean"])
        title = vals + (f"\nrunout {pm(s, 'runout_m')} m" if math.isfinite(r) else "")
        ax.set_title(title, fontsize=8)
        ax.axhline(0, color="0.25", lw=1)
        ax.axvline(0, color="0.6", lw=0.6, ls=":")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="upper right")
        else:
            ax.text(0.5, 0.5, "no complete run yet", transform=ax.transAxes, ha="center", va="center", color="0.4")
        if k % cols == 0:
            ax.set_ylabel(hlabel, fontsize=8)
    for k in range(n, rows_n * cols):
        axes[k // cols][k % cols].axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("x from the toe (m)")
    fig.tight_layout()
    save(fig, out, "matrix_profiles.png")
    fig, ax = plt.subplots(figsize=(max(6, 1.1 * n + 2), 4), dpi=DPI)
    labels = ["\n".join(f"{k.split('.')[-1]} {v}" for k, v in info["points"][p]["values"].items()) for p in pts]
    mean = np.array([fnum(summ[p]["runout_m_mean"]) for p in pts])
    sd = np.array([fnum(summ[p]["runout_m_std"]) for p in pts])
    lo = np.array([fnum(summ[p]["runout_m_min"]) for p in pts])
    hi = np.array([fnum(summ[p]["runout_m_max"]) for p in pts])
    pos = np.arange(n)
    ax.bar(pos, np.nan_to_num(mean), yerr=np.nan_to_num(sd), capsize=4, color="C0", alpha=0.8, label="runout, mean ± sd over seeds")
    ax.plot(pos, lo, "_", color="k", ms=14, label="min, max")
    ax.plot(pos, hi, "_", color="k", ms=14)
    for k, p in enumerate(pts):
        mi = info["points"][p]["measured"]
        if mi is not None and info["measured"][mi]["runout_m"] is not None:
            ax.plot([k - 0.4, k + 0.4], [info["measured"][mi]["runout_m"]] * 2, "r--", lw=1.5,
                    label="measured" if k == 0 else None)
    ax.set_xticks(pos)
    ax.set_xticklabels(labels, fontsize=7)
    ax.set_ylabel("runout from the toe (m)")
    ax.set_title("Runout per case")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, out, "matrix_runout.png")
    return 2


def study_table(d, out, info, summ):
    keys = info["varied_keys"]
    has_err = "profile_rmse_m_mean" in (summ[0] if summ else {})
    head = ["point", "group"] + keys + ["runs", "runout (m)", "max runout (m)", "floor centroid (m)"]
    if has_err:
        head += ["runout error (m)", "profile RMSE (m)", "overlap", "rank"]

    def f(v, fmt_):
        x = fnum(v)
        return format(x, fmt_) if math.isfinite(x) else "–"
    lines = [f"# {info['title']}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for s in summ:
        row = [s["point"], s["group"]] + [s.get(k, "") or "" for k in keys] + [s["runs_complete"], pm(s, "runout_m"), pm(s, "max_runout_m"), pm(s, "floor_centroid_m")]
        if has_err:
            row += [f(s["runout_error_m_mean"], "+.3f"), f(s["profile_rmse_m_mean"], ".4f"), f(s["profile_overlap_mean"], ".3f"),
                    s["rank_in_group"] or "–"]
        lines.append("| " + " | ".join(row) + " |")
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, "summary.md")
    with open(path + ".tmp", "w") as fh:
        fh.write("\n".join(lines) + "\n")
    os.replace(path + ".tmp", path)
    print(path)


def compare(dirs, measured, out):
    fig, ax = plt.subplots(figsize=(9, 4), dpi=DPI)
    for d in dirs:
        p = read_table(os.path.join(d, "deposition_profile.csv"))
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


def save(fig, out, name):
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, name)
    fig.savefig(path + ".tmp.png")
    os.replace(path + ".tmp.png", path)  # never a half-written PNG
    plt.close(fig)
    print(path)


def main():
    ap = argparse.ArgumentParser(prog="talus plot", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", nargs="?", help="a run's output folder")
    ap.add_argument("--out", help="where the PNGs go (default RUN/figures, or ./figures with --compare)")
    ap.add_argument("--times", default="0.2,0.4,0.6,0.8,1.0,1.4",
                    help="times after the release for the velocity frames, s, comma-separated")
    ap.add_argument("--dpi", type=float, default=DPI, help=f"resolution (default {DPI}; the figures' sizes are in inches)")
    ap.add_argument("--compare", nargs="+", metavar="DIR", help="overlay these runs' deposition profiles")
    ap.add_argument("--measured", nargs="+", default=[], metavar="CSV[:LABEL]",
                    help="measured profiles (x, height in m) to overlay with --compare")
    a = ap.parse_args()
    if not 10 <= a.dpi <= 600:
        fail(f"--dpi {a.dpi}: between 10 and 600")
    plt.rcParams["savefig.dpi"] = a.dpi
    if a.compare:
        for d in a.compare:
            if not os.path.exists(os.path.join(d, "deposition_profile.csv")):
                fail(f"{d}: no deposition_profile.csv (is it a flume run's folder?)")
        compare(a.compare, a.measured, a.out or "figures")
        if not a.run:
            return
    if not a.run:
        fail("give a run's folder (or --compare DIR ...)")
    if not os.path.isdir(a.run):
        fail(f"{a.run}: no such folder")
    try:
        times = [float(t) for t in a.times.split(",") if t.strip()]
    except ValueError:
        fail(f"--times {a.times!r}: give times in seconds, comma-separated")
    out = a.out or os.path.join(a.run, "figures")
    if os.path.exists(os.path.join(a.run, "study.json")):
        if not os.path.exists(os.path.join(a.run, "results.csv")):
            fail(f"{a.run}: a study with no results.csv yet (has any run finished?)")
        study_figures(a.run, out)
        return
    if calibration(a.run, out):
        return
    geo = flume_geometry(a.run)
    if os.path.exists(os.path.join(a.run, "deposition_profile.csv")):
        deposition(a.run, out, geo)
    else:
        print("talus plot: no deposition_profile.csv (not a flume run?): no deposition figure", file=sys.stderr)
    if not velocity_frames(a.run, out, geo, times):
        print("talus plot: no camera.csv ([camera] enabled = true films the flow): no velocity figures", file=sys.stderr)
    front_and_dead_zone(a.run, out)


if __name__ == "__main__":
    main()
