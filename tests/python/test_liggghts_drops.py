"""The paper's drop test of the LIGGGHTS peer's 6-sphere clump (examples/03_flume_clumps, the
middle class, `liggghts` form) against LIGGGHTS 3.8 itself: 500 mm onto the board in the
paper's 20 postures, `talus calibrate rebound` against the rises LIGGGHTS gave for the same body
(bench/liggghts_walls/drop_clump.py, 2026-12-21; raw in bench/results/amd-epyc-2core/
2026-12-21_python/peer_clump_drops_vs_liggghts.txt). Postures k and k + 10 are the same drop
(the clump is symmetric under the half turn), so ten values stand for twenty. With the wall
lever arm to the surface (r − δ) instead of LIGGGHTS' r − δ/2, talus was 3-9 % low and up to
6.2 mm off in a posture."""

import os
import subprocess

import numpy as np
import pytest

ROOT = os.environ.get("TALUS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
TALUS = os.environ.get("TALUS_EXE", os.path.join(ROOT, "build", "talus"))

LIGGGHTS_MM = {  # rise of the centre of mass, postures 0-9
    0.64: [78.317, 39.633, 124.383, 114.2, 163.613, 204.423, 163.613, 114.2, 124.383, 39.633],
    0.3: [0.65, 0.0, 19.976, 9.742, 31.71, 44.177, 31.71, 9.742, 19.976, 0.0],
    0.19: [0.0, 0.0, 4.706, 1.619, 10.412, 17.393, 10.412, 1.619, 4.706, 0.0],
}


@pytest.mark.parametrize("e", sorted(LIGGGHTS_MM))
def test_the_peer_clump_rebounds_as_in_liggghts(tmp_path, e):
    text = open(os.path.join(ROOT, "examples", "03_flume_clumps", "scenario.toml"), encoding="utf-8").read()
    text = text.replace('file = "../data/', 'file = "' + os.path.join(ROOT, "examples", "data") + "/")
    assert text.count("restitution = 0.64") == 1  # rock-board only
    (tmp_path / "s.toml").write_text(text.replace("restitution = 0.64", f"restitution = {e}"))
    (tmp_path / "m.toml").write_text('scenario = "s.toml"\n[[rebound]]\nonto = "board"\nboard_material = "board"\n'
                                     'drop_height_m = 0.5\npostures = 20\n')
    subprocess.run([TALUS, "calibrate", "rebound", "m.toml", "--out", "cal", "-q"], cwd=tmp_path, check=True)
    rows = [line.strip().split(",") for line in open(tmp_path / "cal" / "rebound_trials.csv", encoding="utf-8")][1:]
    ours = 1e3 * np.array([float(r[5]) for r in sorted(rows, key=lambda r: int(r[4]))])
    theirs = np.array(LIGGGHTS_MM[e] * 2)
    assert len(ours) == 20
    np.testing.assert_allclose(ours, theirs, atol=1.0)  # every posture within 1 mm
    assert abs(np.median(ours) / np.median(theirs) - 1) < 0.01  # the median within 1 %
