#!/usr/bin/python3
"""Writes a talus output folder's last particle frame as a LIGGGHTS text dump
(ITEM: ATOMS id type mol x y z vx vy vz radius mass), so that one analysis script, such as the
LIGGGHTS peer's analyze_deposit.py, can be run on both codes' results.

usage: /usr/bin/python3 tools/talus_to_liggghts_dump.py OUT_DIR DUMP [--density 2700]

Clump spheres carry their clump's mass, as LIGGGHTS' multisphere dumps do (the peer's script
divides it by the spheres per body). Free spheres get 4/3 pi r^3 rho with --density.
"""
import math
import os
import sys
import xml.etree.ElementTree as ET

import vtk
from vtk.util.numpy_support import vtk_to_numpy


def last_frame(out_dir, pvd):
    path = os.path.join(out_dir, pvd)
    if not os.path.exists(path):
        return None
    sets = ET.parse(path).getroot().iter("DataSet")
    last = max(sets, key=lambda d: float(d.get("timestep")))
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(os.path.join(out_dir, last.get("file")))
    reader.Update()
    return reader.GetOutput(), float(last.get("timestep"))


def main():
    args = sys.argv[1:]
    density = None
    if "--density" in args:
        i = args.index("--density")
        density = float(args[i + 1])
        del args[i:i + 2]
    if len(args) != 2:
        sys.exit(__doc__)
    out_dir, dump = args
    frame = last_frame(out_dir, "particles.pvd")
    if frame is None:
        sys.exit(f"error: {out_dir}: no particles.pvd")
    spheres, t = frame
    pd = spheres.GetPointData()
    x = vtk_to_numpy(spheres.GetPoints().GetData())
    v = vtk_to_numpy(pd.GetArray("velocity"))
    r = vtk_to_numpy(pd.GetArray("radius"))
    ids = vtk_to_numpy(pd.GetArray("id"))
    clump = vtk_to_numpy(pd.GetArray("clump_id")) if pd.GetArray("clump_id") else None
    body_mass = {}
    if clump is not None and (clump >= 0).any():
        cframe = last_frame(out_dir, "clumps.pvd")
        if cframe is None:
            sys.exit(f"error: {out_dir}: spheres carry clump_id but there is no clumps.pvd")
        c = cframe[0].GetPointData()
        body_mass = dict(zip(vtk_to_numpy(c.GetArray("id")).tolist(),
                             vtk_to_numpy(c.GetArray("mass")).tolist()))
    rows = []
    for k in range(len(r)):
        b = int(clump[k]) if clump is not None else -1
        if b >= 0:
            mass, mol = body_mass[b], b + 1
        else:
            if density is None:
                sys.exit("error: free spheres need --density (kg/m^3) for their mass")
            mass, mol = 4.0 / 3.0 * math.pi * r[k] ** 3 * density, 0
        rows.append(f"{int(ids[k]) + 1} 1 {mol} {x[k][0]:.9g} {x[k][1]:.9g} {x[k][2]:.9g} "
                    f"{v[k][0]:.9g} {v[k][1]:.9g} {v[k][2]:.9g} {r[k]:.9g} {mass:.9g}")
    text = (f"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n{len(rows)}\n"
            "ITEM: BOX BOUNDS ff ff ff\n-10 10\n-10 10\n-10 10\n"
            "ITEM: ATOMS id type mol x y z vx vy vz radius mass\n" + "\n".join(rows) + "\n")
    tmp = dump + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, dump)
    print(f"{dump}: {len(rows)} spheres at t = {t:g} s")


if __name__ == "__main__":
    main()
