"""A scene built in code: the scenario's tables as Python dicts and lists (numpy arrays welcome),
written as TOML text and loaded with the same checks as a file. The keys are the scenario's own
(`talus keys` lists them, docs/scenario.md explains them), so a scene written in Python and the
same scene written in a file are one scenario, with one state hash.

    s = talus.scene({
        "time": {"dt_s": 1e-5, "end_time_s": 0.2},
        "materials": [{"name": "rock", "density_kgpm3": 2650, "youngs_modulus_pa": 5e7}],
        "walls": [{"type": "plane", "point_m": [0, 0, 0], "normal": [0, 0, 1]}],
        "particles": {"position_m": xyz, "radius_m": 0.01, "material": "rock"},
    })

`particles` may be given by columns, as numpy holds them (position_m an n x 3 array, the
others one value for all or one per particle); they become the scenario's `particles.list`.
"""

import math
import os
import re

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")
# particles.list's keys, in the order a row lists them
_PARTICLE_COLUMNS = ("position_m", "velocity_mps", "angular_velocity_radps", "radius_m", "material", "rotation_locked")


def _plain(v):
    """numpy arrays and numbers as Python lists and numbers."""
    tolist = getattr(v, "tolist", None)
    return tolist() if tolist is not None else v


def _key(k):
    if not isinstance(k, str):
        raise TypeError(f"talus.scene: a key must be a string, got {k!r}")
    return k if _BARE_KEY.match(k) else '"' + k.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _value(v, where):
    v = _plain(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)  # the shortest text that reads back as the same double
    if isinstance(v, str):
        out = v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t")
        out = "".join(f"\\u{ord(c):04x}" if c < " " or c == "\x7f" else c for c in out)  # TOML's control characters
        return '"' + out + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(e, where) for e in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(e, f'{where}.{k}')}" for k, e in v.items()) + "}"
    raise TypeError(f"talus.scene: {where} = {v!r} ({type(v).__name__}): give a number, string, bool, list, "
                    "dict or numpy array")


def _is_table_list(v):
    return isinstance(v, (list, tuple)) and len(v) > 0 and all(isinstance(e, dict) for e in v)


def _table(lines, path, table):
    """`table`'s plain keys under [path], then its sub-tables and arrays of tables."""
    plain = {k: v for k, v in table.items() if not isinstance(v, dict) and not _is_table_list(v)}
    if path and (plain or not table):
        lines.append(f"\n[{path}]")
    for k, v in plain.items():
        if isinstance(v, (list, tuple)) and len(v) > 8:  # long lists one element a line
            lines.append(f"{_key(k)} = [")
            lines.extend(f"  {_value(e, f'{path}.{k}[]')}," for e in v)
            lines.append("]")
        else:
            lines.append(f"{_key(k)} = {_value(v, f'{path}.{k}' if path else k)}")
    for k, v in table.items():
        sub = f"{path}.{_key(k)}" if path else _key(k)
        if isinstance(v, dict):
            _table(lines, sub, v)
        elif _is_table_list(v):
            for e in v:
                lines.append(f"\n[[{sub}]]")
                _table_body(lines, sub, e)


def _table_body(lines, path, table):
    """An element of an array of tables: its keys (sub-tables inline)."""
    for k, v in table.items():
        lines.append(f"{_key(k)} = {_value(v, f'{path}[].{k}')}")


def _particles_by_column(p):
    """{"position_m": (n, 3), "radius_m": r or (n,), ...} as particles.list's rows."""
    xyz = _plain(p["position_m"])
    if not isinstance(xyz, list) or not all(isinstance(r, list) and len(r) == 3 for r in xyz):
        raise ValueError("talus.scene: particles.position_m by columns is an n x 3 array of centres (m)")
    n = len(xyz)
    cols = {}
    for k, v in p.items():
        if k not in _PARTICLE_COLUMNS:
            raise ValueError(f"talus.scene: particles.{k}: by columns, particles take {', '.join(_PARTICLE_COLUMNS)}")
        v = _plain(v)
        vector = k in ("position_m", "velocity_mps", "angular_velocity_radps")
        per_row = isinstance(v, list) and (not vector or (len(v) > 0 and isinstance(v[0], list)))
        if per_row and len(v) != n:
            raise ValueError(f"talus.scene: particles.{k} has {len(v)} rows for {n} centres")
        cols[k] = v if per_row else [v] * n
    return [{k: cols[k][i] for k in _PARTICLE_COLUMNS if k in cols} for i in range(n)]


def to_toml(tables):
    """The scenario's tables (a dict of dicts and lists) as TOML text, as a scenario file holds it."""
    if not isinstance(tables, dict):
        raise TypeError("talus.scene: give the scenario as a dict of its sections")
    tables = dict(tables)
    p = tables.get("particles")
    if isinstance(p, dict) and "position_m" in p:
        tables["particles"] = {"list": _particles_by_column(p)}
    lines = []
    top = {k: v for k, v in tables.items() if not isinstance(v, dict) and not _is_table_list(v)}
    _table(lines, "", top)
    for k, v in tables.items():
        if k in top:
            continue
        if isinstance(v, dict):
            if "list" in v and _is_table_list(v["list"]):  # particles.list: an array of inline tables
                lines.append(f"\n[{_key(k)}]")
                _table_body(lines, k, {q: e for q, e in v.items() if q != "list"})
                lines.append("list = [")
                lines.extend(f"  {_value(e, f'{k}.list[]')}," for e in v["list"])
                lines.append("]")
            else:
                _table(lines, _key(k), v)
        else:
            for e in v:
                lines.append(f"\n[[{_key(k)}]]")
                _table_body(lines, k, e)
    return "\n".join(lines) + "\n"


def source_name(base_dir):
    """The name a scene's messages cite; its folder is where relative file names are found."""
    return os.path.join(os.path.abspath(os.fspath(base_dir or ".")), "<scene built in Python>")
