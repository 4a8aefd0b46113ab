"""Reads the walls of a flume run back with VTK's XML reader: every frame opens, the triangles
match flume.stl (read by VTK's STL reader) at t = 0, and the gate has turned by the last frame.

Usage: /usr/bin/python3 check_walls_vtk.py OUTPUT_DIR GATE_INDEX
"""
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

out, gate = Path(sys.argv[1]), int(sys.argv[2])
frames = ET.parse(out / "walls.pvd").getroot().findall(".//DataSet")
polys = []
for f in frames:
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(str(out / f.get("file")))
    r.Update()
    assert r.GetErrorCode() == 0
    polys.append(r.GetOutput())
stl = vtk.vtkSTLReader()
stl.SetFileName(str(out / "flume.stl"))
stl.Update()
n_stl = stl.GetOutput().GetNumberOfCells()
first, last = polys[0], polys[-1]
assert first.GetNumberOfCells() == n_stl, (first.GetNumberOfCells(), n_stl)
wall = vtk_to_numpy(first.GetCellData().GetArray("wall"))
p0 = vtk_to_numpy(first.GetPoints().GetData())
p1 = vtk_to_numpy(last.GetPoints().GetData())
moved = np.abs(p1 - p0).max(axis=1).reshape(-1, 3).max(axis=1)
assert (moved[wall == gate] > 0.01).all(), "gate did not turn"
assert (moved[wall != gate] == 0).all(), "only the gate moves"
print(f"walls VTK OK: {n_stl} triangles, {len(frames)} frames, gate turned")
