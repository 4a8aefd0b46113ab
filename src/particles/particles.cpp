#include "particles/particles.hpp"

#include <omp.h>

#include <numbers>
#include <type_traits>

#include "core/parallel.hpp"

namespace talus {

std::uint32_t Particles::add(const ParticleInit& p) {
  const double r = p.radius_m;
  const double m = p.density_kgpm3 * (4.0 / 3.0) * std::numbers::pi * r * r * r;
  const double inertia_kgm2 = 0.4 * m * r * r;
  x.push_back(p.position_m);
  v.push_back(p.velocity_mps);
  w.push_back(p.angular_velocity_radps);
  f.push_back({});
  t.push_back({});
  x_build.push_back(p.position_m);
  radius.push_back(r);
  mass.push_back(m);
  inv_mass.push_back(1.0 / m);
  inertia.push_back(inertia_kgm2);
  inv_inertia.push_back(p.rotation_locked ? 0.0 : 1.0 / inertia_kgm2);
  material.push_back(p.material);
  tag.push_back(next_tag);
  carry.push_back(0);
  body.push_back(kNoBody);
  offset.push_back({});
  return next_tag++;
}

std::uint32_t Particles::add_clump_sphere(double radius_m, std::uint16_t mat, std::uint32_t b,
                                          const Vec3& offset_m, double body_mass_kg) {
  x.push_back({});
  v.push_back({});
  w.push_back({});
  f.push_back({});
  t.push_back({});
  x_build.push_back({});
  radius.push_back(radius_m);
  mass.push_back(body_mass_kg);
  inv_mass.push_back(0.0);
  inertia.push_back(0.0);
  inv_inertia.push_back(0.0);
  material.push_back(mat);
  tag.push_back(next_tag);
  carry.push_back(0);
  body.push_back(b);
  offset.push_back(offset_m);
  return next_tag++;
}

namespace {
template <class T>
void apply_keep(std::vector<T>& a, const std::vector<char>& remove) {
  std::size_t o = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (!remove[k]) a[o++] = a[k];
  a.resize(o);
}
}  // namespace

std::size_t Particles::memory_bytes() const {
  std::size_t b = 0;
  for (const auto* a : {&x, &v, &w, &f, &t, &x_build, &offset}) b += a->capacity() * sizeof(Vec3);
  for (const auto* a : {&radius, &mass, &inv_mass, &inertia, &inv_inertia}) b += a->capacity() * sizeof(double);
  return b + material.capacity() * sizeof(std::uint16_t) +
         (tag.capacity() + carry.capacity() + body.capacity()) * sizeof(std::uint32_t);
}

void Particles::permute(const std::vector<std::uint32_t>& perm, bool keep_x_build) {
  // One temporary per element type, swapped with each array in turn. A team gathers each
  // array (every element written once, by one thread): this was a serial part of every
  // neighbour build, the second thread idle through it.
  std::vector<Vec3> tv;
  std::vector<double> td;
  std::vector<std::uint16_t> tm;
  std::vector<std::uint32_t> tt;
  auto temporary = [&](auto& a) -> auto& {
    using T = typename std::decay_t<decltype(a)>::value_type;
    if constexpr (std::is_same_v<T, Vec3>) return tv;
    else if constexpr (std::is_same_v<T, double>) return td;
    else if constexpr (std::is_same_v<T, std::uint16_t>) return tm;
    else return tt;
  };
  const std::size_t n = perm.size();
  tv.resize(n), td.resize(n), tm.resize(n), tt.resize(n);  // sized once: a swap leaves one of n
  // Two barriers per array (the gather's, the swap's): each waits for a descheduled thread
  // when other processes load the cores (bench/under_load.sh).
#pragma omp parallel if (n >= kMinParallelItems && !omp_in_parallel())
  for_each_array([&](auto& a) {
    if (!keep_x_build && static_cast<const void*>(&a) == static_cast<const void*>(&x_build)) return;
    auto& tmp = temporary(a);
#pragma omp for schedule(static)
    for (std::size_t k = 0; k < n; ++k) tmp[k] = a[perm[k]];
#pragma omp single
    a.swap(tmp);
  });
}

void Particles::remove_flagged(const std::vector<char>& r) {
  apply_keep(x, r); apply_keep(v, r); apply_keep(w, r); apply_keep(f, r); apply_keep(t, r);
  apply_keep(x_build, r); apply_keep(radius, r); apply_keep(mass, r); apply_keep(inv_mass, r);
  apply_keep(inertia, r); apply_keep(inv_inertia, r); apply_keep(material, r); apply_keep(tag, r);
  apply_keep(carry, r); apply_keep(body, r); apply_keep(offset, r);
}

}  // namespace talus
