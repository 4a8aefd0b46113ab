#include "run/runner.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "analysis/deposit.hpp"
#include "core/error.hpp"
#include "io/stl.hpp"
#include "core/memory.hpp"
#include "io/atomic_file.hpp"
#include "io/json.hpp"
#include "io/vtk.hpp"
#include "scenario/build.hpp"
#include "talus/base_case.hpp"
#include "talus/version.hpp"

namespace talus {
namespace {

class Log {
 public:
  explicit Log(bool echo) : echo_(echo) {}
  void line(const std::string& s) {
    text_ += s + "\n";
    if (echo_) std::fprintf(stderr, "%s\n", s.c_str());
  }
  const std::string& text() const { return text_; }

 private:
  bool echo_;
  std::string text_;
};

std::atomic<int> g_stop{0};
extern "C" void on_signal(int) { g_stop.store(1); }

// Throughput used for the wall-time estimate of `talus check`: the benchmark's lowest figure
// per thread on the reference 2-core machine (bench/README.md), so the estimate errs long.
constexpr double kEstimatedSphereStepsPerThreadPerS = 8e6;

// The deposit as the analysis sees it: free spheres and clumps, each with its spheres.
std::vector<DepositParticle> deposit_particles(const Simulation& sim) {
  const Particles& p = sim.particles();
  const Bodies& b = sim.bodies();
  std::vector<DepositParticle> out;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.body[k] != kNoBody) continue;
    out.push_back({p.x[k], p.mass[k], norm(p.v[k]), 2.0 * p.radius[k], {{p.x[k], p.radius[k]}}});
  }
  for (std::size_t k = 0; k < b.size(); ++k) {
    DepositParticle d;
    d.centre_m = b.x[k];
    d.mass_kg = b.mass[k];
    d.speed_mps = norm(b.v[k]);
    double rho = 0;
    for (std::uint32_t q = b.sphere_begin[k]; q < b.sphere_begin[k + 1]; ++q) {
      const std::uint32_t s = b.sphere_index[q];
      d.spheres.push_back({p.x[s], p.radius[s]});
      rho = sim.materials().material(p.material[s]).density_kgpm3;
    }
    d.equivalent_diameter_m = rho > 0 ? std::cbrt(6.0 * d.mass_kg / (3.14159265358979323846 * rho)) : 0.0;
    out.push_back(std::move(d));
  }
  return out;
}

std::string display_name(const RunOptions& opt) {
  return opt.scenario_path.empty() ? std::string(kBaseCaseName) : opt.scenario_path;
}

// Loads and builds; on bad input prints every problem and returns false.
bool load_and_build(const RunOptions& opt, Scenario& sc, BuiltRun& built, const char* consequence) {
  try {
    sc = opt.scenario_path.empty() ? load_scenario_string(kBaseCaseToml, kBaseCaseName, opt.overrides)
                                   : load_scenario_file(opt.scenario_path, opt.overrides);
    built = build_simulation(sc);
  } catch (const InputError& e) {
    for (const auto& m : e.messages()) std::fprintf(stderr, "%s\n", m.c_str());
    std::fprintf(stderr, "talus: %zu problem(s) in %s%s\n", e.messages().size(), display_name(opt).c_str(),
                 consequence);
    return false;
  }
  return true;
}

}  // namespace

int check_scenario(const RunOptions& opt) {
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  Scenario sc;
  BuiltRun built;
  if (!load_and_build(opt, sc, built, "")) return kExitInputError;
  Simulation& sim = *built.sim;
  sim.step(0);  // builds the contact lists: the memory figure includes them
  const std::size_t ns = sim.particles().size();
  // Flume mode ends at rest; the bound is settling and flow at their longest.
  const double sim_s = sc.run.flume ? sc.run.settle_max_s + sc.run.max_time_s : sc.end_time_s;
  const auto steps = static_cast<std::uint64_t>(std::llround(sim_s / sc.dt_s));
  const int threads = omp_get_max_threads();
  const double est = static_cast<double>(ns) * static_cast<double>(steps) /
                     (kEstimatedSphereStepsPerThreadPerS * std::min(threads, 2) * (threads > 1 ? 0.8 : 1.0));
  std::printf("%s: OK\n", opt.scenario_path.c_str());
  std::printf("  particles        %zu (%zu clumps, %zu free spheres), %zu spheres in all, %.4g kg\n",
              sim.particle_count(), sim.bodies().size(), sim.particle_count() - sim.bodies().size(),
              ns, sim.total_mass_kg());
  std::printf("  walls            %zu, meshes %zu (%zu triangles)\n", sim.walls().size(), sim.meshes().meshes.size(),
              sim.meshes().size());
  std::printf("  time step        %s\n", built.timestep.summary().c_str());
  for (const auto& w : built.warnings) std::printf("  %s\n", w.c_str());
  std::printf("  run              %s%.4g s simulated = %llu steps, output every %.4g s\n",
              sc.run.flume ? "settle + flow until at rest, at most " : "", sim_s,
              static_cast<unsigned long long>(steps), sc.output_interval_s);
  std::printf("  memory           %.1f MiB for particles and contact lists at the start (%.0f bytes per sphere)\n",
              static_cast<double>(sim.memory_bytes()) / (1024.0 * 1024.0),
              ns ? static_cast<double>(sim.memory_bytes()) / static_cast<double>(ns) : 0.0);
  std::printf("  wall time        %s%.0f s on %d thread%s (estimate at %.0f million sphere-steps/s per thread)\n",
              sc.run.flume ? "at most about " : "about ", est, threads, threads == 1 ? "" : "s", kEstimatedSphereStepsPerThreadPerS / 1e6);
  return 0;
}

