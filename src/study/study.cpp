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

extern char** environ;

namespace talus {
namespace fs = std::filesystem;
namespace {

std::atomic<int> g_study_stop{0};
extern "C" void on_study_signal(int) { g_study_stop.store(1); }

// The local time of day, for a study's progress lines (a long study's log is read hours later).
std::string clock_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[16];
  std::strftime(buf, sizeof buf, "%H:%M:%S", &tm);
  return buf;
}

// A `talus run` process for run k (posix_spawn: no copy of the study's memory, and safe
// beside MPI, which a fork is not always); its terminal output appended to NAME.log.
pid_t launch(const char* exe, const StudyPlan& plan, const StudyRun& r, const fs::path& out, bool resume) {
  std::vector<std::string> args{exe, "run"};
  const fs::path dir = out / "runs" / r.name;
  if (resume) {
    args.insert(args.end(), {"--resume", dir.string()});
  } else {
    if (!plan.base.empty()) args.push_back(plan.base);
    args.insert(args.end(), {"--out", dir.string()});
    for (const std::string& o : r.overrides) args.insert(args.end(), {"--set", o});
  }
  args.insert(args.end(), {"--quiet", "--threads", std::to_string(plan.threads_per_run)});
  const std::string log = (out / "runs" / (r.name + ".log")).string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // The run dies with the study, however the study ends (run/runner.cpp reads this: a
  // SIGTERM when its parent goes, so it checkpoints and stops).
  std::string parent = std::string(kParentPidEnv) + "=" + std::to_string(getpid());
  std::vector<char*> envp;
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, kParentPidEnv, std::strlen(kParentPidEnv)) != 0 || (*e)[std::strlen(kParentPidEnv)] != '=')
      envp.push_back(*e);
  envp.push_back(parent.data());
  envp.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, exe, &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    errno = rc;
    return -1;
  }
  return pid;
}

// The cores this rank may use: those it is bound to, or the machine's shared among the ranks on it.
int usable_cores(const StudyRanks* ranks) {
  const int machine = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  cpu_set_t set;
  int bound = machine;
  if (sched_getaffinity(0, sizeof set, &set) == 0) bound = std::max(1, CPU_COUNT(&set));
  if (bound < machine || !ranks || ranks->local_ranks() <= 1) return bound;
  const int n = ranks->local_ranks(), r = ranks->local_rank();
  return std::max(1, machine / n + (r < machine % n ? 1 : 0));
}

// What rank 0 needs of a finished run for results.csv and the figures (not the snapshots,
// the camera's frames or checkpoints: they stay on the machine that ran it).
RunReport report_of(const StudyRun& r, std::uint64_t k, int code, double wall_s, const fs::path& out) {
  RunReport rep;
  rep.run = k, rep.exit_code = code, rep.wall_s = wall_s;
  std::error_code ec;
  auto add = [&](const std::string& rel) {
    const fs::path p = out / "runs" / rel;
    if (!fs::is_regular_file(p, ec) || fs::file_size(p, ec) > (16u << 20)) return;
    rep.files.push_back(rel);
    rep.contents.push_back(read_run_text(p));
  };
  add(r.name + ".log");
  add(r.name + ".exit");
  for (const RunFileInfo& f : kRunFiles)
    if (f.to_study_lead) add(r.name + "/" + std::string(f.name));
  return rep;
}

