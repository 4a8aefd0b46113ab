#include "run/camera.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>

#include "core/steps.hpp"
#include "io/archive.hpp"
#include "io/atomic_file.hpp"

namespace talus {

std::vector<FieldParticle> field_particles(const Simulation& sim) {
  const Particles& p = sim.particles();
  const Bodies& b = sim.bodies();
  std::vector<FieldParticle> out;
  out.reserve(sim.particle_count());
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.body[k] == kNoBody)
      out.push_back({p.x[k], p.v[k], p.mass[k], (4.0 / 3.0) * std::numbers::pi * p.radius[k] * p.radius[k] * p.radius[k],
                     p.tag[k]});
  for (std::size_t k = 0; k < b.size(); ++k) {
    const std::uint32_t s = b.sphere_index[b.sphere_begin[k]];
    const double rho = sim.materials().material(p.material[s]).density_kgpm3;
    // Clumps and free spheres count tags apart: a clump's identity is put above 2^32.
    out.push_back({b.x[k], b.v[k], b.mass[k], rho > 0.0 ? b.mass[k] / rho : 0.0, (std::uint64_t{1} << 32) | b.tag[k]});
  }
  return out;
}

std::vector<FieldContact> field_contacts(const Simulation& sim, const std::vector<ContactForce>& cs) {
  const Particles& p = sim.particles();
  const Bodies& b = sim.bodies();
  auto centre = [&](std::uint32_t k) { return p.body[k] == kNoBody ? p.x[k] : b.x[p.body[k]]; };
  std::vector<FieldContact> out;
  out.reserve(cs.size());
  for (const ContactForce& c : cs) {
    const Vec3 ci = centre(c.i);
    out.push_back({ci, c.wall ? ci : centre(c.partner), c.point_m, c.normal, c.force_n, c.wall});
  }
  return out;
}

namespace {

constexpr std::uint64_t kNever = ~std::uint64_t{0};

// The largest particle's size: a clump's bounding diameter about its centre of mass.
double largest_size_m(const Simulation& sim) {
  const Particles& p = sim.particles();
  const Bodies& b = sim.bodies();
  double d = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.body[k] == kNoBody) d = std::max(d, 2.0 * p.radius[k]);
  for (std::size_t k = 0; k < b.size(); ++k) {
    double r = 0.0;
    for (std::uint32_t q = b.sphere_begin[k]; q < b.sphere_begin[k + 1]; ++q) {
      const std::uint32_t s = b.sphere_index[q];
      r = std::max(r, norm(p.x[s] - b.x[k]) + p.radius[s]);
    }
    d = std::max(d, 2.0 * r);
  }
  return d;
}

std::string g6(double v) { return fmt::format("{:.6g}", v); }

// The slab through a side wall that the camera films (camera.wall_y_min, camera.depth_m, one
// rock's size by default): y from, y to.
std::pair<double, double> wall_slab(const Scenario::Camera& cfg, double width_m, double size_m) {
  const double depth = std::min(cfg.depth_m.value_or(size_m), width_m);
  if (cfg.wall_y_min) return {-0.5 * width_m, -0.5 * width_m + depth};
  return {0.5 * width_m - depth, 0.5 * width_m};
}

}  // namespace

Camera::Camera(const Scenario& sc, std::filesystem::path out)
    : enabled_(sc.camera.enabled && sc.flume.has_value()), flume_(sc.flume.has_value()), cfg_(sc.camera),
      dt_s_(sc.dt_s), out_(std::move(out)) {
  if (sc.flume) {
    slope_angle_deg_ = sc.flume->slope_angle_deg;
    width_m_ = sc.flume->width_m;
    grid_.slope_angle_deg = whole_.slope_angle_deg = slope_angle_deg_;
    grid_.s_min_m = whole_.s_min_m = -sc.flume->slope_length_m;
    grid_.s_max_m = whole_.s_max_m = sc.flume->floor_length_m;
    grid_.cell_m = whole_.cell_m = cfg_.cell_m;
    whole_.b_max_m = cfg_.h_max_m.value_or(sc.flume->side_wall_height_m);
    whole_.y_min_m = -0.5 * width_m_, whole_.y_max_m = 0.5 * width_m_;
  }
  period_steps_ = steps_of(1.0 / cfg_.fps, dt_s_);
}

