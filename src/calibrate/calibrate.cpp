#include "calibrate/calibrate.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>

#include "calibrate/lab_tests.hpp"
#include "calibrate/measurements.hpp"
#include "calibrate/shape_fit.hpp"
#include "core/error.hpp"
#include "io/toml_schema.hpp"
#include "core/input_file.hpp"
#include "io/atomic_file.hpp"
#include "scenario/build.hpp"
#include "talus/base_case.hpp"
#include "scenario/load.hpp"

namespace talus {

namespace {

namespace fs = std::filesystem;

// --- the rock under test, from a scenario --------------------------------------------------

struct Lab {
  Scenario sc;
  BuiltRun built;
  LabSetup setup;
  std::string rock_material, board_material, scenario_name;
  std::size_t class_index = 0;
};

// The scenario named by the measurements (relative to their file), or the built-in base case;
// the rock is one class of one clump template, its material the one that class was inserted of.
Lab make_lab(const toml::table& root, const toml::table& section, const std::string& path, MeasurementsReader& rd) {
  Lab lab;
  const std::string scen = rd.text(root, "scenario");  // the top-level key
  try {
    if (scen.empty()) {
      lab.sc = load_scenario_string(kBaseCaseToml, kBaseCaseName, {});
      lab.scenario_name = kBaseCaseName;
    } else {
      const fs::path p = fs::path(rd.file()).parent_path() / scen;
      lab.sc = load_scenario_file(p.string(), {});
      lab.scenario_name = p.string();
    }
    // Only the rock's template, classes and materials are needed: each insertion is cut to one
    // rock (80 kg of them costs seconds and tells nothing here).
    for (InsertDef& d : lab.sc.inserts) {
      d.count = 1;
      d.mass_kg.reset();
    }
    lab.built = build_simulation(lab.sc);
  } catch (const InputError& e) {
    std::vector<std::string> m = e.messages();
    m.push_back(fmt::format("talus calibrate: the scenario {} of {} has problems", scen.empty() ? "(built in)" : scen, rd.file()));
    throw InputError(m);
  }
  const Simulation& sim = *lab.built.sim;
  if (lab.built.classes.empty()) {
    rd.errors.push_back(fmt::format("error: {}: the scenario {} inserts no clumps: the laboratory tests drop one of "
                                    "its rocks (give a scenario with [clumps] and an [[insert]] of them)",
                                    rd.file(), lab.scenario_name));
    return lab;
  }
  const auto n_classes = static_cast<std::int64_t>(lab.built.classes.size());
  const std::string at = path.rfind("rebound", 0) == 0 ? "rebound[]" : "tilt";
  const std::int64_t cls = rd.maybe_integer(section, at + ".class").value_or(n_classes / 2);
  if (cls >= n_classes)
    rd.errors.push_back(fmt::format("error: {}: {}.class = {}: the scenario {} has classes 0 to {}",
                                    rd.where(*section.get("class")), path, cls, lab.scenario_name, n_classes - 1));
  lab.class_index = static_cast<std::size_t>(std::min(cls, n_classes - 1));
  const BuiltRun::ClumpClass& cc = lab.built.classes[lab.class_index];
  LabSetup& s = lab.setup;
  s.rock.shape = lab.built.templates[cc.template_index];
  s.rock.scale = cc.scale;
  s.rock.mass_kg = cc.mass_kg;
  s.materials = sim.materials();
  for (const InsertDef& d : lab.sc.inserts)  // the material of the first insertion of clumps
    if (!d.clump.empty()) {
      s.rock.material = static_cast<std::uint16_t>(std::max(0, s.materials.find(d.material)));
      break;
    }
  lab.rock_material = s.materials.material(s.rock.material).name;
  lab.board_material = rd.text(section, at + ".board_material");
  if (lab.board_material.empty()) lab.board_material = lab.sc.flume_material;
  const int bm = s.materials.find(lab.board_material);
  if (bm < 0) {
    const toml::node* n = section.get("board_material");
    std::string names;
    for (std::size_t k = 0; k < s.materials.size(); ++k)
      names += fmt::format("{}\"{}\"", names.empty() ? "" : ", ", s.materials.material(static_cast<std::uint16_t>(k)).name);
    if (lab.board_material.empty())
      rd.errors.push_back(fmt::format("error: {}: {}: give board_material: the scenario {} has no [flume] whose material "
                                      "the board would take (its materials: {})", rd.file(), path, lab.scenario_name, names));
    else
      rd.errors.push_back(fmt::format("error: {}: {}board_material = \"{}\" is not a material of {} (its materials: {})",
                                      n ? rd.where(*n) : rd.file(), path.empty() ? "" : path + ".", lab.board_material,
                                      lab.scenario_name, names));
  } else {
    s.board_material = static_cast<std::uint16_t>(bm);
  }
  if (!contact_model_by_name(lab.sc.contact_model, lab.sc.tangential, lab.sc.rolling_model, s.model))
    rd.errors.push_back(fmt::format("error: {}: contact model {} / {} / {} unknown", lab.scenario_name,
                                    lab.sc.contact_model, lab.sc.tangential, lab.sc.rolling_model));
  s.dt_s = lab.sc.dt_s;
  s.gravity_mps2 = norm(lab.sc.gravity_mps2);
  return lab;
}

LabSetup with_pair(const LabSetup& s, std::uint16_t a, std::uint16_t b, double restitution, double friction) {
  LabSetup t = s;
  PairCoefficients c = t.materials.coefficients(a, b);
  c.restitution = restitution;
  c.friction = friction;
  t.materials.set_pair(a, b, c);
  t.materials.finalize();
  return t;
}

void write_outputs(const fs::path& out, const std::string& stem, const std::string& report, const std::string& trials,
                   const std::string& toml_block, bool quiet) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError(fmt::format("error: cannot create the output folder {}: {}", out.string(), ec.message()));
  write_file_atomic((out / (stem + "_report.txt")).string(), report);
  write_file_atomic((out / (stem + "_trials.csv")).string(), trials);
  write_file_atomic((out / (stem + ".toml")).string(), toml_block);
  if (!quiet) std::fputs(report.c_str(), stdout);
  if (!quiet)
    std::printf("wrote %s_report.txt, %s_trials.csv and %s.toml into %s\n", stem.c_str(), stem.c_str(), stem.c_str(),
                out.string().c_str());
}

std::string posture_line(const std::vector<double>& v, double unit) {
  std::string s;
  for (double x : v) s += fmt::format(" {:.1f}", x * unit);
  return s;
}

const char* reading_description(ReboundReading r) {
  switch (r) {
    case ReboundReading::LowestPoint: return "the rise of the rock's lowest point above its height at first touch";
    case ReboundReading::NormalToBoard: return "the rise of the centre of mass along the board's normal";
    default: return "the rise of the centre of mass above its height at first touch";
  }
}

// The range of e around a fit within which the median stays within tol of the target: from
// the fit towards the nearest value tried on each side that missed (or the search's end, if
// none did), halving the gap until it is below kFitRangeResolution (at most 12 times a side);
// lo and hi fit, lo_miss and hi_miss (where known) do not.
constexpr double kFitRangeResolution = 0.002;
struct FitRange {
  double lo, hi;
  std::optional<double> lo_miss, hi_miss;
  std::string describe() const {
    return fmt::format("{}, {}", lo_miss ? fmt::format("missing at {:.3f}", *lo_miss) : std::string("down to the search's end"),
                       hi_miss ? fmt::format("at {:.3f}", *hi_miss) : std::string("up to its end"));
  }
};
template <class F>
FitRange fitting_range(const SearchResult& s, F&& median_at, double target, double tol, double e_min, double e_max) {
  const double fit = *s.x;
  FitRange r{fit, fit, {}, {}};
  for (const SearchStep& q : s.steps) {
    const bool fits = std::fabs(q.value - target) <= tol;
    if (q.x < fit) {
      if (fits) r.lo = std::min(r.lo, q.x);
      else if (!r.lo_miss || q.x > *r.lo_miss) r.lo_miss = q.x;
    } else if (q.x > fit) {
      if (fits) r.hi = std::max(r.hi, q.x);
      else if (!r.hi_miss || q.x < *r.hi_miss) r.hi_miss = q.x;
    }
  }
  // A fit nearer the fit than a miss on the far side of it is inside the range; the search
  // keeps its bracket, so misses lie outside the fits on their side.
  if (r.lo_miss && *r.lo_miss > r.lo) r.lo = fit;
  if (r.hi_miss && *r.hi_miss < r.hi) r.hi = fit;
  for (int k = 0; k < 12 && r.lo_miss && r.lo - *r.lo_miss > kFitRangeResolution; ++k) {
    const double m = 0.5 * (*r.lo_miss + r.lo);
    (std::fabs(median_at(m) - target) <= tol ? r.lo : *r.lo_miss) = m;
  }
  for (int k = 0; k < 12 && r.hi_miss && *r.hi_miss - r.hi > kFitRangeResolution; ++k) {
    const double m = 0.5 * (r.hi + *r.hi_miss);
    (std::fabs(median_at(m) - target) <= tol ? r.hi : *r.hi_miss) = m;
  }
  if (!r.lo_miss) r.lo = std::min(r.lo, e_min);
  if (!r.hi_miss) r.hi = std::max(r.hi, e_max);
  return r;
}

// A command's body with its failures turned into messages and exit codes.
template <class F>
int guarded(F&& body) {
  try {
    return body();
  } catch (const InputError& e) {
    for (const auto& m : e.messages()) std::fprintf(stderr, "%s\n", m.c_str());
    return kExitInputError;
  } catch (const PhysicsFault& f) {
    std::fprintf(stderr, "error: a simulated trial stopped: %s\ntalus calibrate: nothing was written\n", f.what());
    return kExitPhysicsFault;
  }
}

}  // namespace

