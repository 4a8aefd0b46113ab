#include "study/study.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "run/checkpoint.hpp"
#include "run/runner.hpp"
#include "scenario/build.hpp"
#include "scenario/scenario.hpp"
#include "talus/base_case.hpp"

namespace talus {
namespace fs = std::filesystem;
namespace {

std::atomic<int> g_study_stop{0};
extern "C" void on_study_signal(int) { g_study_stop.store(1); }

std::string where(const toml::node& n, const std::string& file) {
  return fmt::format("{}:{}", file, n.source().begin.line);
}

// A TOML value as `--set` takes it.
std::optional<std::string> set_value(const toml::node& n) {
  if (auto v = n.value_exact<std::int64_t>()) return fmt::format("{}", *v);
  if (auto v = n.value_exact<double>()) return fmt::format("{}", *v);
  if (auto v = n.value_exact<bool>()) return std::string(*v ? "true" : "false");
  if (auto v = n.value_exact<std::string>()) {
    std::ostringstream os;
    os << toml::value<std::string>(*v);
    return os.str();
  }
  return std::nullopt;
}

// The last part of a dotted key and a value, as a folder name can hold them.
std::string name_part(const std::string& key, const std::string& value) {
  std::string k = key.substr(key.find_last_of('.') == std::string::npos ? 0 : key.find_last_of('.') + 1);
  std::string s = k + "=" + value;
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '=' || c == '-' || c == '+' || c == '_')) c = '_';
  return s.substr(0, 60);
}

std::vector<std::string> strings_of(const toml::node* n, const std::string& key, const std::string& file,
                                    std::vector<std::string>& errors) {
  std::vector<std::string> out;
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) {
    errors.push_back(fmt::format("error: {}: {} must be an array of strings", where(*n, file), key));
    return out;
  }
  for (const toml::node& e : *a) {
    if (auto s = e.value_exact<std::string>()) out.push_back(*s);
    else errors.push_back(fmt::format("error: {}: {}: every entry must be a string", where(e, file), key));
  }
  return out;
}

}  // namespace

