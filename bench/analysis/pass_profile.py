# Per pass of the step, where a run's CPU time goes: perf's samples per symbol (perf report -n
# --no-children --sort symbol -g none, its text on stdin) grouped into the step's passes, as a
# share and as nanoseconds per sphere-step of CPU time (given the run's CPU seconds, its steps
# and its spheres).
#   perf report -i perf.data -n --no-children --sort symbol -g none | \
#     /usr/bin/python3 bench/analysis/pass_profile.py CPU_S STEPS SPHERES
import re, sys

cpu_s, steps, spheres = float(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
passes = [  # (pass, patterns of its symbols), first match wins
    ("contact pass: pairs", [r"run_block_pairs", r"evaluate_block\b", r"pairs_of", r"run_scalar"]),
    ("contact pass: walls and meshes", [r"run_block_walls", r"evaluate_wall_block", r"closest_point", r"mesh_entries", r"wall_entry"]),
    ("gather and kicks of free spheres", [r"gather_pass", r"kick_drift_spheres", r"add_range"]),
    ("body pass (clumps)", [r"body_pass", r"place_spheres", r"rotate_", r"body_forces", r"body_kick_drift"]),
    ("neighbour build", [r"collect_by_row", r"finish_pairs", r"finish_walls", r"sort_by_cell", r"bucket_sort", r"apply_perm",
                         r"grid_", r"save_history", r"TriangleBins", r"unit_pair", r"sphere_pair_candidates", r"HistoryStore",
                         r"remove_outside", r"index_body", r"reorder", r"rebuild", r"NeighborList"]),
    ("thread team waits (libgomp)", [r"libgomp", r"^0x0000"]),
    ("kernel", [r"\[k\]"]),
]
total, by = 0, {}
for line in sys.stdin:
    m = re.match(r"\s+([0-9.]+)%\s+(\d+)\s+(.*)", line)
    if not m:
        continue
    n, sym = int(m.group(2)), m.group(3)
    total += n
    name = next((p for p, pats in passes if any(re.search(x, sym) for x in pats)), "other")
    by[name] = by.get(name, 0) + n
ns = cpu_s * 1e9 / (steps * spheres)
print(f"| pass | share of CPU | ns per sphere-step (CPU) |")
print(f"|---|---|---|")
for name in [p for p, _ in passes] + ["other"]:
    if name in by:
        print(f"| {name} | {by[name] / total:.1%} | {by[name] / total * ns:.2f} |")
print(f"| all | 100 % | {ns:.2f} |")
