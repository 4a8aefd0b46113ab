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
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas  # noqa: F401 (the folders' reader, talusplot/folders.py)
except ImportError as e:  # the message a user needs, not a traceback
    sys.exit(f"talus plot: needs Debian's python3-matplotlib, python3-numpy and python3-pandas for /usr/bin/python3 "
             f"(apt install python3-matplotlib python3-pandas): {e}")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from talusplot.calibration import calibration  # noqa: E402
from talusplot.common import DPI, RunFolder, fail, flume_geometry  # noqa: E402
from talusplot.run import compare, deposition, front_and_dead_zone, velocity_frames  # noqa: E402
from talusplot.study import study_figures  # noqa: E402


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
    try:
        run = RunFolder(a.run)  # the Python module's reader (python/talus/folders.py)
    except FileNotFoundError as e:
        fail(str(e))
    geo = flume_geometry(run)
    if run.profile is not None and run.map is not None:
        deposition(run, out, geo)
    else:
        print("talus plot: no deposition_profile.csv (not a flume run?): no deposition figure", file=sys.stderr)
    if not velocity_frames(run, out, geo, times):
        print("talus plot: no camera.csv ([camera] enabled = true films the flow): no velocity figures", file=sys.stderr)
    front_and_dead_zone(run, out)


if __name__ == "__main__":
    main()
