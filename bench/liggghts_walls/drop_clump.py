#!/usr/bin/python3
"""The paper's drop test of the LIGGGHTS peer's 6-sphere clump (examples/03_flume_clumps, the
middle class) in LIGGGHTS 3.8, posture by posture, against `talus calibrate rebound` on the same
set-up: dropped with its lowest point 500 mm above a plane (fix wall/gran primitive zplane), the
paper's 20 postures (posture k rotated 18° k about x, then about y: calibrate/lab_tests.cpp),
rock-board e as given, μ = 0.325, E = 5e7 Pa, ν = 0.32, dt = 1e-5 s, g = 9.81 m/s². The rebound
is talus' reading: the rise of the centre of mass from its height at first touch to its highest
point before it touches again or starts to fall.

The body LIGGGHTS gets is talus' own: the spheres in the body frame, the mass and the principal
moments read from a talus Simulation of example 03 (through the Python module), rotated into
each posture (a template per posture, inserted with `orientation template`, the inertia tensor
given). Its centre of mass is found from the dumped sphere centres (the best-fit rotation of the
template onto them), so it does not depend on LIGGGHTS' Monte Carlo centre.

  PYTHONPATH=build/python /usr/bin/python3 bench/liggghts_walls/drop_clump.py BUILD_DIR [E ...]

prints per e the rise of every posture in both codes and the medians (default e: 0.64 0.3 0.19).
"""
import os
import subprocess
import sys
import tempfile

import numpy as np

import talus

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..")
G, DT, DROP_M = 9.81, 1e-5, 0.5


