"""A calibration's figures: rebound against restitution, tilt onset against friction."""
import os

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from .common import DPI, read_table, save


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
