#!/usr/bin/python3
"""The method end to end (examples/09_studies/method_chain.toml): per case, mean ± sd over
seeds of the runout, the floor centroid and the dead zone's onset, the flow mode, the deposit's
profile RMS against the reference case's mean profile (beside the reference seeds' own RMS
about it: the seed spread), and the deep overlaps. Reads one study folder or several (cases
by their label, in the order met; a case in two folders is taken from the first):
    /usr/bin/python3 bench/method_chain/table.py out/method_chain [out/drop_readings ...] [--reference "table 1"]
"""
import csv, json, math, os, sys


def profile(run):
    rows = [r for r in csv.reader(open(os.path.join(run, "deposition_profile.csv"))) if r and not r[0].startswith("#")]
    head = rows[0]
    xi, hi = head.index("x_m"), head.index("mean_height_m")
    return [float(r[xi]) for r in rows[1:]], [float(r[hi]) for r in rows[1:]]


def rms(a, b):
    """Over the bins where either profile has material (the empty flume left out)."""
    d = [(p - q) ** 2 for p, q in zip(a, b) if p > 0 or q > 0]
    return math.sqrt(sum(d) / len(d)) if d else 0.0


def ms(v, f="{:.3f}"):
    v = [x for x in v if x is not None and math.isfinite(x)]
    if not v:
        return "–"
    m = sum(v) / len(v)
    if len(v) < 2:
        return f.format(m) + " (1 run)"
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1))
    return f.format(m) + " ± " + f.format(sd)


def num(s):
    try:
        return float(s)
    except (TypeError, ValueError):
        return None


def main():
    args = sys.argv[1:]
    ref = "table 1"
    if "--reference" in args:
        k = args.index("--reference")
        ref = args[k + 1]
        del args[k:k + 2]
    rows, cases = [], []
    for d in args:
        new = [dict(r, dir=d) for r in csv.DictReader(open(os.path.join(d, "results.csv"))) if r["end_reason"] == "at_rest"]
        met = set(cases)
        for r in new:
            if r["case"] not in met:
                rows.append(r)
                if r["case"] not in cases:
                    cases.append(r["case"])
    runs = {c: [os.path.join(r["dir"], "runs", r["run"]) for r in rows if r["case"] == c] for c in cases}
    profs = {c: [profile(p) for p in runs[c]] for c in cases}
    x = profs[ref][0][0]
    mean_ref = [sum(p[1][k] for p in profs[ref]) / len(profs[ref]) for k in range(len(x))]
    spread = [rms(p[1], mean_ref) for p in profs[ref]]
    print(f"reference: {ref!r}; its seeds' profile RMS about their mean (the seed spread): {ms([1000 * v for v in spread], '{:.1f}')} mm\n")
    print("| case | runs | runout (m) | floor centroid (m) | on the slope (kg) | profile RMS vs reference mean (mm) | dead zone onset (s) "
          "| flow mode (base speed ratio, wall / whole width) | deep overlaps > 0.1 r (contacts), largest | wall time (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for c in cases:
        rs = [r for r in rows if r["case"] == c]
        sums = [json.load(open(os.path.join(p, "summary.json"))) for p in runs[c]]
        modes = ", ".join(f"{s['flow_mode']} ({s['flow_mode_base_speed_ratio']:.2f} / {s['flow_mode_base_speed_ratio_whole_width']:.2f})"
                          if s.get("flow_mode_base_speed_ratio") is not None else s.get("flow_mode", "–") for s in sums)
        prms = [rms(p[1], mean_ref) for p in profs[c]]
        deep = ", ".join(f"{s.get('deep_overlap_contacts_over_01', 0)} ({s.get('deep_overlap_largest_ratio', 0):.2f})" for s in sums)
        print(f"| {c} | {len(rs)} | {ms([num(r['runout_m']) for r in rs])} | {ms([num(r['floor_centroid_m']) for r in rs])} "
              f"| {ms([num(r['mass_on_slope_kg']) for r in rs], '{:.1f}')} | {ms([1000 * v for v in prms], '{:.1f}')} | {ms([num(r['dead_zone_onset_s']) for r in rs])} | {modes} | {deep} "
              f"| {ms([num(r['wall_time_s']) for r in rs], '{:.0f}')} |")


if __name__ == "__main__":
    main()
