"""Reads talus clump output back with VTK's XML reader: clumps_*.vtp against summary.json and
clumps.csv, and the spheres of particles_*.vtp against rigid-body kinematics of their clump
(v_sphere = V + ω × (x_sphere − X), ω_sphere = ω).

Usage: /usr/bin/python3 check_clumps_vtk.py OUTPUT_DIR
"""
import csv
import json
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def read(path):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(str(path))
    r.Update()
    assert r.GetErrorCode() == 0, f"VTK reader error on {path}"
    poly = r.GetOutput()
    pd = poly.GetPointData()
    arrays = {pd.GetArrayName(i): vtk_to_numpy(pd.GetArray(i)) for i in range(pd.GetNumberOfArrays())}
    return vtk_to_numpy(poly.GetPoints().GetData()), arrays


out = Path(sys.argv[1])
summary = json.loads((out / "summary.json").read_text())
last = lambda pvd: ET.parse(out / pvd).getroot().findall(".//DataSet")[-1].get("file")
cx, ca = read(out / last("clumps.pvd"))
sx, sa = read(out / last("particles.pvd"))
nc = summary["n_clumps"]
assert len(cx) == nc and summary["n_particles"] == nc, (len(cx), summary)
assert len(sx) == summary["n_spheres"]
for name, comps in [("velocity", 3), ("angular_velocity", 3), ("orientation_wxyz", 4), ("mass", 1),
                    ("id", 1), ("class", 1), ("sphere_count", 1)]:
    a = ca[name]
    assert (a.shape[1] if a.ndim == 2 else 1) == comps, (name, a.shape)
q = ca["orientation_wxyz"]
assert np.allclose((q ** 2).sum(axis=1), 1.0, atol=1e-12)
assert abs(ca["mass"].sum() - summary["total_mass_kg"]) < 1e-9
rows = list(csv.DictReader(open(out / "clumps.csv")))
assert len(rows) == nc and sorted(int(r["id"]) for r in rows) == sorted(ca["id"].tolist())
index = {int(i): k for k, i in enumerate(ca["id"])}
cid = sa["clump_id"]
assert (cid >= 0).all(), "every sphere belongs to a clump here"
k = np.array([index[int(i)] for i in cid])
assert (np.bincount(k, minlength=nc) == ca["sphere_count"]).all()
r = sx - cx[k]
v_rigid = ca["velocity"][k] + np.cross(ca["angular_velocity"][k], r)
assert np.abs(sa["velocity"] - v_rigid).max() < 1e-9, np.abs(sa["velocity"] - v_rigid).max()
assert np.abs(sa["angular_velocity"] - ca["angular_velocity"][k]).max() < 1e-12
assert np.linalg.norm(r, axis=1).max() < 0.05
print(f"clump VTK OK: {nc} clumps, {len(sx)} spheres")
