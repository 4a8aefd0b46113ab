#pragma once
// Small builders so physics tests state their set-up in a few lines.
#include "engine/simulation.hpp"

namespace talus::test {

struct MaterialSpec {
  double E = 5e7, nu = 0.32, rho = 2700;
};

inline MaterialTable one_material(const MaterialSpec& m, double e, double mu, double mu_r = 0.0) {
  MaterialTable t;
  const auto a = t.add_material({"m", m.E, m.nu, m.rho});
  t.set_pair(a, a, {e, mu, mu_r});
  return t;
}

inline Wall plane(Vec3 point, Vec3 normal, std::uint16_t material = 0) {
  Wall w;
  w.type = WallType::Plane;
  w.name = "plane";
  w.point = point;
  w.normal = normalized(normal);
  w.material = material;
  return w;
}

inline ParticleInit sphere(Vec3 x, double r, double rho, Vec3 v = {}, Vec3 w = {}) {
  ParticleInit p;
  p.position_m = x;
  p.radius_m = r;
  p.density_kgpm3 = rho;
  p.velocity_mps = v;
  p.angular_velocity_radps = w;
  return p;
}

inline SimulationConfig config(double dt, Vec3 g = {}) {
  SimulationConfig c;
  c.dt_s = dt;
  c.gravity_mps2 = g;
  c.skin_m = 1e-3;
  return c;
}

}  // namespace talus::test