// --- rebound -------------------------------------------------------------------------------

int calibrate_rebound(const CalibrateOptions& o) {
  return guarded([&] {
    toml::table root = parse_measurements(o.input);
    MeasurementsReader rd(o.input);
    rd.check(root);
    rd.fail_if_any("rebound");
    const toml::array* tests = root["rebound"].as_array();
    if (!tests || tests->empty() || !tests->front().is_table()) {
      rd.errors.push_back(fmt::format("error: {}: no [[rebound]] entries: each is one drop test (onto = \"board\" or "
                                      "\"rock\", drop_height_m, target_median_m, ...)", o.input));
      rd.fail_if_any("rebound");
    }
    std::string report, block;
    std::string trials = "test,onto,iteration,restitution,posture,rebound_m,fall_m,bounced,target_median_m,reading,"
                         "board_angle_deg,centre_rise_m,lowest_point_rise_m,normal_rise_m\n";
    block = fmt::format("# talus calibrate rebound {}: paste into a scenario, or extend it with these [[pairs]]\n", o.input);
    int rc = 0;
    for (std::size_t t = 0; t < tests->size(); ++t) {
      const toml::table* sec = (*tests)[t].as_table();
      const std::string path = fmt::format("rebound[{}]", t);
      const bool onto_rock = rd.text(*sec, "rebound[].onto") == "rock";
      const double height = rd.number(*sec, "rebound[].drop_height_m");
      const double angle = rd.number(*sec, "rebound[].board_angle_deg");
      const std::string reading_name = rd.text(*sec, "rebound[].reading");
      const ReboundReading reading = reading_name == "lowest_point"      ? ReboundReading::LowestPoint
                                     : reading_name == "normal_to_board" ? ReboundReading::NormalToBoard
                                                                         : ReboundReading::CentreOfMass;
      const auto n = static_cast<int>(rd.integer(*sec, "rebound[].postures"));
      const bool random = rd.text(*sec, "rebound[].posture") == "random";
      const auto seed = static_cast<std::uint64_t>(rd.integer(*sec, "rebound[].seed"));
      const std::optional<double> target = rd.maybe_number(*sec, "rebound[].target_median_m");
      if (target) {
        if (*target >= height)
          rd.errors.push_back(fmt::format("error: {}: {}.target_median_m = {} m is not below drop_height_m = {} m: a "
                                          "rebound cannot reach the drop height (restitution ≤ 1)",
                                          rd.where(*sec->get("target_median_m")), path, *target, height));
      }
      const double tol = rd.number(*sec, "rebound[].tolerance_m", target ? std::max(0.02 * *target, 2e-4) : 0.0);
      Lab lab = make_lab(root, *sec, path, rd);
      rd.fail_if_any("rebound");
      const std::uint16_t a = lab.setup.rock.material, b = onto_rock ? lab.setup.rock.material : lab.setup.board_material;
      const PairCoefficients now = lab.setup.materials.coefficients(a, b);
      const double e_given = rd.number(*sec, "rebound[].restitution", now.restitution);
      rd.fail_if_any("rebound");
      const std::vector<Quat> postures = lab_postures(n, random, seed);
      int iteration = 0;
      std::map<double, int> rose_at;  // e → postures that rose more than 1 mm by the reading searched
      auto median_at = [&](double e) {
        const std::vector<DropResult> r =
            drop_all(with_pair(lab.setup, a, b, e, now.friction), postures, height, onto_rock, angle);
        std::vector<double> h, centre, lowest, normal;
        int bounced = 0;
        for (std::size_t k = 0; k < r.size(); ++k) {
          h.push_back(reading_of(r[k], reading));
          centre.push_back(r[k].rebound_m), lowest.push_back(r[k].lowest_point_rise_m), normal.push_back(r[k].normal_rise_m);
          bounced += r[k].bounced;
          trials += fmt::format("{},{},{},{:.6g},{},{:.6g},{:.6g},{},{},{},{},{:.6g},{:.6g},{:.6g}\n", t,
                                onto_rock ? "rock" : "board", iteration, e, k, h.back(), r[k].fall_m, r[k].bounced ? 1 : 0,
                                target ? fmt::format("{:.6g}", *target) : "", reading_name, angle, r[k].rebound_m,
                                r[k].lowest_point_rise_m, r[k].normal_rise_m);
        }
        const auto rose = static_cast<int>(std::count_if(h.begin(), h.end(), [](double x) { return x > 1e-3; }));
        rose_at[e] = rose;
        const double m = median(h);
        report += fmt::format("  e = {:.4f}: median {:.2f} mm ({}); {} of {} rose more than 1 mm, {} left the {} at "
                              "all; medians: centre {:.2f}, lowest point {:.2f}, along the normal {:.2f} mm; by posture "
                              "(mm):{}\n",
                              e, 1e3 * m, reading_name, rose, r.size(), bounced, onto_rock ? "rock" : "board",
                              1e3 * median(centre), 1e3 * median(lowest), 1e3 * median(normal), posture_line(h, 1e3));
        ++iteration;
        return m;
      };
      const double mass_g = 1e3 * lab.setup.rock.mass_kg;
      report += fmt::format("rebound test {}: class {} of {} ({:.1f} g, template '{}' × {:.4g}) dropped {:.0f} mm onto {}{} "
                            "({} postures, {}), pair {}-{}, {} / {}, dt = {:.3g} s; reading: {}\n",
                            t, lab.class_index, lab.scenario_name, mass_g, lab.setup.rock.shape.name, lab.setup.rock.scale,
                            1e3 * height, onto_rock ? "a rock fixed on the board" : "the board",
                            angle == 0.0 ? std::string(" (level)") : fmt::format(" inclined at {:g}°", angle), n,
                            random ? fmt::format("random, seed {}", seed) : "18° steps about x and y", lab.rock_material,
                            onto_rock ? lab.rock_material : lab.board_material, lab.sc.contact_model, lab.sc.tangential,
                            lab.setup.dt_s, reading_description(reading));
      double e_out = e_given;
      std::string range_note;
      if (!target) {
        const double m = median_at(e_given);
        report += fmt::format("  median rebound {:.2f} mm at e = {:.4f} (no target_median_m: nothing searched)\n", 1e3 * m, e_given);
      } else {
        const SearchResult s = search_increasing(median_at, 0.05, 1.0, *target, tol, 14);
        if (s.x && s.why_not.empty()) {
          e_out = *s.x;
          report += fmt::format("  found e = {:.4f}: median {:.2f} mm against the target {:.2f} ± {:.2f} mm ({} evaluations); "
                                "{} of {} postures rose more than 1 mm there\n",
                                e_out, 1e3 * std::find_if(s.steps.begin(), s.steps.end(), [&](auto& q) { return q.x == e_out; })->value,
                                1e3 * *target, 1e3 * tol, s.steps.size(), rose_at[e_out], n);
          // How far e may move with the median still within the tolerance: a median that is flat
          // in e (rocks that do not leave an inclined board) fits over a range, not at one value.
          const FitRange fr = fitting_range(s, median_at, *target, tol, 0.05, 1.0);
          range_note = fmt::format("the median stays within ±{:.2f} mm of the target for e from {:.3f} to {:.3f}", 1e3 * tol,
                                   fr.lo, fr.hi);
          report += fmt::format("  {} ({}): {}\n", range_note, fr.describe(), fr.hi - fr.lo > 0.1
                                                                                    ? "the target does not pin e down; "
                                                                                      "another reading or test would"
                                                                                    : "a narrow range");
        } else if (s.x) {
          e_out = *s.x;
          report += "  " + s.why_not + "\n";
        } else {
          report += fmt::format("  no restitution in (0, 1] reaches the target: {}. {}\n", s.why_not,
                                s.steps.back().value < *target
                                    ? "Rotation takes the energy a clump's centre would need to rise that far: the shape "
                                      "(axis ratios, sphere count) or the drop height differ from the experiment's."
                                    : "The rock bounces higher than measured even when nearly plastic: check the "
                                      "measurement's definition (a rise of the centre of mass) and the drop height.");
          rc = 1;
          continue;
        }
      }
      block += fmt::format("\n# rebound {}: onto {}{}, {}, reading {}{}\n[[pairs]]\nmaterials = [\"{}\", \"{}\"]\n"
                           "restitution = {:.4f}\nfriction = {}\n",
                           t, onto_rock ? "a fixed rock" : "the board",
                           angle == 0.0 ? std::string() : fmt::format(" at {:g}°", angle),
                           target ? fmt::format("target median {:.2f} mm", 1e3 * *target) : "as given", reading_name,
                           range_note.empty() ? std::string() : "\n# " + range_note, lab.rock_material,
                           onto_rock ? lab.rock_material : lab.board_material, e_out, now.friction);
    }
    rd.fail_if_any("rebound");
    write_outputs(o.out_dir, "rebound", report, trials, block, o.quiet);
    return rc;
  });
}

