// The simulated laboratory tests (calibrate/): a sphere dropped on the board rebounds to
// e² × its fall and the search recovers e from that rebound within 1 %; a rock dropped onto the
// fixed rock bounces off it; the shape fit recovers the axis ratios,
// the density and equal-count mass classes of a synthetic set drawn from known distributions.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>

#include "calibrate/lab_tests.hpp"
#include "calibrate/shape_fit.hpp"
#include "core/error.hpp"

using namespace talus;

namespace {

constexpr double kRho = 2700.0;

LabSetup sphere_setup(double radius_m, double e, double mu) {
  LabSetup s;
  s.rock.shape = make_clump_template("ball", {{{0, 0, 0}, 1.0}});
  s.rock.scale = radius_m;
  s.rock.mass_kg = kRho * 4.0 / 3.0 * std::numbers::pi * radius_m * radius_m * radius_m;
  const auto rock = s.materials.add_material({"rock", 5e7, 0.32, kRho});
  const auto board = s.materials.add_material({"board", 5e7, 0.32, kRho});
  s.materials.set_pair(rock, rock, {e, mu, 0.0});
  s.materials.set_pair(rock, board, {e, mu, 0.0});
  s.materials.set_pair(board, board, {e, mu, 0.0});
  s.materials.finalize();
  s.rock.material = rock;
  s.board_material = board;
  s.model = HertzMindlin<TangentialCoulomb>{};
  s.dt_s = 2e-5;
  return s;
}

LabSetup with_e(LabSetup s, double e) {
  s.materials.set_pair(s.rock.material, s.board_material, {e, 0.3, 0.0});
  s.materials.finalize();
  return s;
}

TEST(LabTests, ASphereReboundsToESquaredItsFallAndTheSearchFindsE) {
  const double h = 0.1, e0 = 0.6;
  const LabSetup s = sphere_setup(0.01, e0, 0.3);
  const DropResult d = drop_once(s, Quat{}, h, false);
  ASSERT_TRUE(d.bounced);
  EXPECT_NEAR(d.fall_m, h, 3e-4 * h);  // first touch within one step (1.4 m/s × 2e-5 s) of the board
  EXPECT_NEAR(std::sqrt(d.rebound_m / d.fall_m), e0, 0.01 * e0);
  // Search from the rebound alone: e = sqrt(h_rebound / h_drop) within 1 %.
  const double target = e0 * e0 * h;
  const SearchResult r = search_increasing(
      [&](double e) { return drop_once(with_e(s, e), Quat{}, h, false).rebound_m; }, 0.05, 1.0, target, 1e-3 * target, 20);
  ASSERT_TRUE(r.x) << r.why_not;
  EXPECT_NEAR(*r.x, std::sqrt(target / h), 0.01 * e0);
  // A target no e reaches says so (a rebound above the drop cannot be met by e ≤ 1).
  const SearchResult no = search_increasing(
      [&](double e) { return drop_once(with_e(s, e), Quat{}, h, false).rebound_m; }, 0.05, 1.0, 1.2 * h, 1e-4, 5);
  EXPECT_FALSE(no.x);
  EXPECT_NE(no.why_not.find("below the target"), std::string::npos) << no.why_not;
}

// The drop onto an inclined board (the paper's slope model): a sphere falling v0 = sqrt(2 g h)
// onto a board at θ meets it with v_n = v0 cos θ and v_t = v0 sin θ; it leaves with e v_n and,
// sliding throughout (μ below 2 tan θ / (7 (1 + e))), v_t − μ (1 + e) v_n, so its centre rises
// (e v_n cos θ − v_t' sin θ)² / 2g vertically and (e v_n)² / (2 g cos θ) along the normal.
// Rigid theory's rolling regime (v_t' = 5/7 v_t) and a frictionless board give 17 % and 19 %
// other rises: the test tells them apart.
TEST(LabTests, ASphereOnAnInclinedBoardLeavesWithImpactTheorysVelocities) {
  const double h = 0.5, e = 0.8, mu = 0.05, theta_deg = 30.0, g = 9.81;
  const double th = theta_deg * std::numbers::pi / 180.0;
  ASSERT_LT(mu, 2.0 * std::tan(th) / (7.0 * (1.0 + e)));  // the sliding regime
  const LabSetup s = sphere_setup(0.01, e, mu);
  const DropResult d = drop_once(s, Quat{}, h, false, theta_deg);
  ASSERT_TRUE(d.bounced);
  EXPECT_NEAR(d.fall_m, h, 3e-4 * h);  // the fall ends at the first touch, on the inclined plane
  const double v0 = std::sqrt(2.0 * g * d.fall_m);
  const double vn = v0 * std::cos(th), vt = v0 * std::sin(th);
  const double vt_after = vt - mu * (1.0 + e) * vn;
  const double vz_after = e * vn * std::cos(th) - vt_after * std::sin(th);
  const double rise = vz_after * vz_after / (2.0 * g);
  // 3 %: the tangential spring builds up before the contact slides, so the compliant contact
  // takes a little less than μ J_n (1.9 % less rise here; the normal part is within 0.3 %).
  EXPECT_NEAR(d.rebound_m, rise, 0.03 * rise);
  EXPECT_LT(d.rebound_m, rise);
  EXPECT_NEAR(d.lowest_point_rise_m, d.rebound_m, 1e-9);  // a sphere's lowest point moves with its centre
  const double normal_rise = (e * vn) * (e * vn) / (2.0 * g * std::cos(th));
  EXPECT_NEAR(d.normal_rise_m, normal_rise, 0.005 * normal_rise);
  // Not the rolling regime's rise, nor a frictionless board's.
  const double vz_rolling = e * vn * std::cos(th) - (5.0 / 7.0) * vt * std::sin(th);
  const double vz_frictionless = e * vn * std::cos(th) - vt * std::sin(th);
  EXPECT_GT(std::fabs(d.rebound_m - vz_rolling * vz_rolling / (2 * g)), 0.1 * rise);
  EXPECT_GT(std::fabs(d.rebound_m - vz_frictionless * vz_frictionless / (2 * g)), 0.1 * rise);
  // On a level board the normal and the vertical are one: the same rise.
  const DropResult level = drop_once(s, Quat{}, h, false, 0.0);
  EXPECT_EQ(level.normal_rise_m, level.rebound_m);
}

// Onto a rock fixed on the inclined board: the fixed rock lies on the board and the dropped one
// falls onto its top. Two spheres, the dropped one straight above the fixed one's centre: a
// head-on impact whatever the board's angle, rebounding e² times the fall.
TEST(LabTests, ASphereDroppedOntoARockOnAnInclinedBoardHitsItsTop) {
  const double h = 0.1, e = 0.6;
  const LabSetup s = sphere_setup(0.01, e, 0.3);
  for (double theta : {0.0, 45.0}) {
    const DropResult d = drop_once(s, Quat{}, h, true, theta);
    ASSERT_TRUE(d.bounced) << theta;
    EXPECT_NEAR(d.fall_m, h, 3e-4 * h) << theta;
    EXPECT_NEAR(std::sqrt(d.rebound_m / d.fall_m), e, 0.01 * e) << theta;
  }
}

// A flat-bottomed rock (four spheres in a square 6 radii wide: it would tip only at 72°) on the
// tilting board: it turns with the board and slides when tan θ = μ. (A sphere with its spin
// locked cannot turn with the board, so it slips from the first degree.)
TEST(LabTests, AFlatBottomedRockSlidesAtTheFrictionAngle) {
  for (double mu : {0.3, 0.6}) {
    LabSetup s = sphere_setup(0.01, 0.5, mu);
    s.rock.shape = make_clump_template("table", {{{-3, -3, 0}, 1.0}, {{3, -3, 0}, 1.0}, {{3, 3, 0}, 1.0}, {{-3, 3, 0}, 1.0}});
    s.rock.mass_kg = 4 * kRho * 4.0 / 3.0 * std::numbers::pi * 1e-6;
    TiltProtocol tp;
    tp.rate_degps = 10.0, tp.max_angle_deg = 45.0, tp.settle_max_s = 0.5, tp.threshold_m = 1e-3;
    const TiltResult t = tilt_once(s, Quat{}, tp);
    ASSERT_TRUE(t.onset_deg) << "mu " << mu;
    // The onset is when it has slid 1 mm: a little after the angle at which it starts, 0.04 s at 10°/s.
    EXPECT_NEAR(*t.onset_deg, std::atan(mu) * 180.0 / std::numbers::pi, 0.5) << "mu " << mu;
    EXPECT_FALSE(t.rolled) << "mu " << mu << " turned " << t.turned_deg << "°";
  }
}

// The angular rock talus ships (shape = "rounded_box", the default ratios and rounding, 27
// spheres), put down lying on the board in the tilt test's postures: it would tip over its long
// edge only beyond tan θ = (0.75 − 0.275) / 0.55 (41°), so at μ = 0.6 it slides, at atan(μ) = 31°.
TEST(LabTests, TheAngularRockSlidesAtTheFrictionAngleInEveryLyingPosture) {
  const double mu = 0.6, size_m = 0.0267;  // the middle class's 2b
  LabSetup s = sphere_setup(1.0, 0.5, mu);
  s.rock.shape = generate_rounded_box_clump("angular", {1.0, 0.75, 0.55}, 0.5, 27);
  s.rock.scale = size_m / 1.5;
  s.rock.mass_kg = clump_mass_kg(s.rock.shape, s.rock.scale, kRho, MassRule::Ellipsoid);
  s.dt_s = 1e-5;
  TiltProtocol tp;
  tp.rate_degps = 10.0, tp.max_angle_deg = 45.0, tp.settle_max_s = 0.5, tp.threshold_m = 1e-3;
  const std::vector<TiltResult> t = tilt_all(s, lab_lying_postures(2), tp);  // one face up, one down
  for (std::size_t k = 0; k < t.size(); ++k) {
    ASSERT_TRUE(t[k].onset_deg) << "posture " << k;
    EXPECT_NEAR(*t[k].onset_deg, std::atan(mu) * 180.0 / std::numbers::pi, 1.0) << "posture " << k;
    EXPECT_FALSE(t[k].rolled) << "posture " << k << " turned " << t[k].turned_deg << "°";
    EXPECT_LT(t[k].turned_deg, 1.0) << "posture " << k;
  }
}

// The other reading of the same test: a free sphere cannot slide on the board, it rolls from
// the first degrees, turning by its travel over its radius (8 mm on 10 mm: 46°).
TEST(LabTests, ASphereOnTheTiltingBoardRollsAndIsSaidToHaveRolled) {
  LabSetup s = sphere_setup(0.01, 0.5, 0.6);
  TiltProtocol tp;
  tp.rate_degps = 10.0, tp.max_angle_deg = 45.0, tp.settle_max_s = 0.5, tp.threshold_m = 1e-3;
  const TiltResult t = tilt_once(s, Quat{}, tp);
  ASSERT_TRUE(t.onset_deg);
  EXPECT_LT(*t.onset_deg, 5.0);
  EXPECT_TRUE(t.rolled);
  EXPECT_NEAR(t.turned_deg, 8e-3 / 0.01 * 180.0 / std::numbers::pi, 10.0);
}

TEST(LabTests, ARockDroppedOntoTheFixedRockBouncesAndTheFixedOneStays) {
  LabSetup s = sphere_setup(0.01, 0.6, 0.3);
  // A two-sphere rock (a clump), so the fixed one is a body held still.
  s.rock.shape = make_clump_template("pair", {{{-0.6, 0, 0}, 1.0}, {{0.6, 0, 0}, 1.0}});
  s.rock.mass_kg = 2 * kRho * 4.0 / 3.0 * std::numbers::pi * 1e-6;
  s.materials.set_pair(s.rock.material, s.rock.material, {0.6, 0.3, 0.0});
  s.materials.finalize();
  const DropResult d = drop_once(s, Quat{}, 0.05, true);
  ASSERT_TRUE(d.bounced);
  EXPECT_NEAR(d.fall_m, 0.05, 0.002);  // its lowest point fell 5 cm onto the fixed rock's top
  EXPECT_GT(d.rebound_m, 0.0);
  EXPECT_LT(d.rebound_m, d.fall_m);  // e < 1 and rotation: less than it fell
}

TEST(LabTests, PosturesAreTheParersStepsOrSeededRandom) {
  const std::vector<Quat> q = lab_postures(20, false, 0);
  ASSERT_EQ(q.size(), 20u);
  EXPECT_NEAR(q[0].w, 1.0, 1e-15);
  EXPECT_NE(q[1].w, 1.0);
  const std::vector<Quat> a = lab_postures(5, true, 7), b = lab_postures(5, true, 7), c = lab_postures(5, true, 8);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(a[k].x, b[k].x);
    EXPECT_NEAR(norm2(a[k]), 1.0, 1e-12);
  }
  EXPECT_NE(a[0].x, c[0].x);
}

