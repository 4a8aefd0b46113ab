#!/usr/bin/python3
"""The figure of docs/calibration.md, "Reading a rebound": one drop (bench/drop_trace.cpp)
onto a level board and onto the board at 45°, each reading of the rebound as the rise after
the first touch, its peak marked.

    ./build/bench/drop_trace 5 > trace.csv
    /usr/bin/python3 bench/drop_trace/plot.py trace.csv docs/figures/rebound_readings.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(src, dst):
    rows = list(csv.DictReader(open(src, encoding="utf-8")))
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=False)
    for ax, angle in zip(axes, ("0", "45")):
        r = [x for x in rows if x["board_angle_deg"] == angle]
        first = next(i for i, x in enumerate(r) if x["touching"] == "1")
        t0 = float(r[first]["t_s"])
        t = [1e3 * (float(x["t_s"]) - t0) for x in r[first:]]
        for key, label, colour in (("z_m", "centre of mass, vertical", "C0"),
                                   ("lowest_z_m", "lowest point, vertical", "C1"),
                                   ("normal_m", "centre of mass, along the normal", "C2")):
            y0 = float(r[first][key])
            y = [1e3 * (float(x[key]) - y0) for x in r[first:]]
            k = max(range(len(y)), key=lambda i: y[i])
            ax.plot(t, y, color=colour, label=f"{label}: {max(y[k], 0.0):.1f} mm")
            ax.plot([t[k]], [y[k]], "o", color=colour)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_title("level board" if angle == "0" else "board at 45°")
        ax.set_xlabel("time since the first touch (ms)")
        ax.set_ylabel("rise since the first touch (mm)")
        ax.legend(fontsize=8, loc="lower left" if angle == "45" else "lower center")
    fig.suptitle("one drop from 500 mm, talus' rock, posture 5 of the paper's 20, e = 0.64: the three readings")
    fig.tight_layout()
    fig.savefig(dst, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
