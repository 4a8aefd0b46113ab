#pragma once
// The contact (candidate pair) lists. Each candidate owns one slot: the law writes the force
// on the first particle, the contact point and the extra torque into it, then every particle
// sums its own slots in a fixed order (CSR below). No two threads write the same memory and the
// sum order never depends on the thread count — the determinism guarantee rests on this.
#include <cstdint>
#include <vector>

#include "contact/contact_law.hpp"
#include "core/vec3.hpp"

namespace talus {

struct PairContacts {
  std::vector<std::uint32_t> i, j;             // particle indices, i < j
  std::vector<TangentialHistory> history;
  std::vector<Vec3> force, point, torque;      // per-step slots
  std::vector<std::uint8_t> touching;
  std::vector<std::uint32_t> i_begin;          // pairs with first particle k: [i_begin[k], i_begin[k+1])
  std::vector<std::uint32_t> j_begin, j_pairs; // CSR of pairs whose second particle is k

  std::size_t size() const { return i.size(); }
};

struct WallContacts {
  std::vector<std::uint32_t> particle;
  std::vector<std::uint16_t> wall;
  std::vector<TangentialHistory> history;
  std::vector<Vec3> force, point, torque;
  std::vector<std::uint8_t> touching;
  std::vector<std::uint32_t> begin;            // candidates of particle k: [begin[k], begin[k+1])

  std::size_t size() const { return particle.size(); }
};

}  // namespace talus
