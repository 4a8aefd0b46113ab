#pragma once
// A block of touching sphere-sphere contacts in structure-of-arrays form, for a law that
// evaluates many contacts in one vectorisable loop (evaluate_block) instead of one at a time.
// The contact pass uses it for sphere pairs where the CPU runs it vectorised
// (Simulation::contact_forces); bench/law_bench.cpp measures the gain per contact, and
// tests/unit/test_contact_block.cpp checks that it gives the scalar law's results bit for bit,
// so that the block and scalar passes give the same state hashes.
//
// Inputs per contact k: d = x_i − x_j, the radii, R* and m*, v_i − v_j, ω_i, ω_j, the pair's
// constants (law-specific, as Pair members) and the history spring (also an output). Outputs:
// the force on i, the torque on i about its centre (lever arm −a_i n, the rolling part
// included), the torque on j, and the overlap. WallBlock is the same for sphere-wall contacts.
namespace talus {

struct ContactBlock {
  static constexpr int kSize = 64;
  // in
  double dx[kSize], dy[kSize], dz[kSize];
  double ri[kSize], rj[kSize], r_eff[kSize], m_eff[kSize];
  double vx[kSize], vy[kSize], vz[kSize];  // v_i − v_j
  double wix[kSize], wiy[kSize], wiz[kSize], wjx[kSize], wjy[kSize], wjz[kSize];
  // pair constants of HertzMindlin (the only law with a block form so far)
  double e_eff[kSize], g_eff[kSize], damping[kSize], friction[kSize], tdr[kSize];
  // in and out
  double hx[kSize], hy[kSize], hz[kSize];
  // out
  double fx[kSize], fy[kSize], fz[kSize];
  double tix[kSize], tiy[kSize], tiz[kSize], tjx[kSize], tjy[kSize], tjz[kSize];
  double overlap[kSize];
};

/// A block of touching sphere-wall contacts (planes, rectangles, mesh triangles): the wall
/// pass's geometry comes in (unit normal towards the centre, overlap, lever arm from the
/// centre to the contact point, the wall's velocity there), the law's force and the torque
/// on the sphere go out.
struct WallBlock {
  static constexpr int kSize = 64;
  // in
  double nx[kSize], ny[kSize], nz[kSize], overlap[kSize], arm[kSize];
  double ri[kSize], mass[kSize];  // R* and m* of a sphere-wall contact
  double vx[kSize], vy[kSize], vz[kSize], wx[kSize], wy[kSize], wz[kSize];
  double vwx[kSize], vwy[kSize], vwz[kSize];
  double e_eff[kSize], g_eff[kSize], damping[kSize], friction[kSize], tdr[kSize];
  // in and out
  double hx[kSize], hy[kSize], hz[kSize];
  // out
  double fx[kSize], fy[kSize], fz[kSize], tix[kSize], tiy[kSize], tiz[kSize];
};

}  // namespace talus
