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

# The OpenMP threads' wait, as the talus command runs (src/core/team_wait.hpp: kTeamSpinCount,
# the extension's team_spin_count, which tests/python checks this against): libgomp reads it
# when it is loaded, with the extension below, unless another module loaded it before.
_team_wait_set = "OMP_WAIT_POLICY" not in os.environ and "GOMP_SPINCOUNT" not in os.environ
if _team_wait_set:
    os.environ["GOMP_SPINCOUNT"] = "1000"

from ._talus import InputError, PhysicsFault, Scenario, Simulation, StateError, version  # noqa: F401
from . import _talus
from .folders import RunFolder, StudyFolder, read_run, read_study  # noqa: F401
from .scene import source_name, to_toml  # noqa: F401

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


def _kept(scenario, path, overrides):
    scenario._path, scenario._overrides = path, overrides  # what talus.run needs to run it as loaded
    return scenario


def load(path, set=None):
    """The scenario at `path`, with `set` ({"time.dt_s": 5e-6} or ["time.dt_s=5e-6"]) applied as
    --set does; raises talus.InputError naming the file, line and key of every problem."""
    overrides = _overrides(set)
    return _kept(_talus._load(os.fspath(path), overrides), os.fspath(path), overrides)


def _write_atomic(path, text):
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)  # never a half-written scenario


def loads(text, set=None, path=None, base_dir=None):
    """A scenario from TOML text. With `path`, the text is written there first and loaded as that
    file (talus.run can then run it, and resume it); without, relative file names in it are found
    in `base_dir` (default: the working folder) and it can be stepped but not run into a folder."""
    overrides = _overrides(set)
    if path is not None:
        _write_atomic(os.fspath(path), text)
        return load(path, set)
    try:
        s = _talus._loads(text, source_name(base_dir), overrides)
    except InputError as e:
        raise InputError(f"{e}\n(the lines cited are those of the scene's TOML text: talus.to_toml(tables) for a "
                         "scene built from tables)") from None
    return _kept(s, None, overrides)


def scene(tables, set=None, path=None, base_dir=None):
    """A scenario built in code: `tables` is the scenario's sections as dicts and lists (numpy
    arrays welcome; particles may be given by columns), checked as a file would be. `path` and
    `base_dir` as for talus.loads. docs/python.md, "A scene built in code"."""
    return loads(to_toml(tables), set=set, path=path, base_dir=base_dir)


def run(path=None, out=None, set=None, threads=0, quiet=True, resume=None):
    """Runs the scenario at `path` (None: the paper's base case; or a talus.Scenario that has a
    file, as talus.load or talus.scene(..., path=...) give) as `talus run` does, into the run folder
    `out` (the same files, the same state hash), and returns it read back (RunFolder).
    resume: a run folder to continue from its newest checkpoint. Raises talus.InputError for a
    scenario with problems and RuntimeError for a run that did not end complete."""
    if out is None and resume is None:
        raise ValueError("talus.run: give out, the run folder to write")
    if isinstance(path, Scenario):
        if getattr(path, "_path", None) is None:
            raise ValueError("talus.run: this scenario was built in code without a file; a run folder records the "
                             "file its run came from (to resume it): build it with talus.scene(tables, path=...)")
        if set:
            raise ValueError("talus.run: give set when loading the scenario, not again here")
        path, set = path._path, path._overrides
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
