// Whole-run benchmark on the LIGGGHTS peer's flume (examples/02_flume_spheres): settle with the
// gate closed (peer phase a), then the avalanche (phase b), timed separately, for each thread
// count. Prints one CSV row per (size, threads, phase).
//
//   talus_bench [--scene FILE] [--size small|large|both] [--threads 1,2] [--settle S] [--run S]
#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "core/memory.hpp"
#include "scenario/build.hpp"

using namespace talus;

namespace {

std::vector<int> parse_list(const char* s) {
  std::vector<int> v;
  for (const char* p = s; *p;) {
    v.push_back(std::atoi(p));
    while (*p && *p != ',') ++p;
    if (*p == ',') ++p;
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene = TALUS_SOURCE_DIR "/examples/02_flume_spheres/scenario.toml";
  std::string size = "both";
  std::vector<int> threads{1, 2};
  double settle = 1.0, run = 1.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--scene")) scene = argv[i + 1];
    else if (!std::strcmp(argv[i], "--size")) size = argv[i + 1];
    else if (!std::strcmp(argv[i], "--threads")) threads = parse_list(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--settle")) settle = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--run")) run = std::atof(argv[i + 1]);
  }
  struct Size {
    const char* name;
    std::vector<std::string> sets;
  };
  std::vector<Size> sizes;
  if (size == "small" || size == "both") sizes.push_back({"flume_40kg", {}});
  // Same flume and mass, radii scaled by 0.46: about ten times as many spheres.
  if (size == "large" || size == "both")
    sizes.push_back({"flume_40kg_fine", {"insert[0].radii_m=[0.00437, 0.005175, 0.006141, 0.007268, 0.008625]",
                                         "insert[0].max_attempts=100000"}});

  std::printf("scene,threads,phase,spheres,steps,wall_s,sphere_steps_per_s,per_thread,contacts,"
              "neighbor_builds,candidates,engine_bytes_per_sphere,peak_rss_mib,state_hash\n");
  for (const Size& sz : sizes) {
    for (int nt : threads) {
      omp_set_num_threads(nt);
      std::vector<std::string> sets = sz.sets;
      sets.push_back(fmt::format("walls[6].remove_at_s={}", settle));
      Scenario sc = load_scenario_file(scene, sets);
      BuiltRun b = build_simulation(sc);
      Simulation& sim = *b.sim;
      const double dt = sim.config().dt_s;
      for (auto [phase, seconds] : {std::pair{"settle", settle}, std::pair{"avalanche", run}}) {
        const auto nsteps = static_cast<std::uint64_t>(seconds / dt + 0.5);
        const std::size_t n0 = sim.particles().size();
        const auto builds0 = sim.neighbors().builds;
        const auto t0 = std::chrono::steady_clock::now();
        sim.step(nsteps);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double n_avg = 0.5 * static_cast<double>(n0 + sim.particles().size());
        const double sps = n_avg * static_cast<double>(nsteps) / wall;
        std::printf("%s,%d,%s,%zu,%llu,%.3f,%.4g,%.4g,%zu,%llu,%llu,%.0f,%.1f,%016llx\n", sz.name, nt, phase,
                    sim.particles().size(), static_cast<unsigned long long>(nsteps), wall, sps, sps / nt,
                    sim.touching_contacts(), static_cast<unsigned long long>(sim.neighbors().builds - builds0),
                    static_cast<unsigned long long>(sim.neighbors().pairs.size() + sim.neighbors().wall_contacts.size()),
                    static_cast<double>(sim.memory_bytes()) / static_cast<double>(sim.particles().size()),
                    peak_rss_mib(), static_cast<unsigned long long>(sim.state_hash()));
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
