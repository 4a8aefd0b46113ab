#include "study/plan.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "core/input_file.hpp"
#include "io/archive.hpp"
#include "io/toml_schema.hpp"
#include "run/runner.hpp"
#include "scenario/load.hpp"
#include "talus/base_case.hpp"

namespace talus {
namespace fs = std::filesystem;
namespace {

// Rows (points × seeds) a study may have: each run's scenario is loaded before any starts.
constexpr std::size_t kMaxRows = 100000;

Schema make_study_schema() {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  auto key = [](std::string p, KeyType t, std::string unit, std::string def, double lo, double hi, std::string doc,
                std::vector<std::string> choices = {}) {
    return KeyDecl{std::move(p), t, std::move(unit), std::move(def), lo, hi, false, false, false, std::move(choices), std::move(doc)};
  };
  using K = KeyType;
  return {{
              key("title", K::String, "", "", -kInf, kInf, "The study's name in results and figures (default: the file's name)."),
              key("base", K::String, "", "", -kInf, kInf, "The base scenario, relative to the study (default: the paper's base case)."),
              key("seeds", K::Int, "", "1", 1, 1000, "Runs per point, each with another seed."),
              key("seed_keys", K::StringArray, "", "", -kInf, kInf, "The keys the seed goes to (default [\"insert[0].seed\"] with seeds > 1)."),
              key("first_seed", K::Int, "", "1", 0, 4503599627370496.0, "The first seed; run k of a point has first_seed + k."),
              key("set", K::StringArray, "", "", -kInf, kInf, "--set overrides of every run (\"key=value\")."),
              key("threads_per_run", K::Int, "", "1", 1, 1024, "Threads of each run."),
              key("processes", K::Int, "", "0", 0, 1024, "Runs at a time (0: the cores / threads_per_run)."),
              key("matrix", K::Table, "", "", -kInf, kInf, "Every combination of the values of its keys."),
              key("matrix.*", K::ScalarArray, "", "", -kInf, kInf, "A scenario key (dotted, quoted) and its values."),
              key("sweep", K::TableArray, "", "", -kInf, kInf, "One key (or keys together) through its values, the rest at the base."),
              key("sweep[].key", K::String, "", "", -kInf, kInf, "The scenario key it varies."),
              key("sweep[].keys", K::StringArray, "", "", -kInf, kInf, "Keys that take each value together (E of rock and board)."),
              key("sweep[].values", K::ScalarArray, "", "", -kInf, kInf, "The values."),
              key("case", K::TableArray, "", "", -kInf, kInf,
                  "A named set of values on the base (a calibration's results), a point of the group \"case\"."),
              key("case[].label", K::String, "", "", -kInf, kInf, "Its name: results.csv's `case` column and its runs' folders."),
              key("case[].set", K::StringArray, "", "", -kInf, kInf, "Its --set overrides (\"key=value\"), after the study's `set`."),
              key("measured", K::TableArray, "", "", -kInf, kInf, "A measured result the runs are compared with."),
              key("measured[].label", K::String, "", "", -kInf, kInf, "Its name in results and figures."),
              key("measured[].where", K::Table, "", "", -kInf, kInf, "The points it belongs to: { \"key\" = value, ... } of varied keys."),
              key("measured[].where.*", K::Scalar, "", "", -kInf, kInf, "A varied key's value."),
              key("measured[].runout_m", K::Float, "m", "", -1e4, 1e4, "The measured runout."),
              key("measured[].max_runout_m", K::Float, "m", "", -1e4, 1e4, "The measured farthest particle."),
              key("measured[].profile", K::String, "", "", -kInf, kInf, "A CSV of x_m, height_m from the toe, relative to the study."),
              key("measured[].profile_height", K::String, "", "\"max\"", -kInf, kInf,
                  "\"max\": the highest height across the flume (what a side photograph shows), or \"mean\".",
                  {"max", "mean"}),
          },
          {"matrix", "measured[].where"}};
}

std::string where(const toml::node& n, const std::string& file) { return source_line(n, file); }

// A TOML value as results.csv and folder names write it (45.0 as 45).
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

// The same value as `--set` takes it: a float stays a float (45.0, not 45), so that a sweep's
// value equal to the base's gives the very same resolved scenario.
std::optional<std::string> set_text(const toml::node& n) {
  if (auto v = n.value_exact<double>()) {
    std::string s = fmt::format("{}", *v);
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // not for inf, nan
    return s;
  }
  return set_value(n);
}

// The last part of a dotted key and a value, as a folder name can hold them.
std::string name_part(const std::string& key, const std::string& value) {
  std::string k = key.substr(key.find_last_of('.') == std::string::npos ? 0 : key.find_last_of('.') + 1);
  std::string s = k + "=" + value;
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '=' || c == '-' || c == '+' || c == '_')) c = '_';
  return s.substr(0, 60);
}

