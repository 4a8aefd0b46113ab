// The paper's rebound test (section 4.3), simulated with each tangential form: one rock (talus'
// default 8-sphere clump, axes 1 : 0.75 : 0.55, the middle class, 2b = 26.7 mm) dropped from
// 500 mm (its lowest point above the plane) onto a flat board, in 20 postures (posture k
// rotated by 18° k about x and then about y, as the paper's), rock-board e = 0.64, μ = 0.325,
// the paper's Table 1 materials, dt = 1e-5 s. Prints, per form, every posture's rebound height
// (the rise of the centre of mass from its height at first touch to its peak after the first
// bounce) and the median, which the paper matched to its experiment (4 mm), and the median
// apparent restitution sqrt(rise / fall) of the centre of mass.
//
//   ./build/bench/drop_rebound
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "contact/registry.hpp"
#include "engine/simulation.hpp"
#include "particles/clump_template.hpp"

using namespace talus;

namespace {

struct Drop {
  double rise_m, fall_m;
};

template <class Law>
Drop drop(const ClumpTemplate& rock, int posture) {
  MaterialTable mt;
  const auto r = mt.add_material({"rock", 5e7, 0.32, 2700});
  const auto board = mt.add_material({"board", 5e7, 0.32, 2700});
  mt.set_pair(r, r, {0.26, 0.466, 0.0});
  mt.set_pair(r, board, {0.64, 0.325, 0.0});
  mt.set_pair(board, board, {0.64, 0.325, 0.0});
  const double a = 18.0 * posture * std::numbers::pi / 180.0;
  const Quat q = normalized(axis_angle({0, 1, 0}, a) * axis_angle({1, 0, 0}, a));
  double lowest = 0.0;
  for (const SphereShape& s : rock.spheres) lowest = std::min(lowest, rotate(q, s.centre_m).z - s.radius_m);
  ClumpPlacement c;
  c.orientation = q;
  c.position_m = {0, 0, 0.5 - lowest};
  c.mass_kg = clump_mass_kg(rock, 1.0, 2700, MassRule::Ellipsoid);
  c.material = r;
  Particles p;
  Bodies b;
  add_clump(rock, c, p, b);
  Wall plane;
  plane.type = WallType::Plane;
  plane.name = "board";
  plane.point = {0, 0, 0};
  plane.normal = {0, 0, 1};
  plane.material = board;
  SimulationConfig cfg;
  cfg.dt_s = 1e-5;
  cfg.gravity_mps2 = {0, 0, -9.81};
  cfg.skin_m = 0.002;
  Simulation sim(cfg, std::move(mt), Law{}, {plane}, std::move(p), std::move(b));
  auto touching = [&] {
    const Particles& ps = sim.particles();
    for (std::size_t k = 0; k < ps.size(); ++k)
      if (ps.x[k].z < ps.radius[k]) return true;
    return false;
  };
  const double z0 = sim.bodies().x[0].z;
  while (!touching() && sim.time_s() < 1.0) sim.step();
  const double z_touch = sim.bodies().x[0].z;
  // The first bounce: the contact ends, the centre rises to its peak (or touches again).
  bool left = false;
  double peak = z_touch;
  for (int s = 0; s < 100000; ++s) {
    sim.step();
    const bool t = touching();
    if (!t) left = true;
    peak = std::max(peak, sim.bodies().x[0].z);
    if (left && (t || sim.bodies().v[0].z <= 0.0)) break;
  }
  return {peak - z_touch, z0 - z_touch};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return 0.5 * (v[(v.size() - 1) / 2] + v[v.size() / 2]);
}

template <class Law>
void measure(const ClumpTemplate& rock) {
  std::vector<double> rise, e;
  std::printf("%-8s rise (mm) by posture:", Law::Tangential::name());
  for (int k = 0; k < 20; ++k) {
    const Drop d = drop<Law>(rock, k);
    rise.push_back(d.rise_m);
    e.push_back(std::sqrt(std::max(d.rise_m, 0.0) / d.fall_m));
    std::printf(" %.1f", 1e3 * d.rise_m);
  }
  std::printf("\n%-8s median rebound %.1f mm, median apparent restitution %.3f (input e 0.64)\n",
              Law::Tangential::name(), 1e3 * median(rise), median(e));
}

}  // namespace

int main() {
  const double b = 0.5 * 0.0267;
  const ClumpTemplate rock = generate_ellipsoid_clump("rock", {b / 0.75, b, b * 0.55 / 0.75}, 8);
  measure<HertzMindlin<TangentialLiggghts>>(rock);
  measure<HertzMindlin<TangentialCoulomb>>(rock);
  return 0;
}
