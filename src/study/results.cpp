#include "study/results.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "analysis/profile_compare.hpp"
#include "core/error.hpp"
#include "core/input_file.hpp"
#include "io/atomic_file.hpp"
#include "io/json.hpp"
#include "run/checkpoint.hpp"
#include "run/run_folder.hpp"
#include "talus/version.hpp"

namespace talus {
namespace fs = std::filesystem;

std::string read_run_text(const fs::path& file) {
  static constexpr InputFileKind kRunFile{"a file of a run folder", 64 * kMiB};
  std::error_code ec;
  if (!fs::exists(file, ec)) return {};
  try {
    return read_input_file(file.string(), kRunFile);
  } catch (const InputError&) {
    return {};
  }
}

std::map<std::string, std::string> read_summary(const fs::path& file) {
  // Through the one input reader (a summary.json that is a FIFO or a device is no summary) and
  // a JSON parser; each value as its text in the file (numbers as written: %.17g, integers).
  std::map<std::string, std::string> out;
  const std::string text = read_run_text(file);
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return out;
  for (const auto& [k, v] : j.items()) {
    if (v.is_string()) out[k] = v.get<std::string>();
    else if (v.is_number_float()) out[k] = fmt::format("{:.17g}", v.get<double>());
    else if (v.is_number_unsigned()) out[k] = std::to_string(v.get<std::uint64_t>());
    else if (v.is_number_integer()) out[k] = std::to_string(v.get<std::int64_t>());
    else if (v.is_boolean()) out[k] = v.get<bool>() ? "true" : "false";
    else if (v.is_null()) out[k] = "null";
    else out[k] = v.dump();
  }
  return out;
}

bool is_complete_end(const std::string& end_reason) {
  const std::optional<EndReason> r = end_reason_named(end_reason);
  return r && is_complete(*r);
}

RunState run_state(const fs::path& dir) {
  std::error_code ec;
  const bool checkpoint = !list_checkpoints(dir).empty();
  if (!fs::exists(dir / "summary.json", ec)) return checkpoint ? RunState::kResume : RunState::kTodo;
  const std::string reason = read_summary(dir / "summary.json")["end_reason"];
  if (is_complete_end(reason)) return RunState::kDone;
  if (const auto r = end_reason_named(reason); r == EndReason::kPhysicsFault || r == EndReason::kError)
    return RunState::kFailed;
  return checkpoint ? RunState::kResume : RunState::kTodo;  // interrupted
}

std::optional<std::string> foreign_run(const fs::path& dir, std::uint64_t loaded_hash,
                                       const std::function<std::uint64_t()>& built_hash) {
  const std::string want = fmt::format("{:016x}", loaded_hash);
  std::error_code ec;
  if (fs::exists(dir / "summary.json", ec)) {
    const auto s = read_summary(dir / "summary.json");
    const auto it = s.find("scenario_hash");
    if (it != s.end() && it->second != want)
      return fmt::format("its summary.json is of another scenario (checksum {}, this study's {})", it->second, want);
  }
  if (!built_hash || run_state(dir) != RunState::kResume) return std::nullopt;
  std::vector<std::string> skipped;
  const std::optional<LoadedCheckpoint> ck = newest_checkpoint(dir, skipped);
  if (!ck) return std::nullopt;  // none intact: the run starts afresh
  if (ck->meta.talus_version != kVersion)
    return fmt::format("its checkpoint {} was written by talus {}; this talus {} resumes only its own",
                       ck->file.filename().string(), ck->meta.talus_version, kVersion);
  const std::uint64_t built = built_hash();
  if (ck->meta.scenario_hash != built)
    return fmt::format("its checkpoint {} is of another scenario (checksum {:016x} as built, this study's {:016x})",
                       ck->file.filename().string(), ck->meta.scenario_hash, built);
  return std::nullopt;
}

std::vector<fs::path> set_aside_damaged_checkpoints(const fs::path& dir) {
  std::vector<fs::path> moved;
  if (run_state(dir) != RunState::kResume) return moved;
  std::vector<std::string> skipped;
  if (newest_checkpoint(dir, skipped)) return moved;
  for (const fs::path& f : list_checkpoints(dir)) {
    std::error_code ec;
    fs::rename(f, fs::path(f.string() + ".damaged"), ec);
    if (!ec) moved.push_back(f);
  }
  return moved;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const char* kResultKeys[] = {"end_reason", "runout_m", "max_runout_m", "floor_centroid_m", "mass_on_slope_kg", "mass_on_floor_kg",
                             "lost_mass_kg", "dead_zone_onset_s", "dead_zone_peak_mass_kg", "flow_mode", "flow_mode_base_speed_ratio",
                             "flow_mode_base_speed_ratio_whole_width", "flow_mode_override_share",
                             "flow_mode_rank_correlation", "steps", "sim_time_s", "wall_time_s", "state_hash"};
// Error measures against [[measured]], per run and (as means) per point.
const char* kErrorKeys[] = {"runout_error_m", "max_runout_error_m", "profile_rmse_m", "profile_overlap"};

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

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string(); }

double number(const std::map<std::string, std::string>& s, const char* key) {
  const auto it = s.find(key);
  if (it == s.end() || it->second.empty() || it->second == "null") return kNaN;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  return end == it->second.c_str() ? kNaN : v;
}

// deposition_profile.csv's x and one height column.
bool read_run_profile(const fs::path& file, bool max_height, std::vector<double>& x, std::vector<double>& h) {
  const std::string text = read_run_text(file);
  TextStream in(text);
  std::string line;
  int col = -1;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::istringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
    if (col < 0) {
      const auto it = std::find(f.begin(), f.end(), max_height ? "max_height_m" : "mean_height_m");
      if (f.empty() || f[0] != "x_m" || it == f.end()) return false;
      col = static_cast<int>(it - f.begin());
      continue;
    }
    if (static_cast<int>(f.size()) <= col) return false;
    x.push_back(std::strtod(f[0].c_str(), nullptr));
    h.push_back(std::strtod(f[static_cast<std::size_t>(col)].c_str(), nullptr));
  }
  return x.size() >= 2;
}

