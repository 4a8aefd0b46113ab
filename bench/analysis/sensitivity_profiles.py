# Per point of the sensitivity study: the deposit's centroid along the floor (a continuous measure
# the 0.05 m runout bins hide) and how far the point's mean profile lies from the Table 1 point's,
# against the seed-to-seed noise of a mean of 3.
import csv, sys, os, itertools, statistics as st
import numpy as np
d = sys.argv[1]
rows = list(csv.DictReader(open(f"{d}/results.csv")))
keys = ["materials.rock.youngs_modulus_pa", "time.dt_s", "pairs[0].friction", "pairs[1].friction"]
names = {"materials.rock.youngs_modulus_pa": "E (Pa)", "time.dt_s": "dt (s)", "pairs[0].friction": "μ particle-particle", "pairs[1].friction": "μ particle-wall"}
def prof(run):
    p = os.path.join(d, "runs", run, "deposition_profile.csv")
    a = np.genfromtxt(p, delimiter=",", skip_header=1, names=True)
    return a["x_m"], a["mean_height_m"]
def centroid(x, h):
    m = x > -0.05   # the floor's deposit (what reached the toe and beyond)
    return float((x[m] * h[m]).sum() / h[m].sum())
def rms(a, b):
    m = (X > -0.1) & (X < 2.0)   # the floor from the toe to past the farthest deposit
    return float(np.sqrt(np.mean((a[m] - b[m]) ** 2)))
pts = {}
for r in rows:
    if r["exit_code"] == "0": pts.setdefault((r["group"], int(r["point"])), []).append(r)
groups = []
for r in rows:
    if r["group"] not in groups: groups.append(r["group"])
base_key = None
X = None
profiles = {}
for (g, p), rs in pts.items():
    ps = [prof(r["run"]) for r in rs]
    X = ps[0][0]
    profiles[(g, p)] = [np.interp(X, px, ph, left=0, right=0) for px, ph in ps]
table1 = {"materials.rock.youngs_modulus_pa": 5e7, "time.dt_s": 1e-5, "pairs[0].friction": 0.466, "pairs[1].friction": 0.325}
def keyval(r):
    k = next(k for k in keys if r[k] != ""); return k, float(r[k])
base = next(gp for gp, rs in pts.items() if (lambda kv: abs(kv[1] - table1[kv[0]]) < 1e-12 * max(1, table1[kv[0]]))(keyval(rs[0])))
B = np.mean(profiles[base], axis=0)
pair = [rms(a, b) for a, b in itertools.combinations(profiles[base], 2)]
print(f"seed-to-seed: single runs' profiles differ by {st.mean(pair)*1000:.1f} mm RMS (pairs of the Table 1 point's {len(profiles[base])} seeds), so two means of 3 by about {st.mean(pair)/np.sqrt(3)*1000:.1f} mm")
print()
print("| parameter | value | runs | deposit centroid, mean ± sd (m) | peak height of the mean profile (mm) | mean profile vs Table 1's, RMS over x from −0.1 to 2 m (mm) |")
print("|---|---|---|---|---|---|")
for g in groups:
    for (gg, p) in sorted(k for k in pts if k[0] == g):
        rs = pts[(gg, p)]; k, v = keyval(rs[0])
        c = [centroid(X, h) for h in profiles[(gg, p)]]
        M = np.mean(profiles[(gg, p)], axis=0)
        sd = f"{st.stdev(c):.3f}" if len(c) > 1 else "(one run)"
        same = abs(v - table1[k]) < 1e-12 * max(1, table1[k])
        print(f"| {names[k]} | {v:g}{' (Table 1)' if same else ''} | {len(rs)} | {st.mean(c):.3f} ± {sd} | {M.max()*1000:.1f} | {'—' if same else f'{rms(M, B)*1000:.1f}'} |")