StudyPlan plan_study(const std::string& path) {
  toml::table t;
  {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw InputError(fmt::format("error: {}: cannot open the study file", path));
    if (fs::file_size(path, ec) > (1u << 20)) throw InputError(fmt::format("error: {}: larger than 1 MiB; a study file is a few lines", path));
    try {
      t = toml::parse_file(path);
    } catch (const toml::parse_error& e) {
      throw InputError(fmt::format("error: {}:{}:{}: TOML syntax error: {}", path, e.source().begin.line,
                                   e.source().begin.column, e.description()));
    }
  }
  std::vector<std::string> errors;
  static const std::set<std::string> known{"title", "base", "seeds", "seed_keys", "first_seed", "set", "threads_per_run",
                                           "processes", "sweep", "matrix"};
  for (auto&& [k, v] : t)
    if (!known.count(std::string(k.str())))
      errors.push_back(fmt::format("error: {}: unknown key '{}' (a study has: base, seeds, seed_keys, first_seed, set, "
                                   "threads_per_run, processes, [[sweep]], [matrix])", where(v, path), k.str()));
  StudyPlan plan;
  if (const toml::node* b = t.get("base")) {
    if (auto s = b->value_exact<std::string>())
      plan.base = (fs::path(path).parent_path() / *s).lexically_normal().string();
    else
      errors.push_back(fmt::format("error: {}: base must be the base scenario's file name, relative to the study", where(*b, path)));
  }
  auto int_key = [&](const char* key, std::int64_t def, std::int64_t lo, std::int64_t hi) {
    const toml::node* n = t.get(key);
    if (!n) return def;
    const auto v = n->value_exact<std::int64_t>();
    if (!v || *v < lo || *v > hi) {
      errors.push_back(fmt::format("error: {}: {} must be an integer in [{}, {}]", where(*n, path), key, lo, hi));
      return def;
    }
    return *v;
  };
  const auto seeds = static_cast<int>(int_key("seeds", 1, 1, 1000));
  const std::int64_t first_seed = int_key("first_seed", 1, 0, std::int64_t{1} << 52);
  plan.threads_per_run = static_cast<int>(int_key("threads_per_run", 1, 1, 1024));
  plan.processes = static_cast<int>(int_key("processes", 0, 0, 1024));
  std::vector<std::string> seed_keys = strings_of(t.get("seed_keys"), "seed_keys", path, errors);
  if (seed_keys.empty() && seeds > 1) seed_keys.push_back("insert[0].seed");
  const std::vector<std::string> common = strings_of(t.get("set"), "set", path, errors);

  // Points: the matrix's every combination (or the base alone), then each sweep's values one at a time.
  using Point = std::vector<std::pair<std::string, std::string>>;
  std::vector<Point> points;
  if (const toml::node* m = t.get("matrix")) {
    const toml::table* mt = m->as_table();
    if (!mt) errors.push_back(fmt::format("error: {}: [matrix] must be a table of key = [values]", where(*m, path)));
    points.push_back({});
    if (mt)
      for (auto&& [k, v] : *mt) {
        const toml::array* a = v.as_array();
        if (!a || a->empty()) {
          errors.push_back(fmt::format("error: {}: matrix.\"{}\" must be a non-empty array of values", where(v, path), k.str()));
          continue;
        }
        plan.varied_keys.emplace_back(k.str());
        std::vector<Point> next;
        for (const Point& p : points)
          for (const toml::node& e : *a) {
            const auto s = set_value(e);
            if (!s) {
              errors.push_back(fmt::format("error: {}: matrix.\"{}\": a number, string or boolean", where(e, path), k.str()));
              continue;
            }
            Point q = p;
            q.emplace_back(std::string(k.str()), *s);
            next.push_back(std::move(q));
          }
        points = std::move(next);
      }
  }
  if (const toml::node* sw = t.get("sweep")) {
    const toml::array* a = sw->as_array();
    if (!a || !a->is_array_of_tables()) errors.push_back(fmt::format("error: {}: sweeps are [[sweep]] tables with key and values", where(*sw, path)));
    if (a && a->is_array_of_tables())
      for (const toml::node& e : *a) {
        const toml::table& st = *e.as_table();
        // key = "a.b", or keys = ["a.b", "c.d"]: every key listed takes each value (E of the
        // rock and of the board together).
        std::vector<std::string> keys;
        if (auto k = st["key"].value_exact<std::string>()) keys.push_back(*k);
        for (const std::string& k : strings_of(st.get("keys"), "sweep keys", path, errors)) keys.push_back(k);
        const toml::array* vals = st["values"].as_array();
        if (keys.empty() || !vals || vals->empty()) {
          errors.push_back(fmt::format("error: {}: a [[sweep]] needs key = \"dotted.key\" (or keys = [...]) and "
                                       "values = [...]", where(e, path)));
          continue;
        }
        for (const std::string& k : keys)
          if (std::find(plan.varied_keys.begin(), plan.varied_keys.end(), k) == plan.varied_keys.end())
            plan.varied_keys.push_back(k);
        for (const toml::node& v : *vals) {
          const auto s = set_value(v);
          if (!s) {
            errors.push_back(fmt::format("error: {}: sweep {}: a number, string or boolean", where(v, path), keys[0]));
            continue;
          }
          Point p;
          for (const std::string& k : keys) p.emplace_back(k, *s);
          points.push_back(std::move(p));
        }
      }
  }
  if (points.empty()) points.push_back({});
  if (!errors.empty()) throw InputError(errors);

  for (std::size_t pi = 0; pi < points.size(); ++pi)
    for (int k = 0; k < seeds; ++k) {
      StudyRun r;
      r.point = pi, r.seed_index = k;
      r.values = points[pi];
      r.overrides = common;
      std::string name = fmt::format("p{:03d}", pi);
      for (const auto& [key, v] : points[pi]) {
        r.overrides.push_back(fmt::format("{}={}", key, v));
        name += fmt::format("_{}", name_part(key, v));
      }
      if (!seed_keys.empty()) {
        const std::string sv = fmt::format("{}", first_seed + k);
        for (const std::string& sk : seed_keys) r.overrides.push_back(fmt::format("{}={}", sk, sv));
        r.values.emplace_back("seed", sv);
        name += fmt::format("_seed={}", sv);
      }
      r.name = name;
      plan.runs.push_back(std::move(r));
    }
  // Every run's scenario loads (the keys exist, the values are allowed) before any starts.
  for (const StudyRun& r : plan.runs) {
    try {
      if (plan.base.empty()) load_scenario_string(kBaseCaseToml, kBaseCaseName, r.overrides);
      else load_scenario_file(plan.base, r.overrides);
    } catch (const InputError& e) {
      for (const std::string& m : e.messages()) errors.push_back(fmt::format("{} (run {})", m, r.name));
      if (errors.size() > 50) break;
    }
  }
  if (!errors.empty()) throw InputError(errors);
  return plan;
}

