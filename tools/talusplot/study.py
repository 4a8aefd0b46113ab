"""A study's figures (the paper's Figs. 9 and 10) and its summary table."""
import math
import os

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from .common import DPI, RunFolder, StudyFolder, columns, save


def study_profile(run, use_max):
    t = columns(RunFolder(run).profile)
    if t is None:
        return None
    return t["x_m"], t["max_height_m" if use_max else "mean_height_m"]


def mean_profile(profiles):
    """The seeds' profiles on the first one's x (they share the flume's bins)."""
    x = profiles[0][0]
    return x, np.mean([np.interp(x, px, ph, left=0, right=0) for px, ph in profiles], axis=0)


def study_rows(study):
    """results.csv and summary.csv of a StudyFolder, each row a dict of the file's text."""
    return study.text_rows("results.csv"), study.text_rows("summary.csv")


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
    study = StudyFolder(d)
    info = study.study
    rows, summ = study_rows(study)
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
