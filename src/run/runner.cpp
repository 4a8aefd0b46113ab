#include "run/runner.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "core/error.hpp"
#include "io/stl.hpp"
#include "core/memory.hpp"
#include "io/atomic_file.hpp"
#include "io/json.hpp"
#include "io/vtk.hpp"
#include "run/camera.hpp"
#include "run/frames.hpp"
#include "run/protocol.hpp"
#include "run/report.hpp"
#include "scenario/build.hpp"
#include "talus/base_case.hpp"
#include "talus/version.hpp"

namespace talus {
namespace {

std::atomic<int> g_stop{0};
extern "C" void on_signal(int) { g_stop.store(1); }

// Throughput used for the wall-time estimate of `talus check`: the benchmark's lowest figure
// per thread on the reference 2-core machine (bench/JOURNAL.md), so the estimate errs long.
constexpr double kEstimatedSphereStepsPerThreadPerS = 8e6;

std::string display_name(const RunOptions& opt) {
  return opt.scenario_path.empty() ? std::string(kBaseCaseName) : opt.scenario_path;
}

// Loads and builds; on bad input prints every problem and returns false.
bool load_and_build(const RunOptions& opt, Scenario& sc, BuiltRun& built, const char* consequence) {
  try {
    sc = opt.scenario_path.empty() ? load_scenario_string(kBaseCaseToml, kBaseCaseName, opt.overrides)
                                   : load_scenario_file(opt.scenario_path, opt.overrides);
    built = build_simulation(sc);
  } catch (const InputError& e) {
    for (const auto& m : e.messages()) std::fprintf(stderr, "%s\n", m.c_str());
    std::fprintf(stderr, "talus: %zu problem(s) in %s%s\n", e.messages().size(), display_name(opt).c_str(),
                 consequence);
    return false;
  }
  return true;
}

}  // namespace

int check_scenario(const RunOptions& opt) {
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  Scenario sc;
  BuiltRun built;
  if (!load_and_build(opt, sc, built, "")) return kExitInputError;
  Simulation& sim = *built.sim;
  sim.step(0);  // builds the contact lists: the memory figure includes them
  const std::size_t ns = sim.particles().size();
  // Flume mode ends at rest; the bound is settling and flow at their longest.
  const double sim_s = sc.run.flume ? sc.run.settle_max_s + sc.run.max_time_s : sc.end_time_s;
  const auto steps = static_cast<std::uint64_t>(std::llround(sim_s / sc.dt_s));
  const int threads = omp_get_max_threads();
  const double est = static_cast<double>(ns) * static_cast<double>(steps) /
                     (kEstimatedSphereStepsPerThreadPerS * std::min(threads, 2) * (threads > 1 ? 0.8 : 1.0));
  std::printf("%s: OK\n", opt.scenario_path.c_str());
  std::printf("  particles        %zu (%zu clumps, %zu free spheres), %zu spheres in all, %.4g kg\n",
              sim.particle_count(), sim.bodies().size(), sim.particle_count() - sim.bodies().size(),
              ns, sim.total_mass_kg());
  std::printf("  walls            %zu, meshes %zu (%zu triangles)\n", sim.walls().size(), sim.meshes().meshes.size(),
              sim.meshes().size());
  std::printf("  time step        %s\n", built.timestep.summary().c_str());
  for (const auto& w : built.warnings) std::printf("  %s\n", w.c_str());
  std::printf("  run              %s%.4g s simulated = %llu steps, output every %.4g s\n",
              sc.run.flume ? "settle + flow until at rest, at most " : "", sim_s,
              static_cast<unsigned long long>(steps), sc.output_interval_s);
  std::printf("  memory           %.1f MiB for particles and contact lists at the start (%.0f bytes per sphere)\n",
              static_cast<double>(sim.memory_bytes()) / (1024.0 * 1024.0),
              ns ? static_cast<double>(sim.memory_bytes()) / static_cast<double>(ns) : 0.0);
  std::printf("  wall time        %s%.0f s on %d thread%s (estimate at %.0f million sphere-steps/s per thread)\n",
              sc.run.flume ? "at most about " : "about ", est, threads, threads == 1 ? "" : "s", kEstimatedSphereStepsPerThreadPerS / 1e6);
  return 0;
}

namespace {

// Whether a file in the output folder is one talus writes (or its .tmp): an earlier run's,
// removed before this one writes, so that no old frame or lost.csv stands beside a new summary.
bool is_talus_output(const std::string& name) {
  static const char* kFiles[] = {"scenario.toml", "summary.json", "run.log", "lost.csv", "clumps.csv", "flume.stl",
                                 "deposition_profile.csv", "deposition_map.csv", "camera.csv", "camera.json",
                                 "front.csv", "wall_loads.csv", "sections.csv", "dead_zone.csv", "particles.pvd",
                                 "walls.pvd", "clumps.pvd", "forces.pvd"};
  std::string n = name;
  if (n.size() > 4 && n.compare(n.size() - 4, 4, ".tmp") == 0) n.resize(n.size() - 4);
  for (const char* f : kFiles)
    if (n == f) return true;
  for (const char* stem : {"particles_", "walls_", "clumps_", "forces_"}) {  // STEM NNNNNN.vtp
    const std::size_t k = std::strlen(stem);
    if (n.size() == k + 10 && n.compare(0, k, stem) == 0 && n.compare(n.size() - 4, 4, ".vtp") == 0 &&
        std::all_of(n.begin() + static_cast<std::ptrdiff_t>(k), n.end() - 4, [](char c) { return c >= '0' && c <= '9'; }))
      return true;
  }
  return false;
}

// The output folder, emptied of an earlier run's files (others are left alone), the resolved
// scenario.toml and, with [flume], the generated geometry; an empty path when the folder cannot
// be made or emptied. `removed` counts the earlier run's files.
std::optional<std::filesystem::path> prepare_output(const RunOptions& opt, const Scenario& sc, const Simulation& sim,
                                                    std::size_t& removed) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "error: cannot create output folder %s: %s\n", opt.out_dir.c_str(), ec.message().c_str());
    return std::nullopt;
  }
  const fs::path out(opt.out_dir);
  removed = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(out, ec)) {
    if (!e.is_regular_file(ec) || !is_talus_output(e.path().filename().string())) continue;
    if (!fs::remove(e.path(), ec) || ec) {
      std::fprintf(stderr, "error: cannot remove %s, an earlier run's output: %s\n", e.path().c_str(),
                   ec ? ec.message().c_str() : "not removed");
      return std::nullopt;
    }
    ++removed;
  }
  std::ostringstream os;
  os << "# Fully resolved scenario: " << display_name(opt) << " with overrides and defaults\n";
  for (const auto& o : opt.overrides) os << "# --set " << o << "\n";
  os << sc.resolved << "\n";
  write_file_atomic((out / "scenario.toml").string(), os.str());
  if (sc.flume && sc.write_flume_geometry) {
    // Every board as built at t = 0, one STL to open in ParaView or to re-use as meshes.
    TriangleMesh all;
    for (const MeshWall& w : sim.meshes().meshes) {
      const auto base = static_cast<std::uint32_t>(all.vertices.size());
      all.vertices.insert(all.vertices.end(), w.mesh.vertices.begin(), w.mesh.vertices.end());
      for (const auto& t : w.mesh.triangles) all.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    }
    write_file_atomic((out / "flume.stl").string(), stl_binary(all, "talus flume"));
  }
  return out;
}