namespace {

// summary.json's top-level values as text (numbers as written, strings without quotes).
std::map<std::string, std::string> read_summary(const fs::path& file) {
  std::map<std::string, std::string> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    const auto q1 = line.find('"');
    const auto q2 = q1 == std::string::npos ? q1 : line.find('"', q1 + 1);
    const auto colon = q2 == std::string::npos ? q2 : line.find(':', q2);
    if (colon == std::string::npos) continue;
    std::string v = line.substr(colon + 1);
    while (!v.empty() && (v.back() == ',' || v.back() == ' ' || v.back() == '\r')) v.pop_back();
    while (!v.empty() && v.front() == ' ') v.erase(v.begin());
    if (v.size() >= 2 && v.front() == '"' && v.back() == '"') v = v.substr(1, v.size() - 2);
    out[line.substr(q1 + 1, q2 - q1 - 1)] = v;
  }
  return out;
}

enum class RunState { kTodo, kResume, kDone, kFailed };

bool is_complete(const std::string& end_reason) {
  return end_reason == "at_rest" || end_reason == "end_time" || end_reason == "max_time";
}

bool has_checkpoint(const fs::path& dir) { return !list_checkpoints(dir).empty(); }

RunState state_of(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir / "summary.json", ec)) return has_checkpoint(dir) ? RunState::kResume : RunState::kTodo;
  const std::string reason = read_summary(dir / "summary.json")["end_reason"];
  if (is_complete(reason)) return RunState::kDone;
  if (reason == "physics_fault" || reason == "error") return RunState::kFailed;
  return has_checkpoint(dir) ? RunState::kResume : RunState::kTodo;  // interrupted
}

const char* kResultKeys[] = {"end_reason", "runout_m", "max_runout_m", "mass_on_slope_kg", "mass_on_floor_kg",
                             "lost_mass_kg", "dead_zone_onset_s", "dead_zone_peak_mass_kg", "flow_mode",
                             "flow_mode_rank_correlation", "steps", "sim_time_s", "wall_time_s", "state_hash"};