// --- tilt ----------------------------------------------------------------------------------

int calibrate_tilt(const CalibrateOptions& o) {
  return guarded([&] {
    toml::table root = parse_measurements(o.input);
    MeasurementsReader rd(o.input);
    rd.check(root);
    rd.fail_if_any("tilt");
    const toml::table* sec = root["tilt"].as_table();
    if (!sec) {
      rd.errors.push_back(fmt::format("error: {}: no [tilt] table (static_friction, postures, rate_degps, ...)", o.input));
      rd.fail_if_any("tilt");
    }
    const std::string path = "tilt";
    const auto n = static_cast<int>(rd.integer(*sec, "tilt.postures"));
    const std::string posture = rd.text(*sec, "tilt.posture");
    const bool random = posture == "random";
    const auto seed = static_cast<std::uint64_t>(rd.integer(*sec, "tilt.seed"));
    TiltProtocol tp;
    tp.rate_degps = rd.number(*sec, "tilt.rate_degps");
    tp.max_angle_deg = rd.number(*sec, "tilt.max_angle_deg");
    tp.threshold_m = rd.number(*sec, "tilt.threshold_m");
    tp.settle_max_s = rd.number(*sec, "tilt.settle_max_s");
    const std::optional<double> target = rd.maybe_number(*sec, "tilt.static_friction");
    const double ratio = rd.number(*sec, "tilt.dynamic_ratio");
    const double tol = rd.number(*sec, "tilt.tolerance");
    if (target && std::atan(*target) * 180.0 / std::numbers::pi >= tp.max_angle_deg)
      rd.errors.push_back(fmt::format("error: {}: tilt.static_friction = {} means sliding at {:.1f}°, beyond max_angle_deg "
                                      "= {}°", rd.where(*sec->get("static_friction")), *target,
                                      std::atan(*target) * 180.0 / std::numbers::pi, tp.max_angle_deg));
    Lab lab = make_lab(root, *sec, path, rd);
    rd.fail_if_any("tilt");
    const std::uint16_t a = lab.setup.rock.material, b = lab.setup.board_material;
    const PairCoefficients now = lab.setup.materials.coefficients(a, b);
    const double mu_given = rd.number(*sec, "tilt.friction", now.friction);
    rd.fail_if_any("tilt");
    const std::vector<Quat> postures = posture == "lying" ? lab_lying_postures(n) : lab_postures(n, random, seed);
    std::string report, trials = "iteration,friction,posture,onset_deg,tan_onset,static_friction,turned_deg,mode\n";
    int iteration = 0;
    auto median_tan = [&](double mu) {
      const std::vector<TiltResult> r = tilt_all(with_pair(lab.setup, a, b, now.restitution, mu), postures, tp);
      std::vector<double> tans, deg;
      int none = 0, rolled = 0;
      std::string modes;
      for (std::size_t k = 0; k < r.size(); ++k) {
        // A rock that never moved counts at the largest angle tried (the median stays honest).
        const double d = r[k].onset_deg.value_or(tp.max_angle_deg);
        none += !r[k].onset_deg;
        deg.push_back(d);
        tans.push_back(std::tan(d * std::numbers::pi / 180.0));
        rolled += r[k].rolled;
        const char* mode = !r[k].onset_deg ? "none" : r[k].rolled ? "rolled" : "slid";
        modes += fmt::format(" {}", !r[k].onset_deg ? "-" : r[k].rolled ? "R" : "S");
        trials += fmt::format("{},{:.6g},{},{},{},{},{},{}\n", iteration, mu, k, r[k].onset_deg ? fmt::format("{:.4f}", d) : "",
                              r[k].onset_deg ? fmt::format("{:.5f}", tans.back()) : "", target ? fmt::format("{:.6g}", *target) : "",
                              r[k].onset_deg ? fmt::format("{:.2f}", r[k].turned_deg) : "", mode);
      }
      const double m = median(tans);
      const double mean = std::accumulate(tans.begin(), tans.end(), 0.0) / static_cast<double>(tans.size());
      double var = 0.0;
      for (double x : tans) var += (x - mean) * (x - mean);
      report += fmt::format("  friction {:.4f}: median tan(onset) {:.4f} ({:.2f}°), mean {:.4f}, sd {:.4f}, range {:.4f}-{:.4f}{}; "
                            "onsets (°):{}\n",
                            mu, m, std::atan(m) * 180.0 / std::numbers::pi, mean, std::sqrt(var / static_cast<double>(tans.size())),
                            *std::min_element(tans.begin(), tans.end()), *std::max_element(tans.begin(), tans.end()),
                            none ? fmt::format(", {} never slid by {}°", none, tp.max_angle_deg) : "", posture_line(deg, 1.0));
      report += fmt::format("    {} of {} rolled or tipped rather than slid ({:.0f} %; turned more than {:g}° against the board "
                            "by 8 × threshold_m); by posture (S slid, R rolled, - never moved):{}\n",
                            rolled, r.size(), 100.0 * rolled / static_cast<double>(r.size()), TiltResult::kRolledDeg, modes);
      ++iteration;
      return m;
    };
    report += fmt::format("tilt test: class {} of {} ({:.1f} g) on a board of '{}' tilting at {:.3g}°/s once it lay still (at most {:.3g} s "
                          "settling ({} postures, {}); onset: extrapolated from the times it had slid {:.3g} and {:.3g} mm relative to the board; {} / {}\n",
                          lab.class_index, lab.scenario_name, 1e3 * lab.setup.rock.mass_kg, lab.board_material,
                          tp.rate_degps, tp.settle_max_s, n,
                          posture == "lying" ? std::string("lying flat, turned 18° at a time")
                                             : random ? fmt::format("random, seed {}", seed) : std::string("18° steps"),
                          1e3 * tp.threshold_m, 8e3 * tp.threshold_m, lab.sc.contact_model, lab.sc.tangential);
    double mu_out = mu_given;
    int rc = 0;
    if (!target) {
      median_tan(mu_given);
    } else {
      const SearchResult s = search_increasing(median_tan, 0.05, std::min(3.0, std::tan(tp.max_angle_deg * std::numbers::pi / 180.0)),
                                               *target, tol, 12);
      if (s.x) {
        mu_out = *s.x;
        report += s.why_not.empty()
                      ? fmt::format("  found friction {:.4f}: its median tan(onset) matches the measured static friction "
                                    "{:.3f} within {:.3g}\n", mu_out, *target, tol)
                      : "  " + s.why_not + "\n";
      } else {
        report += "  no friction reproduces the measured onset: " + s.why_not + "\n";
        rc = 1;
      }
      report += fmt::format("  the paper's rule (particle-wall friction = {:.2f} × static): {:.4f}; the sliding-onset "
                            "match above is the DEM value that starts sliding where the rocks did\n",
                            ratio, ratio * *target);
    }
    std::string block = fmt::format("# talus calibrate tilt {}\n[[pairs]]\nmaterials = [\"{}\", \"{}\"]\nrestitution = {}\n"
                                    "friction = {:.4f}\n",
                                    o.input, lab.rock_material, lab.board_material, now.restitution, mu_out);
    if (target) block += fmt::format("# the paper's rule instead: friction = {:.4f} ({:.2f} × {:.3f})\n", ratio * *target, ratio, *target);
    write_outputs(o.out_dir, "tilt", report, trials, block, o.quiet);
    return rc;
  });
}

