#include "run/report.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>

#include "core/memory.hpp"
#include "io/atomic_file.hpp"
#include "io/json.hpp"
#include "io/vtk.hpp"
#include "talus/version.hpp"

namespace talus {
namespace {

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

}  // namespace

void log_run_header(Log& log, const Scenario& sc, const BuiltRun& built) {
  log.line(fmt::format("particles {} ({} clumps, {} spheres in all), walls {}, meshes {} ({} triangles), "
                       "contact model {}, skin {:.3g} m",
                       built.sim->particle_count(), built.sim->bodies().size(), built.sim->particles().size(),
                       built.sim->walls().size(), built.sim->meshes().meshes.size(), built.sim->meshes().size(),
                       built.sim->contact_model_name(), built.sim->config().skin_m));
  if (sc.flume)
    log.line(fmt::format("flume: slope {:g}° × {:g} m, floor {:g} m, width {:g} m, release box foot at H = {:.4g} m, "
                         "gate {} ({})", sc.flume->slope_angle_deg, sc.flume->slope_length_m,
                         sc.flume->floor_length_m, sc.flume->width_m, built.box_foot_height_m, sc.flume->gate,
                         sc.flume->gate_opening));
  for (const ClumpTemplate& t : built.templates) {
    const ShapeReport r = compare_to_reference(t);
    log.line(fmt::format("clump '{}': {} spheres; against its {} {:.3g} : {:.3g} : {:.3g}: volume "
                         "{:.3f}, surface {:.3f}, inertia {:.3f} / {:.3f} / {:.3f}, extents {:.3f} / {:.3f} / "
                         "{:.3f}, overlap (IoU) {:.3f}",
                         t.name, t.spheres.size(), reference_name(t), 2 * t.ellipsoid_semi_axes_m.x, 2 * t.ellipsoid_semi_axes_m.y,
                         2 * t.ellipsoid_semi_axes_m.z, r.volume_ratio, r.surface_ratio, r.inertia_ratio.x,
                         r.inertia_ratio.y, r.inertia_ratio.z, r.extent_ratio.x, r.extent_ratio.y,
                         r.extent_ratio.z, r.overlap_iou));
  }
  for (std::size_t k = 0; k < built.classes.size(); ++k)
    log.line(fmt::format("  class {}: template '{}' × {:.4g}, {:.4g} kg", k, built.templates[built.classes[k].template_index].name,
                         built.classes[k].scale, built.classes[k].mass_kg));
  log.line("timestep: " + built.timestep.summary());
  for (const auto& w : built.warnings) log.line(w);
}

void report_losses(const Simulation& sim, const RunProtocol& protocol, const std::filesystem::path& out, Log& log) {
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
                         protocol.flume() && protocol.released() ? fmt::format(" (release at {:.3g} s)", protocol.release_time_s()) : "",
                         faces));
  }
}

std::optional<DepositConfig> deposit_config_of(const Scenario& sc, const Simulation& sim) {
  if (!sc.analysis.enabled) return std::nullopt;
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
  return dc;
}

DepositResult deposit_now(const Simulation& sim, const DepositConfig& dc) {
  return analyse_deposit(deposit_particles(sim), dc);
}

std::optional<DepositResult> analyse_deposit_of(const Scenario& sc, const Simulation& sim,
                                                const std::filesystem::path& out) {
  const std::optional<DepositConfig> dc = deposit_config_of(sc, sim);
  if (!dc) return std::nullopt;
  const DepositResult deposit = deposit_now(sim, *dc);
  write_file_atomic((out / "deposition_profile.csv").string(), deposition_profile_csv(deposit));
  write_file_atomic((out / "deposition_map.csv").string(), deposition_map_csv(deposit));
  return deposit;
}

