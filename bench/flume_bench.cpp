// Whole-run benchmark on the LIGGGHTS peer's flume: settle with the gate closed (peer phase a),
// then the avalanche (phase b), timed separately, for each thread count. Prints one CSV row per
// (case, threads, phase). Cases (--size, comma-separated):
//   small     40 kg of spheres (examples/02_flume_spheres), the peer's sphere run
//   large     the same 40 kg as ~20,000 smaller spheres
//   clumps    40 kg of the peer's 6-sphere clumps (examples/03_flume_clumps), the peer's clump run
//   clumps80  80 kg of talus' default rock (8 spheres), the paper's mass
//   mesh      the small case with every board a triangle mesh ([flume], examples/04_flume_mesh)
//   both = small,large; all = every case
//
//   talus_bench [--size LIST] [--threads 1,2] [--settle S] [--run S] [--set KEY=VALUE]...
//               [--alternate-skin A,B] [--interleave N [--twin scalar|split]]
//
// --interleave N builds every listed case for a thread count and steps them in turn, N steps
// each, timing each case's steps: the cases share the machine's state minute by minute, so
// the '#' lines' ratios of time per sphere-step against the first case (mesh against planes,
// clumps against spheres) hold where separate runs drift by 20-30 %. Peak RSS is then the
// process's, all cases together. With --twin scalar every case runs a second time beside
// itself with the block contact pass off (NAME_scalar), and the '#' lines give twin / case:
// what the block pass saves, case by case, in one run. --twin split does the same with every
// step in two thread teams (NAME_split), not many steps in one (ExecutionPolicy::team_steps).
//
// --alternate-skin compares two neighbour skins inside one run (separate runs on these VMs
// drift by 20-30 %): the skin switches between A and B at every neighbour rebuild, steps are
// taken one at a time and each is timed into the bucket of the skin its lists were built
// with (a rebuild step into the new skin's), and a '#' line per phase gives each skin's time
// per step and the ratio B/A. Stepping one at a time skips the fused kick of step(n), the
// same for both skins. The trajectory is neither A's nor B's (its state hash is its own).
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "core/memory.hpp"
#include "scenario/build.hpp"
#include "scenario/load.hpp"
#include "core/team_wait.hpp"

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
  talus::restart_with_team_wait(argv);  // as talus runs (core/team_wait.hpp)
  const std::string spheres = TALUS_SOURCE_DIR "/examples/02_flume_spheres/scenario.toml";
  const std::string clumps = TALUS_SOURCE_DIR "/examples/03_flume_clumps/scenario.toml";
  const std::string mesh = TALUS_SOURCE_DIR "/examples/04_flume_mesh/scenario.toml";
  std::string size = "both";
  std::vector<int> threads{1, 2};
  double settle = 1.0, run = 1.0;
  std::vector<std::string> extra_sets;
  std::vector<double> alt_skin;
  std::uint64_t interleave = 0;
  bool twin_scalar = false;  // a twin of every case: block pass off, or (twin_split) two teams per step
  bool twin_split = false;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--size")) size = argv[i + 1];
    else if (!std::strcmp(argv[i], "--set")) extra_sets.emplace_back(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--alternate-skin")) {
      alt_skin.clear();
      for (const char* p = argv[i + 1]; *p;) {
        alt_skin.push_back(std::atof(p));
        while (*p && *p != ',') ++p;
        if (*p == ',') ++p;
      }
      if (alt_skin.size() != 2 || !(alt_skin[0] > 0.0) || !(alt_skin[1] > 0.0)) {
        std::fprintf(stderr, "talus_bench: --alternate-skin wants two positive skins in m, e.g. 0.003,0.0015\n");
        return 2;
      }
    }
    else if (!std::strcmp(argv[i], "--interleave")) interleave = std::strtoull(argv[i + 1], nullptr, 10);
    else if (!std::strcmp(argv[i], "--twin")) {
      twin_split = !std::strcmp(argv[i + 1], "split");
      if (std::strcmp(argv[i + 1], "scalar") && !twin_split) {
        std::fprintf(stderr, "talus_bench: --twin takes 'scalar' (the block contact pass off) or 'split' "
                             "(two thread teams per step)\n");
        return 2;
      }
      twin_scalar = true;
    }
    else if (!std::strcmp(argv[i], "--threads")) threads = parse_list(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--settle")) settle = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--run")) run = std::atof(argv[i + 1]);
  }
  struct Size {
    const char* name;
    std::string scene;
    std::vector<std::string> sets;
    const char* gate = "walls[6].remove_at_s";  // removed at the end of settling
  };
  auto wanted = [&](const char* c) {
    const std::string l = "," + size + ",";
    const bool group = (size == "all") || (size == "both" && (!std::strcmp(c, "small") || !std::strcmp(c, "large")));
    return group || l.find(std::string(",") + c + ",") != std::string::npos;
  };
  std::vector<Size> sizes;
  if (wanted("small")) sizes.push_back({"flume_40kg", spheres, {}});
  // Same flume and mass, radii scaled by 0.46: about ten times as many spheres.
  if (wanted("large"))
    sizes.push_back({"flume_40kg_fine", spheres,
                     {"insert[0].radii_m=[0.00437, 0.005175, 0.006141, 0.007268, 0.008625]",
                      "insert[0].max_attempts=100000"}});
  if (wanted("mesh"))
    sizes.push_back({"flume_40kg_mesh", mesh, {"flume.gate_opening=\"remove\""}, "flume.gate_open_at_s"});
  if (wanted("clumps")) sizes.push_back({"flume_40kg_clumps6", clumps, {}});
  // 80 kg does not fit the peer's 0.4 m deep release box by random insertion (solid fraction
  // 0.22 is the most reached): the box is made 0.8 m deep normal to the slope here.
  if (wanted("clumps80"))
    sizes.push_back({"flume_80kg_rock8", clumps,
                     {"insert[0].clump=rock", "insert[0].mass_kg=80",
                      "walls[4].edge1_m=[0.565685, 0.0, 0.565685]",
                      "walls[5].origin_m=[-0.848529, -0.2, 1.979899]",
                      "walls[6].edge1_m=[0.565685, 0.0, 0.565685]",
                      "insert[0].edges_m=[0.421436, 0.0, -0.421436, 0.0, 0.396, 0.0, 0.562857, 0.0, 0.562857]"}});

  if (twin_scalar && interleave == 0) {
    std::fprintf(stderr, "talus_bench: --twin needs --interleave N\n");
    return 2;
  }
  std::vector<std::string> twin_names;
  if (twin_scalar) {
    const std::size_t n = sizes.size();
    twin_names.reserve(n);
    for (std::size_t c = 0; c < n; ++c)
      twin_names.push_back(std::string(sizes[c].name) + (twin_split ? "_split" : "_scalar"));
    for (std::size_t c = 0; c < n; ++c) {
      Size t = sizes[c];
      t.name = twin_names[c].c_str();
      sizes.push_back(t);
    }
  }
  if (interleave > 0 && !alt_skin.empty()) {
    std::fprintf(stderr, "talus_bench: --interleave and --alternate-skin do not combine\n");
    return 2;
  }
  std::printf("scene,threads,phase,spheres,clumps,steps,wall_s,sphere_steps_per_s,per_thread,contacts,"
              "neighbor_builds,candidates,engine_bytes_per_sphere,peak_rss_mib,state_hash\n");
  auto build = [&](const Size& sz) {
    std::vector<std::string> sets = sz.sets;
    sets.insert(sets.end(), extra_sets.begin(), extra_sets.end());
    sets.push_back(fmt::format("{}={}", sz.gate, settle));
    Scenario sc = load_scenario_file(sz.scene, sets);
    return build_simulation(sc);
  };
  struct Tally {
    std::size_t n0 = 0;
    std::uint64_t builds0 = 0, nsteps = 0;
    double wall_s = 0.0;
  };
  auto begin_phase = [&](const Simulation& sim, double seconds) {
    Tally t;
    t.nsteps = static_cast<std::uint64_t>(seconds / sim.config().dt_s + 0.5);
    t.n0 = sim.particles().size();
    t.builds0 = sim.neighbors().builds;
    return t;
  };
  auto print_row = [&](const Size& sz, int nt, const char* phase, const Simulation& sim, const Tally& t) {
    const double n_avg = 0.5 * static_cast<double>(t.n0 + sim.particles().size());
    const double sps = n_avg * static_cast<double>(t.nsteps) / t.wall_s;
    std::printf("%s,%d,%s,%zu,%zu,%llu,%.3f,%.4g,%.4g,%zu,%llu,%llu,%.0f,%.1f,%016llx\n", sz.name, nt, phase,
                sim.particles().size(), sim.bodies().size(), static_cast<unsigned long long>(t.nsteps), t.wall_s, sps,
                sps / nt, sim.touching_contacts(), static_cast<unsigned long long>(sim.neighbors().builds - t.builds0),
                static_cast<unsigned long long>(sim.neighbors().pairs.size() + sim.neighbors().wall_contacts.size()),
                static_cast<double>(sim.memory_bytes()) / static_cast<double>(sim.particles().size()), peak_rss_mib(),
                static_cast<unsigned long long>(sim.state_hash()));
    std::fflush(stdout);
  };
  const std::pair<const char*, double> phases[] = {{"settle", settle}, {"avalanche", run}};

  if (interleave > 0) {
    // Every case of one thread count built up front and stepped in turn, `interleave` steps
    // each: all cases see the same machine, so their ratio is not swamped by its drift.
    for (int nt : threads) {
      omp_set_num_threads(nt);
      std::vector<BuiltRun> runs;
      for (const Size& sz : sizes) runs.push_back(build(sz));
      const std::size_t ncase = twin_scalar ? sizes.size() / 2 : sizes.size();
      for (std::size_t c = ncase; c < runs.size(); ++c) {
        if (twin_split) runs[c].sim->execution().team_steps = false;
        else runs[c].sim->execution().block_contacts = false;
      }
      for (auto [phase, seconds] : phases) {
        std::vector<Tally> tally;
        for (const BuiltRun& r : runs) tally.push_back(begin_phase(*r.sim, seconds));
        std::vector<std::uint64_t> done(runs.size(), 0);
        for (bool more = true; more;) {
          more = false;
          for (std::size_t c = 0; c < runs.size(); ++c) {
            const std::uint64_t k = std::min<std::uint64_t>(interleave, tally[c].nsteps - done[c]);
            if (k == 0) continue;
            const auto s0 = std::chrono::steady_clock::now();
            runs[c].sim->step(k);
            tally[c].wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
            done[c] += k;
            more = more || done[c] < tally[c].nsteps;
          }
        }
        for (std::size_t c = 0; c < runs.size(); ++c) print_row(sizes[c], nt, phase, *runs[c].sim, tally[c]);
        auto per_sphere_step = [&](std::size_t c) {
          return tally[c].wall_s / (static_cast<double>(tally[c].nsteps) * runs[c].sim->particles().size());
        };
        for (std::size_t c = 1; c < ncase; ++c)
          std::printf("# %s/%s,%d,%s interleaved: time per sphere-step ratio %.4f\n", sizes[c].name, sizes[0].name,
                      nt, phase, per_sphere_step(c) / per_sphere_step(0));
        for (std::size_t c = ncase; c < runs.size(); ++c)
          std::printf("# %s/%s,%d,%s interleaved: time per sphere-step ratio %.4f%s\n", sizes[c].name,
                      sizes[c - ncase].name, nt, phase, per_sphere_step(c) / per_sphere_step(c - ncase),
                      runs[c].sim->state_hash() == runs[c - ncase].sim->state_hash() ? "" : " (state hashes differ!)");
      }
    }
    return 0;
  }

  for (const Size& sz : sizes) {
    for (int nt : threads) {
      omp_set_num_threads(nt);
      BuiltRun b = build(sz);
      Simulation& sim = *b.sim;
      int skin_now = 0, skin_next = 0;  // alternation: skin of the current lists, of the next build
      if (!alt_skin.empty()) sim.set_next_skin_m(alt_skin[0]);
      for (auto [phase, seconds] : phases) {
        Tally tally = begin_phase(sim, seconds);
        const std::uint64_t nsteps = tally.nsteps;
        const auto t0 = std::chrono::steady_clock::now();
        if (alt_skin.empty()) {
          sim.step(nsteps);
        } else {
          double sum_s[2] = {0.0, 0.0};
          std::uint64_t steps[2] = {0, 0}, builds[2] = {0, 0};
          for (std::uint64_t k = 0; k < nsteps; ++k) {
            const auto b0 = sim.neighbors().builds;
            const auto s0 = std::chrono::steady_clock::now();
            sim.step(1);
            const double ds = std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
            if (sim.neighbors().builds != b0) {
              skin_now = skin_next;
              skin_next = 1 - skin_now;
              sim.set_next_skin_m(alt_skin[skin_next]);
              ++builds[skin_now];
            }
            sum_s[skin_now] += ds;
            ++steps[skin_now];
          }
          const double a = sum_s[0] / std::max<double>(1.0, static_cast<double>(steps[0]));
          const double b = sum_s[1] / std::max<double>(1.0, static_cast<double>(steps[1]));
          std::printf("# %s,%d,%s alternate skin: A %g m %.4g ms/step (%llu steps, %llu builds), "
                      "B %g m %.4g ms/step (%llu steps, %llu builds), B/A %.4f\n",
                      sz.name, nt, phase, alt_skin[0], 1e3 * a, static_cast<unsigned long long>(steps[0]),
                      static_cast<unsigned long long>(builds[0]), alt_skin[1], 1e3 * b,
                      static_cast<unsigned long long>(steps[1]), static_cast<unsigned long long>(builds[1]), b / a);
        }
        tally.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        print_row(sz, nt, phase, sim, tally);
      }
    }
  }
  return 0;
}