int run_scenario(const RunOptions& opt) {
  namespace fs = std::filesystem;
  using clock = std::chrono::steady_clock;
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  const bool tty = isatty(STDERR_FILENO) && !opt.quiet;

  Scenario sc;
  BuiltRun built;
  if (!load_and_build(opt, sc, built, "; nothing was run or written.")) return kExitInputError;
  Simulation& sim = *built.sim;

  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "error: cannot create output folder %s: %s\n", opt.out_dir.c_str(),
                 ec.message().c_str());
    return kExitInputError;
  }
  const fs::path out(opt.out_dir);
  {
    std::ostringstream os;
    os << "# Fully resolved scenario: " << display_name(opt) << " with overrides and defaults\n";
    for (const auto& o : opt.overrides) os << "# --set " << o << "\n";
    os << sc.resolved << "\n";
    write_file_atomic((out / "scenario.toml").string(), os.str());
  }
  if (sc.flume && sc.write_flume_geometry) {
    // Every board as built at t = 0, one STL to open in ParaView or to re-use as meshes.
    TriangleMesh all;
    for (const MeshWall& w : sim.meshes().meshes) {
      const auto base = static_cast<std::uint32_t>(all.vertices.size());
      all.vertices.insert(all.vertices.end(), w.mesh.vertices.begin(), w.mesh.vertices.end());
      for (const auto& t : w.mesh.triangles) all.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    }
    write_file_atomic((out / "flume.stl").string(), stl_binary(all, "talus flume"));
  }

  Log log(!opt.quiet);
  const int threads = omp_get_max_threads();
  log.line(fmt::format("talus {} run {} -> {} ({} thread{})", kVersion, display_name(opt),
                       opt.out_dir, threads, threads == 1 ? "" : "s"));
  for (const auto& o : opt.overrides) log.line("  --set " + o);
  log.line(fmt::format("particles {} ({} clumps, {} spheres in all), walls {}, meshes {} ({} triangles), "
                       "contact model {}, skin {:.3g} m",
                       sim.particle_count(), sim.bodies().size(), sim.particles().size(),
                       sim.walls().size(), sim.meshes().meshes.size(), sim.meshes().size(),
                       sim.contact_model_name(), sim.config().skin_m));
  if (sc.flume)
    log.line(fmt::format("flume: slope {:g}° × {:g} m, floor {:g} m, width {:g} m, release box foot at H = {:.4g} m, "
                         "gate {} ({})", sc.flume->slope_angle_deg, sc.flume->slope_length_m,
                         sc.flume->floor_length_m, sc.flume->width_m, built.box_foot_height_m, sc.flume->gate,
                         sc.flume->gate_opening));
  for (const ClumpTemplate& t : built.templates) {
    const ShapeReport r = compare_to_ellipsoid(t);
    log.line(fmt::format("clump '{}': {} spheres; against its ellipsoid {:.3g} : {:.3g} : {:.3g}: volume "
                         "{:.3f}, surface {:.3f}, inertia {:.3f} / {:.3f} / {:.3f}, extents {:.3f} / {:.3f} / "
                         "{:.3f}, overlap (IoU) {:.3f}",
                         t.name, t.spheres.size(), 2 * t.ellipsoid_semi_axes_m.x, 2 * t.ellipsoid_semi_axes_m.y,
                         2 * t.ellipsoid_semi_axes_m.z, r.volume_ratio, r.surface_ratio, r.inertia_ratio.x,
                         r.inertia_ratio.y, r.inertia_ratio.z, r.extent_ratio.x, r.extent_ratio.y,
                         r.extent_ratio.z, r.overlap_iou));
  }
  for (std::size_t k = 0; k < built.classes.size(); ++k)
    log.line(fmt::format("  class {}: template '{}' × {:.4g}, {:.4g} kg", k, built.templates[built.classes[k].template_index].name,
                         built.classes[k].scale, built.classes[k].mass_kg));
  log.line("timestep: " + built.timestep.summary());
  for (const auto& w : built.warnings) log.line(w);

  const double dt = sc.dt_s;
  const bool flume_mode = sc.run.flume;
  const std::uint64_t never = std::numeric_limits<std::uint64_t>::max();
  const std::uint64_t total_steps =
      flume_mode ? never : static_cast<std::uint64_t>(std::llround(sc.end_time_s / dt));
  const auto frame_steps =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(sc.output_interval_s / dt)));
  const std::uint64_t check_steps =
      flume_mode ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(sc.run.check_interval_s / dt)))
                 : never;
  // Flume mode: every wall and mesh schedule is held (the gate stays shut) until the release.
  bool released = !flume_mode;
  double release_time = 0.0, rest_since = -1.0;
  std::string settle_end;
  if (flume_mode) sim.set_schedule_origin(std::numeric_limits<double>::infinity());
  std::vector<PvdEntry> frames, wall_frames, clump_frames;
  // Times in the .pvd files are from the release (negative while settling).
  auto pvd = [&](const std::vector<PvdEntry>& e) {
    std::vector<PvdEntry> shifted = e;
    for (PvdEntry& x : shifted) x.time_s -= released ? release_time : 0.0;
    return pvd_collection(shifted);
  };
  std::uint64_t last_frame_step = never;
  auto write_frame = [&]() {
    if (!sc.write_vtk || last_frame_step == sim.steps()) return;
    last_frame_step = sim.steps();
    const std::string name = fmt::format("particles_{:06d}.vtp", frames.size());
    write_file_atomic((out / name).string(), vtp_particles(sim.particles(), sim.bodies(), sim.contact_counts()));
    frames.push_back({sim.time_s(), name});
    write_file_atomic((out / "particles.pvd").string(), pvd(frames));
    const std::string wname = fmt::format("walls_{:06d}.vtp", wall_frames.size());
    write_file_atomic((out / wname).string(), vtp_walls(sim.walls(), sim.meshes()));
    wall_frames.push_back({sim.time_s(), wname});
    write_file_atomic((out / "walls.pvd").string(), pvd(wall_frames));
    if (sim.bodies().size() == 0 && clump_frames.empty()) return;
    const std::string cname = fmt::format("clumps_{:06d}.vtp", clump_frames.size());
    write_file_atomic((out / cname).string(), vtp_clumps(sim.bodies()));
    clump_frames.push_back({sim.time_s(), cname});
    write_file_atomic((out / "clumps.pvd").string(), pvd(clump_frames));
  };

  std::string end_reason = "end_time";
  int rc = 0;
  // Ctrl-C / SIGTERM: finish the current frame, then write everything and stop.
  g_stop.store(0);
  auto old_int = std::signal(SIGINT, on_signal);
  auto old_term = std::signal(SIGTERM, on_signal);
  const auto t0 = clock::now();
  auto last_progress = t0;
  const double mass0 = sim.total_mass_kg();
  // Translational only: a sphere spinning in place about the contact normal (twist is not
  // resisted) is at rest for the deposit; so is the peer's criterion.
  auto ke_per_particle = [&]() {
    return sim.kinetic_energy().translational_j / static_cast<double>(std::max<std::size_t>(1, sim.particle_count()));
  };
  try {
    sim.step(0);  // initial forces, so frame 0 shows contact counts
    write_frame();
    while (sim.steps() < total_steps) {
      const std::uint64_t st = sim.steps();
      const std::uint64_t next = std::min({st + frame_steps - st % frame_steps,
                                           check_steps == never ? never : st + check_steps - st % check_steps,
                                           total_steps});
      // Step in slices so the progress line stays live on long frames.
      while (sim.steps() < next) {
        sim.step(std::min<std::uint64_t>(next - sim.steps(), 200));
        const auto now = clock::now();
        if (tty && now - last_progress > std::chrono::milliseconds(500)) {
          last_progress = now;
          const double el = std::chrono::duration<double>(now - t0).count();
          const double sps = static_cast<double>(sim.steps()) / el;
          if (flume_mode)
            std::fprintf(stderr, "\r  %s t = %.4f s   %.0f steps/s   KE %.3e J   ", released ? "flowing" : "settling",
                         sim.time_s() - (released ? release_time : 0.0), sps, sim.kinetic_energy().total());
          else
            std::fprintf(stderr, "\r  t = %.4f / %.4f s   %.0f steps/s   ETA %.0f s   KE %.3e J   ", sim.time_s(),
                         static_cast<double>(total_steps) * dt, sps,
                         static_cast<double>(total_steps - sim.steps()) / std::max(sps, 1e-9),
                         sim.kinetic_energy().total());
        }
      }
      if (sim.steps() % frame_steps == 0 || sim.steps() == total_steps) write_frame();
      if (flume_mode && sim.steps() % check_steps == 0) {
        const double e = ke_per_particle(), t = sim.time_s();
        if (!released) {
          if (e < sc.run.settle_ke_per_particle_j || t >= sc.run.settle_max_s) {
            settle_end = e < sc.run.settle_ke_per_particle_j ? "settled" : "settle_max_s";
            released = true;
            release_time = t;
            sim.set_schedule_origin(t);
            write_frame();
            log.line(fmt::format("release at t = {:.4g} s ({}: {:.3g} J per particle)", t, settle_end, e));
          }
        } else {
          if (e < sc.run.rest_ke_per_particle_j) {
            if (rest_since < 0) rest_since = t;
          } else {
            rest_since = -1.0;
          }
          if (rest_since >= 0 && t - rest_since >= sc.run.rest_duration_s - 0.5 * dt) {
            end_reason = "at_rest";
            write_frame();
            break;
          }
          if (t - release_time >= sc.run.max_time_s - 0.5 * dt) {
            end_reason = "max_time";
            write_frame();
            break;
          }
        }
      }
      if (g_stop.load()) {
        write_frame();
        end_reason = "interrupted";
        rc = kExitInterrupted;
        break;
      }
    }
  } catch (const PhysicsFault& f) {
    if (tty) std::fprintf(stderr, "\n");
    log.line(std::string("error: physics fault: ") + f.what());
    end_reason = "physics_fault";
    rc = kExitPhysicsFault;
  }
  if (tty) std::fprintf(stderr, "\n");
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  const double wall = std::chrono::duration<double>(clock::now() - t0).count();
  const std::size_t n = sim.particles().size();
  const auto ke = sim.kinetic_energy();
  if (sim.bodies().size() || !built.templates.empty())
    write_file_atomic((out / "clumps.csv").string(), clumps_csv(sim.bodies()));
  if (!sim.losses().empty()) {
    // Say where mass went, so that a leak in the geometry is seen, not averaged away.
    write_file_atomic((out / "lost.csv").string(), lost_csv(sim.losses(), sim.config().domain_min_m, sim.config().domain_max_m));
    std::map<std::string, std::pair<std::size_t, double>> by_face;
    double first = sim.losses().front().time_s, last = first;
    for (const Simulation::Loss& l : sim.losses()) {
      auto& e = by_face[exit_face(l.x_m, sim.config().domain_min_m, sim.config().domain_max_m)];
      ++e.first;
      e.second += l.mass_kg;
      last = l.time_s;
    }
    std::string faces;
    for (const auto& [face, e] : by_face)
      faces += fmt::format("{}{} ({:.3g} kg) through {}", faces.empty() ? "" : ", ", e.first, e.second, face);
    log.line(fmt::format("lost: {} particles left the domain between t = {:.3g} and {:.3g} s{}: {} "
                         "(each in lost.csv)", sim.losses().size(), first, last,
                         flume_mode && released ? fmt::format(" (release at {:.3g} s)", release_time) : "",
                         faces));
  }
  std::optional<DepositResult> deposit;
  if (sc.analysis.enabled) {
    DepositConfig dc;
    const auto& a = sc.analysis;
    dc.bin_m = a.bin_m;
    dc.layers_threshold = a.layers_threshold;
    dc.rest_speed_mps = a.rest_speed_mps;
    if (sc.flume) {
      const double th = sc.flume->slope_angle_deg * 3.14159265358979323846 / 180.0;
      dc.slope_angle_deg = sc.flume->slope_angle_deg;
      dc.width_m = sc.flume->width_m;
      dc.x_min_m = -sc.flume->slope_length_m * std::cos(th) - 0.1;
      dc.x_max_m = sc.flume->floor_length_m + 0.1;
    }
    if (a.width_m) dc.width_m = *a.width_m;
    if (!a.flow_line_m.empty()) {
      dc.flow.points_m = a.flow_line_m;
      dc.flow.toe_m = a.toe_m;
      double len = 0;
      for (std::size_t q = 0; q + 1 < a.flow_line_m.size(); ++q) len += norm(a.flow_line_m[q + 1] - a.flow_line_m[q]);
      dc.x_min_m = -len;
      dc.x_max_m = len;
      for (const MeshWall& w : sim.meshes().meshes)
        if (w.name == a.terrain) dc.flow.terrain = &w.mesh;
    }
    deposit = analyse_deposit(deposit_particles(sim), dc);
    write_file_atomic((out / "deposition_profile.csv").string(), deposition_profile_csv(*deposit));
    write_file_atomic((out / "deposition_map.csv").string(), deposition_map_csv(*deposit));
  }
  JsonObject j;
  j.add("talus_version", kVersion);
  j.add("scenario", display_name(opt));
  j.add("end_reason", end_reason);
  j.add("n_particles", static_cast<std::uint64_t>(sim.particle_count()));
  j.add("n_clumps", static_cast<std::uint64_t>(sim.bodies().size()));
  j.add("n_spheres", static_cast<std::uint64_t>(n));
  j.add("steps", sim.steps());
  j.add("run_mode", flume_mode ? "flume" : "fixed");
  if (flume_mode) {
    if (released) {
      j.add("release_time_s", release_time);
      j.add("settle_end", settle_end);
      j.add("time_after_release_s", sim.time_s() - release_time);
    } else {
      j.add_null("release_time_s");
    }
  }
  j.add("at_rest", ke.translational_j / static_cast<double>(std::max<std::size_t>(1, sim.particle_count())) <
                       sc.run.rest_ke_per_particle_j);
  j.add("dt_s", dt);
  j.add("sim_time_s", sim.time_s());
  j.add("wall_time_s", wall);
  j.add("threads", static_cast<std::int64_t>(threads));
  j.add("sphere_steps_per_s", wall > 0 ? static_cast<double>(n) * static_cast<double>(sim.steps()) / wall : 0.0);
  j.add("kinetic_energy_j", ke.total());
  j.add("translational_kinetic_energy_j", ke.translational_j);
  j.add("rotational_kinetic_energy_j", ke.rotational_j);
  j.add("initial_mass_kg", mass0);
  j.add("total_mass_kg", sim.total_mass_kg());
  j.add("lost_mass_kg", sim.lost_mass_kg());
  j.add("lost_particles", sim.lost_count());
  if (deposit) {
    if (deposit->runout_m) j.add("runout_m", *deposit->runout_m);
    else j.add_null("runout_m");
    if (deposit->max_runout_m) j.add("max_runout_m", *deposit->max_runout_m);
    else j.add_null("max_runout_m");
    j.add("deposit_mass_kg", deposit->deposit_mass_kg);
    j.add("mass_on_slope_kg", deposit->mass_on_slope_kg);
    j.add("mass_on_floor_kg", deposit->mass_on_floor_kg);
    j.add("particles_at_rest", static_cast<std::uint64_t>(deposit->particles_at_rest));
    j.add("particle_size_m", deposit->particle_size_m);
  }
  j.add("touching_contacts", static_cast<std::uint64_t>(sim.touching_contacts()));
  j.add("neighbor_builds", sim.neighbors().builds);
  j.add("rayleigh_time_s", built.timestep.rayleigh_s);
  j.add("hertz_time_s", built.timestep.hertz_s);
  j.add("peak_memory_mib", peak_rss_mib());
  j.add("state_hash", fmt::format("{:016x}", sim.state_hash()));
  write_file_atomic((out / "summary.json").string(), j.str());
  log.line(fmt::format("{}: {} steps, t = {:.6g} s in {:.2f} s wall ({:.3g} sphere-steps/s), KE {:.4g} J, "
                       "lost {:.4g} kg", end_reason, sim.steps(), sim.time_s(), wall,
                       wall > 0 ? static_cast<double>(n) * static_cast<double>(sim.steps()) / wall : 0.0,
                       ke.total(), sim.lost_mass_kg()));
  if (deposit) {
    // The answer a user runs a flume for, last on the terminal.
    log.line(deposit->runout_m
                 ? fmt::format("runout {:.3f} m (downstream edge of the deposit 2+ layers thick), farthest particle {:.3f} m, "
                               "{:.3g} kg deposited", *deposit->runout_m, deposit->max_runout_m.value_or(0.0),
                               deposit->deposit_mass_kg)
                 : fmt::format("runout: no depositional area (no cell 2+ layers thick); {}",
                               deposit->max_runout_m ? fmt::format("farthest particle at rest {:.3f} m", *deposit->max_runout_m)
                                                     : std::string("no particle at rest")));
  }
  write_file_atomic((out / "run.log").string(), log.text());
  return rc;
}

}  // namespace talus