void write_summary(const RunEnd& end, const Scenario& sc, const BuiltRun& built, const RunProtocol& protocol,
                   const std::optional<DepositResult>& deposit, const Camera& camera,
                   const std::filesystem::path& out, Log& log) {
  const Simulation& sim = *built.sim;
  const double wall = end.wall_s, dt = sc.dt_s;
  const std::size_t n = sim.particles().size();
  const auto ke = sim.kinetic_energy();
  JsonObject j;
  j.add("talus_version", kVersion);
  j.add("scenario", end.scenario);
  j.add("scenario_hash", fmt::format("{:016x}", sc.loaded_hash));  // which scenario made these results (a study checks it)
  j.add("end_reason", std::string(name(end.end_reason)));
  j.add("n_particles", static_cast<std::uint64_t>(sim.particle_count()));
  j.add("n_clumps", static_cast<std::uint64_t>(sim.bodies().size()));
  j.add("n_spheres", static_cast<std::uint64_t>(n));
  j.add("steps", sim.steps());
  j.add("run_mode", protocol.flume() ? "flume" : "fixed");
  j.add("contact_model", sc.contact_model);
  j.add("tangential", sc.tangential);
  j.add("rolling_model", sc.rolling_model);
  if (protocol.flume()) {
    if (protocol.released()) {
      j.add("release_time_s", protocol.release_time_s());
      j.add("settle_end", protocol.settle_end());
      j.add("time_after_release_s", sim.time_s() - protocol.release_time_s());
    } else {
      j.add_null("release_time_s");
    }
  }
  // One meaning: the run ended because the rest criterion held (docs/analysis.md); how still
  // the particles are at the end, whatever ended the run, is final_ke_per_particle_j.
  j.add("at_rest", end.end_reason == EndReason::kAtRest);
  j.add("final_ke_per_particle_j",
        ke.translational_j / static_cast<double>(std::max<std::size_t>(1, sim.particle_count())));
  j.add("dt_s", dt);
  j.add("sim_time_s", sim.time_s());
  j.add("wall_time_s", wall);
  j.add("threads", static_cast<std::int64_t>(end.threads));
  j.add("threads_min", static_cast<std::int64_t>(end.threads_min));
  j.add("thread_changes", end.thread_changes);
  j.add("ranks", static_cast<std::int64_t>(end.ranks));
  j.add("rank_imbalance_max", end.rank_imbalance_max);
  j.add("checkpoints_written", end.checkpoints);
  j.add("checkpoint_write_s", end.checkpoint_write_s);
  j.add("checkpoint_bytes", end.checkpoint_bytes);
  if (end.resumed_from.empty()) j.add_null("resumed_from");
  else j.add("resumed_from", end.resumed_from);
  j.add("sphere_steps_per_s", wall > 0 ? static_cast<double>(n) * static_cast<double>(sim.steps()) / wall : 0.0);
  j.add("kinetic_energy_j", ke.total());
  j.add("translational_kinetic_energy_j", ke.translational_j);
  j.add("rotational_kinetic_energy_j", ke.rotational_j);
  j.add("initial_mass_kg", end.initial_mass_kg);
  j.add("total_mass_kg", sim.total_mass_kg());
  j.add("lost_mass_kg", sim.lost_mass_kg());
  j.add("lost_particles", sim.lost_count());
  if (deposit) {
    if (deposit->runout_m) j.add("runout_m", *deposit->runout_m);
    else j.add_null("runout_m");
    if (deposit->max_runout_m) j.add("max_runout_m", *deposit->max_runout_m);
    else j.add_null("max_runout_m");
    if (deposit->floor_centroid_m) j.add("floor_centroid_m", *deposit->floor_centroid_m);
    else j.add_null("floor_centroid_m");
    j.add("deposit_mass_kg", deposit->deposit_mass_kg);
    j.add("mass_on_slope_kg", deposit->mass_on_slope_kg);
    j.add("mass_on_floor_kg", deposit->mass_on_floor_kg);
    j.add("particles_at_rest", static_cast<std::uint64_t>(deposit->particles_at_rest));
    j.add("particle_size_m", deposit->particle_size_m);
  }
  camera.add_to_summary(j);
  const DeepOverlaps& dov = sim.deep_overlaps();
  j.add("deep_overlap_largest_ratio", dov.largest_ratio);
  if (dov.steps_over_01 > 0) {
    j.add("deep_overlap_time_s", dov.largest_time_s);
    j.add("deep_overlap_where", dov.largest_where);
    j.add("deep_overlap_cause", dov.largest_cause);
  }
  j.add("deep_overlap_steps_over_01", dov.steps_over_01);
  j.add("deep_overlap_steps_over_025", dov.steps_over_025);
  j.add("deep_overlap_contacts_over_01", dov.contacts_over_01);
  j.add("deep_overlap_contacts_over_025", dov.contacts_over_025);
  j.add("touching_contacts", static_cast<std::uint64_t>(sim.touching_contacts()));
  j.add("neighbor_builds", sim.neighbors().builds);
  j.add("rayleigh_time_s", built.timestep.rayleigh_s);
  j.add("hertz_time_s", built.timestep.hertz_s);
  j.add("peak_memory_mib", peak_rss_mib());
  j.add("state_hash", fmt::format("{:016x}", sim.state_hash()));
  write_file_atomic((out / "summary.json").string(), j.str());
  if (dov.steps_over_01 > 0)
    log.line(fmt::format(
        "warning: deep overlaps: the deepest {:.3g} of the smaller radius at t = {:.6g} s (step {}) between {}; "
        "{} steps had one beyond 0.1 ({} contacts in all), {} beyond 0.25 ({}). Hertz theory assumes small "
        "overlaps; the deepest: {}",
        dov.largest_ratio, dov.largest_time_s, dov.largest_step, dov.largest_where, dov.steps_over_01,
        dov.contacts_over_01, dov.steps_over_025, dov.contacts_over_025, dov.largest_cause));
  log.line(fmt::format("{}: {} steps, t = {:.6g} s in {:.2f} s wall ({:.3g} sphere-steps/s), KE {:.4g} J, "
                       "lost {:.4g} kg{}", name(end.end_reason), sim.steps(), sim.time_s(), wall,
                       wall > 0 ? static_cast<double>(n) * static_cast<double>(sim.steps()) / wall : 0.0,
                       ke.total(), sim.lost_mass_kg(),
                       protocol.ended_by_deposit() ? fmt::format(" (the deposit unchanged for {:g} s: run.rest_rule = "
                                                                 "\"deposit\")", sc.run.rest_duration_s)
                                                   : ""));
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
}

}  // namespace talus