def peer_clump():
    """The middle class of example 03 as talus builds it: body-frame spheres (x, y, z, r), mass, inertia."""
    sim = talus.Simulation(talus.load(os.path.join(ROOT, "examples", "03_flume_clumps", "scenario.toml")), threads=1)
    masses = sim.clump_masses.copy()
    classes = np.unique(masses)
    k = int(np.flatnonzero(masses == classes[len(classes) // 2])[0])
    index, x, r = sim.clump_index.copy(), sim.positions.copy(), sim.radii.copy()
    q = sim.clump_orientations[k].copy()
    com = sim.clump_positions[k].copy()
    inertia = sim.clump_inertia[k].copy()
    rows = np.flatnonzero(index == k)
    body = (rotation(q).T @ (x[rows] - com).T).T
    return np.column_stack([body, r[rows]]), float(masses[k]), inertia


def rotation(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def posture(k):
    """calibrate/lab_tests.cpp lab_postures: axis_angle(y, a) * axis_angle(x, a), a = 18° k."""
    a = np.radians(18.0 * k)
    rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    ry = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    return ry @ rx


SCRIPT = """
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region domain block -2.5 2.5 -2.5 2.5 -0.05 0.7 units box
create_box 2 domain
neighbor 0.002 nsq
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5e7 5e7
fix m2 all property/global poissonsRatio peratomtype 0.32 0.32
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.26 {e} {e} {e}
fix m4 all property/global coefficientFriction peratomtypepair 2 0.466 0.325 0.325 0.325
pair_style gran model hertz tangential history
pair_coeff * *
timestep {dt}
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix zwall all wall/gran model hertz tangential history primitive type 2 zplane 0.0
fix pts all particletemplate/multisphere 15485863 atom_type 1 density constant 2700 nspheres {n} ntry 1000000 &
    spheres file template.txt scale 1.0 type 1 mass {mass} inertia_tensor {inertia} use_density
fix pdd all particledistribution/discrete 32452843 1 pts 1.0
region box block -0.001 0.001 -0.001 0.001 {zlo} {zhi} units box
fix ins all insert/pack seed 49979687 distributiontemplate pdd insert_every once overlapcheck yes orientation template &
    all_in no particles_in_region 1 region box
fix ms all multisphere
run 1
unfix ins
run {free}
dump d all custom 1 near.txt id x y z radius
dump_modify d sort id format "%d %.17g %.17g %.17g %.17g"
run {near}
undump d
dump f all custom 5 far.txt id x y z radius
dump_modify f sort id format "%d %.17g %.17g %.17g %.17g"
run {far}
"""


def frames(path, n):
    rows = [line.split() for line in open(path) if line[:1].isdigit() and len(line.split()) == 5]
    a = np.array(rows, float)
    return a.reshape(-1, n, 5)[:, :, 1:]


def centres_of_mass(xyz, template):
    """Each frame's centre of mass: the template (centred on its mass centre, in the posture)
    fitted onto the frame's sphere centres by the best rotation (Kabsch)."""
    ref = template - template.mean(axis=0)
    out = []
    for f in xyz:
        c = f.mean(axis=0)
        u, _, vt = np.linalg.svd((f - c).T @ ref)
        d = np.sign(np.linalg.det(u @ vt))
        rot = u @ np.diag([1, 1, d]) @ vt
        out.append(c + rot @ (-template.mean(axis=0)))
    return np.array(out)


def liggghts_rise(spheres, mass, inertia, k, e, work):
    rot = posture(k)
    world = (rot @ spheres[:, :3].T).T
    r = spheres[:, 3]
    lowest = float(np.min(world[:, 2] - r))
    z0 = DROP_M - lowest  # the centre of mass above the plane: the lowest point 0.5 m up
    with open(os.path.join(work, "template.txt"), "w") as f:
        for p, rad in zip(world, r):
            f.write(f"{p[0]:.17g} {p[1]:.17g} {p[2]:.17g} {rad:.17g}\n")
    tensor = rot @ np.diag(inertia) @ rot.T
    it = " ".join(f"{v:.17g}" for v in (tensor[0, 0], tensor[0, 1], tensor[0, 2], tensor[1, 1], tensor[1, 2], tensor[2, 2]))
    t_touch = np.sqrt(2 * DROP_M / G)
    free = int(t_touch / DT) - 300
    with open(os.path.join(work, "in.drop"), "w") as f:
        f.write(SCRIPT.format(e=e, dt=DT, n=len(r), mass=f"{mass:.17g}", inertia=it, zlo=z0 - 5e-5, zhi=z0 + 5e-5,
                              free=free, near=3000, far=36000))
    subprocess.run(["liggghts", "-in", "in.drop", "-log", "log.txt", "-echo", "none", "-screen", "screen.txt"], cwd=work, check=True)
    near, far = frames(os.path.join(work, "near.txt"), len(r)), frames(os.path.join(work, "far.txt"), len(r))
    z_low = np.concatenate([np.min(near[:, :, 2] - near[:, :, 3], axis=1), np.min(far[:, :, 2] - far[:, :, 3], axis=1)])
    com = np.concatenate([centres_of_mass(near[:, :, :3], world), centres_of_mass(far[:, :, :3], world)])[:, 2]
    first = int(np.argmax(z_low < 0))  # first frame touching (near.txt: every step)
    z_touch = com[first]
    touching = z_low < 0
    left = first + int(np.argmax(~touching[first:]))  # the first frame off the board again
    peak = z_touch
    for j in range(left, len(com)):
        if touching[j] or (j > left and com[j] < com[j - 1]):
            break
        peak = max(peak, com[j])
    return peak - z_touch


def talus_rise(build, e, work):
    src = os.path.join(ROOT, "examples", "03_flume_clumps", "scenario.toml")
    text = open(src).read().replace('file = "../data/', 'file = "' + os.path.join(ROOT, "examples", "data") + "/")
    text = text.replace("restitution = 0.64", f"restitution = {e}")
    with open(os.path.join(work, "s.toml"), "w") as f:
        f.write(text)
    with open(os.path.join(work, "m.toml"), "w") as f:
        f.write('scenario = "s.toml"\n[[rebound]]\nonto = "board"\nboard_material = "board"\ndrop_height_m = 0.5\npostures = 20\n')
    out = os.path.join(work, "cal")
    subprocess.run([os.path.join(build, "talus"), "calibrate", "rebound", "m.toml", "--out", out, "-q"], cwd=work, check=True)
    rows = [line.strip().split(",") for line in open(os.path.join(out, "rebound_trials.csv"))][1:]
    return np.array([float(r[5]) for r in sorted(rows, key=lambda r: int(r[4]))])


def main():
    build = os.path.abspath(sys.argv[1])
    es = [float(v) for v in sys.argv[2:]] or [0.64, 0.3, 0.19]
    spheres, mass, inertia = peer_clump()
    print(f"the peer clump, middle class: {len(spheres)} spheres, {mass:.7g} kg, principal moments {inertia} kg m2")
    for e in es:
        with tempfile.TemporaryDirectory() as work:
            ours = talus_rise(build, e, work)
            theirs = np.array([liggghts_rise(spheres, mass, inertia, k, e, work) for k in range(20)])
        diff = 1e3 * (ours - theirs)
        print(f"e = {e}: median rise talus {1e3 * np.median(ours):.2f} mm, LIGGGHTS {1e3 * np.median(theirs):.2f} mm "
              f"({np.median(ours) / np.median(theirs) - 1:+.2%}); per posture talus - LIGGGHTS: "
              f"largest {np.max(np.abs(diff)):.3f} mm")
        for k in range(20):
            print(f"  posture {k:2d}: talus {1e3 * ours[k]:8.3f} mm  LIGGGHTS {1e3 * theirs[k]:8.3f} mm  {diff[k]:+.3f}")


if __name__ == "__main__":
    main()
