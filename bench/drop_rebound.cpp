// The paper's rebound test (section 4.3), simulated with each tangential form: one rock (talus'
// default 8-sphere clump, axes 1 : 0.75 : 0.55, the middle class, 2b = 26.7 mm) dropped from
// 500 mm (its lowest point above the plane) onto a flat board, in 20 postures (posture k
// rotated by 18° k about x and then about y, as the paper's), rock-board e = 0.64, μ = 0.325,
// the paper's Table 1 materials, dt = 1e-5 s. Prints, per form, every posture's rebound height
// (the rise of the centre of mass from its height at first touch to its peak after the first
// bounce: calibrate/lab_tests.hpp, what `talus calibrate rebound` runs) and the median, which
// the paper matched to its experiment (4 mm), and the median apparent restitution
// sqrt(rise / fall) of the centre of mass.
//
//   ./build/bench/drop_rebound
#include <cmath>
#include <cstdio>
#include <vector>

#include "calibrate/lab_tests.hpp"
#include "paper_drop.hpp"

using namespace talus;

namespace {

template <class Law>
void measure(const ClumpTemplate& rock) {
  const LabSetup s = bench::paper_drop_setup(rock, Law{});
  const std::vector<DropResult> d = drop_all(s, lab_postures(20, false, 0), 0.5, false);
  std::vector<double> rise, e;
  std::printf("%-8s rise (mm) by posture:", Law::Tangential::name());
  for (const DropResult& x : d) {
    rise.push_back(x.rebound_m);
    e.push_back(std::sqrt(std::max(x.rebound_m, 0.0) / x.fall_m));
    std::printf(" %.1f", 1e3 * x.rebound_m);
  }
  std::printf("\n%-8s median rebound %.1f mm, median apparent restitution %.3f (input e 0.64)\n",
              Law::Tangential::name(), 1e3 * median(rise), median(e));
}

}  // namespace

int main() {
  const ClumpTemplate rock = bench::paper_drop_rock();
  measure<HertzMindlin<TangentialLiggghts>>(rock);
  measure<HertzMindlin<TangentialCoulomb>>(rock);
  return 0;
}
