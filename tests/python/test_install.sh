#!/bin/bash
# `cmake --install BUILD --component python --prefix DIR` gives a package that Debian's Python
# imports from DIR's dist-packages alone (no build folder on the path), with every module the
# package has (a file added to python/talus/ and not to the install rule fails here).
set -eu
build=$1; tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --component python --prefix "$tmp/prefix" > /dev/null
site=$(echo "$tmp"/prefix/lib/python3.*/dist-packages)
cd "$tmp"
PYTHONPATH=$site /usr/bin/python3 - "$site" "$(dirname "$0")/../../python/talus" <<'PY'
import os, sys
import talus, talus.folders, talus.scene
site, source = sys.argv[1], sys.argv[2]
assert talus.__file__.startswith(site), talus.__file__
shipped = {f for f in os.listdir(os.path.join(site, "talus")) if f.endswith(".py")}
wanted = {f for f in os.listdir(source) if f.endswith(".py")}
assert shipped == wanted, f"installed {sorted(shipped)}, the package has {sorted(wanted)}"
s = talus.scene({"time": {"dt_s": 1e-5, "end_time_s": 0.01}, "domain": {"min_m": [-1, -1, -1], "max_m": [1, 1, 1]},
                 "materials": {"rock": {"youngs_modulus_pa": 5e7, "poisson_ratio": 0.3, "density_kgpm3": 2650}},
                 "pairs": [{"materials": ["rock", "rock"], "restitution": 0.5, "friction": 0.5}],
                 "particles": {"position_m": [[0.0, 0.0, 0.1]], "radius_m": 0.01, "material": "rock"}})
sim = talus.Simulation(s, threads=1)
sim.step(100)  # in free fall from rest: z = 0.1 - g t^2 / 2, to the integrator's O(dt)
assert abs(sim.positions[0, 2] - (0.1 - 0.5 * 9.81 * sim.time**2)) < 1e-5, sim.positions[0, 2]
print("installed talus", talus.__version__, "OK")
PY
