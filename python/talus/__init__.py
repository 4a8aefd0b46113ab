"""talus from Python: load a scenario, step it and look at its state as numpy arrays, run it as
the command line does, and read run and study folders as tables. docs/python.md has the tour.

    import talus
    s = talus.load("examples/01_plane_avalanche/scenario.toml", set={"time.end_time_s": 0.1})
    sim = talus.Simulation(s, threads=2)
    sim.run_until(0.05)
    z = sim.positions[:, 2].max()          # a read-only view: valid until the next step
    run = talus.run("examples/02_flume_spheres/scenario.toml", out="out/py")
    print(run.summary["runout_m"], run.profile.head())
"""

import os

from ._talus import InputError, PhysicsFault, Scenario, Simulation, StateError, version  # noqa: F401
from . import _talus
from .folders import RunFolder, StudyFolder, read_run, read_study  # noqa: F401

__version__ = version


def _toml_value(v):
    """A Python value as a TOML value, for a --set override."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(e) for e in v) + "]"
    try:  # a numpy number
        return repr(v.item())
    except AttributeError:
        raise TypeError(f"talus: cannot set a key to {v!r} ({type(v).__name__}): give a number, string, bool or list")


def _overrides(set):
    if not set:
        return []
    if isinstance(set, dict):
        return [f"{k}={_toml_value(v)}" for k, v in set.items()]
    return [str(s) for s in set]  # already "key=value", as the command line takes them


def load(path, set=None):
    """The scenario at `path`, with `set` ({"time.dt_s": 5e-6} or ["time.dt_s=5e-6"]) applied as
    --set does; raises talus.InputError naming the file, line and key of every problem."""
    return _talus._load(os.fspath(path), _overrides(set))


def run(path=None, out=None, set=None, threads=0, quiet=True, resume=None):
    """Runs the scenario at `path` (None: the paper's base case) as `talus run` does, into the run
    folder `out` (the same files, the same state hash), and returns it read back (RunFolder).
    resume: a run folder to continue from its newest checkpoint. Raises talus.InputError for a
    scenario with problems and RuntimeError for a run that did not end complete."""
    if out is None and resume is None:
        raise ValueError("talus.run: give out, the run folder to write")
    folder = os.fspath(resume if resume is not None else out)
    if resume is None and path is not None:
        load(path, set)  # every problem of the scenario as an InputError, before the folder is touched
    code = _talus._run("" if path is None else os.fspath(path), "" if resume else folder, _overrides(set),
                       int(threads), bool(quiet), "" if resume is None else folder)
    if code == 2:
        raise InputError(f"talus.run: {path}: the scenario has problems (run.log or the messages above say which)")
    result = RunFolder(folder)
    if code != 0:
        reason = result.summary.get("end_reason") if result.summary else "unknown"
        raise RuntimeError(f"talus.run: {folder}: the run ended with {reason} (exit code {code}); run.log says why")
    return result