void Camera::on_release(const Simulation& sim, double release_time_s) {
  if (!flume_) return;
  release_s_ = release_time_s;
  at_release_ = field_particles(sim);
  const double size = largest_size_m(sim);
  // The toe's base: a rock's size along the ground either side of the toe, and centres below
  // half a size above it (a rock lying on the ground; one whose centre is higher lies on others).
  ToeCrossingConfig toe{size, 0.5 * size, cfg_.dead_zone_speed_mps, 2, 0.5};
  // Its view: the slab the camera films through the side wall, whether or not it films.
  std::tie(toe.view_y_min_m, toe.view_y_max_m) = wall_slab(cfg_, width_m_, size);
  toe_.emplace(toe, slope_angle_deg_, at_release_);
  if (!enabled_) {  // frames for the toe only
    period_steps_ = steps_of(1.0 / kToeFps, dt_s_);
    next_step_ = sim.steps() + period_steps_;
    return;
  }
  front_gap_m_ = cfg_.front_gap_m.value_or(2.0 * size);
  if (cfg_.side) {
    grid_.view = FieldGrid::View::kSide;
    grid_.b_min_m = 0.0, grid_.b_max_m = whole_.b_max_m;
    if (cfg_.whole_width) grid_.y_min_m = -0.5 * width_m_, grid_.y_max_m = 0.5 * width_m_;
    else std::tie(grid_.y_min_m, grid_.y_max_m) = wall_slab(cfg_, width_m_, size);
  } else {
    grid_.view = FieldGrid::View::kTop;
    grid_.b_min_m = -0.5 * width_m_, grid_.b_max_m = 0.5 * width_m_;
  }
  dead_.emplace(DeadZoneConfig{cfg_.dead_zone_speed_mps, cfg_.dead_zone_s_min_m, cfg_.dead_zone_s_max_m,
                               cfg_.dead_zone_hold_s, 0.05, 0.01},
                whole_);
  for (const Wall& w : sim.walls()) surfaces_.push_back(w.name);
  for (const MeshWall& m : sim.meshes().meshes) surfaces_.push_back(m.name);
  try {
    open_files();
  } catch (const std::exception& e) {  // the run goes on without its camera, and says so
    error_ = e.what();
    enabled_ = false;
    period_steps_ = steps_of(1.0 / kToeFps, dt_s_);
    next_step_ = sim.steps() + period_steps_;
    return;
  }
  next_step_ = sim.steps() + steps_in(cfg_.start_s, dt_s_);
  if (next_step_ == sim.steps()) capture(sim);
}

void Camera::open_files() {
  const bool side = cfg_.side;
  field_ = std::make_unique<StreamFile>(
      out_ / "camera.csv",
      fmt::format("frame,t_s,i_s,i_{0},s_m,{0}_m,count,mass_kg,v_s_mps,v_{0}_mps,speed_mps,{1},contacts,fn_mean_n,fn_max_n\n",
                  side ? "h" : "y", side ? "solid_fraction" : "solid_thickness_m"));
  std::string fh = "frame,t_s,farthest_s_m,mass_front_s_m,front_speed_mps";
  for (double s : cfg_.stations_s_m) fh += fmt::format(",thickness_m_at_{}", g6(s));
  front_ = std::make_unique<StreamFile>(out_ / "front.csv", fh + "\n");
  if (cfg_.forces) {
    loads_ = std::make_unique<StreamFile>(out_ / "wall_loads.csv",
                                          "frame,t_s,surface,contacts,fx_n,fy_n,fz_n,normal_n,tangential_n\n");
    if (side) sections_ = std::make_unique<StreamFile>(out_ / "sections.csv", "frame,t_s,s_m,thrust_npm\n");
  }
  dead_file_ = std::make_unique<StreamFile>(
      out_ / "dead_zone.csv", "frame,t_s,flowing,mass_kg,area_m2,s_min_m,s_max_m,cells,moving_mass_kg,field_mass_kg\n");
}