// The live progress line on a terminal, at most twice a second.
class Progress {
 public:
  explicit Progress(bool tty) : tty_(tty), t0_(std::chrono::steady_clock::now()), last_(t0_) {}
  void show(const Simulation& sim, const RunProtocol& protocol) {
    const auto now = std::chrono::steady_clock::now();
    if (!tty_ || now - last_ <= std::chrono::milliseconds(500)) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - t0_).count();
    const double sps = static_cast<double>(sim.steps()) / el;
    if (protocol.flume())
      std::fprintf(stderr, "\r  %s t = %.4f s   %.0f steps/s   KE %.3e J   ", protocol.released() ? "flowing" : "settling",
                   sim.time_s() - (protocol.released() ? protocol.release_time_s() : 0.0), sps,
                   sim.kinetic_energy().total());
    else
      std::fprintf(stderr, "\r  t = %.4f / %.4f s   %.0f steps/s   ETA %.0f s   KE %.3e J   ", sim.time_s(),
                   static_cast<double>(protocol.total_steps()) * sim.config().dt_s, sps,
                   static_cast<double>(protocol.total_steps() - sim.steps()) / std::max(sps, 1e-9),
                   sim.kinetic_energy().total());
  }
  double elapsed_s() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

 private:
  bool tty_;
  std::chrono::steady_clock::time_point t0_, last_;
};

