#include "integrate/verlet.hpp"

#include "core/lanes.hpp"

namespace talus {

TALUS_LANES4_CLONES
void kick_drift_spheres(std::size_t k_begin, std::size_t k_end, const std::uint32_t* __restrict body,
                        const double* __restrict mass, const double* __restrict inv_mass,
                        const double* __restrict inv_inertia, Vec3* fo, Vec3* to, Vec3* v, Vec3* w, Vec3* x,
                        const Vec3* xb, const Vec3& g, double h, double dt, const Vec3& lo, const Vec3& hi,
                        double& disp2, bool& left, double& finite_check) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  double* __restrict f3 = &fo->x;
  double* __restrict t3 = &to->x;
  double* __restrict v3 = &v->x;
  double* __restrict w3 = &w->x;
  double* __restrict x3 = &x->x;
  const double* __restrict b3 = &xb->x;
  const Lanes4 G{g.x, g.y, g.z, 0.0}, lo4{lo.x, lo.y, lo.z, 0.0}, hi4{hi.x, hi.y, hi.z, 0.0};
  Lanes4 check{0.0, 0.0, 0.0, 0.0};
  Lanes4i inside{-1, -1, -1, -1};
  double d2 = disp2;
  for (std::size_t k = k_begin; k < k_end; ++k) {
    if (body[k] != kNoBody) continue;
    const std::size_t s = 3 * k;
    Lanes4 F = load3(f3 + s);
    const Lanes4 T = load3(t3 + s);
    check += F + T;
    F = F + G * mass[k];
    store3(f3 + s, F);
    const double hm = h * inv_mass[k], hi_ = h * inv_inertia[k];
    Lanes4 V = load3(v3 + s), W = load3(w3 + s);
    V = V + F * hm;  // the closing half kick
    W = W + T * hi_;
    V = V + F * hm;  // the next step's opening half kick
    W = W + T * hi_;
    const Lanes4 X = load3(x3 + s) + V * dt;
    store3(v3 + s, V);
    store3(w3 + s, W);
    store3(x3 + s, X);
    const Lanes4 d = X - load3(b3 + s);
    const Lanes4 dd = d * d;
    d2 = std::max(d2, (dd[0] + dd[1]) + dd[2]);
    inside &= (X >= lo4) & (X <= hi4);  // NaN compares false: a blown-up sphere is outside
  }
  disp2 = d2;
  left = left || !(inside[0] && inside[1] && inside[2]);
  finite_check += (check[0] + check[1]) + check[2];
}

}  // namespace talus