void Camera::capture(const Simulation& sim) {
  if (sim.steps() != next_step_) return;
  const double t = sim.time_s() - release_s_;
  if (!enabled_) {  // the toe's frames only
    if (toe_) toe_->add(t, field_particles(sim));
    next_step_ += period_steps_;
    return;
  }
  if (cfg_.end_s && t > *cfg_.end_s + 0.5 * dt_s_) {
    next_step_ = kNever;
    return;
  }
  next_step_ += period_steps_;
  const std::uint64_t frame = frames_++;
  const std::vector<FieldParticle> ps = field_particles(sim);
  if (toe_) toe_->add(t, ps);
  const VelocityField f = bin_velocity_field(ps, grid_);
  ForceField ff;
  std::vector<ContactForce> raw;
  if (cfg_.forces) {
    raw = sim.contact_force_list();
    ff = bin_contact_forces(field_contacts(sim, raw), grid_);
  }
  const std::string head = fmt::format("{},{}", frame, g6(t));
  std::string rows;
  for (int is = 0; is < f.n_s; ++is)
    for (int ib = 0; ib < f.n_h; ++ib) {
      const std::size_t k = static_cast<std::size_t>(is) * static_cast<std::size_t>(f.n_h) + static_cast<std::size_t>(ib);
      const std::uint32_t nc = cfg_.forces ? ff.count[k] : 0;
      if (!f.count[k] && !nc) continue;
      rows += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", head, is, ib,
                          g6(grid_.s_min_m + (is + 0.5) * grid_.cell_m), g6(grid_.b_min_m + (ib + 0.5) * grid_.cell_m),
                          f.count[k], g6(f.mass_kg[k]), g6(f.v_s_mps[k]), g6(f.v_h_mps[k]), g6(f.speed_mps[k]),
                          g6(f.solid_fraction[k]), nc, nc ? g6(ff.fn_mean_n[k]) : "0", nc ? g6(ff.fn_max_n[k]) : "0");
    }
  field_->write(rows);

  const FlowFront fr = measure_front(ps, slope_angle_deg_, front_gap_m_, cfg_.stations_s_m, grid_.cell_m);
  std::string fl = fmt::format("{},{},{},", head, g6(fr.farthest_s_m), g6(fr.mass_front_s_m));
  fl += frame == 0 || t <= last_t_s_ ? "" : g6((fr.mass_front_s_m - last_front_s_) / (t - last_t_s_));
  for (double h : fr.thickness_m) fl += fmt::format(",{:.6g}", h);
  front_->write(fl + "\n");
  last_front_s_ = fr.mass_front_s_m, last_t_s_ = t;

  if (cfg_.forces) {
    // The load on each surface: the particles' forces on it (the opposite of the force on each particle).
    std::vector<Vec3> load(surfaces_.size());
    std::vector<double> normal(surfaces_.size(), 0.0), tangential(surfaces_.size(), 0.0);
    std::vector<std::uint32_t> n(surfaces_.size(), 0);
    for (const ContactForce& c : raw) {
      if (!c.wall || c.partner >= surfaces_.size()) continue;
      load[c.partner] -= c.force_n;
      normal[c.partner] += c.normal_n();  // pressing on the surface: > 0
      tangential[c.partner] += norm(c.tangential_n());
      ++n[c.partner];
    }
    std::string lr;
    for (std::size_t q = 0; q < surfaces_.size(); ++q)
      lr += fmt::format("{},{},{},{},{},{},{},{}\n", head, surfaces_[q], n[q], g6(load[q].x), g6(load[q].y),
                        g6(load[q].z), g6(normal[q]), g6(tangential[q]));
    loads_->write(lr);
    if (sections_) {
      std::string sr;
      for (std::size_t q = 0; q < ff.section_s_m.size(); ++q)
        if (ff.thrust_npm[q] != 0.0) sr += fmt::format("{},{},{}\n", head, g6(ff.section_s_m[q]), g6(ff.thrust_npm[q]));
      sections_->write(sr);
    }
  }

  const DeadZoneFrame d = dead_->add(t, grid_.view == FieldGrid::View::kSide && cfg_.whole_width ? f : bin_velocity_field(ps, whole_));
  dead_file_->write(fmt::format("{},{},{},{},{},{},{},{},{}\n", head, d.flowing ? 1 : 0, g6(d.mass_kg), g6(d.area_m2),
                                g6(d.s_min_m), g6(d.s_max_m), d.cells, g6(d.moving_mass_kg), g6(d.field_mass_kg)));
}

