# The deposit rest rule (run.rest_rule = "deposit") against the energy rule on the same seeds:
# per seed the steps saved and how far the deposit it ends with lies from the energy rule's
# (runout, floor centroid, deposited mass, the profile's mean height bin by bin), beside the
# spread of the three seeds under the energy rule (their range; the profile: the mean over the
# floor's bins of the per-bin range). The bar for a default: the effect below a tenth
# of the spread.
#   /usr/bin/python3 bench/analysis/rest_rule.py ENERGY_RUN ... -- DEPOSIT_RUN ...
# (the deposit-rule runs of the first seeds, in the energy runs' order; the spread from all
# energy runs)
import csv, json, sys
import numpy as np

args = sys.argv[1:]
cut = args.index("--")
energy, deposit = args[:cut], args[cut + 1:]
assert 0 < len(deposit) <= len(energy) and len(energy) >= 2, "two or more energy runs, deposit runs of their first seeds"

def summary(d):
    return json.load(open(f"{d}/summary.json"))

def profile(d):
    with open(f"{d}/deposition_profile.csv") as f:
        rows = list(csv.DictReader(l for l in f if not l.startswith("#")))
    return np.array([float(r["x_m"]) for r in rows]), np.array([float(r["mean_height_m"]) for r in rows])

E = [summary(d) for d in energy]
D = [summary(d) for d in deposit]
PE = [profile(d) for d in energy]
PD = [profile(d) for d in deposit]
x = PE[0][0]
floor = x > -0.05
def rng(v):
    return max(v) - min(v)
spread = {k: rng([s[k] for s in E]) for k in ("runout_m", "floor_centroid_m", "deposit_mass_kg")}
heights = np.array([p[1] for p in PE])
spread["profile_m"] = float(np.mean(heights[:, floor].max(axis=0) - heights[:, floor].min(axis=0)))
print("seed-to-seed range under the energy rule: " + ", ".join(f"{k} {v:.4g}" for k, v in spread.items()))
print("seed | steps energy / deposit (saved) | wall s energy / deposit | d runout m | d centroid m | d mass kg | profile mean|d| m, max|d| m")
worst = {k: 0.0 for k in spread}
for e, d, pe, pd in zip(E[:len(D)], D, PE[:len(D)], PD):
    dp = np.abs(pd[1][floor] - pe[1][floor])
    diffs = {"runout_m": abs(d["runout_m"] - e["runout_m"]), "floor_centroid_m": abs(d["floor_centroid_m"] - e["floor_centroid_m"]),
             "deposit_mass_kg": abs(d["deposit_mass_kg"] - e["deposit_mass_kg"]), "profile_m": float(dp.mean())}
    for k in worst:
        worst[k] = max(worst[k], diffs[k])
    print(f"{e['steps']} / {d['steps']} ({1 - d['steps'] / e['steps']:.1%}) | {e['wall_time_s']:.0f} / {d['wall_time_s']:.0f} | "
          f"{diffs['runout_m']:.4g} | {diffs['floor_centroid_m']:.3e} | {diffs['deposit_mass_kg']:.3e} | {dp.mean():.2e}, {dp.max():.2e}")
print("largest effect / seed range: " + ", ".join(f"{k} {worst[k] / spread[k]:.3g}" for k in spread))
print("below a tenth of the spread in every measure:", all(worst[k] < 0.1 * spread[k] for k in spread))
