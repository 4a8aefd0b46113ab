// talus._talus: the compiled half of the Python module (python/talus/__init__.py is the other),
// over the public header include/talus/talus.hpp: load a scenario, build and step a Simulation
// with the GIL released, read its state as read-only numpy views, run a scenario as the CLI
// does. docs/python.md explains the use; tests/python/ checks it against the CLI.
#include <omp.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/steps.hpp"
#include "core/team_wait.hpp"
#include "io/archive.hpp"
#include "talus/talus.hpp"
#include "talus/version.hpp"

namespace py = pybind11;
using namespace talus;

namespace {

// The views a Python program holds of one Simulation's arrays. The engine re-sorts and
// re-allocates its arrays while it steps, so a view held across a step would read freed memory:
// step() refuses while any is held, as numpy's resize() refuses for an array that is referenced.
struct ViewCount {
  int held = 0;
};

// The base object of every view: it keeps the Simulation alive and counts itself while it lives.
class ViewGuard {
 public:
  explicit ViewGuard(std::shared_ptr<ViewCount> c) : count_(std::move(c)) { ++count_->held; }
  ~ViewGuard() { --count_->held; }
  ViewGuard(const ViewGuard&) = delete;
  ViewGuard& operator=(const ViewGuard&) = delete;

 private:
  std::shared_ptr<ViewCount> count_;
};

class PySimulation {
 public:
  PySimulation(const Scenario& s, int threads)
      : threads_(threads), scenario_(s), views_(std::make_shared<ViewCount>()) {
    if (threads_ > 0) omp_set_num_threads(threads_);
    built_ = build_simulation(s);
  }

  // The complete state as bytes: a tag, the resolved scenario's checksum, the engine's state
  // (engine/state_io.cpp), as a checkpoint holds it.
  py::bytes save_state() const {
    ArchiveOut ar;
    ar(std::string(kStateTag));
    ar(scenario_hash(built_.resolved));
    built_.sim->save_state(ar);
    return py::bytes(ar.data());
  }

  // Into a Simulation built afresh from the same scenario, which replaces this one only when the
  // whole state has loaded: a refused or damaged state leaves this one as it was.
  void load_state(const std::string& data) {
    refuse_if_viewed();
    ArchiveIn ar(data, "talus.Simulation.load_state");
    std::string tag;
    ar(tag);
    if (tag != kStateTag) throw CheckpointError("talus.Simulation.load_state: not a state saved by save_state()");
    ar.expect(scenario_hash(built_.resolved), "the scenario (its checksum)");
    BuiltRun fresh = build_simulation(scenario_);
    fresh.sim->load_state(ar);
    if (!ar.done()) throw CheckpointError("talus.Simulation.load_state: bytes left over after the state (damaged)");
    built_ = std::move(fresh);
  }

  Simulation& sim() { return *built_.sim; }

  // n steps in slices, the GIL released during each; between slices a pending Ctrl-C (or any
  // signal Python handles) stops the loop with the state at a whole step.
  void step(std::uint64_t n) {
    refuse_if_viewed();
    if (threads_ > 0) omp_set_num_threads(threads_);
    constexpr std::uint64_t kSlice = 2000;  // a few milliseconds to a second between signal checks
    while (n > 0) {
      const std::uint64_t k = std::min(n, kSlice);
      {
        py::gil_scoped_release release;
        sim().step(k);
      }
      n -= k;
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
  }

  // Steps until the time is `t_s` (to the nearest whole step, as a run's length is rounded).
  void run_until(double t_s) {
    const std::uint64_t target = steps_in(t_s, sim().config().dt_s);
    if (target > sim().steps()) step(target - sim().steps());
  }

  // A read-only view of `count` rows of `cols` values of type T at `data` (row stride in bytes).
  template <class T>
  py::array view(const py::object& self, const T* data, std::size_t count, std::size_t cols, std::size_t stride) {
    // `stride`: bytes from one row to the next (a Vec3 row is 3 doubles).
    auto guard = py::cast(new ViewGuard(views_), py::return_value_policy::take_ownership);
    guard.attr("simulation") = self;  // the Simulation outlives its views
    std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(count)}, strides{static_cast<py::ssize_t>(stride)};
    if (cols > 1) shape.push_back(static_cast<py::ssize_t>(cols)), strides.push_back(sizeof(T));
    py::array a(py::dtype::of<T>(), shape, strides, data, guard);
    a.attr("setflags")(py::arg("write") = false);
    return a;
  }

  int views_held() const { return views_->held; }