std::vector<std::string> strings_of(const toml::node* n) {
  std::vector<std::string> out;
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) return out;  // the schema's check said so
  for (const toml::node& e : *a)
    if (auto s = e.value_exact<std::string>()) out.push_back(*s);
  return out;
}

// A measured profile: two columns, x from the toe and height, in metres; a header line and
// '#' comments allowed; x increasing.
void read_profile(const std::string& file, const std::string& at, MeasuredCase& m, std::vector<std::string>& errors) {
  static constexpr InputFileKind kProfile{"a measured profile, CSV of x_m and height_m", 16 * kMiB,
                                          "a measured profile is a few hundred points"};
  std::string text;
  try {
    text = read_input_file(file, kProfile, at + ": profile");
  } catch (const InputError& e) {
    errors.insert(errors.end(), e.messages().begin(), e.messages().end());
    return;
  }
  TextStream in(text);
  std::string line;
  int n = 0;
  bool first = true;  // the first line that is not a comment may be a header
  while (std::getline(in, line) && errors.size() < 100) {
    ++n;
    if (n > 100000) {
      errors.push_back(fmt::format("error: {}: more than 100,000 lines; a measured profile is a few hundred points", file));
      return;
    }
    const auto lead = line.find_first_not_of(" \t\r");
    if (lead == std::string::npos || line[lead] == '#') continue;
    for (char& c : line)
      if (c == ';' || c == '\t') c = ',';
    std::istringstream ls(line);
    std::string a, b;
    std::getline(ls, a, ',');
    std::getline(ls, b, ',');
    char* end_a = nullptr;
    char* end_b = nullptr;
    const double x = std::strtod(a.c_str(), &end_a);
    const double h = std::strtod(b.c_str(), &end_b);
    const bool numbers = end_a != a.c_str() && end_b != b.c_str();
    if (!numbers && first) {
      first = false;
      continue;
    }
    first = false;
    if (!numbers || !std::isfinite(x) || !std::isfinite(h) || h < 0 || std::abs(x) > 1e4 || h > 1e3) {
      errors.push_back(fmt::format("error: {}:{}: a measured profile's line is x_m, height_m (finite, height ≥ 0, "
                                   "metres): '{}'", file, n, line.substr(0, 80)));
      continue;
    }
    if (!m.profile_x_m.empty() && x <= m.profile_x_m.back()) {
      errors.push_back(fmt::format("error: {}:{}: x = {} m after {} m: x must increase", file, n, x, m.profile_x_m.back()));
      continue;
    }
    m.profile_x_m.push_back(x);
    m.profile_height_m.push_back(h);
  }
  if (m.profile_x_m.size() < 2) errors.push_back(fmt::format("error: {}: a measured profile needs at least two points", file));
}

