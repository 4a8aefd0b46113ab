"""Reads talus output back with VTK's own XML reader and checks the arrays (needs python3-vtk9).

Usage: /usr/bin/python3 check_vtk.py OUTPUT_DIR
"""
import json
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import vtk
from vtk.util.numpy_support import vtk_to_numpy

out = Path(sys.argv[1])
summary = json.loads((out / "summary.json").read_text())
frames = ET.parse(out / "particles.pvd").getroot().findall(".//DataSet")
assert len(frames) >= 2, "expected several frames in particles.pvd"
times = [float(f.get("timestep")) for f in frames]
assert times == sorted(times) and abs(times[-1] - summary["sim_time_s"]) < 1e-9, times

reader = vtk.vtkXMLPolyDataReader()
reader.SetFileName(str(out / frames[-1].get("file")))
reader.Update()
assert reader.GetErrorCode() == 0, "VTK reader reported an error"
poly = reader.GetOutput()
n = poly.GetNumberOfPoints()
assert n == summary["n_particles"], (n, summary["n_particles"])
assert poly.GetNumberOfVerts() == n

pd = poly.GetPointData()
arrays = {pd.GetArrayName(i): vtk_to_numpy(pd.GetArray(i)) for i in range(pd.GetNumberOfArrays())}
for name, comps in [("velocity", 3), ("angular_velocity", 3), ("radius", 1), ("id", 1),
                    ("contact_count", 1), ("material", 1)]:
    assert name in arrays, f"array {name} missing; have {sorted(arrays)}"
    a = arrays[name]
    assert (a.shape[1] if a.ndim == 2 else 1) == comps, (name, a.shape)
r = arrays["radius"]
assert r.min() >= 0.006 - 1e-12 and r.max() <= 0.012 + 1e-12, (r.min(), r.max())
ids = arrays["id"]
assert len(set(ids.tolist())) == n, "ids not unique"
pts = vtk_to_numpy(poly.GetPoints().GetData())
assert pts.shape == (n, 3)
# Kinetic energy from the file equals the summary's (same state, written at the same step).
v = arrays["velocity"]
w = arrays["angular_velocity"]
m = 2700 * 4.0 / 3.0 * math.pi * r ** 3
ke = 0.5 * (m * (v ** 2).sum(axis=1)).sum() + 0.5 * (0.4 * m * r ** 2 * (w ** 2).sum(axis=1)).sum()
assert abs(ke - summary["kinetic_energy_j"]) <= 1e-9 * max(1.0, ke), (ke, summary["kinetic_energy_j"])
# Nothing below the floor, and the particle on the floor is in contact.
assert pts[:, 2].min() > 0.0, pts[:, 2].min()
assert arrays["contact_count"].max() >= 1
print(f"VTK OK: {n} particles, {len(frames)} frames, KE {ke:.6g} J")
