"""Run folders and study folders read back: through the run folder's manifest.json (which files
a run wrote, its units, the flume's geometry) and summary.json, each CSV as a pandas DataFrame.
`talus plot` reads folders through this file too (tools/talusplot/folders.py is a link to it);
docs/run_folder.md lists every file."""

import json
import os


def _pandas():
    import pandas  # Debian's python3-pandas; imported on first use, so that `import talus` is fast
    return pandas


def read_csv(path, as_text=False):
    """A talus CSV as a DataFrame: comment lines (#) skipped, numbers read back to the same doubles
    (round_trip); as_text: every cell as the file writes it (a string, "" where empty)."""
    if as_text:
        return _pandas().read_csv(path, comment="#", dtype=str, keep_default_na=False)
    return _pandas().read_csv(path, comment="#", float_precision="round_trip")


def _json(path):
    if not os.path.isfile(path):
        return None
    with open(path, encoding="utf-8") as f:
        return json.load(f)


class RunFolder:
    """A run folder that `talus run` (or talus.run) wrote: `summary` (dict), `manifest` (dict),
    `files` (the names present), and each CSV as a DataFrame: `table(name)`, or the attributes
    `profile`, `map`, `front`, `dead_zone`, `wall_loads`, `sections`, `camera`, `clumps`,
    `particles`, `lost` (None where the run did not write that file); `camera_setup` (camera.json).
    A folder of a talus from before the manifest (0.1) reads with an empty manifest."""

    _tables = {"profile": "deposition_profile.csv", "map": "deposition_map.csv", "front": "front.csv",
               "dead_zone": "dead_zone.csv", "wall_loads": "wall_loads.csv", "sections": "sections.csv",
               "camera": "camera.csv", "clumps": "clumps.csv", "particles": "particles.csv", "lost": "lost.csv"}

    def __init__(self, path):
        self.path = os.fspath(path)
        self.manifest = _json(os.path.join(self.path, "manifest.json"))
        if self.manifest is None:
            if not any(os.path.isfile(os.path.join(self.path, n)) for n in ("summary.json", "scenario.toml")):
                raise FileNotFoundError(f"{self.path}: no manifest.json, summary.json or scenario.toml: not a talus run "
                                        "folder")
            self.manifest = {}  # an older talus's folder
        self.summary = _json(os.path.join(self.path, "summary.json"))  # None: a run still going (or killed)
        self.camera_setup = _json(os.path.join(self.path, "camera.json"))
        self.files = sorted(n for n in os.listdir(self.path) if not n.startswith("."))
        self._cache = {}

    @property
    def complete(self):
        """Whether the run ended in a complete way (its end reason, as the manifest declares them)."""
        if not self.summary:
            return False
        reason = self.summary.get("end_reason")
        return bool(self.manifest.get("end_reasons", {}).get(reason, {}).get("complete"))

    @property
    def state_hash(self):
        """The final state's checksum as an integer (summary.json writes it in hex)."""
        return int(self.summary["state_hash"], 16) if self.summary else None

    def table(self, name):
        """A CSV of the folder as a DataFrame (comment lines starting with # skipped), or None."""
        if name not in self._cache:
            p = os.path.join(self.path, name)
            self._cache[name] = read_csv(p) if os.path.isfile(p) else None
        return self._cache[name]

    def __getattr__(self, attr):
        if attr in RunFolder._tables:
            return self.table(RunFolder._tables[attr])
        raise AttributeError(attr)

    def __repr__(self):
        end = self.summary.get("end_reason") if self.summary else "not ended"
        return f"<talus.RunFolder {self.path}: {end}>"


class StudyFolder:
    """A study folder that `talus study` wrote: `results` (results.csv as a DataFrame, one row per
    run), `summary` (summary.csv, one row per point), `study` (study.json), and `run(name)`, each
    run's RunFolder."""

    def __init__(self, path):
        self.path = os.fspath(path)
        jpath = os.path.join(self.path, "study.json")
        if not os.path.isfile(jpath):
            raise FileNotFoundError(f"{self.path}: no study.json: not a talus study folder")
        self.study = _json(jpath)
        rpath, spath = os.path.join(self.path, "results.csv"), os.path.join(self.path, "summary.csv")
        self.results = read_csv(rpath) if os.path.isfile(rpath) else None
        self.summary = read_csv(spath) if os.path.isfile(spath) else None

    def text_rows(self, name):
        """results.csv or summary.csv as a list of dicts of the file's own text (for tables)."""
        p = os.path.join(self.path, name)
        return read_csv(p, as_text=True).to_dict("records") if os.path.isfile(p) else []

    def run(self, name):
        return RunFolder(os.path.join(self.path, "runs", name))

    def __repr__(self):
        n = 0 if self.results is None else len(self.results)
        return f"<talus.StudyFolder {self.path}: {n} runs in results.csv>"


def read_run(path):
    """The run folder at `path` (talus.RunFolder)."""
    return RunFolder(path)


def read_study(path):
    """The study folder at `path` (talus.StudyFolder)."""
    return StudyFolder(path)
