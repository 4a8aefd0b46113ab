#pragma once
// The contact (candidate pair) lists, grouped by first particle. The kernel visits each
// particle's own candidates in order and sums its share on the spot; for the second partner it
// leaves the force and that partner's torque in the pair's slot, which the partner then sums in
// a fixed order (CSR below). No two threads write the same memory and the
// sum order never depends on the thread count — the determinism guarantee rests on this.
#include <cstdint>
#include <vector>

#include "contact/contact_law.hpp"
#include "core/parallel.hpp"
#include "core/vec3.hpp"

namespace talus {

template <class... V>
std::size_t capacity_bytes(const V&... v) {
  return (... + (v.capacity() * sizeof(typename V::value_type)));
}

struct PairContacts {
  std::vector<std::uint32_t> i, j;             // particle indices, i < j
  std::vector<double> r_eff, m_eff;            // R*, m* of the pair, fixed between builds
  std::vector<TangentialHistory> history;
  std::vector<Vec3> force;                     // per-step slots: force on i, N
  std::vector<Vec3> torque_j;                  // torque on j about its centre, N·m
  std::vector<std::uint8_t> touching;
  std::vector<std::uint32_t> i_begin;          // pairs with first particle k: [i_begin[k], i_begin[k+1])
  std::vector<std::uint32_t> j_begin, j_pairs; // CSR of pairs whose second particle is k

  std::size_t size() const { return i.size(); }
  std::size_t memory_bytes() const {
    return capacity_bytes(i, j, r_eff, m_eff, history, force, torque_j, touching, i_begin, j_begin,
                          j_pairs);
  }
};

/// Candidates of a particle against walls: an id below the number of primitive walls is a
/// `Wall`; id − n_walls is a mesh triangle (MeshSet). A particle's primitive walls come first,
/// then its triangles, both in increasing id.
struct WallContacts {
  std::vector<std::uint32_t> particle;
  std::vector<std::uint32_t> wall;
  std::vector<TangentialHistory> history;
  std::vector<std::uint8_t> touching;
  std::vector<std::uint32_t> begin;            // candidates of particle k: [begin[k], begin[k+1])
  /// Prefix sums of the kernel work of particles' wall candidates (a triangle counts as
  /// kTriangleWork pair candidates), for balancing threads.
  std::vector<std::uint32_t> work_begin;
  static constexpr std::uint32_t kTriangleWork = 4;

  std::size_t size() const { return particle.size(); }
  std::size_t memory_bytes() const {
    return capacity_bytes(particle, wall, history, touching, begin, work_begin);
  }
};

}  // namespace talus