std::string csv_field(std::string s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// A field after a comma (appended in two steps: GCC 12 warns about "," + std::string).
void cell(std::string& row, const std::string& field) {
  row.push_back(',');
  row.append(field);
}

// results.csv and summary.csv from what the run folders hold now.
void write_results(const StudyPlan& plan, const fs::path& out) {
  std::string rows = "run,point,seed_index";
  for (const std::string& k : plan.varied_keys) cell(rows, csv_field(k));
  rows += ",seed,exit_code";
  for (const char* k : kResultKeys) rows += std::string(",") + k;
  rows += "\n";
  struct Stats {
    std::size_t complete = 0;
    std::vector<double> runout, max_runout;
  };
  std::vector<Stats> per_point;
  for (const StudyRun& r : plan.runs) {
    const fs::path dir = out / "runs" / r.name;
    auto s = read_summary(dir / "summary.json");
    std::string code;
    std::ifstream(out / "runs" / (r.name + ".exit")) >> code;
    std::map<std::string, std::string> vals(r.values.begin(), r.values.end());
    rows += fmt::format("{},{},{}", csv_field(r.name), r.point, r.seed_index);
    for (const std::string& k : plan.varied_keys) cell(rows, csv_field(vals.count(k) ? vals[k] : ""));
    cell(rows, vals.count("seed") ? vals["seed"] : "");
    cell(rows, code);
    for (const char* k : kResultKeys) cell(rows, csv_field(s.count(k) ? s[k] : ""));
    rows += "\n";
    if (per_point.size() <= r.point) per_point.resize(r.point + 1);
    if (is_complete(s["end_reason"])) {
      ++per_point[r.point].complete;
      auto num = [&](const char* k, std::vector<double>& v) {
        if (s.count(k) && s[k] != "null" && !s[k].empty()) v.push_back(std::atof(s[k].c_str()));
      };
      num("runout_m", per_point[r.point].runout);
      num("max_runout_m", per_point[r.point].max_runout);
    }
  }
  write_file_atomic((out / "results.csv").string(), rows);
  std::string sum = "point";
  for (const std::string& k : plan.varied_keys) cell(sum, csv_field(k));
  sum += ",runs_complete";
  for (const char* m : {"runout_m", "max_runout_m"})
    for (const char* f : {"mean", "std", "min", "max"}) sum += fmt::format(",{}_{}", m, f);
  sum += "\n";
  std::set<std::size_t> seen;
  for (const StudyRun& r : plan.runs) {
    if (!seen.insert(r.point).second) continue;
    std::map<std::string, std::string> vals(r.values.begin(), r.values.end());
    sum += fmt::format("{}", r.point);
    for (const std::string& k : plan.varied_keys) cell(sum, csv_field(vals.count(k) ? vals[k] : ""));
    const Stats& st = per_point[r.point];
    sum += fmt::format(",{}", st.complete);
    for (const std::vector<double>* v : {&st.runout, &st.max_runout}) {
      if (v->empty()) {
        sum += ",,,,";
        continue;
      }
      double mean = 0, var = 0;
      for (double x : *v) mean += x;
      mean /= static_cast<double>(v->size());
      for (double x : *v) var += (x - mean) * (x - mean);
      const double sd = v->size() > 1 ? std::sqrt(var / static_cast<double>(v->size() - 1)) : 0.0;
      sum += fmt::format(",{:.6g},{:.6g},{:.6g},{:.6g}", mean, sd, *std::min_element(v->begin(), v->end()),
                         *std::max_element(v->begin(), v->end()));
    }
    sum += "\n";
  }
  write_file_atomic((out / "summary.csv").string(), sum);
}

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
  const pid_t pid = fork();
  if (pid != 0) return pid;
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd >= 0) {
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  execv(exe, argv.data());
  _exit(127);
}

}  // namespace

