// One drop of the paper's rebound test, traced for the figure of docs/calibration.md, "Reading a
// rebound" (docs/figures/rebound_readings.png, bench/drop_trace/plot.py): talus' default rock
// (8 spheres, axes 1 : 0.75 : 0.55, the middle class, 2b = 26.7 mm, as bench/drop_rebound)
// dropped 500 mm onto the board, level and at 45°, in one of the paper's postures, the paper's
// Table 1 pair (e = 0.64, μ = 0.325), the liggghts form, dt = 1e-5 s. Writes a CSV of the path
// (the centre of mass, the lowest point, the centre along the board's normal) and prints the
// three readings drop_once gives (calibrate/lab_tests.hpp).
//
//   ./build/bench/drop_trace [POSTURE (default 5)] > trace.csv
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "calibrate/lab_tests.hpp"
#include "paper_drop.hpp"

using namespace talus;

int main(int argc, char** argv) {
  const int posture = argc > 1 ? std::atoi(argv[1]) : 5;
  if (posture < 0 || posture >= 20) {
    std::fprintf(stderr, "drop_trace: POSTURE is one of the paper's 20, 0 to 19\n");
    return 2;
  }
  const LabSetup s = bench::paper_drop_setup(bench::paper_drop_rock(), HertzMindlin<TangentialLiggghts>{});
  const Quat q = lab_postures(20, false, 0)[static_cast<std::size_t>(posture)];
  std::printf("board_angle_deg,t_s,x_m,z_m,lowest_z_m,normal_m,touching\n");
  for (double angle : {0.0, 45.0}) {
    std::vector<DropSample> trace;
    const DropResult d = drop_once(s, q, 0.5, false, angle, &trace);
    const Vec3 n = board_normal(angle);
    for (const DropSample& x : trace)
      std::printf("%g,%.6f,%.7f,%.7f,%.7f,%.7f,%d\n", angle, x.t_s, x.x_m.x, x.x_m.z, x.lowest_z_m, dot(x.x_m, n),
                  x.touching ? 1 : 0);
    std::fprintf(stderr, "posture %d at %g°: centre of mass %.2f mm, lowest point %.2f mm, along the normal %.2f mm "
                 "(fall %.1f mm, %s)\n", posture, angle, 1e3 * d.rebound_m, 1e3 * d.lowest_point_rise_m,
                 1e3 * d.normal_rise_m, 1e3 * d.fall_m, d.bounced ? "left the board" : "stayed on it");
  }
  return 0;
}
