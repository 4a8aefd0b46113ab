#include "integrate/body_pass.hpp"

#include <omp.h>

#include <algorithm>

#include "core/lanes.hpp"
#include "integrate/rigid_body.hpp"

namespace talus {

// One sphere's x, y and z as one 4-lane vector (core/lanes.hpp): the same bits as the scalar
// formulas in about half the instructions; this was the body pass's second largest part.
TALUS_LANES4_CLONES
void place_spheres(const Bodies& bd, std::size_t b, Particles& p, const Vec3& lo, const Vec3& hi, double& disp2,
                   bool& left) {
  const Mat3 R = rotation_matrix(bd.q[b]);
  // The columns of R: the scalar row-times-vector sums r_k0 a_x + r_k1 a_y + r_k2 a_z, lane k.
  const Lanes4 c0{R.r0.x, R.r1.x, R.r2.x, 0.0}, c1{R.r0.y, R.r1.y, R.r2.y, 0.0},
      c2{R.r0.z, R.r1.z, R.r2.z, 0.0};
  const Vec3 pi = bd.pi[b], ii = bd.inv_inertia[b];
  const double bx = pi.x * ii.x, by = pi.y * ii.y, bz = pi.z * ii.z;  // ω in the body frame
  const Lanes4 om = (c0 * bx + c1 * by) + c2 * bz;
  const Lanes4 om_yzx{om[1], om[2], om[0], 0.0}, om_zxy{om[2], om[0], om[1], 0.0};
  const Lanes4 X = load3(&bd.x[b].x), V = load3(&bd.v[b].x);
  const Lanes4 lo4{lo.x, lo.y, lo.z, 0.0}, hi4{hi.x, hi.y, hi.z, 0.0};
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  double* __restrict x = &p.x.data()->x;
  double* __restrict v = &p.v.data()->x;
  double* __restrict w = &p.w.data()->x;
  const double* __restrict off = &p.offset.data()->x;
  const double* __restrict xb = &p.x_build.data()->x;
  double d2 = 0.0;  // locals: through the references they would be stored every sphere
  Lanes4i inside{-1, -1, -1, -1};
  for (std::uint32_t q = bd.sphere_begin[b], e = bd.sphere_begin[b + 1]; q < e; ++q) {
    const std::size_t s = 3 * std::size_t{bd.sphere_index[q]};
    const Lanes4 a = load3(off + s);
    const Lanes4 r = (c0 * a[0] + c1 * a[1]) + c2 * a[2];
    const Lanes4 px = X + r;
    store3(x + s, px);
#if defined(__clang__)  // the fuzz build (tools/fuzz.sh): the same lanes, clang's spelling
    const Lanes4 r_zxy = __builtin_shufflevector(r, r, 2, 0, 1, 3);
    const Lanes4 r_yzx = __builtin_shufflevector(r, r, 1, 2, 0, 3);
#else
    const Lanes4 r_zxy = __builtin_shuffle(r, Lanes4i{2, 0, 1, 3});
    const Lanes4 r_yzx = __builtin_shuffle(r, Lanes4i{1, 2, 0, 3});
#endif
    store3(v + s, V + (om_yzx * r_zxy - om_zxy * r_yzx));
    store3(w + s, om);
    const Lanes4 d = px - load3(xb + s);
    const Lanes4 dd = d * d;
    d2 = std::max(d2, (dd[0] + dd[1]) + dd[2]);
    inside &= (px >= lo4) & (px <= hi4);  // NaN compares false: a blown-up sphere is outside
  }
  disp2 = std::max(disp2, d2);
  left = left || !(inside[0] && inside[1] && inside[2]);
}

TALUS_LANES4_CLONES
void sum_body_forces(const Bodies& bd, const Particles& p, const Vec3& g, std::size_t b0, std::size_t b1, Vec3* f_out,
                     Vec3* t_out) {
  const double* __restrict x = &p.x.data()->x;
  const double* __restrict fs = &p.f.data()->x;
  const double* __restrict ts = &p.t.data()->x;
  const Lanes4 g4{g.x, g.y, g.z, 0.0};
  for (std::size_t b = b0; b < b1; ++b) {
    const Lanes4 X = load3(&bd.x[b].x);
    Lanes4 F = g4 * bd.mass[b], T{0.0, 0.0, 0.0, 0.0};
    for (std::uint32_t q = bd.sphere_begin[b], e = bd.sphere_begin[b + 1]; q < e; ++q) {
      const std::size_t s = 3 * std::size_t{bd.sphere_index[q]};
      const Lanes4 f = load3(fs + s), a = load3(x + s) - X;
      F += f;
      // cross(a, f) lane by lane: a_y f_z − a_z f_y, a_z f_x − a_x f_z, a_x f_y − a_y f_x
#if defined(__clang__)
      const Lanes4 a_yzx = __builtin_shufflevector(a, a, 1, 2, 0, 3), a_zxy = __builtin_shufflevector(a, a, 2, 0, 1, 3);
      const Lanes4 f_yzx = __builtin_shufflevector(f, f, 1, 2, 0, 3), f_zxy = __builtin_shufflevector(f, f, 2, 0, 1, 3);
#else
      const Lanes4 a_yzx = __builtin_shuffle(a, Lanes4i{1, 2, 0, 3}), a_zxy = __builtin_shuffle(a, Lanes4i{2, 0, 1, 3});
      const Lanes4 f_yzx = __builtin_shuffle(f, Lanes4i{1, 2, 0, 3}), f_zxy = __builtin_shuffle(f, Lanes4i{2, 0, 1, 3});
#endif
      T += load3(ts + s) + (a_yzx * f_zxy - a_zxy * f_yzx);
    }
    store3(&f_out[b].x, F);
    store3(&t_out[b].x, T);
  }
}

namespace {
// Half kick of one body: v += h F / M, π += h Rᵀ T.
inline void kick_body(Bodies& bd, std::size_t b, const Vec3& F, const Vec3& T, double h) {
  bd.v[b] += F * (h * bd.inv_mass[b]);
  bd.pi[b] += rotation_matrix(bd.q[b]).transpose_times(T) * h;
}
}  // namespace

void body_kick_drift(Bodies& bd, Particles& p, const std::vector<Vec3>& body_f, const std::vector<Vec3>& body_t,
                     const BodyStep& step, bool parallel, double& disp2_out, bool& left_out) {
  const std::size_t nb = bd.size();
  const double dt = step.dt;
  double disp2 = 0.0;
  bool left = false;
  constexpr std::size_t kRun = 64;
  const std::size_t nrun = (nb + kRun - 1) / kRun;
  auto pass = [&] {
#pragma omp for schedule(static)
    for (std::size_t b = 0; b < nb; ++b) {
      kick_body(bd, b, body_f[b], body_t[b], step.half_dt);
      bd.x[b] += bd.v[b] * dt;
    }
    // The free rotations: rotate_free_many on runs of 64 bodies, a few of its vector blocks.
#pragma omp for schedule(static)
    for (std::size_t r = 0; r < nrun; ++r) {
      const std::size_t b = r * kRun;
      rotate_free_many(&bd.q[b], &bd.pi[b], &bd.inv_inertia[b], std::min(kRun, nb - b), dt);
    }
#pragma omp for schedule(static) reduction(max : disp2) reduction(|| : left)
    for (std::size_t b = 0; b < nb; ++b)
      place_spheres(bd, b, p, step.domain_min_m, step.domain_max_m, disp2, left);
  };
  // No region when serial: a team of one still costs a futex wake (engine/forces.cpp); inside
  // another parallel region one is kept, for the orphaned loops to bind to.
  if (parallel || omp_in_parallel()) {
#pragma omp parallel
    pass();
  } else {
    pass();
  }
  disp2_out = std::max(disp2_out, disp2);
  left_out = left_out || left;
}

}  // namespace talus
