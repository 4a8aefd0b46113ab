// The `talus` command: a thin layer over the library.
#include <CLI/CLI.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <optional>

#include <fmt/format.h>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <omp.h>

#include "calibrate/calibrate.hpp"
#include "study/plan.hpp"
#include "study/ranks.hpp"
#include "study/study.hpp"
#include "core/comm.hpp"
#include "core/error.hpp"
#include "run/run_folder.hpp"
#include "scenario/schema.hpp"
#include "talus/talus.hpp"
#include "talus/version.hpp"
#include "core/team_wait.hpp"

namespace {

// `talus plot` is tools/talus_plot.py (matplotlib) run by Debian's Python: the copy beside
// this executable (the build puts it there), else the source tree's; TALUS_PLOT_SCRIPT overrides.
int plot(const std::vector<std::string>& args) {
  namespace fs = std::filesystem;
  std::string script;
  if (const char* env = std::getenv("TALUS_PLOT_SCRIPT")) script = env;
  std::error_code ec;
  const fs::path beside = fs::read_symlink("/proc/self/exe", ec).parent_path() / "talus_plot.py";
  if (script.empty() && !ec && fs::exists(beside)) script = beside.string();
  if (script.empty()) script = TALUS_SOURCE_DIR "/tools/talus_plot.py";
  if (!fs::exists(script)) {
    std::fprintf(stderr, "talus plot: its script %s is missing (set TALUS_PLOT_SCRIPT to tools/talus_plot.py)\n",
                 script.c_str());
    return talus::kExitInputError;
  }
  std::vector<std::string> argv_s{"/usr/bin/python3", script};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  execv(argv[0], argv.data());
  std::perror("talus plot: cannot run /usr/bin/python3 (apt install python3 python3-matplotlib)");
  return talus::kExitInputError;
}

// --checkpoint-every: "0.1" simulated seconds, "60s" / "10min" / "2h" wall clock, as a --set.
std::optional<std::string> checkpoint_override(const std::string& v) {
  std::size_t used = 0;
  double x = 0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (!(x > 0) || !std::isfinite(x)) return std::nullopt;
  const std::string unit = v.substr(used);
  if (unit.empty()) return "checkpoint.every_s=" + v;
  const double scale = unit == "s" ? 1 : unit == "min" ? 60 : unit == "h" ? 3600 : 0;
  if (scale == 0) return std::nullopt;
  return fmt::format("checkpoint.every_wall_s={}", x * scale);
}

}  // namespace

