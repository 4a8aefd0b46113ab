#include "run/runner.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <sys/statvfs.h>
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
#include "run/checkpoint.hpp"
#include "run/thread_governor.hpp"
#include "run/frames.hpp"
#include "run/protocol.hpp"
#include "run/report.hpp"
#include "scenario/build.hpp"
#include "talus/base_case.hpp"
#include "talus/version.hpp"

namespace talus {
namespace {

// SIGINT / SIGTERM: the first asks the run to stop at the end of the current slice of steps
// (a fraction of a second) with a checkpoint and a complete folder; a third quits at once.
std::atomic<int> g_signals{0};
extern "C" void on_signal(int) {
  const int n = g_signals.fetch_add(1) + 1;
  if (n == 2) {
    static const char m[] = "\ntalus: stopping after the current steps; signal once more to quit at once, without a summary\n";
    [[maybe_unused]] const ssize_t w = write(STDERR_FILENO, m, sizeof m - 1);
  }
  if (n >= 3) _exit(kExitInterrupted);
}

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
    sc.loaded_hash = scenario_hash(sc);
    built = build_simulation(sc);
  } catch (const InputError& e) {
    for (const auto& m : e.messages()) std::fprintf(stderr, "%s\n", m.c_str());
    std::fprintf(stderr, "talus: %zu problem(s) in %s%s\n", e.count(), display_name(opt).c_str(),
                 consequence);
    return false;
  }
  return true;
}

// The longest a run can simulate: a flume's settling and flow at their limits, else end_time_s.
double longest_sim_s(const Scenario& sc) {
  return sc.run.flume ? sc.run.settle_max_s + sc.run.max_time_s : sc.end_time_s;
}

// The most a run can write, bytes: every snapshot up to its longest (a flume's settling and
// flow at their limits), the camera's files, the checkpoints kept. Per item, what the base
// case's files measure (bench/JOURNAL.md), rounded up.
double estimate_output_bytes(const Scenario& sc, const Simulation& sim) {
  const double spheres = static_cast<double>(sim.particles().size()), clumps = static_cast<double>(sim.bodies().size());
  const double sim_s = longest_sim_s(sc);
  double bytes = 0;
  if (sc.write_vtk) {
    const double frames = std::floor(sim_s / sc.output_interval_s) + 3;
    const double per_frame = 130.0 * spheres + 160.0 * clumps + (sc.write_contact_forces ? 45.0 * spheres : 0.0) +
                             200.0 * static_cast<double>(sim.meshes().size()) + 300.0 * static_cast<double>(sim.walls().size());
    bytes += frames * per_frame;
  }
  if (sc.camera.enabled && sc.flume) {
    const double film_s = std::max(0.0, sc.camera.end_s.value_or(sc.run.max_time_s) - sc.camera.start_s);
    bytes += sc.camera.fps * film_s * (1.5 * spheres + 4000.0);
  }
  bytes += (sc.checkpoint.keep + 1) * 600.0 * spheres;
  return bytes;
}

// Free space where the output goes (the nearest folder that exists), bytes; none if unknown.
std::optional<double> free_space_bytes(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p = fs::absolute(dir.empty() ? "." : dir, ec);
  while (!p.empty() && !fs::exists(p, ec)) p = p.parent_path();
  struct statvfs st {};
  if (p.empty() || statvfs(p.c_str(), &st) != 0) return std::nullopt;
  return static_cast<double>(st.f_bavail) * static_cast<double>(st.f_frsize);
}

}  // namespace

double estimate_wall_s(const Scenario& sc, const Simulation& sim, int threads) {
  const double sim_s = longest_sim_s(sc);
  const double steps = std::round(sim_s / sc.dt_s);
  return static_cast<double>(sim.particles().size()) * steps /
         (kEstimatedSphereStepsPerThreadPerS * std::min(threads, 2) * (threads > 1 ? 0.8 : 1.0));
}