struct RunMeasures {
  std::map<std::string, std::string> summary;
  std::string exit_code;
  bool complete = false;
  double err[4] = {kNaN, kNaN, kNaN, kNaN};
};

RunMeasures measure(const StudyPlan& plan, const StudyRun& r, const fs::path& out) {
  RunMeasures m;
  m.summary = read_summary(out / "runs" / r.name / "summary.json");
  std::istringstream(read_run_text(out / "runs" / (r.name + ".exit"))) >> m.exit_code;
  m.complete = is_complete_end(m.summary["end_reason"]);
  const std::size_t mi = plan.point_measured[r.point];
  if (!m.complete || mi == StudyRun::kNone) return m;
  const MeasuredCase& mc = plan.measured[mi];
  m.err[0] = number(m.summary, "runout_m") - mc.runout_m;
  m.err[1] = number(m.summary, "max_runout_m") - mc.max_runout_m;
  std::vector<double> x, h;
  if (!mc.profile_x_m.empty() && read_run_profile(out / "runs" / r.name / "deposition_profile.csv", mc.profile_max, x, h)) {
    const ProfileAgreement a = compare_profiles(x, h, mc.profile_x_m, mc.profile_height_m);
    m.err[2] = a.rmse_m, m.err[3] = a.overlap;
  }
  return m;
}

struct Stats {
  double mean = kNaN, sd = kNaN, min = kNaN, max = kNaN;
};
Stats stats_of(const std::vector<double>& v_all) {
  std::vector<double> v;
  for (double x : v_all)
    if (std::isfinite(x)) v.push_back(x);
  Stats s;
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double var = 0;
  for (double x : v) var += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(var / static_cast<double>(v.size() - 1)) : kNaN;  // one run has no spread (an empty field)
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}

struct PointResult {
  std::size_t complete = 0;
  Stats runout, max_runout, floor_centroid;
  double err_mean[4] = {kNaN, kNaN, kNaN, kNaN};
  double score = kNaN;  ///< lower agrees better: the profile's RMSE, else |runout error|, else |max runout error|
  std::size_t rank = 0;  ///< 1 = the best of its group; 0 = not ranked
};

std::vector<PointResult> point_results(const StudyPlan& plan, const std::vector<RunMeasures>& runs) {
  std::vector<PointResult> pr(plan.points());
  std::vector<std::vector<double>> runout(plan.points()), max_runout(plan.points()), centroid(plan.points());
  std::vector<std::array<std::vector<double>, 4>> err(plan.points());
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    const std::size_t p = plan.runs[i].point;
    if (!runs[i].complete) continue;
    ++pr[p].complete;
    runout[p].push_back(number(runs[i].summary, "runout_m"));
    max_runout[p].push_back(number(runs[i].summary, "max_runout_m"));
    centroid[p].push_back(number(runs[i].summary, "floor_centroid_m"));
    for (int k = 0; k < 4; ++k) err[p][static_cast<std::size_t>(k)].push_back(runs[i].err[k]);
  }
  for (std::size_t p = 0; p < plan.points(); ++p) {
    pr[p].runout = stats_of(runout[p]);
    pr[p].max_runout = stats_of(max_runout[p]);
    pr[p].floor_centroid = stats_of(centroid[p]);
    for (int k = 0; k < 4; ++k) pr[p].err_mean[k] = stats_of(err[p][static_cast<std::size_t>(k)]).mean;
    pr[p].score = std::isfinite(pr[p].err_mean[2]) ? pr[p].err_mean[2]
                  : std::isfinite(pr[p].err_mean[0]) ? std::abs(pr[p].err_mean[0])
                                                     : std::abs(pr[p].err_mean[1]);
  }
  for (const StudyGroup& g : plan.groups) {
    std::vector<std::size_t> ranked;
    for (std::size_t p : g.points)
      if (std::isfinite(pr[p].score)) ranked.push_back(p);
    std::stable_sort(ranked.begin(), ranked.end(), [&](std::size_t a, std::size_t b) { return pr[a].score < pr[b].score; });
    for (std::size_t k = 0; k < ranked.size(); ++k) pr[ranked[k]].rank = k + 1;
  }
  return pr;
}

