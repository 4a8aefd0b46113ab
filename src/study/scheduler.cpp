#include "study/scheduler.hpp"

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

}  // namespace

int run_scheduled(const StudyPlan& plan, const StudyOptions& opt, const fs::path& out, const char* talus_exe,
                  StudyRanks* ranks, int processes) {
  Scheduler s(plan, opt, out, talus_exe, ranks, processes);
  return s.run();
}

}  // namespace talus
