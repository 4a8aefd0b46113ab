#include "calibrate/lab_tests.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <omp.h>

#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "core/steps.hpp"
#include "core/rng.hpp"
#include "engine/simulation.hpp"
#include "geometry/mesh.hpp"

namespace talus {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
// The fixed rock's mass: what its contacts' m* sees (m* = m m_f / (m + m_f) → m); it never moves.
constexpr double kFixedMassKg = 1e20;

bool one_sphere(const LabRock& r) {
  return r.shape.spheres.size() == 1 && norm(r.shape.spheres[0].centre_m) == 0.0;
}

// The lowest and highest point of the rock's spheres along the unit vector n, about its centre
// in posture q (along z: dot(x, {0, 0, 1}) is x.z exactly).
std::pair<double, double> extent_along(const LabRock& r, const Quat& q, const Vec3& n) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const SphereShape& s : r.shape.spheres) {
    const double z = dot(rotate(q, s.centre_m * r.scale), n);
    lo = std::min(lo, z - s.radius_m * r.scale);
    hi = std::max(hi, z + s.radius_m * r.scale);
  }
  return {lo, hi};
}
std::pair<double, double> z_extent(const LabRock& r, const Quat& q) { return extent_along(r, q, {0.0, 0.0, 1.0}); }

// Adds the rock at centre x in posture q: a free sphere (spin locked if asked) for a one-sphere
// rock, else a clump. Returns its tag.
std::uint32_t add_rock(const LabSetup& s, const Vec3& x, const Quat& q, Particles& p, Bodies& b) {
  const LabRock& r = s.rock;
  if (one_sphere(r)) {
    const double rad = r.shape.spheres[0].radius_m * r.scale;
    ParticleInit pi;
    pi.position_m = x;
    pi.radius_m = rad;
    pi.material = r.material;
    pi.density_kgpm3 = r.mass_kg / ((4.0 / 3.0) * std::numbers::pi * rad * rad * rad);
    pi.rotation_locked = s.rotation_locked;
    return p.add(pi);
  }
  ClumpPlacement c;
  c.position_m = x;
  c.orientation = q;
  c.scale = r.scale;
  c.mass_kg = r.mass_kg;
  c.material = r.material;
  return add_clump(r.shape, c, p, b);
}

SimulationConfig lab_config(const LabSetup& s, bool inclined = false) {
  SimulationConfig cfg;
  cfg.dt_s = s.dt_s;
  cfg.gravity_mps2 = {0.0, 0.0, -s.gravity_mps2};
  cfg.skin_m = 0.05 * z_extent(s.rock, Quat{}).second;  // a twentieth of the rock: few rebuilds
  cfg.domain_min_m = {-2, -2, -1};
  cfg.domain_max_m = {2, 2, 101};  // the highest drop the measurements allow is 100 m
  if (inclined) cfg.domain_min_m.z = -100, cfg.domain_max_m.x = 100;  // a rock slides on down the board
  return cfg;
}

// Where the rock is now (a free sphere or its clump), by its tag.
struct RockState {
  Vec3 x, v;
  bool touching = false;
  double fastest_mps = 0.0;  ///< the fastest of its spheres
  double lowest_z = 0.0;     ///< the height of its lowest point
};
/// A clump rock's orientation (body to world).
Quat rock_orientation(const Simulation& sim, std::uint32_t tag) {
  const Bodies& b = sim.bodies();
  for (std::size_t k = 0; k < b.size(); ++k)
    if (b.tag[k] == tag) return b.q[k];
  return {};
}
/// A one-sphere rock's spin.
Vec3 sphere_spin(const Simulation& sim, std::uint32_t tag) {
  const Particles& p = sim.particles();
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.body[k] == kNoBody && p.tag[k] == tag) return p.w[k];
  return {};
}