int main(int argc, char** argv) {
  talus::restart_with_team_wait(argv);  // first: libgomp reads its wait policy only at start-up
  CLI::App app{"talus — discrete element simulation of rock avalanches"};
  app.set_version_flag("--version", std::string(talus::kVersion));
  app.require_subcommand(1);

  talus::RunOptions opt;
  auto* run = app.add_subcommand("run", "Run a scenario");
  opt.out_dir = "out/base_case";
  run->add_option("scenario", opt.scenario_path,
                  "Scenario file (TOML); none: the paper's base case (45°, H = 800 mm, 80 kg of clumps)");
  run->add_option("--out,-o", opt.out_dir, "Output folder (default out/base_case)");
  run->add_option("--set", opt.overrides, "Override a scenario key: dotted.key=value (repeatable)");
  run->add_option("--threads,-j", opt.threads, "OpenMP threads (default: all cores)")->check(CLI::Range(0, 1024));
  run->add_flag("--quiet,-q", opt.quiet, "No log or progress on the terminal");
  run->add_flag("--fixed-threads", opt.fixed_threads,
                "Keep the thread count when other processes load the cores (default: fewer threads while they do)");
  run->add_flag("--skip-resource-check", opt.skip_resource_check,
                "Run even when the output folder's free space is less than the run may write");
  run->add_option("--resume", opt.resume_dir,
                  "Continue the run in this folder from its newest intact checkpoint (its scenario and overrides)");
  std::string checkpoint_every;
  run->add_option("--checkpoint-every", checkpoint_every,
                  "Checkpoints every this much simulated time (0.1) or wall-clock time (60s, 10min, 2h)");

  talus::RunOptions copt;
  auto* check = app.add_subcommand("check", "Validate a scenario and print what the run would be, without running");
  check->add_option("scenario", copt.scenario_path, "Scenario file (TOML)")->required();
  check->add_option("--set", copt.overrides, "Override a scenario key: dotted.key=value (repeatable)");
  check->add_option("--threads,-j", copt.threads, "OpenMP threads the run would use")->check(CLI::Range(0, 1024));

  auto* keys = app.add_subcommand("keys", "Print every scenario key as Markdown (docs/scenario.md)");
  bool run_folder_keys = false, study_keys = false, calibration_keys = false;
  keys->add_flag("--run-folder", run_folder_keys,
                 "Instead: the run folder's files, end reasons and summary.json keys (docs/run_folder.md)");
  keys->add_flag("--study", study_keys, "Instead: every key of a study file (docs/study_keys.md)");
  keys->add_flag("--calibration", calibration_keys,
                 "Instead: every key of a calibration's measurements (docs/calibration_keys.md)");

  talus::CalibrateOptions cal;
  auto* calib = app.add_subcommand("calibrate", "From laboratory measurements to a material (docs/calibration.md)");
  calib->require_subcommand(1);
  auto* cal_shape = calib->add_subcommand("shape", "Axis ratios, the clump fitted to them and mass classes from a CSV of rocks");
  cal_shape->add_option("rocks", cal.input, "CSV: a, b, c (mm), optionally mass (g), one rock per line")->required();
  cal_shape->add_option("--classes", cal.classes, "Number of mass classes (default 5, the paper's)");
  cal_shape->add_option("--density", cal.density_kgpm3, "The rock's density, kg/m³ (default 2700): checked against the masses");
  cal_shape->add_option("--sphere-count", cal.sphere_count, "Spheres of the fitted clump (default 8; 27 for --rock rounded_box)");
  cal_shape->add_option("--rock", cal.rock, "The clump: ellipsoid (default) or rounded_box, the angular rock (docs/clumps.md)")
      ->check(CLI::IsMember({"ellipsoid", "rounded_box"}));
  cal_shape->add_option("--edge-radius-ratio", cal.edge_radius_ratio,
                        "rounded_box: edges rounded to this × the shortest half axis (default 0.5)")
      ->check(CLI::Range(1e-6, 1.0));
  auto* cal_rebound = calib->add_subcommand("rebound", "Restitution from drop tests: simulate the drops, search e for the median rebound");
  cal_rebound->add_option("measurements", cal.input, "TOML with [[rebound]] entries (examples/08_calibration)")->required();
  auto* cal_tilt = calib->add_subcommand("tilt", "Particle-wall friction from tilt tests: the onset of sliding on a tilting board");
  cal_tilt->add_option("measurements", cal.input, "TOML with a [tilt] table (examples/08_calibration)")->required();
  int cal_threads = 0;
  for (auto* c : {cal_shape, cal_rebound, cal_tilt}) {
    c->add_option("--out,-o", cal.out_dir, "Output folder (default out/calibrate)");
    c->add_flag("--quiet,-q", cal.quiet, "No report on the terminal");
    c->add_option("--threads,-j", cal_threads, "Trials run in parallel on this many threads (default: all cores)")
        ->check(CLI::Range(0, 1024));
  }

  talus::StudyOptions sopt;
  auto* study = app.add_subcommand("study", "Sweeps, case matrices and seed replicates as runs side by side, across machines "
                                   "under mpirun (docs/studies.md)");
  study->add_option("study", sopt.study_path, "Study file (TOML): base, [[sweep]], [matrix], seeds, [[measured]]")->required();
  study->add_option("--out,-o", sopt.out_dir, "Output folder (default out/<study file's name>)");
  study->add_flag("--dry-run", sopt.dry_run, "List the runs and their estimated time; run nothing");
  study->add_option("--processes,-p", sopt.processes, "Runs side by side (on each MPI rank; default: cores / threads per run)")
      ->check(CLI::Range(0, 1024));
  study->add_option("--threads-per-run", sopt.threads_per_run, "Threads of each run (default: the study's, else 1)")
      ->check(CLI::Range(0, 1024));
  study->add_flag("--quiet,-q", sopt.quiet, "No progress on the terminal");

  auto* plotc = app.add_subcommand("plot", "Figures of a run's or a study's folder as PNG (talus plot --help after the folder for all options)");
  plotc->prefix_command();  // everything after `plot` goes to the script as it is
  plotc->set_help_flag();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : talus::kExitInputError;
  }
  if (*run && !opt.resume_dir.empty() && (!opt.scenario_path.empty() || !opt.overrides.empty() || !checkpoint_every.empty())) {
    std::fprintf(stderr, "talus run: --resume continues a run with its own scenario and overrides: give no scenario, "
                 "--set or --checkpoint-every with it\n");
    return talus::kExitInputError;
  }
  if (*run && !checkpoint_every.empty()) {
    const std::optional<std::string> set = checkpoint_override(checkpoint_every);
    if (!set) {
      std::fprintf(stderr, "talus run: --checkpoint-every %s: give simulated seconds (0.1) or wall-clock time with a "
                   "unit (60s, 10min, 2h), above 0\n", checkpoint_every.c_str());
      return talus::kExitInputError;
    }
    opt.overrides.push_back(*set);
  }
  if (*keys) {
    const std::string md = run_folder_keys    ? talus::run_folder_markdown()
                           : study_keys       ? talus::study_schema_markdown()
                           : calibration_keys ? talus::measurements_schema_markdown()
                                              : talus::schema_markdown();
    std::fputs(md.c_str(), stdout);
    return 0;
  }
  try {
    if (*check) return talus::check_scenario(copt);
    if (*run) {
      // Under mpirun (several ranks): one run split over them (engine/decomposition.hpp); not
      // a run a study started (it inherits the study's MPI environment, not its ranks).
      std::optional<talus::MpiSession> mpi;
      if (talus::StudyRanks::launched_by_mpi() && !std::getenv(talus::kParentPidEnv)) {
        if (!talus::MpiSession::available()) {
          std::fprintf(stderr, "talus run: started by mpirun, but this talus was built without MPI (libopenmpi-dev): "
                       "run it without mpirun, or build it with MPI\n");
          return talus::kExitInputError;
        }
        mpi.emplace();
      }
      return talus::run_scenario(opt);
    }
    if (*plotc) return plot(plotc->remaining());
    if (*study) {
      std::error_code ec;
      const std::string exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
      return talus::run_study(sopt, ec ? argv[0] : exe.c_str());
    }
    if (*calib) {
      if (cal_threads > 0) omp_set_num_threads(cal_threads);
      if (*cal_shape) return talus::calibrate_shape(cal);
      if (*cal_rebound) return talus::calibrate_rebound(cal);
      return talus::calibrate_tilt(cal);
    }
  } catch (const std::exception& e) {  // never an abort: what went wrong, and an exit code of its own
    std::fprintf(stderr, "talus: error: %s\n", e.what());
    return talus::kExitRuntimeError;
  }
  return 0;
}