int run_study(const StudyOptions& opt, const char* talus_exe) {
  StudyPlan plan;
  try {
    plan = plan_study(opt.study_path);
  } catch (const InputError& e) {
    for (const auto& m : e.messages()) std::fprintf(stderr, "%s\n", m.c_str());
    std::fprintf(stderr, "talus: %zu problem(s) in %s; nothing was run.\n", e.count(), opt.study_path.c_str());
    return kExitInputError;
  }
  if (opt.threads_per_run > 0) plan.threads_per_run = opt.threads_per_run;
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  int processes = opt.processes > 0 ? opt.processes : plan.processes > 0 ? plan.processes : std::max(1, cores / plan.threads_per_run);
  processes = std::min<int>(processes, static_cast<int>(plan.runs.size()));
  const fs::path out = opt.out_dir.empty() ? fs::path("out") / fs::path(opt.study_path).stem() : fs::path(opt.out_dir);

  if (opt.dry_run) {
    std::printf("%s: %zu runs (%zu points × seeds), %d at a time × %d thread%s, into %s\n", opt.study_path.c_str(),
                plan.runs.size(), plan.runs.empty() ? 0 : plan.runs.back().point + 1, processes, plan.threads_per_run,
                plan.threads_per_run == 1 ? "" : "s", out.c_str());
    double total = 0;
    std::size_t refused = 0;
    std::map<std::size_t, double> est;       // per point: seeds change no count
    std::map<std::size_t, std::string> why;  // a point whose build refuses it
    for (const StudyRun& r : plan.runs) {
      if (!est.count(r.point) && !why.count(r.point)) {
        try {
          Scenario sc = plan.base.empty() ? load_scenario_string(kBaseCaseToml, kBaseCaseName, r.overrides)
                                          : load_scenario_file(plan.base, r.overrides);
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
      total += est[r.point];
      std::printf("  %-50s at most %7.1f s  %s\n", r.name.c_str(), est[r.point], sets.c_str());
    }
    if (refused) std::printf("%zu runs would fail at their build (above)\n", refused);
    std::printf("at most %.0f s of runs, about %.0f s on %d processes (estimates that err long: a flume's settling "
                "and flow at their limits)\n", total, total / processes, processes);
    return 0;
  }

  std::error_code ec;
  fs::create_directories(out / "runs", ec);
  if (ec) {
    std::fprintf(stderr, "error: cannot create %s: %s\n", (out / "runs").c_str(), ec.message().c_str());
    return kExitInputError;
  }
  {
    std::ifstream in(opt.study_path);
    std::ostringstream os;
    os << in.rdbuf();
    write_file_atomic((out / "study.toml").string(), os.str());
  }
  std::vector<std::size_t> queue;
  std::vector<bool> resume(plan.runs.size(), false);
  std::size_t done = 0, failed = 0;
  for (std::size_t k = 0; k < plan.runs.size(); ++k) {
    const RunState s = state_of(out / "runs" / plan.runs[k].name);
    // A study killed between a run's end and its .exit file: the summary says how it ended.
    const fs::path exit_file = out / "runs" / (plan.runs[k].name + ".exit");
    if ((s == RunState::kDone || s == RunState::kFailed) && !fs::exists(exit_file, ec)) {
      const std::string reason = read_summary(out / "runs" / plan.runs[k].name / "summary.json")["end_reason"];
      std::ofstream(exit_file) << (s == RunState::kDone ? 0 : reason == "physics_fault" ? kExitPhysicsFault : kExitRuntimeError)
                               << "\n";
    }
    if (s == RunState::kDone) ++done;
    else if (s == RunState::kFailed) ++failed;
    else {
      resume[k] = s == RunState::kResume;
      queue.push_back(k);
    }
  }
  if (!opt.quiet && (done || failed))
    std::fprintf(stderr, "study: %zu runs complete and %zu failed before; %zu to run\n", done, failed, queue.size());
  g_study_stop.store(0);
  auto old_int = std::signal(SIGINT, on_study_signal);
  auto old_term = std::signal(SIGTERM, on_study_signal);
  std::map<pid_t, std::pair<std::size_t, std::chrono::steady_clock::time_point>> running;
  std::size_t next = 0;
  double wall_sum = 0;
  std::size_t finished_here = 0;
  bool stopping = false;
  while (next < queue.size() || !running.empty()) {
    if (g_study_stop.load() && !stopping) {
      stopping = true;  // the runs checkpoint and stop; started again, the study resumes them
      for (auto& [pid, r] : running) kill(pid, SIGTERM);
    }
    while (!stopping && next < queue.size() && static_cast<int>(running.size()) < processes) {
      const std::size_t k = queue[next++];
      fs::remove(out / "runs" / (plan.runs[k].name + ".exit"), ec);
      const pid_t pid = launch(talus_exe, plan, plan.runs[k], out, resume[k]);
      if (pid < 0) {
        std::fprintf(stderr, "error: cannot start a run: %s\n", std::strerror(errno));
        ++failed;
        continue;
      }
      running[pid] = {k, std::chrono::steady_clock::now()};
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const auto [k, t0] = it->second;
    running.erase(it);
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    const StudyRun& r = plan.runs[k];
    if (code != kExitInterrupted || !stopping) {
      std::ofstream(out / "runs" / (r.name + ".exit")) << code << "\n";
      const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      wall_sum += took, ++finished_here;
      auto s = read_summary(out / "runs" / r.name / "summary.json");
      const bool ok = code == 0 && is_complete(s["end_reason"]);
      ok ? ++done : ++failed;
      const std::size_t left = queue.size() - next + running.size();
      if (!opt.quiet)
        std::fprintf(stderr, "[%zu/%zu done, %zu running, %zu failed, ETA %.0f s] %s: %s%s (%.0f s)\n", done,
                     plan.runs.size(), running.size(), failed,
                     static_cast<double>(left) * wall_sum / static_cast<double>(finished_here) / processes, r.name.c_str(),
                     ok ? s["end_reason"].c_str() : fmt::format("failed, exit {}, {}", code, s.count("end_reason") ? s["end_reason"] : "no summary").c_str(),
                     ok && s.count("runout_m") && s["runout_m"] != "null" ? fmt::format(", runout {} m", s["runout_m"]).c_str() : "",
                     took);
    }
    write_results(plan, out);
  }
  write_results(plan, out);
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  if (!opt.quiet)
    std::fprintf(stderr, "study: %zu of %zu runs complete, %zu failed; %s\n", done, plan.runs.size(), failed,
                 (out / "results.csv").c_str());
  if (stopping) return kExitInterrupted;
  return failed ? kExitRuntimeError : 0;
}

}  // namespace talus
