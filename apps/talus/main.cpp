// The `talus` command: a thin layer over the library.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "core/error.hpp"
#include "scenario/schema.hpp"
#include "talus/talus.hpp"
#include "talus/version.hpp"

int main(int argc, char** argv) {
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
  run->add_option("--threads,-j", opt.threads, "OpenMP threads (default: all cores)")->check(CLI::NonNegativeNumber);
  run->add_flag("--quiet,-q", opt.quiet, "No log or progress on the terminal");

  talus::RunOptions copt;
  auto* check = app.add_subcommand("check", "Validate a scenario and print what the run would be, without running");
  check->add_option("scenario", copt.scenario_path, "Scenario file (TOML)")->required();
  check->add_option("--set", copt.overrides, "Override a scenario key: dotted.key=value (repeatable)");
  check->add_option("--threads,-j", copt.threads, "OpenMP threads the run would use")->check(CLI::NonNegativeNumber);

  auto* keys = app.add_subcommand("keys", "Print every scenario key as Markdown (docs/scenario.md)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : talus::kExitInputError;
  }
  if (*keys) {
    std::fputs(talus::schema_markdown().c_str(), stdout);
    return 0;
  }
  if (*check) return talus::check_scenario(copt);
  return talus::run_scenario(opt);
}
