#pragma once
// The restitution a damped normal contact gives, from its dimensionless equation of motion,
// and its inverse: the damping that gives a wanted restitution. A law whose total normal force
// is floored at zero (physics.tangential = "coulomb") separates before the overlap closes, so
// its rebound is livelier than the closed form for the unfloored contact says (e = 0.26 gives
// 0.368 with Hertz); the law then takes its damping from damping_for_restitution so that a
// binary collision still rebounds with the input e (docs/method.md).
namespace talus {

/// The normal force of a law with viscous damping, in units where m* = 1 and the spring's
/// coefficient is 1: F = δ^stiffness_exp + c δ^damping_exp δ̇. Hertz with Tsuji damping is
/// (3/2, 1/4), with c = damping_factor · sqrt(3/2); the linear spring-dashpot (1, 0), c = 2ζ.
/// For both the restitution depends on c alone, not on the impact speed.
struct NormalModel {
  double stiffness_exp;
  double damping_exp;
};
inline constexpr NormalModel kHertzNormal{1.5, 0.25};
inline constexpr NormalModel kLinearNormal{1.0, 0.0};

/// Rebound speed over impact speed of a collision with damping coefficient c ≥ 0, the force
/// floored at zero or not (integrated numerically, relative error below 1e-5).
double normal_restitution(NormalModel model, double c, bool floored);

/// The c ≥ 0 for which normal_restitution(model, c, floored) = e, for 0 < e ≤ 1 (e = 1: 0;
/// e below 1e-6 is solved as 1e-6).
/// Remembered per (model, e, floored): a scenario asks for a few values many times.
double damping_for_restitution(NormalModel model, double e, bool floored);

}  // namespace talus
