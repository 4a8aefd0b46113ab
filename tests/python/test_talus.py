"""The Python module against the command line: the same state hash on 1 and 2 threads, numpy
views that hold the engine's values (against the run's VTK), input errors that cite their line,
talus.run's folder read back as the CLI's files hold it, and the guard on views held across a
step. Run by ctest (python_module) with PYTHONPATH at the build's python/ folder."""

import glob
import json
import os
import subprocess

import numpy as np
import pytest

import talus

ROOT = os.environ.get("TALUS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
TALUS = os.environ.get("TALUS_EXE", os.path.join(ROOT, "build", "talus"))
EX01 = os.path.join(ROOT, "examples", "01_plane_avalanche", "scenario.toml")
FLUME = os.path.join(ROOT, "tests", "run", "flume.toml")
SHORT = {"time.end_time_s": 0.03, "time.output_interval_s": 0.03}


def cli(scenario, out, sets, threads=2):
    args = [TALUS, "run", scenario, "--out", str(out), "--quiet", "--threads", str(threads)]
    for k, v in sets.items():
        args += ["--set", f"{k}={talus._toml_value(v)}"]
    subprocess.run(args, check=True)
    with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
        return json.load(f)


def test_stepping_from_python_gives_the_cli_state_hash(tmp_path):
    summary = cli(EX01, tmp_path / "cli", dict(SHORT, **{"output.vtk": False}))
    for threads in (1, 2):
        sim = talus.Simulation(talus.load(EX01, set=SHORT), threads=threads)
        sim.run_until(0.03)
        assert sim.steps == 3000
        assert sim.state_hash == int(summary["state_hash"], 16), f"{threads} thread(s)"
    # Stepped in other slices (the module steps in slices of its own between signal checks).
    sim = talus.Simulation(talus.load(EX01, set=SHORT), threads=2)
    for n in (1, 999, 2000):
        sim.step(n)
    assert sim.state_hash == int(summary["state_hash"], 16)


def test_views_hold_the_engine_values_the_vtk_has(tmp_path):
    vtk = pytest.importorskip("vtk")
    cli(EX01, tmp_path / "cli", SHORT)
    last = sorted(glob.glob(str(tmp_path / "cli" / "particles_*.vtp")))[-1]
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(last)
    reader.Update()
    data = reader.GetOutput()
    from vtk.util.numpy_support import vtk_to_numpy
    points = vtk_to_numpy(data.GetPoints().GetData())
    ids = vtk_to_numpy(data.GetPointData().GetArray("id"))
    radius = vtk_to_numpy(data.GetPointData().GetArray("radius"))
    sim = talus.Simulation(talus.load(EX01, set=SHORT), threads=2)
    sim.run_until(0.03)
    order = np.argsort(sim.ids)
    assert len(order) == len(ids) == 600
    vorder = np.argsort(ids)
    np.testing.assert_array_equal(sim.ids[order], ids[vorder])
    np.testing.assert_array_equal(sim.positions[order], points[vorder])  # bit for bit
    np.testing.assert_array_equal(sim.radii[order], radius[vorder])
    assert not sim.positions.flags.writeable
    assert sim.positions.base is not None  # a view, not a copy


def test_a_view_held_across_a_step_is_refused():
    sim = talus.Simulation(talus.load(EX01, set=SHORT), threads=1)
    x = sim.positions[:, 2]
    with pytest.raises(RuntimeError, match="still held"):
        sim.step(1)
    kept = x.copy()
    del x
    sim.step(1)  # no view left: it steps
    assert sim.steps == 1 and sim.views_held == 0
    assert kept.shape == (600,)


def test_an_input_error_names_the_file_line_and_key(tmp_path):
    bad = tmp_path / "bad.toml"
    text = open(EX01, encoding="utf-8").read().replace("dt_s = 1e-5", "dt_s = -1e-5")
    bad.write_text(text)
    line = text.splitlines().index("dt_s = -1e-5") + 1
    with pytest.raises(talus.InputError, match=rf"bad.toml:{line}: time.dt_s = -1e-05"):
        talus.load(bad)
    with pytest.raises(talus.InputError, match="--set: time.dt_s"):
        talus.load(EX01, set={"time.dt_s": 0})
    with pytest.raises(talus.InputError):
        talus.run(bad, out=tmp_path / "never")
    assert not (tmp_path / "never").exists()  # refused before the folder is made


def test_run_gives_the_cli_folder_and_reads_it_back(tmp_path):
    sets = {"run.mode": "flume", "run.settle_max_s": 0.05, "run.max_time_s": 0.15, "output.vtk": False}
    summary = cli(FLUME, tmp_path / "cli", sets)
    run = talus.run(FLUME, out=tmp_path / "py", set=sets, threads=2)
    assert run.state_hash == int(summary["state_hash"], 16)
    assert run.complete and run.summary["end_reason"] == summary["end_reason"]
    assert run.summary["runout_m"] == summary["runout_m"]
    raw = np.loadtxt(tmp_path / "py" / "deposition_profile.csv", delimiter=",", comments="#", skiprows=2)
    assert list(run.profile.columns[:2]) == ["x_m", "mean_height_m"]
    np.testing.assert_array_equal(run.profile.to_numpy(), raw)
    assert run.manifest["flume"]["slope_length_m"] == 1.0
    assert run.front is None  # no camera in this run: no front.csv
    again = talus.read_run(tmp_path / "cli")
    assert again.summary == summary


def test_the_python_sweep_gives_the_study_results(tmp_path):
    pd = pytest.importorskip("pandas")
    example = os.path.join(ROOT, "examples", "11_python")
    subprocess.run([TALUS, "study", os.path.join(example, "study.toml"), "--out", str(tmp_path / "study"), "--quiet"],
                   check=True)
    subprocess.run(["/usr/bin/python3", os.path.join(example, "sweep.py"), str(tmp_path / "py")], check=True,
                   stdout=subprocess.DEVNULL, env=dict(os.environ))
    study = talus.read_study(tmp_path / "study").results.sort_values(["pairs[1].friction", "seed"])
    ours = pd.read_csv(tmp_path / "py" / "results.csv", float_precision="round_trip").sort_values(["pairs[1].friction", "seed"])
    assert len(study) == len(ours) == 6
    for col in ["pairs[1].friction", "seed", "end_reason", "runout_m", "max_runout_m", "floor_centroid_m",
                "mass_on_floor_kg", "steps", "state_hash"]:
        assert study[col].reset_index(drop=True).equals(ours[col].reset_index(drop=True)), col  # NaN: no runout
    assert study["runout_m"].notna().sum() >= 4  # most runs leave a deposit two layers deep


def test_ctrl_c_stops_a_step_loop_at_a_whole_step():
    import signal
    import time

    def interrupt(*_):
        raise KeyboardInterrupt

    sim = talus.Simulation(talus.load(EX01), threads=1)
    old = signal.signal(signal.SIGALRM, interrupt)  # as Ctrl-C would: a Python handler that raises
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.3)
        t0 = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            sim.step(10**8)
        assert time.monotonic() - t0 < 10
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    assert 0 < sim.steps < 10**8 and sim.steps % 2000 == 0  # between slices
    before = sim.steps
    sim.step(5)
    assert sim.steps == before + 5