void Camera::finish(const Simulation& sim) {
  if (flume_ && !at_release_.empty()) mode_ = flow_mode(at_release_, field_particles(sim), slope_angle_deg_);
  if (!enabled_ || !field_) return;
  for (auto* f : {field_.get(), front_.get(), loads_.get(), sections_.get(), dead_file_.get()})
    if (f) files_ok_ = f->close() && files_ok_;
  JsonObject j;  // what a reader of camera.csv needs to rebuild the grid
  j.add("view", cfg_.side ? "side" : "top");
  j.add("depth", cfg_.side ? (cfg_.whole_width ? "width" : "wall") : "all");
  j.add("slope_angle_deg", slope_angle_deg_);
  j.add("s_min_m", grid_.s_min_m);
  j.add("s_max_m", grid_.s_max_m);
  j.add(cfg_.side ? "h_min_m" : "y_min_grid_m", grid_.b_min_m);
  j.add(cfg_.side ? "h_max_m" : "y_max_grid_m", grid_.b_max_m);
  j.add("cell_m", grid_.cell_m);
  j.add("n_s", static_cast<std::int64_t>(grid_.n_s()));
  j.add(cfg_.side ? "n_h" : "n_y", static_cast<std::int64_t>(grid_.n_b()));
  if (cfg_.side) {
    j.add("slab_y_min_m", grid_.y_min_m);
    j.add("slab_y_max_m", grid_.y_max_m);
  }
  j.add("fps_requested", cfg_.fps);
  j.add("frame_interval_s", static_cast<double>(period_steps_) * dt_s_);
  j.add("frames", frames_);
  j.add("front_gap_m", front_gap_m_);
  j.add("release_time_s", release_s_);
  write_file_atomic((out_ / "camera.json").string(), j.str());
}

template <class Ar>
void Camera::transfer(Ar& ar) {
  ar(enabled_), ar(grid_), ar(front_gap_m_), ar(next_step_), ar(frames_), ar(release_s_), ar(last_front_s_),
      ar(last_t_s_), ar(at_release_), ar(surfaces_), ar(files_ok_), ar(error_);
  bool tracking = dead_.has_value();
  ar(tracking);
  if constexpr (Ar::kReading)
    if (tracking)
      dead_.emplace(DeadZoneConfig{cfg_.dead_zone_speed_mps, cfg_.dead_zone_s_min_m, cfg_.dead_zone_s_max_m,
                                   cfg_.dead_zone_hold_s, 0.05, 0.01},
                    whole_);
  if (tracking) dead_->transfer(ar);
  bool toe = toe_.has_value();
  ar(toe), ar(period_steps_);
  if constexpr (Ar::kReading)
    if (toe) toe_.emplace(ToeCrossingConfig{}, slope_angle_deg_, std::vector<FieldParticle>{});
  if (toe) toe_->transfer(ar);
  const char* names[] = {"camera.csv", "front.csv", "wall_loads.csv", "sections.csv", "dead_zone.csv"};
  std::unique_ptr<StreamFile>* files[] = {&field_, &front_, &loads_, &sections_, &dead_file_};
  for (std::size_t k = 0; k < 5; ++k) {
    bool open = static_cast<bool>(*files[k]);
    std::uint64_t bytes = open ? (*files[k])->bytes() : 0;
    if constexpr (!Ar::kReading)
      if (open && !(*files[k])->sync()) throw std::runtime_error(std::string("cannot write ") + names[k] + ".tmp");
    ar(open), ar(bytes);
    if constexpr (Ar::kReading)
      if (open) *files[k] = std::make_unique<StreamFile>(out_ / names[k], bytes);
  }
}

void Camera::save(ArchiveOut& ar) { transfer(ar); }
void Camera::load(ArchiveIn& ar) { transfer(ar); }