RockState rock_state(const Simulation& sim, bool sphere, std::uint32_t tag) {
  const Particles& p = sim.particles();
  const Bodies& b = sim.bodies();
  const std::vector<std::uint32_t> counts = sim.contact_counts();
  RockState r;
  if (sphere) {
    for (std::size_t k = 0; k < p.size(); ++k)
      if (p.body[k] == kNoBody && p.tag[k] == tag)
        return {p.x[k], p.v[k], counts[k] > 0, norm(p.v[k]) + p.radius[k] * norm(p.w[k]), p.x[k].z - p.radius[k]};
    return r;
  }
  for (std::size_t k = 0; k < b.size(); ++k) {
    if (b.tag[k] != tag) continue;
    r.x = b.x[k], r.v = b.v[k];
    r.lowest_z = std::numeric_limits<double>::infinity();
    for (std::uint32_t q = b.sphere_begin[k]; q < b.sphere_begin[k + 1]; ++q) {
      const std::uint32_t i = b.sphere_index[q];
      r.touching |= counts[i] > 0;
      r.fastest_mps = std::max(r.fastest_mps, norm(p.v[i]));
      r.lowest_z = std::min(r.lowest_z, p.x[i].z - p.radius[i]);
    }
  }
  return r;
}

Wall board_plane(std::uint16_t material, const Vec3& normal) {
  Wall w;
  w.type = WallType::Plane;
  w.name = "board";
  w.point = {0, 0, 0};
  w.normal = normal;
  w.material = material;
  return w;
}

// Trials in parallel, one per thread, each Simulation inside on that thread alone. Plain
// threads, not an OpenMP team: each is then an initial thread of its own, and the engine's
// passes run with no region at all (a region costs a futex wake per pass, engine/forces.cpp).
template <class F>
void for_each_trial(std::size_t n, F&& f) {
  const auto threads = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, omp_get_max_threads())), n);
  if (threads <= 1) {
    for (std::size_t k = 0; k < n; ++k) f(k);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      omp_set_num_threads(1);  // this thread's own regions, if a trial makes any, stay serial
      for (std::size_t k = next++; k < n; k = next++) {
        try {
          f(k);
        } catch (...) {
          const std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
        }
      }
    });
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace

std::vector<Quat> lab_lying_postures(int n) {
  std::vector<Quat> q;
  for (int k = 0; k < n; ++k) {
    const Quat turn = axis_angle({0, 0, 1}, 18.0 * k * kDeg);
    q.push_back(normalized(k % 2 ? turn * axis_angle({1, 0, 0}, std::numbers::pi) : turn));
  }
  return q;
}

std::vector<Quat> lab_postures(int n, bool random, std::uint64_t seed) {
  std::vector<Quat> q;
  Rng rng(seed);
  for (int k = 0; k < n; ++k) {
    if (random) {
      const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
      q.push_back(normalized(uniform_rotation(u1, u2, u3)));
    } else {
      const double a = 18.0 * k * kDeg;
      q.push_back(normalized(axis_angle({0, 1, 0}, a) * axis_angle({1, 0, 0}, a)));
    }
  }
  return q;
}

Vec3 board_normal(double board_angle_deg) {
  const double a = board_angle_deg * kDeg;
  return {std::sin(a), 0.0, std::cos(a)};
}