std::map<std::string, std::string> point_values(const StudyPlan& plan, std::size_t point) {
  for (const StudyRun& r : plan.runs)
    if (r.point == point) return {r.values.begin(), r.values.end()};
  return {};
}

// Per group, its ranked points from best to worst agreement.
std::string ranking_text(const StudyPlan& plan, const std::vector<PointResult>& pr) {
  if (plan.measured.empty()) return {};
  std::string s;
  for (const StudyGroup& g : plan.groups) {
    std::vector<std::size_t> ranked;
    for (std::size_t p : g.points)
      if (pr[p].rank) ranked.push_back(p);
    if (ranked.empty()) continue;
    std::sort(ranked.begin(), ranked.end(), [&](std::size_t a, std::size_t b) { return pr[a].rank < pr[b].rank; });
    s += fmt::format("agreement with the measurements, {} (best first):\n", g.name);
    for (std::size_t p : ranked) {
      auto vals = point_values(plan, p);
      std::string what;
      for (const std::string& k : g.keys) what += fmt::format("{}{} = {}", what.empty() ? "" : ", ", k, vals[k]);
      if (g.keys.empty()) what = fmt::format("point {}", p);
      s += fmt::format("  {}. {}: ", pr[p].rank, what);
      if (std::isfinite(pr[p].err_mean[2]))
        s += fmt::format("profile RMSE {:.4f} m, overlap {:.3f}; ", pr[p].err_mean[2], pr[p].err_mean[3]);
      if (std::isfinite(pr[p].err_mean[0])) s += fmt::format("runout {:+.3f} m; ", pr[p].err_mean[0]);
      if (std::isfinite(pr[p].err_mean[1])) s += fmt::format("max runout {:+.3f} m; ", pr[p].err_mean[1]);
      s += fmt::format("{} run{}\n", pr[p].complete, pr[p].complete == 1 ? "" : "s");
    }
  }
  return s;
}

}  // namespace

std::string write_study_results(const StudyPlan& plan, const fs::path& out) {
  const bool measured = !plan.measured.empty();
  std::vector<RunMeasures> runs;
  for (const StudyRun& r : plan.runs) runs.push_back(measure(plan, r, out));

  std::string rows = "run,point,group,seed_index";
  for (const std::string& k : plan.varied_keys) cell(rows, csv_field(k));
  rows += ",seed,exit_code";
  for (const char* k : kResultKeys) rows += std::string(",") + k;
  if (measured) {
    rows += ",measured";
    for (const char* k : kErrorKeys) rows += std::string(",") + k;
  }
  rows += "\n";
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    const StudyRun& r = plan.runs[i];
    RunMeasures& m = runs[i];
    std::map<std::string, std::string> vals(r.values.begin(), r.values.end());
    rows += fmt::format("{},{},{},{}", csv_field(r.name), r.point, csv_field(plan.groups[plan.point_group[r.point]].name),
                        r.seed_index);
    for (const std::string& k : plan.varied_keys) cell(rows, csv_field(vals.count(k) ? vals[k] : ""));
    cell(rows, vals.count("seed") ? vals["seed"] : "");
    cell(rows, m.exit_code);
    for (const char* k : kResultKeys) cell(rows, csv_field(m.summary.count(k) ? m.summary[k] : ""));
    if (measured) {
      const std::size_t mi = plan.point_measured[r.point];
      cell(rows, mi == StudyRun::kNone ? "" : csv_field(plan.measured[mi].label));
      for (double e : m.err) cell(rows, num(e));
    }
    rows += "\n";
  }
  write_file_atomic((out / "results.csv").string(), rows);

  const std::vector<PointResult> pr = point_results(plan, runs);
  std::string sum = "point,group";
  for (const std::string& k : plan.varied_keys) cell(sum, csv_field(k));
  sum += ",runs_complete";
  for (const char* m : {"runout_m", "max_runout_m", "floor_centroid_m"})
    for (const char* f : {"mean", "std", "min", "max"}) sum += fmt::format(",{}_{}", m, f);
  if (measured) {
    sum += ",measured";
    for (const char* k : kErrorKeys) sum += fmt::format(",{}_mean", k);
    sum += ",rank_in_group";
  }
  sum += "\n";
  for (std::size_t p = 0; p < plan.points(); ++p) {
    auto vals = point_values(plan, p);
    sum += fmt::format("{},{}", p, csv_field(plan.groups[plan.point_group[p]].name));
    for (const std::string& k : plan.varied_keys) cell(sum, csv_field(vals.count(k) ? vals[k] : ""));
    sum += fmt::format(",{}", pr[p].complete);
    for (const Stats* s : {&pr[p].runout, &pr[p].max_runout, &pr[p].floor_centroid})
      sum += fmt::format(",{},{},{},{}", num(s->mean), num(s->sd), num(s->min), num(s->max));
    if (measured) {
      const std::size_t mi = plan.point_measured[p];
      cell(sum, mi == StudyRun::kNone ? "" : csv_field(plan.measured[mi].label));
      for (double e : pr[p].err_mean) cell(sum, num(e));
      cell(sum, pr[p].rank ? std::to_string(pr[p].rank) : "");
    }
    sum += "\n";
  }
  write_file_atomic((out / "summary.csv").string(), sum);
  return ranking_text(plan, pr);
}