// --- shape ---------------------------------------------------------------------------------

int calibrate_shape(const CalibrateOptions& o) {
  return guarded([&] {
    if (o.classes < 1 || o.classes > 100)
      throw InputError(fmt::format("error: --classes {}: from 1 to 100", o.classes));
    if (!(o.density_kgpm3 > 0.0) || !std::isfinite(o.density_kgpm3))
      throw InputError(fmt::format("error: --density {}: a positive number (kg/m³)", o.density_kgpm3));
    if (o.sphere_count < 1 || o.sphere_count > 50)
      throw InputError(fmt::format("error: --sphere-count {}: from 1 to 50 (clumps.*.sphere_count)", o.sphere_count));
    const std::vector<RockMeasurement> rocks = read_rocks_csv(o.input);
    if (static_cast<int>(rocks.size()) < o.classes)
      throw InputError(fmt::format("error: {}: {} rocks cannot make {} classes (--classes)", o.input, rocks.size(), o.classes));
    const ShapeFit f = fit_shape(rocks, o.classes);
    const Vec3 half{0.5, 0.5 * f.b_over_a, 0.5 * f.c_over_a};
    const bool angular = o.rock == "rounded_box";
    const ClumpTemplate t = angular ? generate_rounded_box_clump("rock", half, o.edge_radius_ratio, o.sphere_count)
                                    : generate_ellipsoid_clump("rock", half, o.sphere_count);
    const ShapeReport sr = compare_to_reference(t);
    std::string r = fmt::format("shape of {} rocks ({}):\n", f.rocks, o.input);
    r += fmt::format("  axis ratios a : b : c = 1 : {:.3f} : {:.3f} (standard deviations {:.3f}, {:.3f})\n", f.b_over_a,
                     f.c_over_a, f.b_over_a_sd, f.c_over_a_sd);
    r += fmt::format("  the clump fitted: {} spheres; against its {} volume {:.3f}, surface {:.3f}, inertia "
                     "{:.3f} / {:.3f} / {:.3f}, overlap (IoU) {:.3f}\n",
                     t.spheres.size(), reference_name(t), sr.volume_ratio, sr.surface_ratio, sr.inertia_ratio.x, sr.inertia_ratio.y,
                     sr.inertia_ratio.z, sr.overlap_iou);
    const bool masses = !f.class_mass_kg.empty();
    r += fmt::format("  {} classes of equal count by {}:\n", f.class_fraction.size(),
                     masses ? "mass" : "size (2b; no masses given)");
    for (std::size_t c = 0; c < f.class_fraction.size(); ++c)
      r += masses ? fmt::format("    class {}: {:.1f} g, {:.1f} % of the mass, mean 2b {:.1f} mm\n", c,
                                1e3 * f.class_mass_kg[c], 100.0 * f.class_fraction[c], 1e3 * f.class_size_m[c])
                  : fmt::format("    class {}: mean 2b {:.1f} mm, {:.1f} % of the rocks\n", c, 1e3 * f.class_size_m[c],
                                100.0 * f.class_fraction[c]);
    if (f.density_kgpm3) {
      r += fmt::format("  density from masses and ellipsoid volumes (π/6 a b c): {:.0f} kg/m³ (given {:.0f})\n",
                       *f.density_kgpm3, o.density_kgpm3);
      if (std::fabs(*f.density_kgpm3 / o.density_kgpm3 - 1.0) > 0.1)
        r += fmt::format("  warning: the measured density differs from the given {:.0f} kg/m³ by {:+.0f} %: a clump's "
                         "mass is its ellipsoid's volume × the material's density (clumps.*.mass_rule), so the classes' "
                         "masses would not be the rocks' (check the units, mm and g, or --density)\n",
                         o.density_kgpm3, 100.0 * (*f.density_kgpm3 / o.density_kgpm3 - 1.0));
    }
    std::string csv = "line,a_mm,b_mm,c_mm,mass_g,b_over_a,c_over_a,class\n";
    for (std::size_t k = 0; k < rocks.size(); ++k)
      csv += fmt::format("{},{:.4g},{:.4g},{:.4g},{},{:.4f},{:.4f},{}\n", rocks[k].line, 1e3 * rocks[k].a_m,
                         1e3 * rocks[k].b_m, 1e3 * rocks[k].c_m,
                         rocks[k].mass_kg ? fmt::format("{:.4g}", 1e3 * *rocks[k].mass_kg) : "",
                         rocks[k].b_m / rocks[k].a_m, rocks[k].c_m / rocks[k].a_m, f.class_of[k]);
    auto list = [](const std::vector<double>& v) {
      std::string s;
      for (double x : v) s += fmt::format("{}{:.5g}", s.empty() ? "" : ", ", x);
      return "[" + s + "]";
    };
    std::string block = fmt::format(
        "# talus calibrate shape {}: {} rocks\n[clumps.rock]\nshape = \"{}\"\naxis_ratios = [1.0, {:.4f}, {:.4f}]\n"
        "sphere_count = {}\n{}\n# the classes, for the [[insert]] of these rocks (its material and region stay yours)\n"
        "[[insert]]\n",
        o.input, f.rocks, o.rock, f.b_over_a, f.c_over_a, o.sphere_count,
        angular ? fmt::format("edge_radius_ratio = {}\n", o.edge_radius_ratio) : "");
    if (masses) {
      // Each class's mass as the fitted ellipsoid's size at --density (the ellipsoid mass rule,
      // the default): V = (π/6) a b c with a = b / β, c = b γ / β gives b = cbrt(6 m β² / (π ρ γ)).
      // Sizes, not masses, so that the block also goes over a scenario that gives sizes.
      std::vector<double> sizes;
      for (double m : f.class_mass_kg)
        sizes.push_back(std::cbrt(6.0 * m * f.b_over_a * f.b_over_a / (std::numbers::pi * o.density_kgpm3 * f.c_over_a)));
      block += fmt::format("# class masses {} kg at {} kg/m³\nclass_sizes_m = {}\nfractions = {}\nfraction_basis = \"mass\"\n",
                           list(f.class_mass_kg), o.density_kgpm3, list(sizes), list(f.class_fraction));
    } else {
      block += fmt::format("class_sizes_m = {}\nfractions = {}\nfraction_basis = \"number\"\n", list(f.class_size_m),
                           list(f.class_fraction));
    }
    write_outputs(o.out_dir, "shape", r, csv, block, o.quiet);
    return 0;
  });
}

}  // namespace talus
