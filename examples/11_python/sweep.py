#!/usr/bin/python3
"""A small sweep written in Python: the rock-board friction of the small flume at three values,
two seeds each, each run by talus.run into its own folder, the results as one pandas table
with the columns of a study's results.csv (the same runs as study.toml).

    PYTHONPATH=build/python /usr/bin/python3 examples/11_python/sweep.py [OUT=out/11_python]
"""
import os
import sys

import pandas as pd

import talus

here = os.path.dirname(os.path.abspath(__file__))
out = sys.argv[1] if len(sys.argv) > 1 else os.path.join("out", "11_python")
keys = ["end_reason", "runout_m", "max_runout_m", "floor_centroid_m", "mass_on_slope_kg", "mass_on_floor_kg", "steps",
        "sim_time_s", "state_hash"]
rows = []
for friction in (0.25, 0.325, 0.4):
    for seed in (1, 2):
        run = talus.run(os.path.join(here, "small_flume.toml"), out=os.path.join(out, f"f{friction}_seed{seed}"),
                        set={"pairs[1].friction": friction, "insert[0].seed": seed})
        rows.append({"pairs[1].friction": friction, "seed": seed, **{k: run.summary[k] for k in keys}})
table = pd.DataFrame(rows)
os.makedirs(out, exist_ok=True)
table.to_csv(os.path.join(out, "results.csv"), index=False)
print(table[["pairs[1].friction", "seed", "runout_m", "floor_centroid_m", "end_reason"]].to_string(index=False))
