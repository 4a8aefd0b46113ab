#include "run/run_folder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/atomic_file.hpp"
#include "io/folder_lock.hpp"
#include "run/checkpoint.hpp"
#include "scenario/scenario.hpp"
#include "talus/version.hpp"

namespace talus {

std::optional<EndReason> end_reason_named(std::string_view n) {
  for (const EndReasonInfo& i : kEndReasons)
    if (i.name == n) return i.reason;
  return std::nullopt;
}

bool is_run_output(std::string_view n) {
  if (n.size() > 4 && n.substr(n.size() - 4) == ".tmp") n.remove_suffix(4);
  if (is_checkpoint_file_name(std::string(n))) return true;
  for (const RunFileInfo& f : kRunFiles) {
    if (f.name == std::string_view(kLockFileName) || f.name.back() == '/') continue;  // never removed
    if (f.match == RunFileName::kExact && n == f.name) return true;
    if (f.match == RunFileName::kSeries && n.size() == f.name.size() + 10 && n.substr(0, f.name.size()) == f.name &&
        n.substr(n.size() - 4) == ".vtp" &&
        std::all_of(n.begin() + static_cast<std::ptrdiff_t>(f.name.size()), n.end() - 4,
                    [](char c) { return c >= '0' && c <= '9'; }))
      return true;
  }
  return false;
}

const std::vector<SummaryKeyInfo>& summary_keys() {
  // In the order write_summary writes them (run/report.cpp; the camera's from Camera::add_to_summary).
  static const std::vector<SummaryKeyInfo> keys{
      {"talus_version", "", "the talus that made the run"},
      {"scenario", "", "the scenario file (or the built-in base case)"},
      {"scenario_hash", "", "checksum of the resolved scenario: which scenario made these results"},
      {"end_reason", "", "why the run ended (the table above)"},
      {"n_particles", "", "particles: clumps and free spheres"},
      {"n_clumps", "", "rigid clumps"},
      {"n_spheres", "", "spheres, a clump's counted one by one"},
      {"steps", "", "time steps taken"},
      {"run_mode", "", "fixed or flume"},
      {"contact_model", "", "physics.contact_model"},
      {"tangential", "", "physics.tangential"},
      {"rolling_model", "", "physics.rolling_model"},
      {"release_time_s", "s", "flume: when the gate opened (null: never released)"},
      {"settle_end", "", "flume: settled (energy) or settle_max_s (time)"},
      {"time_after_release_s", "s", "flume: simulated time from the release to the end"},
      {"at_rest", "", "the run ended because the rest criterion held"},
      {"final_ke_per_particle_j", "J", "translational kinetic energy per particle at the end"},
      {"dt_s", "s", "the time step"},
      {"sim_time_s", "s", "simulated time at the end"},
      {"wall_time_s", "s", "stepping time, all processes of a resumed run together"},
      {"threads", "", "threads at the start"},
      {"threads_min", "", "the fewest threads used (the load)"},
      {"thread_changes", "", "thread count changes with the load"},
      {"ranks", "", "MPI ranks the run was split over (mpirun -np N talus run; 1 without)"},
      {"rank_imbalance_max", "", "the largest rank's work (spheres and contact candidates) over the mean, at the worst split"},
      {"checkpoints_written", "", "checkpoints this process wrote"},
      {"checkpoint_write_s", "s", "wall time writing them"},
      {"checkpoint_bytes", "B", "the last checkpoint's size"},
      {"resumed_from", "", "the checkpoint this process started from (null: none)"},
      {"sphere_steps_per_s", "1/s", "spheres × steps / wall time"},
      {"kinetic_energy_j", "J", "kinetic energy at the end"},
      {"translational_kinetic_energy_j", "J", "its translational part"},
      {"rotational_kinetic_energy_j", "J", "its rotational part"},
      {"initial_mass_kg", "kg", "mass at the start"},
      {"total_mass_kg", "kg", "mass at the end"},
      {"lost_mass_kg", "kg", "mass that left the domain (lost.csv)"},
      {"lost_particles", "", "particles that left the domain"},
      {"runout_m", "m", "downstream edge of the deposit 2+ layers thick, from the toe (null: none)"},
      {"max_runout_m", "m", "the farthest particle at rest, from the toe"},
      {"floor_centroid_m", "m", "mass-weighted mean distance from the toe of the particles at rest on the floor"},
      {"deposit_mass_kg", "kg", "mass at rest"},
      {"mass_on_slope_kg", "kg", "mass at rest on the slope"},
      {"mass_on_floor_kg", "kg", "mass at rest on the floor"},
      {"particles_at_rest", "", "particles at rest"},
      {"particle_size_m", "m", "the size the deposit's layers are counted in"},
      {"flow_mode", "", "push_out or override, at the toe (docs/analysis.md)"},
      {"flow_mode_base_speed_ratio", "", "the toe's base speed over that of the debris crossing it, through the side wall (null: no crossing over a base)"},
      {"flow_mode_base_speed_ratio_whole_width", "", "the same across the whole width"},
      {"flow_mode_override_share", "", "share of the mass crossing the toe that crossed over a stalled base"},
      {"flow_mode_crossed_mass_kg", "kg", "mass that crossed the toe"},
      {"flow_mode_first_crossing_s", "s", "first crossing of the toe, after the release"},
      {"flow_mode_toe_stall_s", "s", "when the toe's base first stalled, after the release (null: never)"},
      {"flow_order", "", "kept, reversed or mixed: the order of release against the final order"},
      {"flow_mode_rank_correlation", "", "rank correlation of release order and final position"},
      {"flow_mode_first_released_final_s_m", "m", "where the first-released fifth ends, along the slope"},
      {"flow_mode_last_released_final_s_m", "m", "where the last-released fifth ends, along the slope"},
      {"flow_mode_first_released_final_h_m", "m", "the first-released fifth's final height"},
      {"flow_mode_last_released_final_h_m", "m", "the last-released fifth's final height"},
      {"camera_frames", "", "frames the camera took"},
      {"dead_zone_onset_s", "s", "after the release, when the dead zone at the toe formed (null: none)"},
      {"dead_zone_peak_mass_kg", "kg", "the dead zone's largest mass"},
      {"dead_zone_final_mass_kg", "kg", "its mass at the end"},
      {"deep_overlap_largest_ratio", "", "the deepest overlap over the smaller radius"},
      {"deep_overlap_time_s", "s", "when it was (with one beyond 0.1)"},
      {"deep_overlap_where", "", "between which particles or walls"},
      {"deep_overlap_cause", "", "its likely cause"},
      {"deep_overlap_steps_over_01", "", "steps with an overlap beyond 0.1 of the smaller radius"},
      {"deep_overlap_steps_over_025", "", "steps with one beyond 0.25"},
      {"deep_overlap_contacts_over_01", "", "contacts beyond 0.1, over all steps"},
      {"deep_overlap_contacts_over_025", "", "contacts beyond 0.25, over all steps"},
      {"touching_contacts", "", "contacts touching at the end"},
      {"neighbor_builds", "", "neighbour list rebuilds"},
      {"rayleigh_time_s", "s", "the Rayleigh time of the smallest particle"},
      {"hertz_time_s", "s", "the Hertz contact time at the impact speed"},
      {"peak_memory_mib", "MiB", "the process's peak resident memory"},
      {"state_hash", "", "a checksum of the final state: the same bits on any thread count"},
  };
  return keys;
}

const SummaryKeyInfo* summary_key(std::string_view key) {
  for (const SummaryKeyInfo& k : summary_keys())
    if (k.key == key) return &k;
  return nullptr;
}

void write_manifest(const std::string& dir, const Scenario& sc, std::optional<EndReason> ended) {
  namespace fs = std::filesystem;
  nlohmann::ordered_json m;
  m["format"] = "talus run folder";
  m["format_version"] = 1;
  m["talus_version"] = kVersion;
  m["units"] = "SI: m, s, kg, N, J, Pa; angles in degrees where a key ends in _deg";
  m["state"] = ended ? "ended" : "running";
  m["end_reason"] = ended ? nlohmann::ordered_json(std::string(name(*ended))) : nlohmann::ordered_json(nullptr);
  m["run_mode"] = sc.run.flume ? "flume" : "fixed";
  m["dt_s"] = sc.dt_s;
  m["output_interval_s"] = sc.output_interval_s;
  if (sc.flume) {
    const FlumeSpec& f = *sc.flume;
    m["flume"] = {{"slope_angle_deg", f.slope_angle_deg}, {"slope_length_m", f.slope_length_m},
                  {"floor_length_m", f.floor_length_m}, {"width_m", f.width_m},
                  {"slope_and_floor", f.slope_and_floor}, {"box_length_m", f.box_length_m},
                  {"box_depth_m", f.box_depth_m}, {"gate", f.gate}, {"gate_opening", f.gate_opening}};
  } else {
    m["flume"] = nullptr;
  }
  if (sc.analysis.enabled) {
    nlohmann::ordered_json line = nlohmann::ordered_json::array();
    for (const Vec3& p : sc.analysis.flow_line_m) line.push_back({p.x, p.y, p.z});
    m["analysis"] = {{"toe_m", {sc.analysis.toe_m.x, sc.analysis.toe_m.y, sc.analysis.toe_m.z}},
                     {"flow_line_m", line}, {"bin_m", sc.analysis.bin_m}};
  } else {
    m["analysis"] = nullptr;
  }
  nlohmann::ordered_json reasons = nlohmann::ordered_json::object();
  for (const EndReasonInfo& i : kEndReasons)
    reasons[std::string(i.name)] = {{"complete", i.complete}, {"exit_code", i.exit_code}};
  m["end_reasons"] = reasons;
  // The files there now, by the table's entries (a series once, with how many frames).
  nlohmann::ordered_json files = nlohmann::ordered_json::array();
  std::error_code ec;
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  for (const RunFileInfo& f : kRunFiles) {
    std::size_t count = 0;
    for (const std::string& n : names) {
      if (n.size() > 4 && n.compare(n.size() - 4, 4, ".tmp") == 0) continue;
      const bool match = f.match == RunFileName::kExact        ? n == f.name || n + "/" == f.name
                         : f.match == RunFileName::kCheckpoint ? is_checkpoint_file_name(n)
                                                               : n.rfind(f.name, 0) == 0 && is_run_output(n);
      count += match;
    }
    if (f.name == "manifest.json") count = 1;  // this file
    if (!count || f.name == std::string_view(kLockFileName)) continue;
    nlohmann::ordered_json e{{"name", f.match == RunFileName::kSeries       ? std::string(f.name) + "NNNNNN.vtp"
                                      : f.match == RunFileName::kCheckpoint ? std::string(f.name) + "NNNNNNNNNNNN.tcp"
                                                                            : std::string(f.name)},
                             {"holds", std::string(f.holds)}};
    if (f.match != RunFileName::kExact) e["count"] = count;
    files.push_back(e);
  }
  m["files"] = files;
  write_file_atomic((fs::path(dir) / "manifest.json").string(), m.dump(2) + "\n");
}

std::string run_folder_markdown() {
  std::string s =
      "# The run folder\n\nGenerated by `talus keys --run-folder` from `src/run/run_folder.*`, the declaration the "
      "runner, the study and `manifest.json` use.\n\n## Why a run ends (`end_reason`)\n\n"
      "| end_reason | complete | exit code | meaning |\n|---|---|---|---|\n";
  for (const EndReasonInfo& i : kEndReasons)
    s += fmt::format("| `{}` | {} | {} | {} |\n", i.name, i.complete ? "yes" : "no", i.exit_code, i.meaning);
  s += "\n## Files\n\n| file | written | holds |\n|---|---|---|\n";
  for (const RunFileInfo& f : kRunFiles) {
    const std::string name = f.match == RunFileName::kSeries       ? fmt::format("{}NNNNNN.vtp", f.name)
                             : f.match == RunFileName::kCheckpoint ? fmt::format("{}NNNNNNNNNNNN.tcp", f.name)
                                                                   : std::string(f.name);
    s += fmt::format("| `{}` | {} | {} |\n", name, f.when, f.holds);
  }
  s += "\n## summary.json\n\n| key | unit | meaning |\n|---|---|---|\n";
  for (const SummaryKeyInfo& k : summary_keys())
    s += fmt::format("| `{}` | {} | {} |\n", k.key, k.unit.empty() ? "–" : std::string(k.unit), k.meaning);
  return s;
}

}  // namespace talus