// On rank 0: a report's files where they are not already (a file system shared with the
// rank that ran it has them).
void store_report(const RunReport& rep, const fs::path& out) {
  for (std::size_t i = 0; i < rep.files.size() && i < rep.contents.size(); ++i) {
    const fs::path rel = fs::path(rep.files[i]).lexically_normal();
    if (rel.is_absolute() || rel.empty() || *rel.begin() == "..") continue;  // only under runs/
    const fs::path p = out / "runs" / rel;
    std::error_code ec;
    if (fs::is_regular_file(p, ec) && read_run_text(p) == rep.contents[i]) continue;
    fs::create_directories(p.parent_path(), ec);
    write_file_atomic(p.string(), rep.contents[i]);
  }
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

// The study's own loop, the same on every rank: keep `processes` runs going, taking the next
// from the queue (rank 0's, or asked of it), and record each as it ends. Rank 0 (or a local
// study) also answers the other ranks and writes results.csv after every run.
class Scheduler {
 public:
  Scheduler(const StudyPlan& plan, const StudyOptions& opt, const fs::path& out, const char* exe, StudyRanks* ranks,
            int processes)
      : plan_(plan), opt_(opt), out_(out), exe_(exe), ranks_(ranks), processes_(processes) {}

  int run() {
    const bool lead = !ranks_ || ranks_->rank() == 0;
    if (lead) build_queue();
    g_study_stop.store(0);
    auto old_int = std::signal(SIGINT, on_study_signal);
    auto old_term = std::signal(SIGTERM, on_study_signal);
    std::size_t finished_ranks = 0;
    const std::size_t other_ranks = ranks_ ? static_cast<std::size_t>(ranks_->size() - 1) : 0;
    bool said_finished = false;
    for (;;) {
      if (g_study_stop.load() && !stopping_) {
        stopping_ = true;  // the runs checkpoint and stop; started again, the study resumes them
        for (auto& [pid, r] : running_) kill(pid, SIGTERM);
      }
      if (lead && ranks_) {
        for (StudyRanks::Incoming in = ranks_->poll(); in.kind != StudyRanks::Incoming::kNothing; in = ranks_->poll()) {
          if (in.kind == StudyRanks::Incoming::kRequest) ranks_->assign(in.from, take());
          if (in.kind == StudyRanks::Incoming::kFinished) ++finished_ranks;
          if (in.kind == StudyRanks::Incoming::kReport && in.report.run < plan_.runs.size()) {
            store_report(in.report, out_);
            ended(in.report.run, in.report.exit_code, in.report.wall_s, in.from);
          }
        }
      }
      start_waiting();
      while (!stopping_ && !exhausted_ && static_cast<int>(running_.size() + waiting_.size()) < processes_) {
        const std::optional<std::size_t> k = lead ? take() : ranks_->request_run();
        if (!k) {
          exhausted_ = true;
          break;
        }
        start(*k);
      }
      if (running_.empty() && (stopping_ || (exhausted_ && waiting_.empty()))) {
        if (!lead) {
          if (!said_finished) ranks_->send_finished();
          said_finished = true;
          break;
        }
        if (finished_ranks >= other_ranks) break;
      }
      int status = 0;
      const pid_t pid = waitpid(-1, &status, WNOHANG);
      if (pid <= 0) {
        if (lead) heartbeat();
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        continue;
      }
      auto it = running_.find(pid);
      if (it == running_.end()) continue;
      const auto [k, t0] = it->second;
      running_.erase(it);
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      if (code == kExitInterrupted && stopping_) continue;  // stopped with a checkpoint: resumed next time
      const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      finish_run(k, code, took);
    }
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
    if (lead) {
      const std::string ranking = write_study_results(plan_, out_);
      if (!opt_.quiet) {
        std::fputs(ranking.c_str(), stderr);
        std::fprintf(stderr, "study: %zu of %zu runs complete, %zu failed; %s\n", done_, plan_.distinct_runs(), failed_,
                     (out_ / "results.csv").c_str());
      }
    }
    if (stopping_) return kExitInterrupted;
    // Every rank's exit code says whether the study failed (rank 0 saw every run).
    return lead && failed_ ? kExitRuntimeError : 0;
  }

 private:
  void build_queue() {
    std::error_code ec;
    for (std::size_t k = 0; k < plan_.runs.size(); ++k) {
      const StudyRun& r = plan_.runs[k];
      if (r.same_as != StudyRun::kNone) continue;  // run once, as the run it is the same as
      const RunState s = run_state(out_ / "runs" / r.name);
      // A study killed between a run's end and its .exit file: the summary says how it ended.
      const fs::path exit_file = out_ / "runs" / (r.name + ".exit");
      if ((s == RunState::kDone || s == RunState::kFailed) && !fs::exists(exit_file, ec)) {
        const auto reason = end_reason_named(read_summary(out_ / "runs" / r.name / "summary.json")["end_reason"]);
        write_file_atomic(exit_file.string(), fmt::format("{}\n", s == RunState::kDone ? 0
                                                                  : reason ? info(*reason).exit_code
                                                                           : kExitRuntimeError));
      }
      if (s == RunState::kDone) ++done_;
      else if (s == RunState::kFailed) ++failed_;
      else queue_.push_back(k);
    }
    if (!opt_.quiet && (done_ || failed_))
      std::fprintf(stderr, "study: %zu runs complete and %zu failed before; %zu to run\n", done_, failed_, queue_.size());
  }

  std::optional<std::size_t> take() {
    if (stopping_ || next_ >= queue_.size()) return std::nullopt;
    return queue_[next_++];
  }

  // Runs whose folder another process still writes (a run left by an earlier start of the
  // study): each starts, from what that process left, once its lock is free.
  void start_waiting() {
    for (std::size_t i = 0; i < waiting_.size();) {
      const std::size_t k = waiting_[i];
      if (FolderLock::holder(out_ / "runs" / plan_.runs[k].name)) {
        ++i;
        continue;
      }
      waiting_.erase(waiting_.begin() + static_cast<std::ptrdiff_t>(i));
      if (!stopping_) start(k);
    }
  }

  // Starts run k here: resumed from its checkpoint, afresh, or (complete already in this
  // rank's folder, which rank 0 may not see) only reported; or, while another process holds
  // its folder, later.
  void start(std::size_t k) {
    const StudyRun& r = plan_.runs[k];
    if (const auto holder = FolderLock::holder(out_ / "runs" / r.name)) {
      if (!opt_.quiet)
        std::fprintf(stderr, "%s study: runs/%s is still being written by %s; it goes on from there when that ends\n",
                     clock_now().c_str(), r.name.c_str(), holder->c_str());
      waiting_.push_back(k);
      return;
    }
    const RunState s = run_state(out_ / "runs" / r.name);
    if (s == RunState::kDone || s == RunState::kFailed) {
      std::string code;
      std::istringstream(read_run_text(out_ / "runs" / (r.name + ".exit"))) >> code;
      finish_run(k, code.empty() ? (s == RunState::kDone ? 0 : kExitRuntimeError) : std::atoi(code.c_str()), 0.0);
      return;
    }
    std::error_code ec;
    fs::create_directories(out_ / "runs", ec);
    fs::remove(out_ / "runs" / (r.name + ".exit"), ec);
    const pid_t pid = launch(exe_, plan_, r, out_, s == RunState::kResume);
    if (pid < 0) {
      std::fprintf(stderr, "error: cannot start run %s: %s\n", r.name.c_str(), std::strerror(errno));
      finish_run(k, kExitRuntimeError, 0.0);
      return;
    }
    running_[pid] = {k, std::chrono::steady_clock::now()};
  }

  void finish_run(std::size_t k, int code, double took) {
    const StudyRun& r = plan_.runs[k];
    write_file_atomic((out_ / "runs" / (r.name + ".exit")).string(), fmt::format("{}\n", code));
    if (ranks_ && ranks_->rank() != 0) {
      ranks_->send_report(report_of(r, k, code, took, out_));
      return;
    }
    ended(k, code, took, 0);
  }

  // On rank 0 (or a local study): one run ended, here or on another rank.
  void ended(std::size_t k, int code, double took, int from) {
    const StudyRun& r = plan_.runs[k];
    auto s = read_summary(out_ / "runs" / r.name / "summary.json");
    const bool ok = code == 0 && is_complete_end(s["end_reason"]);
    ok ? ++done_ : ++failed_;
    if (took > 0) wall_sum_ += took, ++timed_;
    last_line_ = std::chrono::steady_clock::now();
    write_study_results(plan_, out_);
    if (opt_.quiet) return;
    const std::size_t left = plan_.distinct_runs() - std::min(plan_.distinct_runs(), done_ + failed_);
    const double slots = static_cast<double>(processes_) * (ranks_ ? ranks_->size() : 1);
    const std::string eta = timed_ ? fmt::format("ETA {:.0f} s", static_cast<double>(left) * wall_sum_ / static_cast<double>(timed_) / slots) : "ETA -";
    const std::string how = ok ? s["end_reason"] + (s.count("runout_m") && s["runout_m"] != "null" ? ", runout " + s["runout_m"] + " m" : "")
                               : fmt::format("failed, exit {}, {}", code, s.count("end_reason") ? s["end_reason"] : "no summary");
    std::fprintf(stderr, "%s [%zu/%zu done, %zu running, %zu failed, %s] %s%s: %s (%.0f s)\n", clock_now().c_str(), done_, plan_.distinct_runs(),
                 running_.size(), failed_, eta.c_str(), r.name.c_str(),
                 ranks_ ? fmt::format(" (rank {})", from).c_str() : "", how.c_str(), took);
  }

  // Every minute without a run ending, a line on what is running here (runs of ten minutes
  // and more would otherwise leave the terminal silent).
  void heartbeat() {
    const auto now = std::chrono::steady_clock::now();
    if (opt_.quiet || running_.empty() || now - last_line_ < std::chrono::seconds(60)) return;
    last_line_ = now;
    std::string what;
    for (const auto& [pid, r] : running_)
      what += fmt::format("{}{} {:.0f} s", what.empty() ? "" : ", ", plan_.runs[r.first].name,
                          std::chrono::duration<double>(now - r.second).count());
    std::fprintf(stderr, "%s [%zu/%zu done, %zu failed] running here: %s\n", clock_now().c_str(), done_, plan_.distinct_runs(),
                 failed_, what.c_str());
  }

  const StudyPlan& plan_;
  const StudyOptions& opt_;
  std::chrono::steady_clock::time_point last_line_ = std::chrono::steady_clock::now();
  fs::path out_;
  const char* exe_;
  StudyRanks* ranks_;
  int processes_;
  std::vector<std::size_t> queue_, waiting_;
  std::size_t next_ = 0, done_ = 0, failed_ = 0, timed_ = 0;
  double wall_sum_ = 0;
  bool stopping_ = false, exhausted_ = false;
  std::map<pid_t, std::pair<std::size_t, std::chrono::steady_clock::time_point>> running_;
};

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
  Scheduler s(plan, opt, out, talus_exe, ranks.get(), processes);
  return s.run();
}

}  // namespace talus