 private:
  void refuse_if_viewed() const {
    if (views_->held > 0)
      throw std::runtime_error(
          std::to_string(views_->held) +
          " view(s) of this Simulation's state are still held (positions, velocities, ...): the arrays move while it "
          "steps. Keep a copy (x = sim.positions.copy()) or delete the views (del x) before stepping");
  }

  static constexpr const char* kStateTag = "talus state 1";
  int threads_;
  Scenario scenario_;
  BuiltRun built_;
  std::shared_ptr<ViewCount> views_;
};

std::string toml_text(const toml::table& t) {
  std::ostringstream s;
  s << t;
  return s.str();
}

// An array of the state as numpy sees it: its scalar type and how many per row.
template <class T>
struct Rows {
  using scalar = T;
  static constexpr std::size_t cols = 1;
  static const scalar* first(const T* p) { return p; }
};
template <>
struct Rows<Vec3> {
  using scalar = double;
  static constexpr std::size_t cols = 3;
  static const double* first(const Vec3* p) { return &p->x; }
};
template <>
struct Rows<Quat> {
  using scalar = double;
  static constexpr std::size_t cols = 4;
  static const double* first(const Quat* p) { return &p->w; }
};

// A property that views one array of the spheres' or the clumps' state (`owner`: particles or
// bodies; `member`: the array).
template <class Owner, class T>
auto state_view(const Owner& (Simulation::*owner)() const, std::vector<T> Owner::*member) {
  return [owner, member](py::object self) {
    auto& p = self.cast<PySimulation&>();
    const std::vector<T>& v = (p.sim().*owner)().*member;
    static const T none{};  // an empty array still needs a valid address
    return p.view(self, Rows<T>::first(v.empty() ? &none : v.data()), v.size(), Rows<T>::cols, sizeof(T));
  };
}

}  // namespace

