#include "study/study.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sched.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/folder_lock.hpp"
#include "run/checkpoint.hpp"
#include "run/run_folder.hpp"
#include "run/runner.hpp"
#include "scenario/build.hpp"
#include "scenario/scenario.hpp"
#include "study/ranks.hpp"
#include "study/results.hpp"
#include "study/scheduler.hpp"

extern char** environ;

namespace talus {
namespace fs = std::filesystem;
namespace {

int usable_cores(const StudyRanks* ranks) {
  const int machine = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  cpu_set_t set;
  int bound = machine;
  if (sched_getaffinity(0, sizeof set, &set) == 0) bound = std::max(1, CPU_COUNT(&set));
  if (bound < machine || !ranks || ranks->local_ranks() <= 1) return bound;
  const int n = ranks->local_ranks(), r = ranks->local_rank();
  return std::max(1, machine / n + (r < machine % n ? 1 : 0));
}

// The study's runs and what each needs: with DIR from an earlier start, where each stands
// (complete, failed, to resume from its checkpoint, to run, not this study's) and the time
// left, from the completed runs' wall times where there are any.
int dry_run(const StudyPlan& plan, const fs::path& out, int processes, const StudyOptions& opt) {
  std::printf("%s: %zu rows (%zu points × seeds), %zu runs (identical scenarios once), %d at a time × %d thread%s, into %s\n",
              opt.study_path.c_str(), plan.runs.size(), plan.points(), plan.distinct_runs(), processes,
              plan.threads_per_run, plan.threads_per_run == 1 ? "" : "s", out.c_str());
  std::size_t refused = 0, done = 0, failed = 0, resume = 0, todo = 0, foreign = 0;
  std::map<std::size_t, double> est;       // per point, the upper bound: seeds change no count
  std::map<std::size_t, std::string> why;  // a point whose build refuses it
  std::map<std::size_t, std::pair<double, int>> took;  // per point: completed runs' wall time, count
  double took_all = 0, est_of_took = 0;
  std::vector<std::size_t> left;  // the points of the runs still to go
  for (const StudyRun& r : plan.runs) {
    if (!est.count(r.point) && !why.count(r.point)) {
      try {
        Scenario sc = load_run_scenario(plan, r);
        const BuiltRun b = build_simulation(sc);
        est[r.point] = estimate_wall_s(sc, *b.sim, plan.threads_per_run);
      } catch (const InputError& e) {
        why[r.point] = e.messages().empty() ? e.what() : e.messages().front();
      }
    }
    std::string sets;
    for (const std::string& o : r.overrides) sets += " --set " + o;
    if (why.count(r.point)) {
      ++refused;
      std::printf("  %-50s would fail: %s\n", r.name.c_str(), why[r.point].c_str());
      continue;
    }
    if (r.same_as != StudyRun::kNone) {
      std::printf("  %-50s the same scenario as an earlier run: run once  %s\n", r.name.c_str(), sets.c_str());
      continue;
    }
    const fs::path dir = out / "runs" / r.name;
    std::error_code ec;
    if (fs::exists(dir, ec)) {
      // The summary's checksum only: building the checkpointed runs is for the study's start.
      if (const auto other = foreign_run(dir, r.scenario_hash, {})) {
        ++foreign;
        std::printf("  %-50s not this study's: %s\n", r.name.c_str(), other->c_str());
        continue;
      }
      const RunState s = run_state(dir);
      auto sum = read_summary(dir / "summary.json");
      if (s == RunState::kDone) {
        ++done;
        const double w = std::atof(sum["wall_time_s"].c_str());
        took[r.point].first += w, ++took[r.point].second, took_all += w, est_of_took += est[r.point];
        const std::string runout = sum["runout_m"].empty() || sum["runout_m"] == "null"
                                       ? std::string()
                                       : fmt::format(", runout {:.3f} m", std::atof(sum["runout_m"].c_str()));
        std::printf("  %-50s complete: %s%s, %.0f s\n", r.name.c_str(), sum["end_reason"].c_str(), runout.c_str(), w);
        continue;
      }
      if (s == RunState::kFailed) {
        ++failed;
        std::printf("  %-50s failed: %s (remove its folder to run it again)\n", r.name.c_str(), sum["end_reason"].c_str());
        continue;
      }
      if (s == RunState::kResume) {
        ++resume;
        const std::string ck = list_checkpoints(dir).front().filename().string();
        std::printf("  %-50s checkpoint %s (step %llu): running now, or to resume from it\n", r.name.c_str(), ck.c_str(),
                    std::strtoull(ck.c_str() + 11, nullptr, 10));
        left.push_back(r.point);
        continue;
      }
    }
    ++todo;
    left.push_back(r.point);
    std::printf("  %-50s at most %7.1f s  %s%s\n", r.name.c_str(), est[r.point], sets.c_str(),
                fs::exists(dir, ec) ? "  (begun, no checkpoint yet: running now, or to run from its start)" : "");
  }
  if (refused) std::printf("%zu runs would fail at their build (above)\n", refused);
  if (foreign)
    std::printf("%zu runs in %s are not this study's (above): the study refuses to start until they are removed or "
                "another --out is given\n", foreign, (out / "runs").c_str());
  // Time left: a point's own completed runs, else the upper bound scaled by how the completed
  // runs compared with theirs, else the upper bound (a resumed run counted whole).
  const double scale = took_all > 0 && est_of_took > 0 ? took_all / est_of_took : 1.0;
  double total = 0;
  for (const std::size_t point : left) {
    const auto t = took.find(point);
    total += t != took.end() ? t->second.first / t->second.second : est[point] * scale;
  }
  if (done || failed || resume)
    std::printf("%zu complete, %zu failed, %zu to resume, %zu to run; about %.0f s left on %d processes (from the "
                "completed runs' wall times; resumed runs counted whole)\n", done, failed, resume, todo,
                total / processes, processes);
  else
    std::printf("at most %.0f s of runs, about %.0f s on %d processes (estimates that err long: a flume's settling "
                "and flow at their limits)\n", total, total / processes, processes);
  return 0;
}

// Whether runs in `out` were made with another scenario under this study's names (the base, a
// file it reads or the study's values changed since, or another talus made them); they are
// named (rank 0) or counted (another rank, whose folder may be shared with rank 0's).
bool has_foreign_runs(const StudyPlan& plan, const fs::path& out, StudyRanks* ranks, bool lead) {
  std::vector<std::string> foreign;
  for (const StudyRun& r : plan.runs) {
    if (r.same_as != StudyRun::kNone) continue;
    const fs::path dir = out / "runs" / r.name;
    for (const fs::path& f : set_aside_damaged_checkpoints(dir))
      std::fprintf(stderr, "warning: %s is damaged and the run has no other checkpoint: set aside as %s.damaged, the "
                   "run starts afresh\n", f.c_str(), f.filename().c_str());
    const auto built_hash = [&] {
      try {
        Scenario sc = load_run_scenario(plan, r);
        const BuiltRun b = build_simulation(sc);
        return scenario_hash(b.resolved);
      } catch (const InputError&) {
        return std::uint64_t{0};  // its build refuses it now: no checkpoint is of it
      }
    };
    if (const auto why = foreign_run(dir, r.scenario_hash, built_hash)) foreign.push_back(r.name + ": " + *why);
  }
  if (!foreign.empty()) {
    // Rank 0 names them; another rank (its folder may be shared with rank 0's) only counts them.
    for (std::size_t i = 0; lead && i < foreign.size() && i < 10; ++i) std::fprintf(stderr, "error: %s\n", foreign[i].c_str());
    if (lead && foreign.size() > 10) std::fprintf(stderr, "error: and %zu more runs\n", foreign.size() - 10);
    const std::string who = lead ? std::string("talus study") : fmt::format("talus study (rank {} on {})", ranks->rank(), ranks->host());
    std::fprintf(stderr, "%s: %zu run%s in %s %s not this study's (the base scenario, a file it reads or "
                 "the study's values changed since, or another talus made them); nothing was run: use another "
                 "--out, or remove those runs' folders to run them again\n", who.c_str(), foreign.size(),
                 foreign.size() == 1 ? "" : "s", (out / "runs").c_str(), foreign.size() == 1 ? "is" : "are");
  }
  return !foreign.empty();
}

}  // namespace

int run_study(const StudyOptions& opt, const char* talus_exe) {
  std::unique_ptr<StudyRanks> ranks;
  if (StudyRanks::launched_by_mpi()) {
    if (!StudyRanks::available()) {
      std::fprintf(stderr, "talus study: started by mpirun, but this talus was built without MPI: install "
                   "libopenmpi-dev and build again (tools/setup.sh), or run the study without mpirun\n");
      return kExitInputError;
    }
    ranks = std::make_unique<StudyRanks>();
  }
  const bool lead = !ranks || ranks->rank() == 0;
  StudyPlan plan;
  bool ok = true;
  try {
    plan = plan_study(opt.study_path);
  } catch (const InputError& e) {
    if (lead) {
      for (const auto& m : e.messages()) std::fprintf(stderr, "%s\n", m.c_str());
      std::fprintf(stderr, "talus: %zu problem(s) in %s; nothing was run.\n", e.count(), opt.study_path.c_str());
    } else {
      std::fprintf(stderr, "talus study (rank %d on %s): %s: %s\n", ranks->rank(), ranks->host().c_str(),
                   opt.study_path.c_str(), e.messages().empty() ? e.what() : e.messages().front().c_str());
    }
    ok = false;
  }
  if (ranks) {
    // Every rank reads the study itself (the same path on every machine): it must make the same runs.
    if (ranks->all(ok) && ranks->broadcast(plan_fingerprint(plan)) != plan_fingerprint(plan)) {
      std::fprintf(stderr, "talus study (rank %d on %s): %s lists other runs here than on rank 0: every machine needs "
                   "the same study and base scenario\n", ranks->rank(), ranks->host().c_str(), opt.study_path.c_str());
      ok = false;
    }
    ok = ranks->all(ok);
  }
  if (!ok) return kExitInputError;
  if (opt.threads_per_run > 0) plan.threads_per_run = opt.threads_per_run;
  const int cores = usable_cores(ranks.get());
  int processes = opt.processes > 0 ? opt.processes : plan.processes > 0 ? plan.processes : std::max(1, cores / plan.threads_per_run);
  processes = std::max(1, std::min<int>(processes, static_cast<int>(plan.distinct_runs())));
  const fs::path out = opt.out_dir.empty() ? fs::path("out") / fs::path(opt.study_path).stem() : fs::path(opt.out_dir);

  if (opt.dry_run) return lead ? dry_run(plan, out, processes, opt) : 0;

  std::error_code ec;
  fs::create_directories(out / "runs", ec);
  if (ec) std::fprintf(stderr, "error: cannot create %s: %s\n", (out / "runs").c_str(), ec.message().c_str());
  if (ranks && !ranks->all(!ec)) return kExitInputError;
  if (ec) return kExitInputError;
  // One study writes a folder at a time (rank 0's lock; the runs' folders have their own).
  std::optional<FolderLock> lock;
  if (lead) {
    std::string why;
    lock = FolderLock::acquire(out, lock_holder_line(fmt::format("talus study {} --out {}", opt.study_path, out.string())), why);
    if (!lock && why.rfind("cannot ", 0) == 0) std::fprintf(stderr, "error: %s; nothing was run\n", why.c_str());
    else if (!lock)
      std::fprintf(stderr, "error: %s is being written by another talus study (%s): one study writes a folder at a "
                   "time; wait for it, or give another --out; nothing was run\n", out.c_str(), why.c_str());
  }
  if (ranks && !ranks->all(!lead || lock.has_value())) return kExitInputError;
  if (lead && !lock) return kExitInputError;
  // Runs made with another scenario under these names (the base or the study changed since) are
  // not this study's: refused, on every rank for its own folder, before anything runs.
  const bool foreign = has_foreign_runs(plan, out, ranks.get(), lead);
  if (ranks && !ranks->all(!foreign)) return kExitInputError;
  if (foreign) return kExitInputError;
  if (lead) {
    write_file_atomic((out / "study.toml").string(), read_run_text(opt.study_path));
    write_study_json(plan, out);
  }
  if (ranks && lead && !opt.quiet)
    std::fprintf(stderr, "study: %d ranks, %d runs at a time on each (rank 0: %s)\n", ranks->size(), processes,
                 ranks->host().c_str());
  return run_scheduled(plan, opt, out, talus_exe, ranks.get(), processes);
}

}  // namespace talus