std::vector<MeasuredCase> read_measured(const toml::table& t, const std::string& path,
                                        const std::vector<std::string>& varied, std::vector<std::string>& errors) {
  const SchemaReader rd(study_schema());
  std::vector<MeasuredCase> out;
  const toml::node* mn = t.get("measured");
  if (!mn) return out;
  const toml::array* a = mn->as_array();
  if (!a || !a->is_array_of_tables()) return out;  // the schema's check said so
  for (const toml::node& e : *a) {
    const toml::table& mt = *e.as_table();
    MeasuredCase m;
    const std::string at = where(e, path);
    m.label = mt["label"].value_or(fmt::format("measured {}", out.size() + 1));
    if (const toml::node* w = mt.get("where")) {
      if (const toml::table* wt = w->as_table()) {
        for (auto&& [k, v] : *wt) {
          const std::string key(k.str());
          // A case's label is shown as it is written (not as a TOML string).
          const auto raw = v.value_exact<std::string>();
          const auto s = key == "case" && raw ? raw : set_value(v);
          if (std::find(varied.begin(), varied.end(), key) == varied.end())
            errors.push_back(fmt::format("error: {}: [[measured]] where: '{}' is not a key this study varies", where(v, path), key));
          else if (s)  // not a scalar: the schema's check said so
            m.where.emplace_back(key, *s);
        }
      }
    }
    if (const auto v = rd.maybe_number(mt, "measured[].runout_m")) m.runout_m = *v;
    if (const auto v = rd.maybe_number(mt, "measured[].max_runout_m")) m.max_runout_m = *v;
    m.profile_max = rd.text(mt, "measured[].profile_height") == "max";
    if (const toml::node* p = mt.get("profile")) {
      if (auto s = p->value_exact<std::string>()) {
        m.profile_file = (fs::path(path).parent_path() / *s).lexically_normal().string();
        read_profile(m.profile_file, where(*p, path), m, errors);
      }
    }
    if (std::isnan(m.runout_m) && std::isnan(m.max_runout_m) && m.profile_file.empty())
      errors.push_back(fmt::format("error: {}: a [[measured]] needs runout_m, max_runout_m or profile", at));
    out.push_back(std::move(m));
  }
  return out;
}

// One value of a point: shown in names and results.csv, and as --set gives it; a [[case]]'s
// label has its overrides instead of one set.
struct Value {
  std::string key, shown, set;
  std::vector<std::string> sets;
};
using Point = std::vector<Value>;

// The matrix's every combination, as points of one group.
void add_matrix_points(const toml::table& t, const std::string& path, StudyPlan& plan, std::vector<Point>& points,
                       std::vector<std::string>& errors) {
  const toml::node* m = t.get("matrix");
  if (!m) return;
  const toml::table* mt = m->as_table();
  points.push_back({});
  StudyGroup g{"matrix", {}, {}};
  if (mt)
    for (auto&& [k, v] : *mt) {
      const toml::array* a = v.as_array();
      if (!a || a->empty()) continue;  // the schema's check said so
      if (points.size() * a->size() > kMaxRows) {
        errors.push_back(fmt::format("error: {}: the matrix has more than {} points with matrix.\"{}\"; a study is "
                                     "at most {} runs", where(v, path), kMaxRows, k.str(), kMaxRows));
        break;
      }
      plan.varied_keys.emplace_back(k.str());
      g.keys.emplace_back(k.str());
      std::vector<Point> next;
      for (const Point& p : points)
        for (const toml::node& e : *a) {
          const auto s = set_value(e);
          if (!s) continue;  // the schema's check said so
          Point q = p;
          q.push_back({std::string(k.str()), *s, *set_text(e), {}});
          next.push_back(std::move(q));
        }
      points = std::move(next);
    }
  for (std::size_t p = 0; p < points.size(); ++p) g.points.push_back(p), plan.point_group.push_back(0);
  plan.groups.push_back(std::move(g));
}

// Each [[sweep]]'s values one at a time (the rest at the base), a group per sweep.
void add_sweep_points(const toml::table& t, const std::string& path, StudyPlan& plan, std::vector<Point>& points,
                      std::vector<std::string>& errors) {
  const toml::node* sw = t.get("sweep");
  if (!sw) return;
  const toml::array* a = sw->as_array();
  if (a && a->is_array_of_tables())
    for (const toml::node& e : *a) {
      const toml::table& st = *e.as_table();
      // key = "a.b", or keys = ["a.b", "c.d"]: every key listed takes each value (E of the
      // rock and of the board together).
      std::vector<std::string> keys;
      if (auto k = st["key"].value_exact<std::string>()) keys.push_back(*k);
      for (const std::string& k : strings_of(st.get("keys"))) keys.push_back(k);
      const toml::array* vals = st["values"].as_array();
      if (keys.empty() || !vals || vals->empty()) {
        errors.push_back(fmt::format("error: {}: a [[sweep]] needs key = \"dotted.key\" (or keys = [...]) and "
                                     "values = [...]", where(e, path)));
        continue;
      }
      for (const std::string& k : keys)
        if (std::find(plan.varied_keys.begin(), plan.varied_keys.end(), k) == plan.varied_keys.end())
          plan.varied_keys.push_back(k);
      StudyGroup g{fmt::format("{}", fmt::join(keys, " + ")), keys, {}};
      for (const toml::node& v : *vals) {
        const auto s = set_value(v);
        if (!s) continue;  // the schema's check said so
        Point p;
        for (const std::string& k : keys) p.push_back({k, *s, *set_text(v), {}});
        g.points.push_back(points.size());
        plan.point_group.push_back(plan.groups.size());
        points.push_back(std::move(p));
      }
      plan.groups.push_back(std::move(g));
    }
}

