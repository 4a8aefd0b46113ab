#pragma once
// The run folder, declared once: why a run ends (and whether that is a complete run), the
// files a run writes and what each holds, and the keys of summary.json with their units.
// The runner, the study, `talus keys --run-folder` (docs/run_folder.md) and the manifest that
// every run folder carries (manifest.json: what `talus plot` and a user's script read instead
// of re-deriving) all take them from here.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"

namespace talus {

enum class EndReason { kEndTime, kAtRest, kMaxTime, kInterrupted, kPhysicsFault, kError };

struct EndReasonInfo {
  EndReason reason;
  std::string_view name;     ///< as summary.json's end_reason says it
  bool complete;             ///< a finished run whose results stand (a study counts it done)
  int exit_code;             ///< the process's exit code for it
  std::string_view meaning;
};

inline constexpr std::array<EndReasonInfo, 6> kEndReasons{{
    {EndReason::kEndTime, "end_time", true, 0, "run.mode = \"fixed\": time.end_time_s reached"},
    {EndReason::kAtRest, "at_rest", true, 0, "flume: the rest criterion held (run.rest_*) after the release"},
    {EndReason::kMaxTime, "max_time", true, 0, "flume: run.max_time_s after the release came before rest"},
    {EndReason::kInterrupted, "interrupted", false, kExitInterrupted,
     "SIGINT or SIGTERM: a checkpoint was written; talus run --resume DIR continues it"},
    {EndReason::kPhysicsFault, "physics_fault", false, kExitPhysicsFault,
     "the run became unphysical (NaN, an overlap beyond limits.max_overlap_ratio): run.log says why and what to change"},
    {EndReason::kError, "error", false, kExitRuntimeError, "neither input nor physics (out of memory, a file that cannot be written)"},
}};

constexpr const EndReasonInfo& info(EndReason r) {
  for (const EndReasonInfo& i : kEndReasons)
    if (i.reason == r) return i;
  return kEndReasons[0];
}
constexpr std::string_view name(EndReason r) { return info(r).name; }
constexpr bool is_complete(EndReason r) { return info(r).complete; }
/// The reason a summary names, or nullopt (no summary, an older or foreign one).
std::optional<EndReason> end_reason_named(std::string_view name);

/// How a file's name is matched: exactly, as a numbered series (STEM_NNNNNN.vtp), or as a
/// checkpoint (checkpoint_NNNNNNNNNNNN.tcp).
enum class RunFileName { kExact, kSeries, kCheckpoint };

struct RunFileInfo {
  std::string_view name;  ///< the file, or the series' stem ("particles_")
  RunFileName match;
  std::string_view when;  ///< when a run writes it
  std::string_view holds;
  bool to_study_lead;     ///< a study's other ranks send it to rank 0 (small, read by the results)
};

inline constexpr std::array<RunFileInfo, 26> kRunFiles{{
    {"manifest.json", RunFileName::kExact, "always, first",
     "what the folder holds: talus version, units, the flume's geometry, the files written, the end reasons", true},
    {"scenario.toml", RunFileName::kExact, "always", "the scenario as run: overrides and defaults filled in", true},
    {"summary.json", RunFileName::kExact, "always, at the end", "the run's results and measures (its keys: docs/run_folder.md)", true},
    {"run.log", RunFileName::kExact, "always, kept current", "what was run, warnings, checkpoints, the final lines", true},
    {"particles.pvd", RunFileName::kExact, "output.vtk", "the particle snapshots as a ParaView time series", false},
    {"particles_", RunFileName::kSeries, "output.vtk",
     "a snapshot: position, velocity, angular_velocity, radius, id, contact_count, material (clump_id)", false},
    {"walls.pvd", RunFileName::kExact, "output.vtk", "the walls' time series", false},
    {"walls_", RunFileName::kSeries, "output.vtk", "rectangles as quads, mesh triangles, with active and wall", false},
    {"clumps.pvd", RunFileName::kExact, "with clumps and output.vtk", "the clumps' time series", false},
    {"clumps_", RunFileName::kSeries, "with clumps and output.vtk",
     "one point per clump: centre of mass, velocity, angular_velocity, orientation_wxyz, mass, id, class", false},
    {"forces.pvd", RunFileName::kExact, "output.contact_forces", "the force chains' time series", false},
    {"forces_", RunFileName::kSeries, "output.contact_forces",
     "each contact as a line centre-contact-centre with normal, tangential and total force", false},
    {"clumps.csv", RunFileName::kExact, "with clumps", "every clump at the end", false},
    {"flume.stl", RunFileName::kExact, "with [flume]", "the generated apparatus at t = 0", false},
    {"deposition_profile.csv", RunFileName::kExact, "with [flume] or a flow line", "the deposit along the flow", true},
    {"deposition_map.csv", RunFileName::kExact, "with [flume] or a flow line", "the deposit along and across", true},
    {"camera.csv", RunFileName::kExact, "with [camera]", "per frame the velocity and force field on the grid", false},
    {"camera.json", RunFileName::kExact, "with [camera]", "the camera's grid and settings", true},
    {"front.csv", RunFileName::kExact, "with [camera]", "the flow front per frame", true},
    {"wall_loads.csv", RunFileName::kExact, "with [camera]", "each surface's load per frame", true},
    {"sections.csv", RunFileName::kExact, "with [camera]", "the thrust through slope-normal sections", true},
    {"dead_zone.csv", RunFileName::kExact, "with [camera]", "the dead zone at the toe per frame", true},
    {"lost.csv", RunFileName::kExact, "when a particle left the domain", "each particle removed: time, centre, face",
     true},
    {"checkpoint_", RunFileName::kCheckpoint, "while a run goes; after an interrupt, a fault or an error",
     "the complete state for --resume (removed when the run completes)", false},
    {".talus.lock", RunFileName::kExact, "always (never removed)",
     "the one writer's lock (flock) and who holds it; the kernel frees it when the writer ends", false},
    {"figures/", RunFileName::kExact, "talus plot", "the figures of talus plot (PNG)", false},
}};

/// Whether `file_name` (or its .tmp) is one a run writes, so an earlier run's is removed
/// before a new one writes (the lock file and figures/ are not: they are never removed).
bool is_run_output(std::string_view file_name);

/// A key of summary.json: its unit ("" for a count or a word) and what it says.
struct SummaryKeyInfo {
  std::string_view key, unit, meaning;
};
/// Every key summary.json may hold (those of the camera, of the deposit, of a flume are
/// written only with them); tests/run check that a run writes none that is not here.
const std::vector<SummaryKeyInfo>& summary_keys();
const SummaryKeyInfo* summary_key(std::string_view key);

/// manifest.json: the folder's declaration for readers (talus plot, the study, a user's
/// script): format, talus version, units, run mode, the flume's geometry or the flow line,
/// the end reasons, and the files of the table that are in the folder now, each with what it
/// holds. Written when the run starts (`state` "running") and again at its end ("ended",
/// with end_reason); atomically.
struct Scenario;
void write_manifest(const std::string& dir, const Scenario& sc, std::optional<EndReason> ended);

/// docs/run_folder.md: the three tables above as Markdown (`talus keys --run-folder`).
std::string run_folder_markdown();

}  // namespace talus