int check_scenario(const RunOptions& opt) {
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  Scenario sc;
  BuiltRun built;
  if (!load_and_build(opt, sc, built, "")) return kExitInputError;
  Simulation& sim = *built.sim;
  sim.step(0);  // builds the contact lists: the memory figure includes them
  const std::size_t ns = sim.particles().size();
  // Flume mode ends at rest; the bound is settling and flow at their longest.
  const double sim_s = longest_sim_s(sc);
  const auto steps = static_cast<std::uint64_t>(std::llround(sim_s / sc.dt_s));
  const int threads = omp_get_max_threads();
  const double est = estimate_wall_s(sc, sim, threads);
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
  const std::optional<double> free_b = free_space_bytes(opt.out_dir.empty() ? "." : opt.out_dir);
  std::printf("  output           at most %.3g MB (snapshots, camera, checkpoints)%s\n", estimate_output_bytes(sc, sim) / 1e6,
              free_b ? fmt::format("; {:.3g} GB free here", *free_b / 1e9).c_str() : "");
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
  if (is_checkpoint_file_name(n)) return true;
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
  // The user's own files are never talus' to replace: a scenario kept as scenario.toml in the
  // folder given as --out would be overwritten by the resolved copy.
  for (const fs::directory_entry& e : fs::directory_iterator(out, ec)) {
    if (!is_talus_output(e.path().filename().string()) || opt.scenario_path.empty()) continue;
    if (fs::equivalent(e.path(), opt.scenario_path, ec)) {
      std::fprintf(stderr, "error: the output folder %s holds the scenario itself (%s), which the run would replace "
                   "with its resolved copy: give another --out; nothing was run or written.\n",
                   opt.out_dir.c_str(), e.path().filename().c_str());
      return std::nullopt;
    }
  }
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

// What the stepping loop reads and writes, and a checkpoint saves.
struct RunContext {
  const Scenario& sc;
  Simulation& sim;
  RunProtocol& protocol;
  FrameWriter& frames;
  Camera& camera;
  Log& log;
  std::filesystem::path out;
  CheckpointMeta meta;  ///< version, scenario, overrides; step, time and wall time filled per checkpoint
  double wall_before_s = 0.0;  ///< stepping time of the run before this process (resumed)
  std::uint64_t checkpoints = 0;
  std::string last_checkpoint;
  double checkpoint_write_s = 0.0, checkpoint_bytes = 0.0;
  double last_log_flush_s = 0.0;

  void checkpoint(double wall_s) {
    const auto t0 = std::chrono::steady_clock::now();
    CheckpointMeta m = meta;
    m.step = sim.steps(), m.time_s = sim.time_s(), m.wall_s = wall_before_s + wall_s;
    ArchiveOut ar;
    ar(m);
    sim.save_state(ar);
    protocol.transfer(ar);
    frames.transfer(ar);
    camera.save(ar);
    ar(log.text());
    const std::string name = checkpoint_file_name(sim.steps());
    write_checkpoint_file((out / name).string(), ar.data());  // throws, the older ones intact
    prune_checkpoints(out, sc.checkpoint.keep);
    ++checkpoints;
    last_checkpoint = name;
    checkpoint_bytes = static_cast<double>(ar.data().size());
    checkpoint_write_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  void load(const std::string& payload, const std::string& file) {
    ArchiveIn ar(payload, file);
    CheckpointMeta m;
    ar(m);
    sim.load_state(ar);
    protocol.transfer(ar);
    frames.transfer(ar);
    camera.load(ar);
    std::string text;
    ar(text);
    log.restore(std::move(text));
    if (!ar.done()) throw CheckpointError(file + ": data after the end (damaged)");
    wall_before_s = m.wall_s;
  }
  /// run.log as it stands, so that a run killed outright still leaves it (at most every 5 s).
  void flush_log(double wall_s, bool now = false) {
    if (!now && wall_s - last_log_flush_s < 5.0) return;
    last_log_flush_s = wall_s;
    write_file_atomic((out / "run.log").string(), log.text());
  }
};

// Steps from frame to frame and check to check until the protocol ends the run, a physics
// fault stops it, or Ctrl-C / SIGTERM asks (then within a slice of steps, a quarter of a
// second, with a checkpoint). Steps run in slices so that signals, wall-clock checkpoints and
// the progress line are served; where a slice ends changes no bit of the run. Sets end_reason
// and wall_s; returns the exit code.
int step_to_end(RunContext& c, bool tty, RunEnd& end, std::uint64_t frame_steps, bool resumed, ThreadGovernor& governor) {
  constexpr std::uint64_t never = RunProtocol::kNever;
  Simulation& sim = c.sim;
  RunProtocol& protocol = c.protocol;
  const std::uint64_t total = protocol.total_steps(), check = protocol.check_steps();
  const std::uint64_t every_steps =
      c.sc.checkpoint.every_s > 0 ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(c.sc.checkpoint.every_s / c.sc.dt_s))) : 0;
  CheckpointSchedule schedule(every_steps, c.sc.checkpoint.every_wall_s);
  int rc = 0;
  g_signals.store(0);
  auto old_int = std::signal(SIGINT, on_signal);
  auto old_term = std::signal(SIGTERM, on_signal);
  Progress progress(tty);
  std::uint64_t slice = 20;  // steps per call, adapted to about kSliceS of wall time
  constexpr double kSliceS = 0.25;
  try {
    if (!resumed) {
      protocol.start(sim);
      sim.step(0);  // initial forces, so frame 0 shows contact counts
      c.frames.write(sim);
    }
    c.flush_log(0.0, true);
    while (sim.steps() < total) {
      const std::uint64_t st = sim.steps();
      const std::uint64_t next = std::min({st + frame_steps - st % frame_steps,
                                           check == never ? never : st + check - st % check, c.camera.next_step(),
                                           schedule.next_step(st), total});
      while (sim.steps() < next) {
        const double t0 = progress.elapsed_s();
        const std::uint64_t n = std::min<std::uint64_t>(next - sim.steps(), slice);
        sim.step(n);
        const double took = progress.elapsed_s() - t0;
        if (n == slice) slice = std::clamp<std::uint64_t>(took > 0 ? static_cast<std::uint64_t>(static_cast<double>(slice) * kSliceS / took) : 2 * slice,
                                                          std::max<std::uint64_t>(1, slice / 2), std::max<std::uint64_t>(2, slice * 2));
        progress.show(sim, protocol);
        const int threads = governor.threads();
        if (governor.after_slice(sim.time_s()) != threads) omp_set_num_threads(governor.threads());
        for (const std::string& l : governor.take_log_lines()) c.log.line(l);
        if (g_signals.load() || schedule.wall_due(progress.elapsed_s())) break;
      }
      if (sim.steps() == c.camera.next_step()) c.camera.capture(sim);
      if (sim.steps() % frame_steps == 0 || sim.steps() == total) c.frames.write(sim);
      if (check != never && sim.steps() % check == 0) {
        const RunProtocol::Event e = protocol.check(sim);
        if (e == RunProtocol::Event::kReleased) {
          c.frames.set_time_origin(protocol.release_time_s());
          c.frames.write(sim);
          c.camera.on_release(sim, protocol.release_time_s());
          c.log.line(fmt::format("release at t = {:.4g} s ({}: {:.3g} J per particle)", protocol.release_time_s(),
                                 protocol.settle_end(), RunProtocol::ke_per_particle_j(sim)));
        } else if (e == RunProtocol::Event::kEnded) {
          end.end_reason = protocol.end_reason();
          c.frames.write(sim);
          break;
        }
      }
      if (g_signals.load()) {
        // The checkpoint first: the extra frame below is the interrupted folder's, not the run's.
        c.checkpoint(progress.elapsed_s());
        c.log.line(fmt::format("interrupted at step {} (t = {:.6g} s): checkpoint {} written; continue with "
                               "talus run --resume {}", sim.steps(), sim.time_s(), c.last_checkpoint, c.out.string()));
        c.frames.write(sim);
        end.end_reason = "interrupted";
        rc = kExitInterrupted;
        break;
      }
      if (schedule.due(sim.steps(), progress.elapsed_s())) {
        c.checkpoint(progress.elapsed_s());
        schedule.written(progress.elapsed_s());
      }
      c.flush_log(progress.elapsed_s());
    }
  } catch (const PhysicsFault& f) {
    if (tty) std::fprintf(stderr, "\n");
    c.log.line(std::string("error: physics fault: ") + f.what());
    end.end_reason = "physics_fault";
    rc = kExitPhysicsFault;
  } catch (const std::exception& e) {  // out of memory, a file that cannot be written: said, and summarised
    if (tty) std::fprintf(stderr, "\n");
    c.log.line(std::string("error: the run stopped: ") + e.what());
    end.end_reason = "error";
    rc = kExitRuntimeError;
  }
  if (tty) std::fprintf(stderr, "\n");
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  end.wall_s = c.wall_before_s + progress.elapsed_s();
  end.threads_min = governor.min_threads_used(), end.thread_changes = governor.changes();
  if (governor.changes())
    c.log.line(fmt::format("threads: {} changes with the load, between {} and {}", governor.changes(),
                           governor.min_threads_used(), governor.max_threads()));
  omp_set_num_threads(governor.max_threads());
  return rc;
}