// Each [[case]] on the base (its own --sets), the group "case"; varied key "case", its label.
void add_case_points(const toml::table& t, const std::string& path, StudyPlan& plan, std::vector<Point>& points,
                     std::vector<std::string>& errors) {
  const toml::node* cn = t.get("case");
  if (!cn) return;
  const toml::array* a = cn->as_array();
  if (!a || !a->is_array_of_tables()) return;  // the schema's check said so
  StudyGroup g{"case", {"case"}, {}};
  std::set<std::string> labels;
  for (const toml::node& e : *a) {
    const toml::table& ct = *e.as_table();
    const auto label = ct["label"].value_exact<std::string>();
    const toml::node* set = ct.get("set");
    if (!label || label->empty() || !set) {
      errors.push_back(fmt::format("error: {}: a [[case]] needs label = \"name\" and set = [\"key=value\", ...]",
                                   where(e, path)));
      continue;
    }
    if (!labels.insert(*label).second) {
      errors.push_back(fmt::format("error: {}: [[case]] label '{}' is used twice; each case needs its own",
                                   where(*ct.get("label"), path), *label));
      continue;
    }
    std::vector<std::string> sets = strings_of(set);
    for (const std::string& o : sets)
      if (o.find('=') == std::string::npos || o.front() == '=')
        errors.push_back(fmt::format("error: {}: [[case]] '{}': '{}' is not key=value", where(*set, path), *label, o));
    g.points.push_back(points.size());
    plan.point_group.push_back(plan.groups.size());
    points.push_back({Value{"case", *label, "", std::move(sets)}});
  }
  if (g.points.empty()) return;
  plan.varied_keys.push_back("case");
  plan.groups.push_back(std::move(g));
}

