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
  std::vector<RollingHistory> rolling;         // a rolling model's springs; empty when it has none
  std::vector<Vec3> force;                     // per-step slots: force on i, N
  std::vector<Vec3> torque_j;                  // torque on j about its centre, N·m
  std::vector<std::uint8_t> touching;
  std::vector<std::uint32_t> i_begin;          // pairs with first particle k: [i_begin[k], i_begin[k+1])
  std::vector<std::uint32_t> j_begin, j_pairs; // CSR of pairs whose second particle is k

  std::size_t size() const { return i.size(); }
  std::size_t memory_bytes() const {
    return capacity_bytes(i, j, r_eff, m_eff, history, rolling, force, torque_j, touching, i_begin, j_begin,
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
  std::vector<RollingHistory> rolling;         // as PairContacts::rolling
  std::vector<std::uint8_t> touching;
  std::vector<std::uint32_t> begin;            // candidates of particle k: [begin[k], begin[k+1])
  /// Prefix sums of the kernel work of particles' wall candidates (a triangle counts as
  /// kTriangleWork pair candidates), for balancing threads.
  std::vector<std::uint32_t> work_begin;
  static constexpr std::uint32_t kTriangleWork = 4;

  std::size_t size() const { return particle.size(); }
  std::size_t memory_bytes() const {
    return capacity_bytes(particle, wall, history, rolling, touching, begin, work_begin);
  }
};

/// What particles get as second partner of their pairs: the force (negated) and torque slots
/// the contact pass left, touching pairs only, added to the sums in f and t in CSR order (a
/// fixed summation order). Only touching slots are read: the flags (one byte per candidate)
/// stay in cache, the 48-byte slots of the ~90 % of candidates that do not touch would not,
/// and skipping a zero changes no sum. One flat loop over the CSR entries of particles
/// [lo, hi), not a loop per particle: a particle's entry count varies at random, and the end
/// of each short loop was a mispredicted branch. Each particle's sequence of additions is the
/// per-particle loop's, so the sums have the same bits.
struct SecondPartnerSlots {
  const std::uint32_t* __restrict begin;
  const std::uint32_t* __restrict pairs;
  const std::uint32_t* __restrict second;  // j of each pair: the particle an entry belongs to
  const std::uint8_t* __restrict touching;
  const Vec3* __restrict force;
  const Vec3* __restrict torque_j;
  explicit SecondPartnerSlots(const PairContacts& pc)
      : begin(pc.j_begin.data()), pairs(pc.j_pairs.data()), second(pc.j.data()), touching(pc.touching.data()),
        force(pc.force.data()), torque_j(pc.torque_j.data()) {}
  void add_range(std::size_t lo, std::size_t hi, Vec3* __restrict f, Vec3* __restrict t) const {
    for (std::uint32_t q = begin[lo], e = begin[hi]; q < e; ++q) {
      const std::uint32_t c = pairs[q];
      if (!touching[c]) continue;
      const std::uint32_t k = second[c];
      f[k] -= force[c];
      t[k] += torque_j[c];
    }
  }
};

/// The work of particles 0..k-1 in the contact pass (owned pair and wall candidates, and one
/// per particle) and in the gather (second-partner entries, one per particle), for thread
/// blocks of equal work (core/thread_blocks.hpp) rather than equal particle count: the owned
/// half-list is much longer in the dense part of the pile.
struct ContactWork {
  const std::uint32_t* ib;
  const std::uint32_t* wall_work;
  ContactWork(const PairContacts& pc, const WallContacts& wc) : ib(pc.i_begin.data()), wall_work(wc.work_begin.data()) {}
  std::uint64_t operator()(std::size_t k) const { return std::uint64_t{ib[k]} + wall_work[k] + k; }
};
struct GatherWork {
  const std::uint32_t* jb;
  explicit GatherWork(const PairContacts& pc) : jb(pc.j_begin.data()) {}
  std::uint64_t operator()(std::size_t k) const { return std::uint64_t{jb[k]} + k; }
};

}  // namespace talus