void Camera::add_to_summary(JsonObject& j) const {
  if (toe_) {
    const ToeCrossingResult r = toe_->result();
    j.add("flow_mode", r.mode);
    const auto ratio = [&](const char* key, const ToeSpeedRatio& q) {
      if (q.ratio()) j.add(key, *q.ratio());
      else j.add_null(key);
    };
    ratio("flow_mode_base_speed_ratio", r.view);
    ratio("flow_mode_base_speed_ratio_whole_width", r.whole);
    j.add("flow_mode_override_share", r.share);
    j.add("flow_mode_crossed_mass_kg", r.crossed_mass_kg);
    if (r.first_crossing_s) j.add("flow_mode_first_crossing_s", *r.first_crossing_s);
    else j.add_null("flow_mode_first_crossing_s");
    if (r.first_stall_s) j.add("flow_mode_toe_stall_s", *r.first_stall_s);
    else j.add_null("flow_mode_toe_stall_s");
  }
  if (mode_) {
    j.add("flow_order", mode_->mode);
    j.add("flow_mode_rank_correlation", mode_->rank_correlation);
    j.add("flow_mode_first_released_final_s_m", mode_->first_final_s_m);
    j.add("flow_mode_last_released_final_s_m", mode_->last_final_s_m);
    j.add("flow_mode_first_released_final_h_m", mode_->first_final_h_m);
    j.add("flow_mode_last_released_final_h_m", mode_->last_final_h_m);
  }
  if (!enabled_) return;
  j.add("camera_frames", frames_);
  if (dead_ && dead_->onset_s()) j.add("dead_zone_onset_s", *dead_->onset_s());
  else j.add_null("dead_zone_onset_s");
  j.add("dead_zone_peak_mass_kg", dead_ ? dead_->peak_mass_kg() : 0.0);
  j.add("dead_zone_final_mass_kg", dead_ ? dead_->final_mass_kg() : 0.0);
}

std::vector<std::string> Camera::log_lines() const {
  std::vector<std::string> l;
  if (!error_.empty()) l.push_back("warning: the camera was switched off at the release: " + error_);
  if (enabled_)
    l.push_back(fmt::format("camera: {} frames every {:.4g} s ({}){}", frames_, static_cast<double>(period_steps_) * dt_s_,
                            cfg_.side ? (cfg_.whole_width ? "side, whole width" : "side, through the wall") : "top",
                            files_ok_ ? "" : "; a camera file could not be written completely (its .tmp is kept)"));
  if (enabled_ && dead_)
    l.push_back(dead_->onset_s() ? fmt::format("dead zone: from t = {:.3g} s after the release, peak {:.3g} kg, {:.3g} kg "
                                               "when the flow stopped", *dead_->onset_s(), dead_->peak_mass_kg(),
                                               dead_->final_mass_kg())
                                 : std::string("dead zone: none formed at the toe"));
  if (toe_) {
    const ToeCrossingResult r = toe_->result();
    const auto ratio = [](const ToeSpeedRatio& q, const char* where) {
      return q.ratio() ? fmt::format("{:.2f} {}", *q.ratio(), where) : fmt::format("no crossing over a base {}", where);
    };
    l.push_back(fmt::format("flow mode: {} (the toe's base moved at a fraction of the speed of the debris crossing it: "
                            "{}, {}; {:.1f} % of the {:.3g} kg crossing the toe crossed over a stalled base; the base "
                            "first stalled {})",
                            r.mode, ratio(r.view, "through the side wall"), ratio(r.whole, "across the whole width"),
                            100.0 * r.share, r.crossed_mass_kg,
                            r.first_stall_s ? fmt::format("at t = {:.3g} s after the release", *r.first_stall_s)
                                            : std::string("never")));
  }
  if (mode_)
    l.push_back(fmt::format("flow order: {} (rank correlation of release and final positions {:.3f}; the first-released "
                            "fifth ends at s = {:.3f} m, the last-released at {:.3f} m)",
                            mode_->mode, mode_->rank_correlation, mode_->first_final_s_m, mode_->last_final_s_m));
  return l;
}

}  // namespace talus
