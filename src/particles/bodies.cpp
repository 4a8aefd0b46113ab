#include "particles/bodies.hpp"

namespace talus {

std::uint32_t Bodies::add(const BodyInit& b) {
  const Quat q0 = normalized(b.orientation);
  const Vec3 inv{1.0 / b.principal_inertia_kgm2.x, 1.0 / b.principal_inertia_kgm2.y,
                 1.0 / b.principal_inertia_kgm2.z};
  const Vec3 w_body = rotation_matrix(q0).transpose_times(b.angular_velocity_radps);
  x.push_back(b.position_m);
  v.push_back(b.velocity_mps);
  q.push_back(q0);
  pi.push_back({w_body.x * b.principal_inertia_kgm2.x, w_body.y * b.principal_inertia_kgm2.y,
                w_body.z * b.principal_inertia_kgm2.z});
  inertia.push_back(b.principal_inertia_kgm2);
  inv_inertia.push_back(inv);
  mass.push_back(b.mass_kg);
  inv_mass.push_back(1.0 / b.mass_kg);
  tag.push_back(next_tag);
  shape.push_back(b.shape);
  return next_tag++;
}

Vec3 Bodies::omega_world(std::size_t b) const {
  const Vec3 wb{pi[b].x * inv_inertia[b].x, pi[b].y * inv_inertia[b].y, pi[b].z * inv_inertia[b].z};
  return rotation_matrix(q[b]) * wb;
}

namespace {
template <class T>
void keep(std::vector<T>& a, const std::vector<char>& remove) {
  std::size_t o = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (!remove[k]) a[o++] = a[k];
  a.resize(o);
}
}  // namespace

namespace {
template <class T>
void reorder(std::vector<T>& a, const std::vector<std::uint32_t>& perm) {
  std::vector<T> t(perm.size());
  for (std::size_t k = 0; k < perm.size(); ++k) t[k] = a[perm[k]];
  a.swap(t);
}
}  // namespace

void Bodies::permute(const std::vector<std::uint32_t>& perm) {
  reorder(x, perm); reorder(v, perm); reorder(q, perm); reorder(pi, perm); reorder(inertia, perm);
  reorder(inv_inertia, perm); reorder(mass, perm); reorder(inv_mass, perm); reorder(tag, perm);
  reorder(shape, perm);
}

std::vector<std::uint32_t> Bodies::remove_flagged(const std::vector<char>& r) {
  std::vector<std::uint32_t> map(size(), kNoBody);
  std::uint32_t o = 0;
  for (std::size_t k = 0; k < size(); ++k)
    if (!r[k]) map[k] = o++;
  keep(x, r); keep(v, r); keep(q, r); keep(pi, r); keep(inertia, r); keep(inv_inertia, r);
  keep(mass, r); keep(inv_mass, r); keep(tag, r); keep(shape, r);
  return map;
}

std::size_t Bodies::memory_bytes() const {
  return (x.capacity() + v.capacity() + pi.capacity() + inertia.capacity() + inv_inertia.capacity()) * sizeof(Vec3) +
         q.capacity() * sizeof(Quat) + (mass.capacity() + inv_mass.capacity()) * sizeof(double) +
         (tag.capacity() + sphere_begin.capacity() + sphere_index.capacity()) * sizeof(std::uint32_t) +
         shape.capacity() * sizeof(std::uint16_t);
}

}  // namespace talus