PYBIND11_MODULE(_talus, m) {
  m.doc() = "talus: DEM of rock slope failures (the compiled part; use the talus package)";
  m.attr("version") = kVersion;
  m.attr("team_spin_count") = kTeamSpinCount;  // what __init__.py sets before loading this (core/team_wait.hpp)

  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<PhysicsFault> physics_fault(m, "PhysicsFault", PyExc_RuntimeError);
  static py::exception<CheckpointError> state_error(m, "StateError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      std::string text;
      for (const auto& line : e.messages()) text += (text.empty() ? "" : "\n") + line;
      input_error(text.c_str());  // sets the Python error
    } catch (const PhysicsFault& e) {
      physics_fault(e.what());
    } catch (const CheckpointError& e) {
      state_error(e.what());
    }
  });

  py::class_<ViewGuard>(m, "_ViewGuard", py::dynamic_attr());

  // dynamic_attr: the Python half keeps with it the overrides it was loaded with (for talus.run)
  py::class_<Scenario>(m, "Scenario", "A loaded, validated scenario (talus.load, talus.scene).", py::dynamic_attr())
      .def_readonly("file", &Scenario::file)
      .def_readonly("title", &Scenario::title)
      .def_readonly("dt_s", &Scenario::dt_s)
      .def_readonly("end_time_s", &Scenario::end_time_s)
      .def_property_readonly("flume_mode", [](const Scenario& s) { return s.run.flume; })
      .def_property_readonly("resolved_toml", [](const Scenario& s) { return toml_text(s.resolved); },
                             "The scenario with extends, --set and the defaults applied, as TOML text.")
      .def("__repr__", [](const Scenario& s) { return "<talus.Scenario " + s.file + ">"; });

  m.def(
      "_load",
      [](const std::string& path, const std::vector<std::string>& overrides) {
        return load_scenario_file(path, overrides);
      },
      py::arg("path"), py::arg("overrides"));
  m.def(
      "_loads",
      [](const std::string& text, const std::string& name, const std::vector<std::string>& overrides) {
        return load_scenario_string(text, name, overrides);
      },
      py::arg("text"), py::arg("name"), py::arg("overrides"));

  py::class_<PySimulation>(m, "Simulation", "A built scenario, stepped from Python.")
      .def(py::init<const Scenario&, int>(), py::arg("scenario"), py::arg("threads") = 0)
      .def("step", &PySimulation::step, py::arg("n") = 1, "n time steps (the GIL released; Ctrl-C stops between slices).")
      .def("run_until", &PySimulation::run_until, py::arg("t_s"), "Steps until the time is t_s.")
      .def("save_state", &PySimulation::save_state,
           "The complete state as bytes (a checkpoint's): loaded into a Simulation of the same scenario, every later "
           "step gives the same bits.")
      .def("load_state", &PySimulation::load_state, py::arg("data"),
           "A state from save_state(); raises ValueError for another scenario's or damaged bytes.")
      .def_property_readonly("time", [](PySimulation& p) { return p.sim().time_s(); })
      .def_property_readonly("steps", [](PySimulation& p) { return p.sim().steps(); })
      .def_property_readonly("dt_s", [](PySimulation& p) { return p.sim().config().dt_s; })
      .def_property_readonly("kinetic_energy", [](PySimulation& p) { return p.sim().kinetic_energy().total(); },
                             "Translational and rotational, J.")
      .def_property_readonly("state_hash", [](PySimulation& p) { return p.sim().state_hash(); },
                             "The checksum summary.json gives as state_hash (there in hex).")
      .def_property_readonly("sphere_count", [](PySimulation& p) { return p.sim().particles().size(); })
      .def_property_readonly("clump_count", [](PySimulation& p) { return p.sim().bodies().size(); })
      .def_property_readonly("views_held", &PySimulation::views_held)
      .def_property_readonly("positions", state_view(&Simulation::particles, &Particles::x),
                             "Sphere centres, m: a read-only (n, 3) view, valid until the next step (copy() to keep).")
      .def_property_readonly("velocities", state_view(&Simulation::particles, &Particles::v), "m/s, (n, 3).")
      .def_property_readonly("angular_velocities", state_view(&Simulation::particles, &Particles::w), "rad/s, (n, 3).")
      .def_property_readonly("radii", state_view(&Simulation::particles, &Particles::radius), "m, (n,).")
      .def_property_readonly("ids", state_view(&Simulation::particles, &Particles::tag),
                             "Each sphere's id, fixed for its life (the arrays' order changes as it steps).")
      .def_property_readonly("clump_index", state_view(&Simulation::particles, &Particles::body),
                             "Each sphere's clump as a row of clump_positions, or 4294967295 for a free sphere.")
      .def_property_readonly("clump_ids", state_view(&Simulation::bodies, &Bodies::tag),
                             "Each clump's id, fixed for its life (the VTK's clump_id).")
      .def_property_readonly("clump_positions", state_view(&Simulation::bodies, &Bodies::x), "Centres of mass, m, (m, 3).")
      .def_property_readonly("clump_orientations", state_view(&Simulation::bodies, &Bodies::q),
                             "Unit quaternions (w, x, y, z), body frame to world, (m, 4).")
      .def_property_readonly("clump_masses", state_view(&Simulation::bodies, &Bodies::mass), "kg, (m,).")
      .def_property_readonly("clump_inertia", state_view(&Simulation::bodies, &Bodies::inertia),
                             "Principal moments of inertia, kg m², about the body axes of clump_orientations, (m, 3).")
      .def(
          "contact_forces",
          [](PySimulation& p) {
            const std::vector<ContactForce> list = p.sim().contact_force_list();
            const auto n = static_cast<py::ssize_t>(list.size());
            py::array_t<std::uint32_t> i(n), partner(n);
            py::array_t<bool> wall(n);
            py::array_t<double> point({n, py::ssize_t{3}}), normal({n, py::ssize_t{3}}), force({n, py::ssize_t{3}});
            auto I = i.mutable_unchecked<1>(), P = partner.mutable_unchecked<1>();
            auto W = wall.mutable_unchecked<1>();
            auto X = point.mutable_unchecked<2>(), N = normal.mutable_unchecked<2>(), F = force.mutable_unchecked<2>();
            for (py::ssize_t k = 0; k < n; ++k) {
              const ContactForce& c = list[static_cast<std::size_t>(k)];
              I(k) = c.i, P(k) = c.partner, W(k) = c.wall;
              for (int a = 0; a < 3; ++a) X(k, a) = c.point_m[a], N(k, a) = c.normal[a], F(k, a) = c.force_n[a];
            }
            py::dict d;
            d["i"] = i, d["partner"] = partner, d["wall"] = wall, d["point_m"] = point, d["normal"] = normal,
            d["force_n"] = force;
            return d;
          },
          "Every touching contact (copies): sphere i, its partner (a sphere, or with wall a surface), the point, the "
          "unit normal from the partner to i, the force on i (N).");

  m.def(
      "_run",
      [](const std::string& path, const std::string& out, const std::vector<std::string>& overrides, int threads,
         bool quiet, const std::string& resume) {
        RunOptions o;
        o.scenario_path = path;
        o.out_dir = out;
        o.overrides = overrides;
        o.threads = threads;
        o.quiet = quiet;
        o.resume_dir = resume;
        py::gil_scoped_release release;
        return run_scenario(o);
      },
      py::arg("path"), py::arg("out"), py::arg("overrides"), py::arg("threads"), py::arg("quiet"), py::arg("resume"));
}