// Steps from frame to frame and check to check until the protocol ends the run, a physics
// fault stops it, or Ctrl-C / SIGTERM asks (then after the current frame). Sets end_reason and
// wall_s; returns the exit code.
int step_to_end(Simulation& sim, RunProtocol& protocol, FrameWriter& frames, Camera& camera, Log& log, bool tty,
                RunEnd& end, std::uint64_t frame_steps) {
  constexpr std::uint64_t never = RunProtocol::kNever;
  const std::uint64_t total = protocol.total_steps(), check = protocol.check_steps();
  int rc = 0;
  g_stop.store(0);
  auto old_int = std::signal(SIGINT, on_signal);
  auto old_term = std::signal(SIGTERM, on_signal);
  Progress progress(tty);
  protocol.start(sim);
  try {
    sim.step(0);  // initial forces, so frame 0 shows contact counts
    frames.write(sim);
    while (sim.steps() < total) {
      const std::uint64_t st = sim.steps();
      const std::uint64_t next = std::min({st + frame_steps - st % frame_steps,
                                           check == never ? never : st + check - st % check, camera.next_step(), total});
      while (sim.steps() < next) {  // in slices, so the progress line stays live on long frames
        sim.step(std::min<std::uint64_t>(next - sim.steps(), 200));
        progress.show(sim, protocol);
      }
      if (sim.steps() == camera.next_step()) camera.capture(sim);
      if (sim.steps() % frame_steps == 0 || sim.steps() == total) frames.write(sim);
      if (check != never && sim.steps() % check == 0) {
        const RunProtocol::Event e = protocol.check(sim);
        if (e == RunProtocol::Event::kReleased) {
          frames.set_time_origin(protocol.release_time_s());
          frames.write(sim);
          camera.on_release(sim, protocol.release_time_s());
          log.line(fmt::format("release at t = {:.4g} s ({}: {:.3g} J per particle)", protocol.release_time_s(),
                               protocol.settle_end(), RunProtocol::ke_per_particle_j(sim)));
        } else if (e == RunProtocol::Event::kEnded) {
          end.end_reason = protocol.end_reason();
          frames.write(sim);
          break;
        }
      }
      if (g_stop.load()) {
        frames.write(sim);
        end.end_reason = "interrupted";
        rc = kExitInterrupted;
        break;
      }
    }
  } catch (const PhysicsFault& f) {
    if (tty) std::fprintf(stderr, "\n");
    log.line(std::string("error: physics fault: ") + f.what());
    end.end_reason = "physics_fault";
    rc = kExitPhysicsFault;
  } catch (const std::exception& e) {  // out of memory, a file that cannot be written: said, and summarised
    if (tty) std::fprintf(stderr, "\n");
    log.line(std::string("error: the run stopped: ") + e.what());
    end.end_reason = "error";
    rc = kExitRuntimeError;
  }
  if (tty) std::fprintf(stderr, "\n");
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  end.wall_s = progress.elapsed_s();
  return rc;
}

}  // namespace

int run_scenario(const RunOptions& opt) {
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  Scenario sc;
  BuiltRun built;
  if (!load_and_build(opt, sc, built, "; nothing was run or written.")) return kExitInputError;
  Simulation& sim = *built.sim;
  std::size_t removed = 0;
  const std::optional<std::filesystem::path> out = prepare_output(opt, sc, sim, removed);
  if (!out) return kExitInputError;

  Log log(!opt.quiet);
  const int threads = omp_get_max_threads();
  log.line(fmt::format("talus {} run {} -> {} ({} thread{})", kVersion, display_name(opt), opt.out_dir, threads,
                       threads == 1 ? "" : "s"));
  for (const auto& o : opt.overrides) log.line("  --set " + o);
  if (removed) log.line(fmt::format("output folder: removed {} files of an earlier run (talus' own; nothing else)", removed));
  log_run_header(log, sc, built);

  RunProtocol protocol(sc);
  FrameWriter frames(*out, sc.write_vtk, sc.write_vtk && sc.write_contact_forces);
  RunEnd end{display_name(opt), "end_time", 0.0, sim.total_mass_kg(), threads};
  const auto frame_steps =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(sc.output_interval_s / sc.dt_s)));
  Camera camera(sc, *out);
  const int rc =
      step_to_end(sim, protocol, frames, camera, log, isatty(STDERR_FILENO) && !opt.quiet, end, frame_steps);
  camera.finish(sim);
  for (const std::string& l : camera.log_lines()) log.line(l);

  if (sim.bodies().size() || !built.templates.empty())
    write_file_atomic((*out / "clumps.csv").string(), clumps_csv(sim.bodies()));
  report_losses(sim, protocol, *out, log);
  const std::optional<DepositResult> deposit = analyse_deposit_of(sc, sim, *out);
  write_summary(end, sc, built, protocol, deposit, camera, *out, log);
  write_file_atomic((*out / "run.log").string(), log.text());
  return rc;
}

}  // namespace talus