namespace {

std::string jstr(const std::string& v) { return json_escape(v); }  // quoted
std::string jnum(double v) { return std::isfinite(v) ? fmt::format("{:.17g}", v) : std::string("null"); }
std::string jlist(const std::vector<std::string>& items) { return fmt::format("[{}]", fmt::join(items, ", ")); }

}  // namespace

void write_study_json(const StudyPlan& plan, const fs::path& out) {
  std::vector<std::string> groups, points, measured, runs, keys;
  for (const std::string& k : plan.varied_keys) keys.push_back(jstr(k));
  for (const StudyGroup& g : plan.groups) {
    std::vector<std::string> gk, gp;
    for (const std::string& k : g.keys) gk.push_back(jstr(k));
    for (std::size_t p : g.points) gp.push_back(std::to_string(p));
    groups.push_back(fmt::format("{{\"name\": {}, \"keys\": {}, \"points\": {}}}", jstr(g.name), jlist(gk), jlist(gp)));
  }
  for (std::size_t p = 0; p < plan.points(); ++p) {
    std::vector<std::string> vals;
    for (const auto& [k, v] : point_values(plan, p))
      if (k != "seed") vals.push_back(fmt::format("{}: {}", jstr(k), jstr(v)));
    points.push_back(fmt::format("{{\"group\": {}, \"values\": {{{}}}, \"measured\": {}}}", plan.point_group[p],
                                 fmt::join(vals, ", "),
                                 plan.point_measured[p] == StudyRun::kNone ? "null" : std::to_string(plan.point_measured[p])));
  }
  for (const MeasuredCase& m : plan.measured) {
    std::vector<std::string> x, h;
    for (double v : m.profile_x_m) x.push_back(jnum(v));
    for (double v : m.profile_height_m) h.push_back(jnum(v));
    measured.push_back(fmt::format("{{\"label\": {}, \"runout_m\": {}, \"max_runout_m\": {}, \"profile_height\": {}, "
                                   "\"profile_x_m\": {}, \"profile_height_m\": {}}}", jstr(m.label), jnum(m.runout_m),
                                   jnum(m.max_runout_m), jstr(m.profile_max ? "max" : "mean"), jlist(x), jlist(h)));
  }
  for (const StudyRun& r : plan.runs) {
    std::string seed;
    for (const auto& [k, v] : r.values)
      if (k == "seed") seed = v;
    runs.push_back(fmt::format("{{\"folder\": {}, \"point\": {}, \"seed\": {}}}", jstr("runs/" + r.name), r.point, jstr(seed)));
  }
  std::vector<std::string> complete;  // the end reasons of a complete run (run/run_folder.hpp)
  for (const EndReasonInfo& i : kEndReasons)
    if (i.complete) complete.push_back(jstr(std::string(i.name)));
  auto block = [](const std::vector<std::string>& v) { return "[\n    " + fmt::format("{}", fmt::join(v, ",\n    ")) + "\n  ]"; };
  write_file_atomic((out / "study.json").string(),
                    fmt::format("{{\n  \"title\": {},\n  \"varied_keys\": {},\n  \"complete_end_reasons\": {},\n  "
                                "\"groups\": {},\n  \"points\": {},\n  \"measured\": {},\n  \"runs\": {}\n}}\n",
                                jstr(plan.title), jlist(keys), jlist(complete), block(groups), block(points),
                                block(measured), block(runs)));
}

}  // namespace talus