def test_clump_views_describe_rigid_bodies():
    sim = talus.Simulation(talus.load(os.path.join(ROOT, "examples", "03_flume_clumps", "scenario.toml")), threads=2)
    sim.step(200)
    q = sim.clump_orientations
    assert q.shape == (sim.clump_count, 4) and sim.clump_count > 100
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    index = sim.clump_index
    assert sim.sphere_count == 6 * sim.clump_count and (index < sim.clump_count).all()
    # every sphere near its own clump's centre (the peer's clump: within 0.03 m), and the ids unique
    reach = np.linalg.norm(sim.positions - sim.clump_positions[index], axis=1)
    assert reach.max() < 0.03
    assert len(np.unique(sim.clump_ids)) == sim.clump_count
    del q, index


def test_a_saved_state_steps_on_to_the_same_bits():
    sim = talus.Simulation(talus.load(EX01, set=SHORT), threads=2)
    sim.step(1000)
    saved = sim.save_state()
    sim.step(2000)
    expected = sim.state_hash
    other = talus.Simulation(talus.load(EX01, set=SHORT), threads=1)
    other.load_state(saved)
    assert other.steps == 1000
    other.step(2000)
    assert other.state_hash == expected
    with pytest.raises(talus.StateError, match="scenario"):  # another scenario's state
        talus.Simulation(talus.load(EX01, set=dict(SHORT, **{"pairs[0].friction": 0.4})), threads=1).load_state(saved)
    with pytest.raises(talus.StateError):  # truncated
        other.load_state(saved[: len(saved) // 2])
    assert other.state_hash == expected  # a refused state leaves the simulation as it was


def drop_scene(restitution, heights_m, dt_s=2e-6):
    """Spheres of 10 mm dropped from rest onto a floor, built in code (particles by columns)."""
    xyz = np.array([[0.05 * k, 0.0, h] for k, h in enumerate(heights_m)])
    return {"time": {"dt_s": dt_s, "end_time_s": 1.0},
            "physics": {"gravity_mps2": [0.0, 0.0, -9.81]},
            "domain": {"min_m": [-0.1, -0.1, -0.05], "max_m": [0.05 * len(heights_m) + 0.1, 0.1, 0.3]},
            "materials": {"rock": {"youngs_modulus_pa": 5e7, "poisson_ratio": 0.3, "density_kgpm3": 2650.0}},
            "pairs": [{"materials": ["rock", "rock"], "restitution": restitution, "friction": 0.5}],
            "walls": [{"type": "plane", "name": "floor", "material": "rock", "point_m": [0, 0, 0], "normal": [0, 0, 1]}],
            "particles": {"position_m": xyz, "radius_m": 0.01, "material": "rock"}}


def test_a_scene_built_in_code_falls_and_rebounds_as_the_physics_says():
    g, r, e = 9.81, 0.01, 0.5
    heights = [0.05, 0.08]
    sim = talus.Simulation(talus.scene(drop_scene(e, heights)), threads=1)
    assert sim.sphere_count == 2
    sim.run_until(0.05)  # in free fall: z = z0 - g t^2 / 2 (to the integrator's O(dt) error)
    order = np.argsort(sim.ids)
    np.testing.assert_allclose(sim.positions[order, 2], np.array(heights) - 0.5 * g * sim.time**2, atol=2e-6)
    # The highest point after the first bounce: (e v)^2 / (2 g) above the height at contact.
    top = np.full(2, -np.inf)
    touched = np.zeros(2, bool)
    while sim.time < 0.30:
        sim.step(200)
        z = sim.positions[np.argsort(sim.ids), 2]
        touched |= z < r
        top = np.where(touched, np.maximum(top, z), top)
        del z
    expected = e**2 * (np.array(heights) - r)
    np.testing.assert_allclose(top - r, expected, rtol=0.03)


def test_a_scene_built_in_code_is_the_same_scenario_as_its_file(tmp_path):
    import tomllib
    with open(EX01, "rb") as f:
        tables = tomllib.load(f)
    tables["time"].update(end_time_s=0.03, output_interval_s=0.03)
    tables["output"] = {"vtk": False}
    from_file = talus.Simulation(talus.load(EX01, set=dict(SHORT, **{"output.vtk": False})), threads=2)
    from_code = talus.Simulation(talus.scene(tables), threads=2)
    from_file.step(1000), from_code.step(1000)
    assert from_code.state_hash == from_file.state_hash
    # Run into a folder: the scene needs a file of its own, which the run folder then records.
    with pytest.raises(ValueError, match="path="):
        talus.run(talus.scene(tables), out=tmp_path / "never")
    s = talus.scene(tables, path=tmp_path / "scene.toml")
    run = talus.run(s, out=tmp_path / "run", threads=2)
    summary = cli(EX01, tmp_path / "cli", dict(SHORT, **{"output.vtk": False}))
    assert run.state_hash == int(summary["state_hash"], 16)


def test_a_scene_with_problems_raises_naming_the_key():
    bad = drop_scene(1.5, [0.05])
    with pytest.raises(talus.InputError, match=r"restitution") as err:
        talus.scene(bad)
    assert "talus.to_toml" in str(err.value)  # where the cited lines are
    with pytest.raises(TypeError, match="particles"):
        talus.scene(dict(drop_scene(0.5, [0.05]), particles={"position_m": [[0, 0, 0.05]], "radius_m": object()}))
    with pytest.raises(ValueError, match="rows"):
        talus.scene(dict(drop_scene(0.5, [0.05]), particles={"position_m": [[0, 0, 0.05]], "radius_m": [0.01, 0.02]}))


def test_to_toml_reads_back_as_the_same_tables():
    import tomllib
    tables = {"title": 'quote " backslash \\ newline \n tab \t control \x01 del \x7f',
              "time": {"dt_s": 1e-5, "end_time_s": 0.1},
              "materials": {"rock": {"youngs_modulus_pa": 5e7, "density_kgpm3": np.float64(2650.0)},
                            "odd key.with dot": {"poisson_ratio": 0.3}},
              "walls": [{"type": "plane", "point_m": np.zeros(3), "normal": [0, 0, 1], "flag": True}],
              "clumps": {"r": {"spheres": list(np.arange(12) * 0.1)}},
              "physics": {"gravity_mps2": [0.0, 0.0, -9.81], "inf_speed": float("inf")}}
    back = tomllib.loads(talus.to_toml(tables))
    expected = dict(tables)
    expected["materials"] = {"rock": {"youngs_modulus_pa": 5e7, "density_kgpm3": 2650.0},
                             "odd key.with dot": {"poisson_ratio": 0.3}}
    expected["walls"] = [{"type": "plane", "point_m": [0.0, 0.0, 0.0], "normal": [0, 0, 1], "flag": True}]
    assert back == expected


def test_read_run_takes_a_folder_from_before_the_manifest_and_refuses_a_stranger(tmp_path):
    import shutil
    sets = {"run.mode": "flume", "run.settle_max_s": 0.05, "run.max_time_s": 0.15, "output.vtk": False}
    cli(FLUME, tmp_path / "run", sets)
    old = tmp_path / "old"
    shutil.copytree(tmp_path / "run", old)
    os.remove(old / "manifest.json")  # as talus wrote folders before the manifest
    folder = talus.read_run(old)
    assert folder.manifest == {} and folder.summary["end_reason"] == "max_time"
    np.testing.assert_array_equal(folder.profile.to_numpy(), talus.read_run(tmp_path / "run").profile.to_numpy())
    (tmp_path / "stranger").mkdir()
    (tmp_path / "stranger" / "notes.txt").write_text("not a run")
    with pytest.raises(FileNotFoundError, match="not a talus run folder"):
        talus.read_run(tmp_path / "stranger")
    # talus plot reads the same folders the same way: the old one gives its deposition figure
    subprocess.run([TALUS, "plot", str(old), "--out", str(tmp_path / "fig")], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    assert (tmp_path / "fig" / "deposition.png").stat().st_size > 10000
    assert subprocess.run([TALUS, "plot", str(tmp_path / "stranger")], capture_output=True).returncode != 0


def test_an_angular_rock_without_a_sphere_count_gets_its_own_default():
    tables = {"time": {"dt_s": 1e-5, "end_time_s": 0.01},
              "domain": {"min_m": [-0.5, -0.5, -0.1], "max_m": [0.5, 0.5, 0.5]},
              "materials": {"rock": {"youngs_modulus_pa": 5e7, "poisson_ratio": 0.3, "density_kgpm3": 2700.0}},
              "pairs": [{"materials": ["rock", "rock"], "restitution": 0.5, "friction": 0.5}],
              "clumps": {"a": {"shape": "rounded_box"}},
              "insert": [{"material": "rock", "clump": "a", "corner_m": [-0.2, -0.2, 0.05],
                          "edges_m": [0.4, 0, 0, 0, 0.4, 0, 0, 0, 0.3], "count": 5, "class_sizes_m": [0.03]}]}
    s = talus.scene(tables)
    assert "sphere_count = 27" in s.resolved_toml
    sim = talus.Simulation(s, threads=1)
    assert sim.clump_count == 5 and sim.sphere_count == 5 * 27
    # the class size is the box's intermediate extent 2b: 0.03 m across, 0.04 m long, 0.022 m thick
    index = sim.clump_index.copy()
    k = index == 0
    r = sim.radii[k].copy()
    assert np.isclose(r.max(), 0.022 / 2) and np.isclose(r.min(), 0.5 * 0.022 / 2)  # the core, the grid


def test_team_wait_as_the_command_line_runs():
    # __init__.py sets the OpenMP wait before loading the extension: the C++ constant's value.
    if not talus._team_wait_set:
        pytest.skip("the user's OMP_WAIT_POLICY or GOMP_SPINCOUNT: kept")
    assert os.environ["GOMP_SPINCOUNT"] == talus._talus.team_spin_count
