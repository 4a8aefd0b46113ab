#!/usr/bin/python3
"""Fails when an include in src/ runs back up the layers (ARCHITECTURE.md, "Layers"):
a folder may include its own headers and those of lower layers, never a higher one or a
sibling of its own layer."""
import pathlib
import re
import sys

LAYERS = [
    ["core"],
    ["particles", "geometry"],
    ["contact"],
    ["neighbor", "integrate", "io", "analysis"],
    ["engine"],
    ["scenario"],
    ["run", "calibrate"],
    ["study"],
]
RANK = {folder: r for r, folders in enumerate(LAYERS) for folder in folders}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/[^"]+"', re.M)

src = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "src")
bad = []
for path in sorted(src.rglob("*")):
    if path.suffix not in {".hpp", ".cpp", ".in"}:
        continue
    own = path.relative_to(src).parts[0]
    if own not in RANK:
        bad.append(f"{path}: folder '{own}' is in no layer (add it to tests/layers/check_layers.py)")
        continue
    for m in INCLUDE.finditer(path.read_text()):
        target = m.group(1)
        if target == own or target == "talus":  # talus/: generated (version, base case)
            continue
        if target not in RANK:
            bad.append(f"{path}: includes '{m.group(0).strip()}' from no known layer")
        elif RANK[target] >= RANK[own]:
            bad.append(f"{path}: '{own}' (layer {RANK[own]}) includes '{target}' (layer {RANK[target]}): "
                       "an include may only run down the layers")
for line in bad:
    print(line)
print(f"{'FAIL' if bad else 'OK'}: {len(bad)} include(s) against the layers")
sys.exit(1 if bad else 0)
