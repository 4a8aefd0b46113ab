#pragma once
// Runs a single collision and measures what theory predicts: rebound velocities, contact
// duration, peak force and peak overlap. Gravity is off so the collision is isolated.
#include <cmath>
#include <numbers>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "contact/registry.hpp"
#include "helpers.hpp"

namespace talus::test {

struct ImpactResult {
  double e_normal = 0.0;     // −v_n,after / v_n,before
  double contact_time_s = 0.0;
  double peak_force_n = 0.0;
  double peak_overlap_m = 0.0;
  Vec3 v_after, w_after;     // particle 0
  Vec3 v2_after, w2_after;   // particle 1 (two_sphere_impact)
};

/// A sphere material (0) and a wall material (1), every pair with e and μ.
inline MaterialTable sphere_on_wall(MaterialSpec s, MaterialSpec w, double e, double mu) {
  MaterialTable t;
  const auto a = t.add_material({"sphere", s.E, s.nu, s.rho});
  const auto b = t.add_material({"wall", w.E, w.nu, w.rho});
  t.set_pair(a, a, {e, mu, 0.0});
  t.set_pair(a, b, {e, mu, 0.0});
  t.set_pair(b, b, {e, mu, 0.0});
  return t;
}

/// Hertz-Mindlin with each tangential form: the impact tests run with both.
inline std::vector<ContactModel> hertz_forms() {
  return {HertzMindlin<TangentialLiggghts>{}, HertzMindlin<TangentialCoulomb>{}};
}
inline std::string form_name(const ContactModel& m) {
  return std::visit([](const auto& l) { return std::string(std::decay_t<decltype(l)>::Tangential::name()); }, m);
}

inline double sphere_mass(double r, double rho) { return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

struct HertzTheory {
  double delta_max, f_max, t_c;
};

inline HertzTheory hertz_theory(double e_eff, double r_eff, double m_eff, double v) {
  const double dmax = std::pow(15.0 * m_eff * v * v / (16.0 * e_eff * std::sqrt(r_eff)), 0.4);
  return {dmax, 4.0 / 3.0 * e_eff * std::sqrt(r_eff) * std::pow(dmax, 1.5),
          2.868 * std::pow(m_eff * m_eff / (r_eff * e_eff * e_eff * v), 0.2)};
}

/// Sphere (material 0) hitting the plane z = 0 (material `wall_material`) with velocity v0.
inline ImpactResult sphere_wall_impact(MaterialTable mats, double r, double rho, Vec3 v0,
                                       double dt, std::uint16_t wall_material = 0,
                                       Vec3 w0 = {}, const ContactModel& law = HertzMindlin<>{}) {
  std::vector<Wall> walls{plane({0, 0, 0}, {0, 0, 1}, wall_material)};
  Particles p;
  const double gap = 1e-3 * r;
  auto init = sphere({0, 0, r + gap}, r, rho, v0, w0);
  p.add(init);
  SimulationConfig cfg = config(dt);
  cfg.skin_m = 0.2 * r;
  Simulation sim(cfg, std::move(mats), law, std::move(walls), std::move(p));
  ImpactResult res;
  bool started = false;
  double t0 = 0.0;
  const double vn0 = -v0.z;
  for (int s = 0; s < 10000000; ++s) {
    sim.step();
    const Particles& q = sim.particles();
    const double overlap = r - q.x[0].z;
    if (overlap > 0.0) {
      if (!started) {
        started = true;
        t0 = sim.time_s();
      }
      res.peak_overlap_m = std::max(res.peak_overlap_m, overlap);
      res.peak_force_n = std::max(res.peak_force_n, std::fabs(q.f[0].z));
    } else if (started) {
      res.contact_time_s = sim.time_s() - t0;
      break;
    }
  }
  const Particles& q = sim.particles();
  res.v_after = q.v[0];
  res.w_after = q.w[0];
  res.e_normal = q.v[0].z / vn0;
  return res;
}

/// Two equal spheres approaching head-on along x with ±v.
inline ImpactResult sphere_sphere_impact(MaterialTable mats, double r, double rho, double v,
                                         double dt, const ContactModel& law = HertzMindlin<>{}) {
  Particles p;
  const double gap = 1e-3 * r;
  p.add(sphere({-(r + gap), 0, 0}, r, rho, {v, 0, 0}));
  p.add(sphere({r + gap, 0, 0}, r, rho, {-v, 0, 0}));
  SimulationConfig cfg = config(dt);
  cfg.skin_m = 0.2 * r;
  Simulation sim(cfg, std::move(mats), law, {}, std::move(p));
  ImpactResult res;
  bool started = false;
  double t0 = 0.0;
  auto index_of = [&](std::uint32_t tag) {
    const Particles& q = sim.particles();
    return q.tag[0] == tag ? 0u : 1u;
  };
  for (int s = 0; s < 10000000; ++s) {
    sim.step();
    const Particles& q = sim.particles();
    const auto a = index_of(0), b = index_of(1);
    const double overlap = 2 * r - norm(q.x[b] - q.x[a]);
    if (overlap > 0.0) {
      if (!started) {
        started = true;
        t0 = sim.time_s();
      }
      res.peak_overlap_m = std::max(res.peak_overlap_m, overlap);
      res.peak_force_n = std::max(res.peak_force_n, norm(q.f[a]));
    } else if (started) {
      res.contact_time_s = sim.time_s() - t0;
      break;
    }
  }
  const Particles& q = sim.particles();
  const auto a = index_of(0), b = index_of(1);
  res.e_normal = (q.v[b].x - q.v[a].x) / (2.0 * v);
  res.v_after = q.v[a];
  res.w_after = q.w[a];
  return res;
}

struct SphereState {
  double r;  ///< radius, m
  Vec3 v, w;
};

/// Sphere a (at −x) and sphere b (at +x, touching along x) colliding with their own
/// velocities and spins; the result holds both after the contact ends.
inline ImpactResult two_sphere_impact(MaterialTable mats, double rho, SphereState a, SphereState b, double dt,
                                      const ContactModel& law) {
  Particles p;
  const double gap = 1e-3 * std::min(a.r, b.r);
  p.add(sphere({-(a.r + 0.5 * gap), 0, 0}, a.r, rho, a.v, a.w));
  p.add(sphere({b.r + 0.5 * gap, 0, 0}, b.r, rho, b.v, b.w));
  SimulationConfig cfg = config(dt);
  cfg.skin_m = 0.2 * std::min(a.r, b.r);
  Simulation sim(cfg, std::move(mats), law, {}, std::move(p));
  auto index_of = [&](std::uint32_t tag) { return sim.particles().tag[0] == tag ? 0u : 1u; };
  bool started = false;
  ImpactResult res;
  for (int s = 0; s < 10000000; ++s) {
    sim.step();
    const Particles& q = sim.particles();
    const auto i = index_of(0), j = index_of(1);
    const double overlap = a.r + b.r - norm(q.x[j] - q.x[i]);
    if (overlap > 0.0) started = true;
    else if (started) break;
  }
  const Particles& q = sim.particles();
  const auto i = index_of(0), j = index_of(1);
  res.v_after = q.v[i], res.w_after = q.w[i];
  res.v2_after = q.v[j], res.w2_after = q.w[j];
  res.e_normal = (q.v[j].x - q.v[i].x) / (a.v.x - b.v.x);
  return res;
}

}  // namespace talus::test
