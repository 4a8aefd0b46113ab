#pragma once
// Linked-cell neighbour search with a skin (Verlet list). Rebuilt only when some particle has
// moved more than half the skin since the last build; at each build the particles are
// re-sorted by cell so neighbours sit close in memory, and the tangential history of every
// touching contact is carried over to the new lists.
#include <algorithm>
#include <array>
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
  /// The skins and the build count of `o` (a decomposed run's, for the gathered copy).
  void copy_skins_from(const NeighborList& o) { skin_m_ = o.skin_m_, next_skin_m_ = o.next_skin_m_, builds = o.builds; }

  // When to rebuild is decided by the engine from the drift pass (integrate/verlet.hpp):
  // some particle moved more than skin / 2 since the last build.

  /// Whether the contact lists keep a rolling spring per candidate (the rolling model has
  /// one: contact/rolling.hpp); from the next build on.
  void keep_rolling_springs(bool on) { keep_rolling_ = on; }
  bool keeps_rolling_springs() const { return keep_rolling_; }

  /// Remembers the tangential history of touching contacts (HistoryStore, keyed through
  /// Particles::carry); call before particles are removed or reordered, then build().
  void save_history(Particles& p);
  /// Sorts `p` spatially, rebuilds both contact lists and restores the saved history.
  void build(Particles& p, const std::vector<Wall>& walls, const MeshSet& meshes);
  /// Most triangles within reach of one particle (the kernel's fixed-size scratch).
  static constexpr std::size_t kMaxTrianglesPerParticle = kMaxPatchCandidates;

  /// What the cell grid of a build depends on, over every particle that is not a ghost: the
  /// box, the largest radius, the count, whether any are clump spheres, and each axis' spread as
  /// integer moments of the positions quantised over the box. Every part combines across ranks
  /// exactly (min, max, or, integer sums: engine/decomposition.cpp), so that ranks holding
  /// parts of the particles reach the grid one process holding all of them would.
  struct GridInputs {
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    double rmax = 0.0;
    std::uint64_t n = 0;
    std::uint32_t nbody = 0;  ///< bodies (0: free spheres only); across ranks only whether any
    /// Per axis: Σq, Σ(q² >> 32), Σ(q² & 0xffffffff), q the position over the box in 2^-24 of
    /// its longest side (filled by grid_moments once lo and hi are final).
    std::array<std::uint64_t, 9> moments{};
  };
  /// The box, r_max, count and bodies of the particles that are not ghosts.
  static GridInputs grid_extent(const Particles& p);
  /// Adds their moments, given the final box.
  static void grid_moments(const Particles& p, GridInputs& in);

  /// The cell grid of a build: cells at least 2 r_max + skin wide over the particles' box, and
  /// the cell order's axes, slowest first.
  struct CellGrid {
    Vec3 lo, ext;
    double rmax = 0.0, cell = 0.0, inv_cell = 0.0;
    std::array<std::int64_t, 3> dims{};
    std::array<int, 3> axis{2, 1, 0};
    std::uint32_t nbody = 0;  ///< bodies (0: free spheres only)
    std::int64_t dim(int order) const { return dims[static_cast<std::size_t>(axis[static_cast<std::size_t>(order)])]; }
    std::size_t cells() const { return static_cast<std::size_t>(dims[0] * dims[1] * dims[2]); }
    std::int64_t coord(const Vec3& x, int a) const {
      const double o = a == 0 ? lo.x : (a == 1 ? lo.y : lo.z);
      return std::clamp<std::int64_t>(static_cast<std::int64_t>((x[a] - o) * inv_cell), 0, dims[static_cast<std::size_t>(a)] - 1);
    }
    std::uint32_t index(const Vec3& x) const {
      return static_cast<std::uint32_t>((coord(x, axis[0]) * dim(1) + coord(x, axis[1])) * dim(2) + coord(x, axis[2]));
    }
  };
  /// The grid of the next build (its skin) from the inputs over every particle.
  CellGrid grid_for(const GridInputs& in) const;

  /// A rank's build (engine/decomposition.cpp): `p` already in the storage order of the whole
  /// run, its ghosts (kGhostSphere) among the rest, the history saved by the ranks installed in
  /// saved_pairs() and saved_walls() under each particle's current index. Pairs of two ghosts
  /// and ghosts' wall contacts are left out: another rank owns them. `ghost_joins[k]` (one per
  /// particle, or empty) says that ghost k is a sphere of the clump of ghost k − 1: with clumps
  /// the search takes the ghosts of one clump as one unit, as it takes the clump on its rank.
  void build_presorted(Particles& p, const std::vector<Wall>& walls, const MeshSet& meshes, const CellGrid& g,
                       const std::vector<std::uint8_t>& ghost_joins);
  HistoryStore& saved_pairs() { return saved_pairs_; }
  HistoryStore& saved_walls() { return saved_walls_; }

  PairContacts pairs;
  WallContacts wall_contacts;
  std::uint64_t builds = 0;

  /// What must survive a checkpoint (engine/state_io.cpp): the lists, their histories and
  /// skins. The rest is the build's scratch, remade at the next build.
  template <class Ar>
  void transfer(Ar& ar) {
    ar(skin_m_), ar(next_skin_m_), ar(builds);
    ar(pairs.i), ar(pairs.j), ar(pairs.r_eff), ar(pairs.m_eff), ar(pairs.history), ar(pairs.rolling),
        ar(pairs.force), ar(pairs.torque_j), ar(pairs.touching), ar(pairs.i_begin), ar(pairs.j_begin),
        ar(pairs.j_pairs);
    ar(wall_contacts.particle), ar(wall_contacts.wall), ar(wall_contacts.history), ar(wall_contacts.rolling),
        ar(wall_contacts.touching), ar(wall_contacts.begin), ar(wall_contacts.work_begin);
  }

 private:
  CellGrid make_grid(const Particles& p) const;
  void cell_starts_presorted(const Particles& p, const CellGrid& g);
  void sort_by_cell(Particles& p, const CellGrid& g);
  void sphere_pair_candidates(const Particles& p, const CellGrid& g);
  void unit_pair_candidates(const Particles& p, const CellGrid& g);
  void unit_neighbours_in_storage(const CellGrid& g, double umax);
  void unit_neighbours_by_grid(const Particles& p, const CellGrid& g, double umax);
  void finish_pairs(const Particles& p);
  void wall_candidates(const Particles& p, const std::vector<Wall>& walls, const MeshSet& meshes, const CellGrid& g);
  void finish_walls(const Particles& p, std::uint32_t nwall);

  double skin_m_, next_skin_m_;
  HistoryStore saved_pairs_, saved_walls_;
  bool keep_rolling_ = false;
  std::vector<std::uint32_t> cell_of_, cell_start_, perm_;
  // cell_start_ covers cells [cell_base_, cell_base_ + cell_start_.size() - 1): all of them in
  // one process, a rank's window of them in a decomposed run.
  std::int64_t cell_base_ = 0;
  bool ghosts_ = false;  // the particles include ghosts (a decomposed run's build)
  const std::vector<std::uint8_t>* ghost_joins_ = nullptr;  // during build_presorted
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