// The rows: every point × seed, named by its values.
void add_runs(const std::vector<Point>& points, int seeds, std::int64_t first_seed, const std::vector<std::string>& seed_keys,
              const std::vector<std::string>& common, StudyPlan& plan) {
  for (std::size_t pi = 0; pi < points.size(); ++pi)
    for (int k = 0; k < seeds; ++k) {
      StudyRun r;
      r.point = pi, r.seed_index = k;
      r.overrides = common;
      std::string name = fmt::format("p{:03d}", pi);
      for (const Value& v : points[pi]) {
        r.values.emplace_back(v.key, v.shown);
        if (v.key == "case") r.overrides.insert(r.overrides.end(), v.sets.begin(), v.sets.end());
        else r.overrides.push_back(fmt::format("{}={}", v.key, v.set));
        name += fmt::format("_{}", name_part(v.key, v.shown));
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
}

}  // namespace

const Schema& study_schema() {
  static const Schema s = make_study_schema();
  return s;
}

std::string study_schema_markdown() {
  return schema_markdown(study_schema(), "Study file keys",
                         "Generated by `talus keys --study` from the declaration `talus study` checks its file against "
                         "(src/study/plan.cpp); docs/studies.md explains them. `*` is any name (a matrix's keys are "
                         "scenario keys), `[]` any element of an array of tables.");
}

std::size_t StudyPlan::distinct_runs() const {
  return static_cast<std::size_t>(std::count_if(runs.begin(), runs.end(), [](const StudyRun& r) {
    return r.same_as == StudyRun::kNone;
  }));
}

StudyPlan plan_study(const std::string& path) {
  toml::table t;
  {
    static constexpr InputFileKind kStudy{"a study file (TOML)", kMiB, "a study file is a few lines"};
    const std::string text = read_input_file(path, kStudy);
    try {
      t = toml::parse(text, path);
    } catch (const toml::parse_error& e) {
      throw InputError(fmt::format("error: {}:{}:{}: TOML syntax error: {}", path, e.source().begin.line,
                                   e.source().begin.column, e.description()));
    }
  }
  // Every key, type and range against the study's schema first; what only the whole study can
  // say (values, measured profiles, the matrix's size) is checked below, all problems together.
  SchemaChecker ck(path, study_schema());
  ck.walk_table(t);
  std::vector<std::string> errors = std::move(ck.errors);
  const SchemaReader rd(study_schema());
  StudyPlan plan;
  plan.study_path = path;
  plan.title = t["title"].value_or(fs::path(path).stem().string());
  if (const toml::node* b = t.get("base")) {
    if (auto s = b->value_exact<std::string>()) plan.base = (fs::path(path).parent_path() / *s).lexically_normal().string();
  }
  const auto seeds = static_cast<int>(rd.integer(t, "seeds"));
  const std::int64_t first_seed = rd.integer(t, "first_seed");
  plan.threads_per_run = static_cast<int>(rd.integer(t, "threads_per_run"));
  plan.processes = static_cast<int>(rd.integer(t, "processes"));
  std::vector<std::string> seed_keys = strings_of(t.get("seed_keys"));
  if (seed_keys.empty() && seeds > 1) seed_keys.push_back("insert[0].seed");
  const std::vector<std::string> common = strings_of(t.get("set"));

  // Points: the matrix's every combination (or the base alone), then each sweep's values one at a time.
  std::vector<Point> points;
  add_matrix_points(t, path, plan, points, errors);
  add_sweep_points(t, path, plan, points, errors);
  add_case_points(t, path, plan, points, errors);
  if (points.size() * static_cast<std::size_t>(seeds) > kMaxRows)
    errors.push_back(fmt::format("error: {}: {} points × {} seeds: a study is at most {} runs", path, points.size(), seeds,
                                 kMaxRows));
  if (points.empty()) {
    points.push_back({});
    plan.groups.push_back({"base", {}, {0}});
    plan.point_group.push_back(0);
  }
  plan.measured = read_measured(t, path, plan.varied_keys, errors);
  if (!errors.empty()) throw InputError(errors);

  // Each point's measurement: the [[measured]] whose `where` it matches (one at most).
  plan.point_measured.assign(points.size(), StudyRun::kNone);
  for (std::size_t p = 0; p < points.size(); ++p) {
    std::map<std::string, std::string> vals;
    for (const Value& v : points[p]) vals[v.key] = v.shown;
    for (std::size_t m = 0; m < plan.measured.size(); ++m) {
      const bool match = std::all_of(plan.measured[m].where.begin(), plan.measured[m].where.end(), [&](const auto& kv) {
        const auto it = vals.find(kv.first);
        return it != vals.end() && it->second == kv.second;
      });
      if (!match) continue;
      if (plan.point_measured[p] != StudyRun::kNone) {
        errors.push_back(fmt::format("error: {}: point {} matches [[measured]] '{}' and '{}': give each `where` its "
                                     "own points", path, p, plan.measured[plan.point_measured[p]].label,
                                     plan.measured[m].label));
        break;
      }
      plan.point_measured[p] = m;
    }
  }
  if (!errors.empty()) throw InputError(errors);

  add_runs(points, seeds, first_seed, seed_keys, common, plan);
  // Every run's scenario loads (the keys exist, the values are allowed) before any starts; a
  // run whose resolved scenario an earlier one already has (a sweep's value that is the base's)
  // shares that run's folder and results.
  std::map<std::uint64_t, std::size_t> first_with;
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    StudyRun& r = plan.runs[i];
    try {
      const Scenario sc = load_run_scenario(plan, r);
      r.scenario_hash = scenario_hash(sc);
      const auto [it, fresh] = first_with.emplace(r.scenario_hash, i);
      if (!fresh) {
        r.same_as = it->second;
        r.name = plan.runs[it->second].name;
      }
    } catch (const InputError& e) {
      for (const std::string& m : e.messages()) errors.push_back(fmt::format("{} (run {})", m, r.name));
      if (errors.size() > 50) break;
    }
  }
  if (!errors.empty()) throw InputError(errors);
  return plan;
}

Scenario load_run_scenario(const StudyPlan& plan, const StudyRun& r) {
  return plan.base.empty() ? load_scenario_string(kBaseCaseToml, kBaseCaseName, r.overrides)
                           : load_scenario_file(plan.base, r.overrides);
}

std::uint64_t plan_fingerprint(const StudyPlan& plan) {
  std::string s = plan.base;
  for (const StudyRun& r : plan.runs) {
    s += "\n" + r.name;
    for (const std::string& o : r.overrides) s += "\t" + o;
  }
  return checksum64(s);
}

}  // namespace talus