DropResult drop_once(const LabSetup& s, const Quat& q, double height_m, bool onto_rock, double board_angle_deg,
                     std::vector<DropSample>* trace) {
  Particles p;
  Bodies b;
  const bool sphere = one_sphere(s.rock);
  const Vec3 n = board_normal(board_angle_deg);
  // The board's tilt, turning z onto n (the identity on a level board).
  const Quat tilt = board_angle_deg == 0.0 ? Quat{} : axis_angle({0, 1, 0}, board_angle_deg * kDeg);
  double target_top = 0.0;  // what the rock falls onto: the board, or the fixed rock's top
  double above_x = 0.0;     // where the rock falls, in x (and at y = 0)
  if (onto_rock) {
    // The fixed rock lies flat on the board (shortest axis along its normal), a hair above it,
    // and never moves.
    const double lo = z_extent(s.rock, Quat{}).first;
    LabRock fixed = s.rock;
    fixed.mass_kg = kFixedMassKg;
    ClumpPlacement c;
    c.position_m = n * (-lo + 1e-6);
    c.orientation = tilt;
    c.scale = fixed.scale;
    c.mass_kg = kFixedMassKg;
    c.material = fixed.material;
    add_clump(fixed.shape, c, p, b);
    b.inv_mass.back() = 0.0;
    b.inv_inertia.back() = {0.0, 0.0, 0.0};
    target_top = c.position_m.z + z_extent(fixed, tilt).second;
    above_x = c.position_m.x;
  }
  // The rock first touches when its centre's height plus `lowest` comes down to target_top:
  // onto the rock, its vertical extent; onto the board, its lowest point along the normal over
  // n_z (the vertical fall that brings a sphere onto the plane). Equal on a level board.
  const double lowest = onto_rock ? z_extent(s.rock, q).first : extent_along(s.rock, q, n).first / n.z;
  const std::uint32_t tag = add_rock(s, {above_x, 0, target_top + height_m - lowest}, q, p, b);
  Simulation sim(lab_config(s, board_angle_deg != 0.0), s.materials, s.model, {board_plane(s.board_material, n)},
                 std::move(p), std::move(b));
  const double z0 = rock_state(sim, sphere, tag).x.z;
  // The fall: long enough for the height and twice over. Far above the target (no rotation in
  // free fall, so the lowest point is the centre plus `lowest`), 20 steps at a time; within
  // 2 cm, one at a time, so that the height at first touch is that of its step.
  const double fall_limit_s = 2.0 * std::sqrt(2.0 * (height_m + 0.01) / s.gravity_mps2) + 0.05;
  RockState r = rock_state(sim, sphere, tag);
  auto record = [&] {
    if (trace) trace->push_back({sim.time_s(), r.x, r.lowest_z, r.touching});
  };
  record();
  while (!r.touching && sim.time_s() < fall_limit_s) {
    sim.step(r.x.z + lowest - target_top > 0.02 ? 20 : 1);
    r = rock_state(sim, sphere, tag);
    record();
  }
  DropResult d;
  if (!r.touching) return d;
  const Vec3 x_touch = r.x;
  const double low_touch = r.lowest_z;
  d.fall_m = z0 - x_touch.z;
  double peak = x_touch.z, peak_low = low_touch, peak_n = dot(x_touch, n);
  const double bounce_limit_s = sim.time_s() + 2.0 * std::sqrt(2.0 * height_m / s.gravity_mps2) + 0.1;
  while (sim.time_s() < bounce_limit_s) {
    sim.step(r.touching ? 1 : 5);  // in flight the peak is flat: 5 steps move it by far less than a micrometre
    r = rock_state(sim, sphere, tag);
    record();
    if (!r.touching) d.bounced = true;
    peak = std::max(peak, r.x.z);
    peak_low = std::max(peak_low, r.lowest_z);
    peak_n = std::max(peak_n, dot(r.x, n));
    // In flight the centre's peaks are past once it falls, vertically and along n; a spinning
    // rock's lowest point may still rise, until it is back below its height at first touch.
    if (d.bounced && (r.touching || (r.v.z <= 0.0 && dot(r.v, n) <= 0.0 && r.lowest_z < low_touch))) break;
  }
  if (d.bounced) {
    d.rebound_m = peak - x_touch.z;
    d.lowest_point_rise_m = peak_low - low_touch;
    d.normal_rise_m = peak_n - dot(x_touch, n);
  }
  return d;
}

std::vector<DropResult> drop_all(const LabSetup& s, const std::vector<Quat>& postures, double height_m,
                                 bool onto_rock, double board_angle_deg) {
  std::vector<DropResult> out(postures.size());
  for_each_trial(postures.size(),
                 [&](std::size_t k) { out[k] = drop_once(s, postures[k], height_m, onto_rock, board_angle_deg); });
  return out;
}