// `--resume DIR`: the newest intact checkpoint there, or why there is none.
std::optional<LoadedCheckpoint> find_checkpoint(const std::string& dir) {
  std::vector<std::string> skipped;
  std::optional<LoadedCheckpoint> ck = newest_checkpoint(dir, skipped);
  for (const std::string& s : skipped) std::fprintf(stderr, "warning: %s; skipped\n", s.c_str());
  if (!ck) {
    std::fprintf(stderr, "error: %s has no %scheckpoint to resume from (checkpoint_*.tcp; a run that ended normally removes its own)\n",
                 dir.c_str(), skipped.empty() ? "" : "usable ");
    return std::nullopt;
  }
  if (ck->meta.talus_version != kVersion) {
    std::fprintf(stderr, "error: %s was written by talus %s; this is talus %s, which resumes only its own checkpoints "
                 "(run that version, or start the run again)\n", ck->file.c_str(), ck->meta.talus_version.c_str(), kVersion);
    return std::nullopt;
  }
  return ck;
}

}  // namespace

std::uint64_t scenario_hash(const Scenario& sc) {
  std::ostringstream os;
  os << sc.resolved;
  return checksum64(os.str());
}

int run_scenario(const RunOptions& opt_in) {
  namespace fs = std::filesystem;
  if (opt_in.threads > 0) omp_set_num_threads(opt_in.threads);
  RunOptions opt = opt_in;
  // From here: its first window measures the load while the scenario is built (one thread),
  // so that a loaded machine is seen before the first step.
  ThreadGovernor governor(omp_get_max_threads(), !opt.fixed_threads);
  std::optional<LoadedCheckpoint> ck;
  if (!opt.resume_dir.empty()) {
    ck = find_checkpoint(opt.resume_dir);
    if (!ck) return kExitInputError;
    opt.scenario_path = ck->meta.scenario_path;
    opt.overrides = ck->meta.overrides;
    opt.out_dir = opt.resume_dir;
  }
  Scenario sc;
  BuiltRun built;
  if (!load_and_build(opt, sc, built, "; nothing was run or written.")) return kExitInputError;
  Simulation& sim = *built.sim;
  const std::uint64_t hash = scenario_hash(sc);
  if (ck && hash != ck->meta.scenario_hash) {
    std::fprintf(stderr, "error: %s is of another scenario: %s (or a file it reads) or the overrides changed since the "
                 "checkpoint was written; a run resumes only with the scenario it started with\n",
                 ck->file.c_str(), display_name(opt).c_str());
    return kExitInputError;
  }
  if (!ck && !opt.skip_resource_check) {
    const double need = estimate_output_bytes(sc, sim);
    const std::optional<double> free_b = free_space_bytes(opt.out_dir);
    if (free_b && need > *free_b) {
      std::fprintf(stderr, "error: %s: the run may write up to %.3g MB (snapshots every %g s, camera, checkpoints) and %s has "
                   "%.3g MB free: set a longer time.output_interval_s, output.vtk = false or output.contact_forces = false, "
                   "or free the space (--skip-resource-check runs it anyway); nothing was run or written.\n",
                   display_name(opt).c_str(), need / 1e6, sc.output_interval_s, opt.out_dir.c_str(), *free_b / 1e6);
      return kExitInputError;
    }
  }
  std::size_t removed = 0;
  std::optional<fs::path> out;
  if (ck) out = fs::path(opt.out_dir);
  else out = prepare_output(opt, sc, sim, removed);
  if (!out) return kExitInputError;

  Log log(!opt.quiet);
  const int threads = omp_get_max_threads();
  RunProtocol protocol(sc);
  FrameWriter frames(*out, sc.write_vtk, sc.write_vtk && sc.write_contact_forces);
  RunEnd end;
  end.scenario = display_name(opt), end.end_reason = "end_time", end.initial_mass_kg = sim.total_mass_kg();
  end.threads = threads;
  const auto frame_steps =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(sc.output_interval_s / sc.dt_s)));
  Camera camera(sc, *out);
  CheckpointMeta meta{std::string(kVersion), hash, opt.scenario_path, opt.overrides, 0, 0.0, 0.0};
  if (!meta.scenario_path.empty()) meta.scenario_path = fs::absolute(meta.scenario_path).string();
  RunContext ctx{sc, sim, protocol, frames, camera, log, *out, meta, 0.0, 0, {}, 0.0, 0.0, 0.0};
  if (ck) {
    try {
      ctx.load(ck->payload, ck->file.string());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: cannot resume from %s: %s\n", ck->file.c_str(), e.what());
      return kExitInputError;
    }
    ck->payload.clear();
    ck->payload.shrink_to_fit();
    log.line(fmt::format("talus {} resumed {} from {} at step {} (t = {:.6g} s) ({} thread{})", kVersion, opt.out_dir,
                         ck->file.filename().string(), sim.steps(), sim.time_s(), threads, threads == 1 ? "" : "s"));
  } else {
    log.line(fmt::format("talus {} run {} -> {} ({} thread{})", kVersion, display_name(opt), opt.out_dir, threads,
                         threads == 1 ? "" : "s"));
    for (const auto& o : opt.overrides) log.line("  --set " + o);
    if (removed) log.line(fmt::format("output folder: removed {} files of an earlier run (talus' own; nothing else)", removed));
    log_run_header(log, sc, built);
  }
  const int rc =
      step_to_end(ctx, isatty(STDERR_FILENO) && !opt.quiet, end, frame_steps, ck.has_value(), governor);
  end.checkpoints = ctx.checkpoints, end.checkpoint_write_s = ctx.checkpoint_write_s;
  end.checkpoint_bytes = ctx.checkpoint_bytes;
  if (ck) end.resumed_from = ck->file.filename().string();
  if (ctx.checkpoints)
    log.line(fmt::format("checkpoints: {} written ({:.1f} MB each, {:.2f} s writing them in all), the last {}{}",
                         ctx.checkpoints, ctx.checkpoint_bytes / 1e6, ctx.checkpoint_write_s, ctx.last_checkpoint,
                         rc == 0 ? " (removed: the run is complete)" : ""));
  const bool complete = rc == 0;
  if (complete)  // nothing left to resume: the checkpoints go (a run's state is tens of MB)
    for (const fs::path& f : list_checkpoints(*out)) {
      std::error_code ec;
      fs::remove(f, ec);
    }
  // The run's results, each written on its own: one that cannot be (a full disk) is said and
  // does not keep the summary and the log from being tried.
  int out_rc = rc;
  auto attempt = [&](const char* what, auto&& write) {
    try {
      write();
    } catch (const std::exception& e) {
      const std::string m = fmt::format("error: cannot write {}: {}{}", what, e.what(),
                                        ctx.checkpoints || ck ? "; the checkpoints are intact: free space, then "
                                                                "talus run --resume " + opt.out_dir : "");
      log.line(m);
      if (opt.quiet) std::fprintf(stderr, "%s\n", m.c_str());
      if (out_rc == 0) out_rc = kExitRuntimeError;
    }
  };
  attempt("the camera's files", [&] { camera.finish(sim); });
  for (const std::string& l : camera.log_lines()) log.line(l);
  if (sim.bodies().size() || !built.templates.empty())
    attempt("clumps.csv", [&] { write_file_atomic((*out / "clumps.csv").string(), clumps_csv(sim.bodies())); });
  attempt("lost.csv", [&] { report_losses(sim, protocol, *out, log); });
  std::optional<DepositResult> deposit;
  attempt("the deposit's files", [&] { deposit = analyse_deposit_of(sc, sim, *out); });
  attempt("summary.json", [&] { write_summary(end, sc, built, protocol, deposit, camera, *out, log); });
  attempt("run.log", [&] { write_file_atomic((*out / "run.log").string(), log.text()); });
  return out_rc;
}

}  // namespace talus
