import csv, sys, statistics as st
d = sys.argv[1]
allrows = list(csv.DictReader(open(f"{d}/results.csv")))
rows = [r for r in allrows if r["exit_code"] == "0"]
keys = ["materials.rock.youngs_modulus_pa", "time.dt_s", "pairs[0].friction", "pairs[1].friction"]
names = {"materials.rock.youngs_modulus_pa": "E (rock and board, Pa)", "time.dt_s": "dt (s)",
         "pairs[0].friction": "μ particle-particle", "pairs[1].friction": "μ particle-wall"}
base = {"materials.rock.youngs_modulus_pa": 5e7, "time.dt_s": 1e-5, "pairs[0].friction": 0.466, "pairs[1].friction": 0.325}
groups = []
for r in allrows:
    if r["group"] not in groups: groups.append(r["group"])
print("| parameter | value | runs | runout, mean ± sd (m) | runs (m) | farthest particle, mean (m) | on the slope, mean (kg) | end | wall per run (s) |")
print("|---|---|---|---|---|---|---|---|---|")
for g in groups:
    pts = {}
    for r in allrows:
        if r["group"] == g: pts.setdefault(int(r["point"]), []).append(r)
    for p in sorted(pts):
        allr = pts[p]; rs = [r for r in allr if r["exit_code"] == "0"]
        k = next(k for k in keys if allr[0][k] != "")
        v = float(allr[0][k])
        label = names[k]
        vs = f"{v:g}" + (" (Table 1)" if abs(v - base[k]) < 1e-12 * max(1, base[k]) else "")
        failed = len([r for r in allr if r["exit_code"] not in ("", "0")])
        pending = len([r for r in allr if r["exit_code"] == ""])
        note = (f" ({failed} failed)" if failed else "") + (f" ({pending} to run)" if pending else "")
        if not rs:
            print(f"| {label} | {vs} | 0 of {len(allr)}{note} | — | — | — | — | {', '.join(r['end_reason'] for r in allr if r['exit_code'] not in ('', '0')) or '—'} | — |"); continue
        ro = [float(r["runout_m"]) for r in rs]
        mx = [float(r["max_runout_m"]) for r in rs]
        sl = [float(r["mass_on_slope_kg"]) for r in rs]
        sd = f"{st.stdev(ro):.3f}" if len(ro) > 1 else "(one run)"
        ends = sorted({r["end_reason"] for r in allr if r["end_reason"]})
        walls = ', '.join('%.0f' % float(r["wall_time_s"]) for r in rs)
        print(f"| {label} | {vs} | {len(rs)}{'' if len(rs) == len(allr) else f' of {len(allr)}'}{note} | {st.mean(ro):.3f} ± {sd} | {', '.join(f'{x:.3f}' for x in ro)} | {st.mean(mx):.2f} | {st.mean(sl):.2f} | {'/'.join(ends)} | {walls} |")
