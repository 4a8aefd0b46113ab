#pragma once
// Linked-cell neighbour search with a skin (Verlet list). Rebuilt only when some particle has
// moved more than half the skin since the last build; at each build the particles are
// re-sorted by cell so neighbours sit close in memory, and the tangential history of every
// touching contact is carried over to the new lists.
#include <cstdint>
#include <vector>

#include "geometry/mesh.hpp"
#include "geometry/mesh_patch.hpp"
#include "geometry/wall.hpp"
#include "neighbor/contact_list.hpp"
#include "neighbor/history_store.hpp"
#include "neighbor/triangle_bins.hpp"
#include "particles/particles.hpp"

namespace talus {

class NeighborList {
 public:
  explicit NeighborList(double skin_m = 0.0) : skin_m_(skin_m), next_skin_m_(skin_m) {}

  /// The skin the current lists were built with (what the rebuild check must use).
  double skin_m() const { return skin_m_; }
  /// The skin of the next build(). The current lists keep theirs: a larger skin applied to
  /// lists built with a smaller one would let the rebuild check miss pairs.
  void set_next_skin_m(double s) { next_skin_m_ = s; }

  // When to rebuild is decided by the engine from the drift pass (integrate/verlet.hpp):
  // some particle moved more than skin / 2 since the last build.

  /// Remembers the tangential history of touching contacts (HistoryStore, keyed through
  /// Particles::carry); call before particles are removed or reordered, then build().
  void save_history(Particles& p);
  /// Sorts `p` spatially, rebuilds both contact lists and restores the saved history.
  void build(Particles& p, const std::vector<Wall>& walls, const MeshSet& meshes);
  /// Most triangles within reach of one particle (the kernel's fixed-size scratch).
  static constexpr std::size_t kMaxTrianglesPerParticle = kMaxPatchCandidates;

  PairContacts pairs;
  WallContacts wall_contacts;
  std::uint64_t builds = 0;

 private:
  double skin_m_, next_skin_m_;
  HistoryStore saved_pairs_, saved_walls_;
  std::vector<std::uint32_t> cell_of_, cell_start_, perm_;
  // Search units with clumps (a clump or a free sphere): sphere ranges, bounding spheres, their
  // grid and each unit's higher neighbours.
  struct UnitBound {
    Vec3 c;
    double r;
  };
  std::vector<std::uint32_t> unit_begin_, unit_of_, unit_cell_start_, unit_list_, unit_nb_begin_, unit_nb_;
  std::vector<UnitBound> unit_bound_, unit_scan_;  // by unit; the same in grid order
  std::vector<std::vector<std::uint32_t>> unit_bufs_;
  std::vector<std::vector<std::uint32_t>> pair_bufs_;  // per-thread scratch, kept for capacity
  std::vector<std::vector<std::uint32_t>> wall_bufs_;
  TriangleBins static_bins_, moving_bins_;
};

}  // namespace talus