TiltResult tilt_once(const LabSetup& s, const Quat& q, const TiltProtocol& tp) {
  Particles p;
  Bodies b;
  const bool sphere = one_sphere(s.rock);
  const double lowest = z_extent(s.rock, q).first;
  const std::uint32_t tag = add_rock(s, {0, 0, -lowest + 1e-5}, q, p, b);
  // The board: a square mesh 10 rock sizes wide, tilting about the y axis through the origin.
  const double half = 10.0 * z_extent(s.rock, Quat{}).second + 0.05;
  MeshWall board;
  board.name = "board";
  board.material = s.board_material;
  append_rectangle(board.mesh, {-half, -half, 0}, {2 * half, 0, 0}, {0, 2 * half, 0}, half / 4);
  board.motion.axis_point_m = {0, 0, 0};
  board.motion.axis_direction = {0, 1, 0};
  const double tilt_s = tp.max_angle_deg / tp.rate_degps;
  board.motion.time_s = {0.0, tilt_s};
  board.motion.angle_rad = {0.0, tp.max_angle_deg * kDeg};
  MeshSet meshes;
  meshes.meshes.push_back(board);
  Simulation sim(lab_config(s), s.materials, s.model, {}, std::move(p), std::move(b), std::move(meshes));
  // Settle with the board held (its schedule's origin at +inf) until the rock has lain still,
  // every sphere slower than 1 mm/s, for 50 ms (a rock put down in any posture first rolls to
  // one it can rest in), or for settle_max_s; then the tilt starts.
  sim.set_schedule_origin(std::numeric_limits<double>::infinity());
  const auto check = steps_of(1e-3, s.dt_s);
  int still = 0;
  while (still < 50 && sim.time_s() < tp.settle_max_s) {
    sim.step(check);
    still = rock_state(sim, sphere, tag).fastest_mps < 1e-3 ? still + 1 : 0;
  }
  sim.set_schedule_origin(sim.time_s());
  auto angle = [&] { return board.motion.angle_at(sim.time_s() - sim.schedule_origin()); };
  auto in_board_frame = [&](const Vec3& x) { return rotate_about(x, {0, 1, 0}, -angle()); };
  const Vec3 start = in_board_frame(rock_state(sim, sphere, tag).x);
  // The rock's turn relative to the board: a clump's orientation against the board's rotation;
  // a single sphere (no orientation kept) by its spin relative to the board's, summed per check.
  const Quat q_start = sphere ? Quat{} : rock_orientation(sim, tag);
  double sphere_turn_rad = 0.0;
  auto turned_deg = [&] {
    if (sphere) return sphere_turn_rad / kDeg;
    const Quat rel = conj(axis_angle({0, 1, 0}, angle())) * rock_orientation(sim, tag) * conj(q_start);
    return 2.0 * std::acos(std::min(1.0, std::fabs(rel.w))) / kDeg;
  };
  const double end_s = sim.time_s() + tilt_s;
  // Sliding under g (sin θ − μ cos θ), which grows in proportion to the time since the onset t0
  // as the board turns, goes as (t − t0)³: from the times it has slid d and 8 d (d =
  // threshold_m, beyond the wobble of a settled clump), t0 = (t8 − 2 t1) / (1 − 2).
  TiltResult t;
  std::optional<double> t1;
  while (sim.time_s() < end_s) {
    sim.step(check);
    if (sphere) sphere_turn_rad += norm(sphere_spin(sim, tag) - Vec3{0, tp.rate_degps * kDeg, 0}) * static_cast<double>(check) * s.dt_s;
    const Vec3 now = in_board_frame(rock_state(sim, sphere, tag).x);
    const double moved = std::hypot(now.x - start.x, now.y - start.y);
    if (!t1 && moved > tp.threshold_m) t1 = sim.time_s();
    if (t1 && moved > 8.0 * tp.threshold_m) {
      const double t0 = std::max(sim.schedule_origin(), std::min(*t1, 2.0 * *t1 - sim.time_s()));
      t.onset_deg = board.motion.angle_at(t0 - sim.schedule_origin()) / kDeg;
      t.turned_deg = turned_deg();
      t.rolled = t.turned_deg > TiltResult::kRolledDeg;
      break;
    }
  }
  return t;
}

std::vector<TiltResult> tilt_all(const LabSetup& s, const std::vector<Quat>& postures, const TiltProtocol& tp) {
  std::vector<TiltResult> out(postures.size());
  for_each_trial(postures.size(), [&](std::size_t k) { out[k] = tilt_once(s, postures[k], tp); });
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return 0.5 * (v[(v.size() - 1) / 2] + v[v.size() / 2]);
}

}  // namespace talus
