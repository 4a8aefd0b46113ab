#include "run/runner.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <sys/prctl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>

#include "core/comm.hpp"
#include "core/error.hpp"
#include "core/memory.hpp"
#include "core/steps.hpp"
#include "engine/decomposition.hpp"
#include "io/archive.hpp"
#include "io/atomic_file.hpp"
#include "io/folder_lock.hpp"
#include "io/stl.hpp"
#include "run/camera.hpp"
#include "run/checkpoint.hpp"
#include "run/frames.hpp"
#include "run/protocol.hpp"
#include "run/ranks_run.hpp"
#include "run/report.hpp"
#include "run/run_folder.hpp"
#include "run/step_loop.hpp"
#include "run/thread_governor.hpp"
#include "scenario/build.hpp"
#include "talus/base_case.hpp"
#include "talus/version.hpp"
#include "scenario/load.hpp"

namespace talus {
namespace {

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
  const auto steps = steps_in(sim_s, sc.dt_s);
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

// The output folder, emptied of an earlier run's files (others are left alone), the resolved
// scenario.toml and, with [flume], the generated geometry; an empty path when the folder cannot
// be made or emptied. `removed` counts the earlier run's files.
std::optional<std::filesystem::path> prepare_output(const RunOptions& opt, const Scenario& sc, const BuiltRun& built,
                                                    std::size_t& removed) {
  const Simulation& sim = *built.sim;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path out(opt.out_dir);
  // The user's own files are never talus' to replace: a scenario kept as scenario.toml in the
  // folder given as --out would be overwritten by the resolved copy.
  for (const fs::directory_entry& e : fs::directory_iterator(out, ec)) {
    if (!is_run_output(e.path().filename().string()) || opt.scenario_path.empty()) continue;
    if (fs::equivalent(e.path(), opt.scenario_path, ec)) {
      std::fprintf(stderr, "error: the output folder %s holds the scenario itself (%s), which the run would replace "
                   "with its resolved copy: give another --out; nothing was run or written.\n",
                   opt.out_dir.c_str(), e.path().filename().c_str());
      return std::nullopt;
    }
  }
  removed = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(out, ec)) {
    if (!e.is_regular_file(ec) || !is_run_output(e.path().filename().string())) continue;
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
  os << built.resolved << "\n";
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

// The folder's one writer: this process, for the run's life; or why not (another holds it).
std::optional<FolderLock> lock_run_folder(const RunOptions& opt) {
  std::string why;
  const std::string who = lock_holder_line(
      opt.resume_dir.empty() ? fmt::format("talus run {} --out {}", display_name(opt), opt.out_dir)
                             : fmt::format("talus run --resume {}", opt.resume_dir));
  std::optional<FolderLock> lock = FolderLock::acquire(opt.out_dir, who, why);
  if (!lock && why.rfind("cannot ", 0) == 0)
    std::fprintf(stderr, "error: %s; nothing was run or written.\n", why.c_str());
  else if (!lock)
    std::fprintf(stderr, "error: %s is being written by another talus process (%s): one run writes a folder at a "
                 "time; wait for it, or give another --out; nothing was run or written.\n",
                 opt.out_dir.c_str(), why.c_str());
  return lock;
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

std::uint64_t scenario_hash(const toml::table& resolved) {
  std::ostringstream os;
  os << resolved;
  return checksum64(os.str());
}

std::uint64_t scenario_hash(const Scenario& sc) { return scenario_hash(sc.resolved); }

namespace {

// A run started by a study dies with it (kParentPidEnv); false when the study is gone already.
bool follow_parent() {
  const char* p = std::getenv(kParentPidEnv);
  if (!p || !*p) return true;
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  return std::to_string(::getppid()) == p;  // after the prctl: a study that died before it is seen here
}

}  // namespace

namespace {

// A run ready to step: its options (a resume's from the checkpoint), the checkpoint, the
// folder's lock, the scenario as loaded and as built, and the folder.
struct OpenedRun {
  RunOptions opt;
  std::optional<LoadedCheckpoint> ck;
  std::optional<FolderLock> lock;  // held until the run's last file is written
  Scenario sc;
  BuiltRun built;
  std::uint64_t hash = 0;  // of the scenario as built: what a checkpoint must match
  std::filesystem::path out;
  std::size_t removed = 0;  // an earlier run's files taken out of the folder
};

// The stages before the first step: lock and checkpoint (a resume), load and build, the
// resource check, the folder (locked, then emptied of an earlier run's files). On bad input
// every problem is said and the result is empty: nothing was run or written.
std::optional<OpenedRun> open_run(const RunOptions& opt_in) {
  namespace fs = std::filesystem;
  OpenedRun r;
  r.opt = opt_in;
  RunOptions& opt = r.opt;
  if (!opt.resume_dir.empty()) {
    std::error_code ec;
    if (!fs::is_directory(opt.resume_dir, ec)) {
      std::fprintf(stderr, "error: --resume %s: no such folder\n", opt.resume_dir.c_str());
      return std::nullopt;
    }
    opt.out_dir = opt.resume_dir;
    // Before the checkpoint is read: a run still writing this folder may be about to replace it.
    if (!(r.lock = lock_run_folder(opt))) return std::nullopt;
    r.ck = find_checkpoint(opt.resume_dir);
    if (!r.ck) return std::nullopt;
    opt.scenario_path = r.ck->meta.scenario_path;
    opt.overrides = r.ck->meta.overrides;
  }
  if (!load_and_build(opt, r.sc, r.built, "; nothing was run or written.")) return std::nullopt;
  r.hash = scenario_hash(r.built.resolved);
  if (r.ck && r.hash != r.ck->meta.scenario_hash) {
    std::fprintf(stderr, "error: %s is of another scenario: %s (or a file it reads) or the overrides changed since the "
                 "checkpoint was written; a run resumes only with the scenario it started with\n",
                 r.ck->file.c_str(), display_name(opt).c_str());
    return std::nullopt;
  }
  if (r.ck) {
    r.out = opt.out_dir;
    return r;
  }
  if (!opt.skip_resource_check) {
    const double need = estimate_output_bytes(r.sc, *r.built.sim);
    const std::optional<double> free_b = free_space_bytes(opt.out_dir);
    if (free_b && need > *free_b) {
      std::fprintf(stderr, "error: %s: the run may write up to %.3g MB (snapshots every %g s, camera, checkpoints) and %s has "
                   "%.3g MB free: set a longer time.output_interval_s, output.vtk = false or output.contact_forces = false, "
                   "or free the space (--skip-resource-check runs it anyway); nothing was run or written.\n",
                   display_name(opt).c_str(), need / 1e6, r.sc.output_interval_s, opt.out_dir.c_str(), *free_b / 1e6);
      return std::nullopt;
    }
  }
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "error: cannot create output folder %s: %s\n", opt.out_dir.c_str(), ec.message().c_str());
    return std::nullopt;
  }
  // Before the folder is emptied: a run that writes it now keeps its files.
  if (!(r.lock = lock_run_folder(opt))) return std::nullopt;
  const std::optional<fs::path> out = prepare_output(opt, r.sc, r.built, r.removed);
  if (!out) return std::nullopt;
  r.out = *out;
  write_manifest(r.out.string(), r.sc, std::nullopt);
  return r;
}

// The run's results, each written on its own: one that cannot be (a full disk) is said and
// does not keep the summary and the log from being tried. Returns the exit code.
int write_results(OpenedRun& r, RunContext& ctx, RunEnd& end, int rc) {
  namespace fs = std::filesystem;
  const Simulation& sim = *r.built.sim;
  Log& log = ctx.log;
  end.checkpoints = ctx.checkpoints, end.checkpoint_write_s = ctx.checkpoint_write_s;
  end.checkpoint_bytes = ctx.checkpoint_bytes;
  if (r.ck) end.resumed_from = r.ck->file.filename().string();
  if (ctx.checkpoints)
    log.line(fmt::format("checkpoints: {} written ({:.1f} MB each, {:.2f} s writing them in all), the last {}{}",
                         ctx.checkpoints, ctx.checkpoint_bytes / 1e6, ctx.checkpoint_write_s, ctx.last_checkpoint,
                         rc == 0 ? " (removed: the run is complete)" : ""));
  if (rc == 0)  // complete: nothing left to resume, the checkpoints go (a run's state is tens of MB)
    for (const fs::path& f : list_checkpoints(r.out)) {
      std::error_code ec;
      fs::remove(f, ec);
    }
  int out_rc = rc;
  auto attempt = [&](const char* what, auto&& write) {
    try {
      write();
    } catch (const std::exception& e) {
      const std::string m = fmt::format("error: cannot write {}: {}{}", what, e.what(),
                                        ctx.checkpoints || r.ck ? "; the checkpoints are intact: free space, then "
                                                                  "talus run --resume " + r.opt.out_dir : "");
      log.line(m);
      if (r.opt.quiet) std::fprintf(stderr, "%s\n", m.c_str());
      if (out_rc == 0) out_rc = kExitRuntimeError;
    }
  };
  attempt("the camera's files", [&] { ctx.camera.finish(sim); });
  for (const std::string& l : ctx.camera.log_lines()) log.line(l);
  if (sim.bodies().size() || !r.built.templates.empty())
    attempt("clumps.csv", [&] { write_file_atomic((r.out / "clumps.csv").string(), clumps_csv(sim.bodies())); });
  attempt("lost.csv", [&] { report_losses(sim, ctx.protocol, r.out, log); });
  std::optional<DepositResult> deposit;
  attempt("the deposit's files", [&] { deposit = analyse_deposit_of(r.sc, sim, r.out); });
  attempt("summary.json", [&] { write_summary(end, r.sc, r.built, ctx.protocol, deposit, ctx.camera, r.out, log); });
  attempt("run.log", [&] { write_file_atomic((r.out / "run.log").string(), log.text()); });
  attempt("manifest.json", [&] { write_manifest(r.out.string(), r.sc, end.end_reason); });
  return out_rc;
}

}  // namespace

namespace {

// Over many ranks, what rank 0 tells the others before the first step: whether the run goes
// ahead, and the scenario and overrides it resolved (a resume's come from its checkpoint).
struct RanksStart {
  bool go = false;
  std::string scenario_path;
  std::vector<std::string> overrides;
};

std::string pack_start(const RanksStart& s) {
  ArchiveOut ar;
  ar(s.go), ar(s.scenario_path), ar(s.overrides);
  return ar.data();
}

// A rank other than 0: the scenario as rank 0 resolved it, the state rank 0 sends, its part of
// the run, then rank 0's commands.
int follow_run(const RunOptions& opt_in, const Comm& comm) {
  // Ctrl-C and SIGTERM reach every rank (mpirun passes them on): rank 0 answers them, with a
  // checkpoint, and then tells this rank to stop.
  std::signal(SIGINT, SIG_IGN);
  std::signal(SIGTERM, SIG_IGN);
  const std::string start_bytes = comm.broadcast({});
  ArchiveIn start_in(start_bytes, "rank 0's start");
  RanksStart start;
  start_in(start.go), start_in(start.scenario_path), start_in(start.overrides);
  if (!start.go) return kExitInputError;  // rank 0 said why
  RunOptions opt = opt_in;
  opt.scenario_path = start.scenario_path, opt.overrides = start.overrides;
  Scenario sc;
  BuiltRun built;
  if (!load_and_build(opt, sc, built, " on this rank")) comm.abort("the scenario does not load here as on rank 0");
  const std::string state_bytes = comm.broadcast({});
  ArchiveIn state(state_bytes, "rank 0's state");
  built.sim->load_state(state);
  built.sim->decompose(comm);
  RankWatchdog watchdog(comm.rank(), RankWatchdog::timeout_from_env(), nullptr);
  return follow_rank0(comm, *built.sim, &watchdog);
}

}  // namespace

int run_scenario(const RunOptions& opt_in) {
  namespace fs = std::filesystem;
  const Comm world = Comm::world();
  const bool ranks = world.size() > 1;
  if (ranks && world.rank() != 0) {
    if (opt_in.threads > 0) omp_set_num_threads(opt_in.threads);
    return follow_run(opt_in, world);
  }
  if (!follow_parent()) {
    std::fprintf(stderr, "talus run: the study that started this run has ended; not started\n");
    if (ranks) world.broadcast(pack_start({}));
    return kExitInterrupted;
  }
  if (opt_in.threads > 0) omp_set_num_threads(opt_in.threads);
  // From here: its first window measures the load while the scenario is built (one thread),
  // so that a loaded machine is seen before the first step. Over ranks the count stays.
  ThreadGovernor governor(omp_get_max_threads(), !opt_in.fixed_threads && !ranks);
  std::optional<OpenedRun> opened = open_run(opt_in);
  if (!opened) {
    if (ranks) world.broadcast(pack_start({}));
    return kExitInputError;
  }
  OpenedRun& r = *opened;
  const RunOptions& opt = r.opt;
  const Scenario& sc = r.sc;
  Simulation& sim = *r.built.sim;

  Log log(!opt.quiet);
  const int threads = omp_get_max_threads();
  RunProtocol protocol(sc);
  if (sc.run.rest_by_deposit)
    if (const std::optional<DepositConfig> dc = deposit_config_of(sc, sim)) protocol.watch_deposit(*dc);
  FrameWriter frames(r.out, sc.write_vtk, sc.write_vtk && sc.write_contact_forces, steps_of(sc.output_interval_s, sc.dt_s),
                     protocol.total_steps());
  RunEnd end;
  end.scenario = display_name(opt), end.end_reason = EndReason::kEndTime, end.initial_mass_kg = sim.total_mass_kg();
  end.threads = threads;
  Camera camera(sc, r.out);
  CheckpointMeta meta{std::string(kVersion), r.hash, opt.scenario_path, opt.overrides, 0, 0.0, 0.0};
  if (!meta.scenario_path.empty()) meta.scenario_path = fs::absolute(meta.scenario_path).string();
  RunContext ctx{sc, sim, protocol, frames, camera, log, r.out, meta, 0.0, 0, {}, 0.0, 0.0, 0.0};
  if (r.ck) {
    try {
      ctx.load(r.ck->payload, r.ck->file.string());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: cannot resume from %s: %s\n", r.ck->file.c_str(), e.what());
      if (ranks) world.broadcast(pack_start({}));
      return kExitInputError;
    }
    r.ck->payload.clear();
    r.ck->payload.shrink_to_fit();
    log.line(fmt::format("talus {} resumed {} from {} at step {} (t = {:.6g} s) ({} thread{})", kVersion, opt.out_dir,
                         r.ck->file.filename().string(), sim.steps(), sim.time_s(), threads, threads == 1 ? "" : "s"));
  } else {
    log.line(fmt::format("talus {} run {} -> {} ({} thread{})", kVersion, display_name(opt), opt.out_dir, threads,
                         threads == 1 ? "" : "s"));
    for (const auto& o : opt.overrides) log.line("  --set " + o);
    if (r.removed) log.line(fmt::format("output folder: removed {} files of an earlier run (talus' own; nothing else)", r.removed));
    log_run_header(log, sc, r.built);
  }
  if (!ranks) {
    Stepper one;
    const int rc = step_to_end(ctx, isatty(STDERR_FILENO) && !opt.quiet, end, r.ck.has_value(), governor, one);
    return write_results(r, ctx, end, rc);
  }
  // Over ranks: every rank builds the scenario and takes rank 0's state (built or resumed);
  // rank 0 keeps this one, the whole state, for its observers and files.
  world.broadcast(pack_start({true, opt.scenario_path, opt.overrides}));
  Scenario rsc;
  BuiltRun rbuilt;
  if (!load_and_build(opt, rsc, rbuilt, " for the ranks")) world.abort("the scenario does not load a second time");
  {
    ArchiveOut ar;
    sim.save_state(ar);
    const std::string bytes = world.broadcast(ar.take());  // one copy of the state at a time
    ArchiveIn in(bytes, "the run's state");
    rbuilt.sim->load_state(in);
  }
  rbuilt.sim->decompose(world);
  // A rank that stops answering: the reason goes to run.log (the main thread waits in MPI then,
  // and does not touch the log), and the job ends.
  std::string timeout_warning;
  const double timeout_s = RankWatchdog::timeout_from_env(&timeout_warning);
  if (!timeout_warning.empty()) log.line(timeout_warning);
  RankWatchdog watchdog(world.rank(), timeout_s, [&](const std::string& why) {
    try {
      write_file_atomic((r.out / "run.log").string(), log.text() + "error: " + why + "\n");
    } catch (...) {
    }
  });
  RanksStepper stepper(world, *rbuilt.sim, &watchdog);
  log.line(fmt::format("ranks: {} × {} thread{} (MPI domain decomposition)", world.size(), threads, threads == 1 ? "" : "s"));
  const int rc = step_to_end(ctx, false, end, r.ck.has_value(), governor, stepper);
  const std::vector<RankTimes> times = stepper.finish(rc);
  const Decomposition& dd = stepper.decomposition();
  end.ranks = world.size();
  end.rank_imbalance_max = dd.max_imbalance;
  log.line(fmt::format("ranks: {} builds, each a new split across {}; work (spheres and candidates) of the largest "
                       "rank over the mean {:.3f} at the last, {:.3f} at most; at most {} spheres and {} ghosts on a rank",
                       dd.builds, "xyz"[dd.axis], dd.imbalance, dd.max_imbalance, dd.max_owned, dd.max_ghosts));
  std::string builds_s, waits_s;
  for (const RankTimes& t : times)
    builds_s += fmt::format("{}{:.1f}", builds_s.empty() ? "" : ", ", t.build_s),
        waits_s += fmt::format("{}{:.1f}", waits_s.empty() ? "" : ", ", t.wait_s);
  log.line(fmt::format("ranks: seconds in the builds per rank {} ({:.3g} ms a build on rank 0); waiting for the others "
                       "at the steps {}",
                       builds_s, dd.builds ? 1e3 * dd.build_total_s / static_cast<double>(dd.builds) : 0.0, waits_s));
  return write_results(r, ctx, end, rc);
}

}  // namespace talus
