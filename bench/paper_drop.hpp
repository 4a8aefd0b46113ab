#pragma once
// The set-up of the paper's rebound test shared by bench/drop_rebound.cpp and
// bench/drop_trace.cpp: talus' default rock (8 spheres, axes 1 : 0.75 : 0.55, the middle class,
// 2b = 26.7 mm), the paper's Table 1 materials and pairs (rock-rock e 0.26, μ 0.466; rock-board
// e 0.64, μ 0.325), dt = 1e-5 s, the law given.
#include "calibrate/lab_tests.hpp"

namespace talus::bench {

inline ClumpTemplate paper_drop_rock() {
  const double b = 0.5 * 0.0267;
  return generate_ellipsoid_clump("rock", {b / 0.75, b, b * 0.55 / 0.75}, 8);
}

inline LabSetup paper_drop_setup(const ClumpTemplate& rock, const ContactModel& model) {
  LabSetup s;
  const auto r = s.materials.add_material({"rock", 5e7, 0.32, 2700});
  const auto board = s.materials.add_material({"board", 5e7, 0.32, 2700});
  s.materials.set_pair(r, r, {0.26, 0.466, 0.0});
  s.materials.set_pair(r, board, {0.64, 0.325, 0.0});
  s.materials.set_pair(board, board, {0.64, 0.325, 0.0});
  s.materials.finalize();
  s.rock = {rock, 1.0, clump_mass_kg(rock, 1.0, 2700, MassRule::Ellipsoid), r};
  s.board_material = board;
  s.model = model;
  s.dt_s = 1e-5;
  return s;
}

}  // namespace talus::bench