// 300 rocks: b/a ~ N(0.75, 0.05), c/a ~ N(0.55, 0.04), a uniform in 20-45 mm, masses from a
// density of 2700 kg/m³ and the ellipsoid's volume.
TEST(ShapeFit, RecoversRatiosDensityAndClasses) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> ba(0.75, 0.05), ca(0.55, 0.04);
  std::uniform_real_distribution<double> a(20.0, 45.0);
  const std::string path = ::testing::TempDir() + "rocks.csv";
  std::ofstream f(path);
  f << "# synthetic\nc,a,b,mass\n";  // columns in any order, axes in any order per rock
  std::vector<double> masses;
  std::vector<std::pair<double, double>> mass_b;  // (mass, intermediate axis) per rock
  for (int k = 0; k < 300; ++k) {
    const double A = a(rng), B = A * ba(rng), C = A * ca(rng);
    const double m_g = kRho * std::numbers::pi / 6.0 * A * B * C * 1e-9 * 1e3;
    masses.push_back(m_g * 1e-3);
    mass_b.push_back({m_g * 1e-3, B * 1e-3});
    f << C << "," << B << "," << A << "," << m_g << "\n";  // a and c swapped: sorted on reading
  }
  f.close();
  const std::vector<RockMeasurement> rocks = read_rocks_csv(path);
  ASSERT_EQ(rocks.size(), 300u);
  const ShapeFit fit = fit_shape(rocks, 5);
  EXPECT_NEAR(fit.b_over_a, 0.75, 0.01);
  EXPECT_NEAR(fit.c_over_a, 0.55, 0.01);
  EXPECT_NEAR(fit.b_over_a_sd, 0.05, 0.01);
  ASSERT_TRUE(fit.density_kgpm3);
  EXPECT_NEAR(*fit.density_kgpm3, kRho, 1e-5 * kRho);
  ASSERT_EQ(fit.class_mass_kg.size(), 5u);
  std::sort(masses.begin(), masses.end());
  std::sort(mass_b.begin(), mass_b.end());
  double total = 0.0, frac = 0.0;
  for (double m : masses) total += m;
  for (int c = 0; c < 5; ++c) {  // equal-count groups of the sorted masses
    double m = 0.0;
    for (int q = 60 * c; q < 60 * (c + 1); ++q) m += masses[static_cast<std::size_t>(q)];
    // The CSV holds 6 significant digits of each mass.
    EXPECT_NEAR(fit.class_mass_kg[static_cast<std::size_t>(c)], m / 60.0, 1e-5 * m / 60.0);
    EXPECT_NEAR(fit.class_fraction[static_cast<std::size_t>(c)], m / total, 1e-5 * m / total);
    frac += fit.class_fraction[static_cast<std::size_t>(c)];
    double b = 0.0;  // the class size: the mean intermediate axis (its length) of the group
    for (int q = 60 * c; q < 60 * (c + 1); ++q) b += mass_b[static_cast<std::size_t>(q)].second;
    EXPECT_NEAR(fit.class_size_m[static_cast<std::size_t>(c)], b / 60.0, 1e-5 * b / 60.0);
    if (c) EXPECT_GT(fit.class_mass_kg[static_cast<std::size_t>(c)], fit.class_mass_kg[static_cast<std::size_t>(c - 1)]);
  }
  EXPECT_NEAR(frac, 1.0, 1e-12);
}

TEST(ShapeFit, BadCsvNamesTheFileLineAndColumn) {
  const std::string path = ::testing::TempDir() + "bad_rocks.csv";
  auto message = [&](const std::string& text) {
    std::ofstream(path) << text;
    try {
      read_rocks_csv(path);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("a,b\n30,20\n").find(path + ":1: no column 'c'"), std::string::npos);
  EXPECT_NE(message("a,b,c\n30,20,15\n31,x,14\n").find(path + ":3: column 'b' = \"x\": must be a positive number (mm)"),
            std::string::npos);
  EXPECT_NE(message("a,b,c,mass\n30,20,15,-2\n").find(path + ":2: column 'mass' = \"-2\""), std::string::npos);
  EXPECT_NE(message("a,b,c\n").find("a header but no rocks"), std::string::npos);
  EXPECT_NE(message("").find("empty"), std::string::npos);
  EXPECT_NE(message("a,b,c\n30,20\n").find(path + ":2: column 'c' = \"\""), std::string::npos);
}

}  // namespace
