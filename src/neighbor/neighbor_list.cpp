#include "neighbor/neighbor_list.hpp"

#include "core/error.hpp"
#include "geometry/sphere_pair.hpp"
#include "geometry/triangle.hpp"
#include "neighbor/bucket_sort.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace talus {
namespace {

// One pass over rows 0..n-1: gen(i, out) appends row i's entries. The rows are cut into
// chunks of consecutive rows (several per thread), each with its own buffer, handed to the
// threads as they come free: rows differ in cost (a dense deposit's against a flying
// front's) and equal blocks of rows left one thread waiting for the other. The chunks are
// concatenated in row order, so `flat` is ordered by row and identical for any thread count
// and whichever thread filled a chunk. begin gets n+1 offsets.
template <class T, class Gen>
void collect_by_row(std::size_t n, std::vector<std::vector<T>>& bufs, std::vector<std::uint32_t>& begin,
                    std::vector<T>& flat, Gen&& gen) {
  begin.assign(n + 1, 0);
  const bool team = n >= kMinParallelItems && omp_get_max_threads() > 1;
  const std::size_t chunks = team ? std::min<std::size_t>(16 * static_cast<std::size_t>(omp_get_max_threads()), n / 64) : 1;
  if (bufs.size() < chunks) bufs.resize(chunks);
#pragma omp parallel for schedule(dynamic, 1) if (team)
  for (std::size_t c = 0; c < chunks; ++c) {
    const std::size_t lo = n * c / chunks, hi = n * (c + 1) / chunks;
    std::vector<T>& out = bufs[c];
    out.clear();
    for (std::size_t i = lo; i < hi; ++i) {
      const std::size_t before = out.size();
      gen(i, out);
      begin[i + 1] = static_cast<std::uint32_t>(out.size() - before);
    }
  }
  for (std::size_t i = 0; i < n; ++i) begin[i + 1] += begin[i];
  flat.resize(begin[n]);
#pragma omp parallel for schedule(static) if (team)
  for (std::size_t c = 0; c < chunks; ++c)
    std::copy(bufs[c].begin(), bufs[c].end(), flat.begin() + begin[n * c / chunks]);
}

// Cell counts per axis for cells at least `cell` wide over `ext`. A sparse cloud spread over a
// large box would need far more cells than items: `cell` is coarsened until there are at most
// 32 per item (the cell array is scanned once per build, so a few tens per item are cheap).
std::array<std::int64_t, 3> grid_dims(const Vec3& ext, double& cell, std::size_t items) {
  auto dims_for = [&](double c) {
    return std::array<std::int64_t, 3>{static_cast<std::int64_t>(ext.x / c) + 1,
                                       static_cast<std::int64_t>(ext.y / c) + 1,
                                       static_cast<std::int64_t>(ext.z / c) + 1};
  };
  auto dims = dims_for(cell);
  while (dims[0] * dims[1] * dims[2] > static_cast<std::int64_t>(32 * items + 4096)) {
    cell *= 1.5;
    dims = dims_for(cell);
  }
  return dims;
}

}  // namespace

void NeighborList::save_history(Particles& p) {
  // Indices change at the re-sort and when particles leave; `carry` takes each particle's
  // current index along. A pair is stored under its lower-tag particle, with the history seen
  // from that particle and the partner's tag, so the sign survives a swap of i and j.
  saved_pairs_.clear();
  saved_walls_.clear();
  for (std::size_t k = 0; k < p.size(); ++k) p.carry[k] = static_cast<std::uint32_t>(k);
  // Rolling springs are saved when the next lists keep them (keep_rolling_); read only where the
  // current lists hold them (not before the first build, nor after the model was switched on).
  const bool pair_roll = pairs.rolling.size() == pairs.size();
  const bool wall_roll = wall_contacts.rolling.size() == wall_contacts.size();
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    if (!pairs.touching[c]) continue;
    const std::uint32_t i = pairs.i[c], j = pairs.j[c];
    const RollingHistory r = pair_roll ? pairs.rolling[c] : RollingHistory{};
    if (p.tag[i] < p.tag[j]) saved_pairs_.add(i, p.tag[j], pairs.history[c], keep_rolling_ ? &r : nullptr);
    else {
      const RollingHistory minus_r = -r;
      saved_pairs_.add(j, p.tag[i], -pairs.history[c], keep_rolling_ ? &minus_r : nullptr);
    }
  }
  for (std::size_t c = 0; c < wall_contacts.size(); ++c)
    if (wall_contacts.touching[c]) {
      const RollingHistory r = wall_roll ? wall_contacts.rolling[c] : RollingHistory{};
      saved_walls_.add(wall_contacts.particle[c], wall_contacts.wall[c], wall_contacts.history[c],
                       keep_rolling_ ? &r : nullptr);
    }
  saved_pairs_.finish(p.size());
  saved_walls_.finish(p.size());
}

// A build, in its steps: the cell grid over the particles (2), the storage order by cell (3),
// the pair candidates (4: a cell search for free spheres, a unit search with clumps), their
// constants and carried history, and the wall and triangle candidates (5).
void NeighborList::build(Particles& p, const std::vector<Wall>& walls, const MeshSet& meshes) {
  ++builds;
  skin_m_ = next_skin_m_;
  ghosts_ = false;
  ghost_joins_ = nullptr;
  const CellGrid grid = make_grid(p);
  sort_by_cell(p, grid);
  if (grid.nbody == 0) sphere_pair_candidates(p, grid);
  else unit_pair_candidates(p, grid);
  finish_pairs(p);
  wall_candidates(p, walls, meshes, grid);
  finish_walls(p, static_cast<std::uint32_t>(walls.size()));
  saved_pairs_.clear();
  saved_walls_.clear();
}

// The cell grid over the particles' bounding box, cells at least one interaction range wide,
// and the cell order's axes, slowest first: z, y, x, except that free spheres put the axis they
// spread most along (variance) first. The threads take contiguous blocks of this
// order, i.e. slabs across its slowest axis, and every pair between two slabs moves data
// between cores at each step (a cache line takes 0.23 µs to cross on the 2-vCPU VMs): slabs
// across the long axis of a flow have the smallest faces. (Clumps keep z, y, x.) The spread
// is compared in integers (positions quantised to 2^-24 of the box's longest side), so that
// the ranks of a decomposed run, each summing its own particles, choose the same axis.
NeighborList::GridInputs NeighborList::grid_extent(const Particles& p) {
  GridInputs in;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.body[k] == kGhostSphere) continue;
    in.lo = cmin(in.lo, p.x[k]);
    in.hi = cmax(in.hi, p.x[k]);
    in.rmax = std::max(in.rmax, p.radius[k]);
    ++in.n;
    if (is_clump_sphere(p.body[k])) in.nbody = std::max(in.nbody, p.body[k] + 1);
  }
  return in;
}

namespace {
double quantum_scale(const NeighborList::GridInputs& in) {
  const Vec3 ext = in.hi - in.lo;
  const double longest = std::max({ext.x, ext.y, ext.z});
  return longest > 0.0 ? 16777216.0 / longest : 0.0;
}
}  // namespace

void NeighborList::grid_moments(const Particles& p, GridInputs& in) {
  const double s = quantum_scale(in);
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.body[k] == kGhostSphere) continue;
    for (int a = 0; a < 3; ++a) {
      const auto q = static_cast<std::uint64_t>(std::clamp((p.x[k][a] - in.lo[a]) * s, 0.0, 16777216.0));
      const std::uint64_t q2 = q * q;
      in.moments[3 * a] += q, in.moments[3 * a + 1] += q2 >> 32, in.moments[3 * a + 2] += q2 & 0xffffffffu;
    }
  }
}

NeighborList::CellGrid NeighborList::grid_for(const GridInputs& in) const {
  CellGrid g;
  g.lo = in.lo;
  Vec3 hi = in.hi;
  if (in.n == 0) g.lo = hi = {};
  g.rmax = in.rmax;
  g.cell = 2.0 * g.rmax + next_skin_m_;
  if (g.cell <= 0.0) g.cell = 1.0;
  g.ext = hi - g.lo;
  g.dims = grid_dims(g.ext, g.cell, in.n);
  g.inv_cell = 1.0 / g.cell;
  g.nbody = in.nbody;
  if (g.nbody == 0 && in.n > 1) {
    // n Σq² − (Σq)², n times the variance in quanta²: exact in 128 bits for n < 2^32.
    __extension__ typedef unsigned __int128 U;
    std::array<U, 3> var{};
    for (int a = 0; a < 3; ++a) {
      const U sum = in.moments[3 * a], sum2 = (U{in.moments[3 * a + 1]} << 32) + in.moments[3 * a + 2];
      var[a] = U{in.n} * sum2 - sum * sum;
    }
    std::stable_sort(g.axis.begin(), g.axis.end(), [&](int a, int b) { return var[a] > var[b]; });
  }
  return g;
}

NeighborList::CellGrid NeighborList::make_grid(const Particles& p) const {
  GridInputs in = grid_extent(p);
  if (in.nbody == 0) grid_moments(p, in);
  return grid_for(in);
}

// Storage order: by cell (a stable counting sort, so deterministic), and the spheres of one
// clump together, in the cell of their mean centre: the body passes (gather, kick, placement)
// then stream through the sphere arrays instead of jumping to eight scattered entries per
// body. Free spheres sort by their own cell.
void NeighborList::sort_by_cell(Particles& p, const CellGrid& g) {
  const std::size_t n = p.size();
  const std::uint32_t nbody = g.nbody;
  cell_of_.resize(n);
  const bool team = n >= kMinParallelItems;
  if (nbody == 0) {
#pragma omp parallel for schedule(static) if (team)
    for (std::size_t k = 0; k < n; ++k) cell_of_[k] = g.index(p.x[k]);
    bucket_sort(cell_of_, g.cells(), cell_start_, perm_);
  } else {
    std::vector<Vec3> sum(nbody);
    std::vector<std::uint32_t> count(nbody, 0), by_body;
    for (std::size_t k = 0; k < n; ++k)
      if (const std::uint32_t b = p.body[k]; b != kNoBody) sum[b] += p.x[k], ++count[b];
    // First by body (free spheres last, in their order), then stably by cell.
    std::vector<std::uint32_t> key(n);
    for (std::size_t k = 0; k < n; ++k) key[k] = p.body[k] == kNoBody ? nbody : p.body[k];
    bucket_sort(key, std::size_t{nbody} + 1, cell_start_, by_body);
#pragma omp parallel for schedule(static) if (team)
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t o = by_body[k], b = p.body[o];
      cell_of_[k] = g.index(b == kNoBody ? p.x[o] : sum[b] * (1.0 / count[b]));
    }
    bucket_sort(cell_of_, g.cells(), cell_start_, perm_);
#pragma omp parallel for schedule(static) if (team)
    for (std::size_t k = 0; k < n; ++k) perm_[k] = by_body[perm_[k]];
  }
  cell_base_ = 0;
  p.permute(perm_, false);  // x_build is set here
#pragma omp parallel for schedule(static) if (team)
  for (std::size_t k = 0; k < n; ++k) p.x_build[k] = p.x[k];
}

// A rank's particles come in the run's storage order, by cell (engine/decomposition.cpp): the
// start of each cell of the window they span, for the free spheres' search.
void NeighborList::cell_starts_presorted(const Particles& p, const CellGrid& g) {
  const std::size_t n = p.size();
  cell_of_.resize(n);
  std::int64_t lo = 0, hi = -1;
  for (std::size_t k = 0; k < n; ++k) {
    cell_of_[k] = g.index(p.x[k]);
    lo = k == 0 ? cell_of_[k] : std::min<std::int64_t>(lo, cell_of_[k]);
    hi = std::max<std::int64_t>(hi, cell_of_[k]);
  }
  cell_base_ = lo;
  cell_start_.assign(static_cast<std::size_t>(hi - lo + 2), 0);
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0 && cell_of_[k] < cell_of_[k - 1])
      throw std::logic_error("a rank's particles are not in the order of their cells");
    ++cell_start_[static_cast<std::size_t>(cell_of_[k] - lo + 1)];
  }
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
}

void NeighborList::build_presorted(Particles& p, const std::vector<Wall>& walls, const MeshSet& meshes,
                                   const CellGrid& grid, const std::vector<std::uint8_t>& ghost_joins) {
  ++builds;
  skin_m_ = next_skin_m_;
  ghosts_ = true;
  if (grid.nbody == 0) {
    cell_starts_presorted(p, grid);
    sphere_pair_candidates(p, grid);
  } else {
    if (!ghost_joins.empty() && ghost_joins.size() != p.size())
      throw std::logic_error("build_presorted: one ghost_joins entry per particle");
    ghost_joins_ = ghost_joins.empty() ? nullptr : &ghost_joins;
    unit_pair_candidates(p, grid);
    ghost_joins_ = nullptr;
  }
  for (std::size_t k = 0; k < p.size(); ++k) p.x_build[k] = p.x[k];
  finish_pairs(p);
  wall_candidates(p, walls, meshes, grid);
  finish_walls(p, static_cast<std::uint32_t>(walls.size()));
  saved_pairs_.clear();
  saved_walls_.clear();
}

// Spheres only: pair candidates j > i within r_i + r_j + skin, each row in increasing j. Cells
// f0..f1 of one grid row (along the fastest axis) are contiguous in the sorted order, so a
// particle scans nine index ranges from i + 1 on, and they come in increasing order because
// the sort key is (slow, mid, fast).
void NeighborList::sphere_pair_candidates(const Particles& p, const CellGrid& g) {
  const std::size_t n = p.size();
  const std::int64_t n_slow = g.dim(0), n_mid = g.dim(1), n_fast = g.dim(2);
  const std::int64_t base = cell_base_, last = static_cast<std::int64_t>(cell_start_.size()) - 1;
  // Cell c's first particle; cells outside the window hold none of them.
  auto start = [&](std::int64_t c) { return cell_start_[static_cast<std::size_t>(std::clamp(c - base, std::int64_t{0}, last))]; };
  const std::uint32_t* body = p.body.data();
  const bool ghosts = ghosts_;
  auto for_candidates = [&](std::size_t i, auto&& emit) {
    const Vec3 xi = p.x[i];
    const double ri = p.radius[i];
    const bool ghost_i = ghosts && body[i] == kGhostSphere;  // then only pairs with a sphere of this rank
    const std::int64_t cs = g.coord(xi, g.axis[0]), cm = g.coord(xi, g.axis[1]), cf = g.coord(xi, g.axis[2]);
    for (std::int64_t a = std::max<std::int64_t>(cs - 1, 0); a <= std::min(cs + 1, n_slow - 1); ++a)
      for (std::int64_t m = std::max<std::int64_t>(cm - 1, 0); m <= std::min(cm + 1, n_mid - 1); ++m) {
        const std::int64_t row = (a * n_mid + m) * n_fast;
        const std::int64_t f0 = std::max<std::int64_t>(cf - 1, 0), f1 = std::min(cf + 1, n_fast - 1);
        std::uint32_t b = start(row + f0), e = start(row + f1 + 1);
        if (b <= i) b = static_cast<std::uint32_t>(i + 1);
        for (std::uint32_t j = b; j < e; ++j) {
          if (ghost_i && body[j] == kGhostSphere) continue;
          const double cut = ri + p.radius[j] + skin_m_;
          if (norm2(p.x[j] - xi) < cut * cut) emit(j);
        }
      }
  };
  collect_by_row(n, pair_bufs_, pairs.i_begin, pairs.j, [&](std::size_t i, std::vector<std::uint32_t>& out) {
    for_candidates(i, [&](std::uint32_t j) { out.push_back(j); });
  });
}

// With clumps the search runs on units, a clump or a free sphere, each a contiguous range of
// spheres now, with a bounding sphere: first unit pairs within R_A + R_B + skin (eight times
// fewer items than spheres), then sphere pairs only between the spheres of neighbouring units.
// Two spheres within r_i + r_j + skin always have their units within R_A + R_B + skin
// (triangle inequality), so nothing is missed; spheres of one clump are one unit and never
// pair. Units B > A only: a sphere of A owns pairs with higher indices.
void NeighborList::unit_pair_candidates(const Particles& p, const CellGrid& g) {
  const std::size_t n = p.size();
  unit_begin_.clear();
  unit_of_.resize(n);
  const std::uint8_t* joins = ghost_joins_ ? ghost_joins_->data() : nullptr;
  for (std::size_t k = 0; k < n; ++k) {
    const bool same_clump = k > 0 && ((is_clump_sphere(p.body[k]) && p.body[k] == p.body[k - 1]) || (joins && joins[k]));
    if (!same_clump) unit_begin_.push_back(static_cast<std::uint32_t>(k));
    unit_of_[k] = static_cast<std::uint32_t>(unit_begin_.size() - 1);
  }
  const std::size_t nu = unit_begin_.size();
  unit_begin_.push_back(static_cast<std::uint32_t>(n));
  unit_bound_.resize(nu);
  double umax = 0.0;
#pragma omp parallel for schedule(static) reduction(max : umax) if (nu >= kMinParallelItems)
  for (std::size_t u = 0; u < nu; ++u) {
    Vec3 c{};
    for (std::uint32_t k = unit_begin_[u]; k < unit_begin_[u + 1]; ++k) c += p.x[k];
    c *= 1.0 / static_cast<double>(unit_begin_[u + 1] - unit_begin_[u]);
    double r = 0.0;
    for (std::uint32_t k = unit_begin_[u]; k < unit_begin_[u + 1]; ++k)
      r = std::max(r, norm(p.x[k] - c) + p.radius[k]);
    unit_bound_[u] = {c, r * (1.0 + 1e-12)};  // round-off in the distances must not lose a pair
    umax = std::max(umax, unit_bound_[u].r);
  }
  // A ghost unit (a free sphere, or the ghosts of one clump) never pairs with another here:
  // another rank owns those pairs.
  if (ghosts_) unit_neighbours_by_grid(p, g, umax);
  else unit_neighbours_in_storage(g, umax);
  // Units in increasing order and each a contiguous range: the row comes out in increasing j.
  collect_by_row(n, pair_bufs_, pairs.i_begin, pairs.j, [&](std::size_t i, std::vector<std::uint32_t>& out) {
    thread_local std::vector<std::uint32_t> row(256);  // this row's entries, then appended to out
    std::size_t kept = 0;
    const Vec3 xi = p.x[i];
    const double ri = p.radius[i] + skin_m_;
    const std::uint32_t a = unit_of_[i];
    const bool ghost_i = ghosts_ && p.body[i] == kGhostSphere;  // then only pairs with a sphere of this rank
    for (std::uint32_t q = unit_nb_begin_[a]; q < unit_nb_begin_[a + 1]; ++q) {
      const std::uint32_t u = unit_nb_[q];
      // Sphere i against unit u's bounding sphere first: a sphere j of u within r_i + r_j +
      // skin has u's centre within r_i + skin + R_u (the same inequality as above), so this
      // drops no candidate and the row is the same; it skips u's spheres for a sphere on the
      // far side of its clump. (Listing once per pair of units the spheres of u that can reach
      // unit a at all cost more than it saved: bench/JOURNAL.md.)
      const double cut_u = ri + unit_bound_[u].r;
      if (norm2(unit_bound_[u].c - xi) >= cut_u * cut_u) continue;
      // Branch-free: every sphere of u is written at the row's end and kept (the count moves
      // on) only where it passes; whether a nearby sphere passes is a coin toss a branch
      // predictor loses. (Room for a unit's spheres first: one check per unit.)
      const std::uint32_t jb = unit_begin_[u], je = unit_begin_[u + 1];
      if (kept + (je - jb) > row.size()) {
        out.insert(out.end(), row.begin(), row.begin() + kept);
        kept = 0;
        if (je - jb > row.size()) row.resize(je - jb);
      }
      for (std::uint32_t j = jb; j < je; ++j) {
        const double cut = ri + p.radius[j];
        row[kept] = j;
        kept += static_cast<std::size_t>(norm2(p.x[j] - xi) < cut * cut) &
                static_cast<std::size_t>(!(ghost_i && p.body[j] == kGhostSphere));
      }
    }
    out.insert(out.end(), row.begin(), row.begin() + kept);
  });
}

// Each unit's higher neighbours (B > A within R_A + R_B + skin) in increasing B, from the
// storage order itself: after sort_by_cell the units lie in the sphere grid's cell order (each
// in the cell of its mean centre), so the units of cells f0..f1 of one grid row are one
// contiguous index range, and the rows of a window around A, visited slow axis first, give
// the neighbours already in increasing order (no sort per row, no second grid). The window
// reaches R_A + skin + R_max from A's centre, and a little more: a unit's sorting centre and
// its bounding sphere's centre may differ in the last bits.
void NeighborList::unit_neighbours_in_storage(const CellGrid& g, double umax) {
  const std::size_t nu = unit_bound_.size(), n = unit_of_.size();
  const std::int64_t n_mid = g.dim(1), n_fast = g.dim(2);
  auto unit_at = [&](std::uint32_t s) { return s < n ? unit_of_[s] : static_cast<std::uint32_t>(nu); };
  const double margin = 1e-6 * g.cell;
  collect_by_row(nu, unit_bufs_, unit_nb_begin_, unit_nb_, [&](std::size_t a, std::vector<std::uint32_t>& out) {
    const Vec3 ca = unit_bound_[a].c;
    const double ra = unit_bound_[a].r + skin_m_;
    const double reach = ra + umax + margin;
    const Vec3 lo_x = ca - Vec3{reach, reach, reach}, hi_x = ca + Vec3{reach, reach, reach};
    const std::int64_t s0 = g.coord(lo_x, g.axis[0]), s1 = g.coord(hi_x, g.axis[0]);
    const std::int64_t m0 = g.coord(lo_x, g.axis[1]), m1 = g.coord(hi_x, g.axis[1]);
    const std::int64_t f0 = g.coord(lo_x, g.axis[2]), f1 = g.coord(hi_x, g.axis[2]);
    for (std::int64_t sl = s0; sl <= s1; ++sl)
      for (std::int64_t m = m0; m <= m1; ++m) {
        const std::int64_t row = (sl * n_mid + m) * n_fast;
        std::uint32_t b = unit_at(cell_start_[static_cast<std::size_t>(row + f0)]);
        const std::uint32_t e = unit_at(cell_start_[static_cast<std::size_t>(row + f1 + 1)]);
        if (b <= a) b = static_cast<std::uint32_t>(a + 1);
        for (std::uint32_t u = b; u < e; ++u) {
          const double cut = ra + unit_bound_[u].r;
          if (norm2(unit_bound_[u].c - ca) < cut * cut) out.push_back(u);
        }
      }
  });
}

// The same neighbours from a grid of units (a decomposed run's build, whose ghosts of one clump
// are a unit that need not lie in its clump's cell): cells 2 R_max + skin wide, 27 of them
// around each unit, each row sorted.
void NeighborList::unit_neighbours_by_grid(const Particles& p, const CellGrid& g, double umax) {
  const std::size_t nu = unit_bound_.size();
  const Vec3 lo = g.lo;
  double ucell = 2.0 * umax + skin_m_;
  const auto ud = grid_dims(g.ext, ucell, nu);
  const double inv_ucell = 1.0 / ucell;
  auto ucoord = [&](const Vec3& x, int a) {
    const double o = a == 0 ? lo.x : (a == 1 ? lo.y : lo.z);
    return std::clamp<std::int64_t>(static_cast<std::int64_t>((x[a] - o) * inv_ucell), 0, ud[a] - 1);
  };
  std::vector<std::uint32_t> ukey(nu);
  for (std::size_t u = 0; u < nu; ++u)
    ukey[u] = static_cast<std::uint32_t>((ucoord(unit_bound_[u].c, 2) * ud[1] + ucoord(unit_bound_[u].c, 1)) * ud[0] +
                                         ucoord(unit_bound_[u].c, 0));
  bucket_sort(ukey, static_cast<std::size_t>(ud[0] * ud[1] * ud[2]), unit_cell_start_, unit_list_);
  unit_scan_.resize(nu);
  for (std::size_t k = 0; k < nu; ++k) unit_scan_[k] = unit_bound_[unit_list_[k]];
  const bool ghosts = ghosts_;
  auto ghost_unit = [&](std::size_t u) { return ghosts && p.body[unit_begin_[u]] == kGhostSphere; };
  collect_by_row(nu, unit_bufs_, unit_nb_begin_, unit_nb_, [&](std::size_t a, std::vector<std::uint32_t>& out) {
    const std::size_t first = out.size();
    const bool ghost_a = ghost_unit(a);
    const Vec3 ca = unit_bound_[a].c;
    const double ra = unit_bound_[a].r + skin_m_;
    const std::int64_t cx = ucoord(ca, 0), cy = ucoord(ca, 1), cz = ucoord(ca, 2);
    for (std::int64_t z = std::max<std::int64_t>(cz - 1, 0); z <= std::min(cz + 1, ud[2] - 1); ++z)
      for (std::int64_t y = std::max<std::int64_t>(cy - 1, 0); y <= std::min(cy + 1, ud[1] - 1); ++y) {
        const std::int64_t row = (z * ud[1] + y) * ud[0];
        const std::int64_t x0 = std::max<std::int64_t>(cx - 1, 0), x1 = std::min(cx + 1, ud[0] - 1);
        for (std::uint32_t k = unit_cell_start_[row + x0], e = unit_cell_start_[row + x1 + 1]; k < e; ++k) {
          if (unit_list_[k] <= a || (ghost_a && ghost_unit(unit_list_[k]))) continue;
          const double cut = ra + unit_scan_[k].r;
          if (norm2(unit_scan_[k].c - ca) < cut * cut) out.push_back(unit_list_[k]);
        }
      }
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
  });
}

// Per pair candidate: its first particle, R*, m* (two divisions per touching contact per step
// saved by computing them once per build), and the history carried over from the last lists;
// then the CSR of pairs by second particle, in increasing pair order.
void NeighborList::finish_pairs(const Particles& p) {
  const std::size_t n = p.size();
  const std::vector<std::uint32_t>& ib = pairs.i_begin;
  const std::size_t np = pairs.j.size();
  pairs.i.resize(np);
  pairs.r_eff.resize(np);
  pairs.m_eff.resize(np);
  // History and flags are set in the parallel pass below (a serial fill of these arrays cost
  // more than the pass itself). The force slots are left as they are: the kernel writes a
  // touching pair's slots before the gather reads them, and nothing reads the others.
  pairs.history.resize(np);
  pairs.rolling.resize(keep_rolling_ ? np : 0);
  RollingHistory* const roll = keep_rolling_ ? pairs.rolling.data() : nullptr;
  pairs.force.resize(np);
  pairs.torque_j.resize(np);
  pairs.touching.resize(np);
#pragma omp parallel for schedule(static) if (n >= kMinParallelItems)
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t c = ib[i]; c < ib[i + 1]; ++c) {
      pairs.i[c] = static_cast<std::uint32_t>(i);
      pairs.history[c] = {};
      if (roll) roll[c] = {};
      pairs.touching[c] = 0;
      const std::uint32_t j = pairs.j[c];
      pairs.r_eff[c] = effective_radius(p.radius[i], p.radius[j]);
      pairs.m_eff[c] = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
      if (saved_pairs_.empty()) continue;
      const std::uint32_t ti = p.tag[i], tj = p.tag[j];
      const std::uint32_t k = ti < tj ? saved_pairs_.find(p.carry[i], tj) : saved_pairs_.find(p.carry[j], ti);
      if (k != HistoryStore::kNone) {
        const TangentialHistory& h = saved_pairs_.tangential(k);
        pairs.history[c] = ti < tj ? h : -h;
        if (roll) roll[c] = ti < tj ? saved_pairs_.rolling(k) : -saved_pairs_.rolling(k);
        pairs.touching[c] = 1;
      }
    }
  }
  // CSR of pairs by second particle, in increasing pair order.
  bucket_sort(pairs.j, n, pairs.j_begin, pairs.j_pairs);
}

// Wall candidates: primitive walls are few, so every particle tests every active one. Mesh
// triangles come from TriangleBins: static meshes binned once per run, moving ones at every
// build; a particle tests the triangles of the cell it lies in.
void NeighborList::wall_candidates(const Particles& p, const std::vector<Wall>& walls, const MeshSet& meshes,
                                   const CellGrid& g) {
  const std::size_t n = p.size();
  const double rmax = g.rmax, cell = g.cell;
  const std::size_t ntri = meshes.size();
  if (ntri) {
    const double reach = rmax + skin_m_;
    if (!static_bins_.built() || reach > static_bins_.reach()) {
      std::vector<std::uint32_t> fixed;
      for (std::uint32_t t = 0; t < ntri; ++t)
        if (!meshes.meshes[meshes.mesh_of[t]].motion.moves()) fixed.push_back(t);
      // Half the particles' cells: a sphere tests the triangles binned with its cell, those
      // within reach of any point of it, and a cell no wider than the reach holds about half
      // as many (which triangles pass, and their order, do not depend on the bins' cells).
      static_bins_.build(meshes, fixed, 0.5 * cell, reach);
    }
    std::vector<std::uint32_t> moving;
    for (std::uint32_t t = 0; t < ntri; ++t)
      if (meshes.meshes[meshes.mesh_of[t]].motion.moves() && meshes.meshes[meshes.mesh_of[t]].active) moving.push_back(t);
    moving_bins_.build(meshes, moving, cell, reach);
  }
  const auto nwall = static_cast<std::uint32_t>(walls.size());
  // Half the skin, the most a particle moves between builds, with room for round-off.
  const double flat_reach_factor = 0.5 * (1.0 + 1e-9);
  WallContacts& wc = wall_contacts;
  std::size_t too_many = 0;
  collect_by_row(n, wall_bufs_, wc.begin, wc.wall, [&](std::size_t k, std::vector<std::uint32_t>& out) {
    if (ghosts_ && p.body[k] == kGhostSphere) return;  // its owner's contact
    for (std::size_t w = 0; w < walls.size(); ++w)
      if (walls[w].active && closer_than(walls[w], p.x[k], p.radius[k] + skin_m_))
        out.push_back(static_cast<std::uint32_t>(w));
    if (!ntri) return;
    const Vec3 xk = p.x[k];
    const double cut = p.radius[k] + skin_m_;
    std::size_t here = 0;
    auto test = [&](std::uint32_t t) {
      const MeshWall& mw = meshes.meshes[meshes.mesh_of[t]];
      if (!mw.active) return;
      const TriangleFrame& f = meshes.frame[t];
      if (meshes.flat_interior[t] && !mw.motion.moves()) {
        // Only its face can touch (geometry/mesh_patch.hpp), and the particle moves at most half the
        // skin before the next build: beyond that of the plane or of an edge's line, skip.
        const double reach_s = flat_reach_factor * skin_m_;
        if (std::fabs(f.height(xk)) >= p.radius[k] + reach_s || f.beyond_edges(xk) > reach_s) return;
        out.push_back(nwall + t);
        ++here;
        return;
      }
      TriPoint tp;
      double d2;
      if (closest_point_triangle_within(xk, cut, f, meshes.a[t], meshes.b[t], meshes.c[t], tp, d2)) {
        out.push_back(nwall + t);
        ++here;
      }
    };
    static_bins_.for_cell(xk, test);
    moving_bins_.for_cell(xk, test);
    if (here > kMaxTrianglesPerParticle) {
#pragma omp atomic write
      too_many = here;
    }
  });
  if (too_many)
    throw PhysicsFault(
        "a particle is within reach of more than 64 mesh triangles: the mesh is too fine for the "
        "particle size and skin; coarsen the mesh (flume.mesh_size_m or the STL)");
}

// The thread blocks' work measure of the wall candidates (a triangle counts as kTriangleWork
// pair candidates), each candidate's particle, and the history carried over.
void NeighborList::finish_walls(const Particles& p, std::uint32_t nwall) {
  const std::size_t n = p.size();
  WallContacts& wc = wall_contacts;
  wc.work_begin.assign(n + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    std::uint32_t w = 0;
    for (std::uint32_t c = wc.begin[k]; c < wc.begin[k + 1]; ++c)
      w += wc.wall[c] < nwall ? 1u : WallContacts::kTriangleWork;
    wc.work_begin[k + 1] = wc.work_begin[k] + w;
  }
  const std::size_t nw = wc.wall.size();
  wc.particle.resize(nw);
  wc.history.resize(nw);
  wc.rolling.resize(keep_rolling_ ? nw : 0);
  RollingHistory* const roll = keep_rolling_ ? wc.rolling.data() : nullptr;
  wc.touching.resize(nw);
#pragma omp parallel for schedule(static) if (n >= kMinParallelItems)
  for (std::size_t k = 0; k < n; ++k) {
    for (std::uint32_t c = wc.begin[k]; c < wc.begin[k + 1]; ++c) {
      wc.particle[c] = static_cast<std::uint32_t>(k);
      wc.history[c] = {};
      if (roll) roll[c] = {};
      wc.touching[c] = 0;
      const std::uint32_t e = saved_walls_.find(p.carry[k], wc.wall[c]);
      if (e != HistoryStore::kNone) {
        wc.history[c] = saved_walls_.tangential(e);
        if (roll) roll[c] = saved_walls_.rolling(e);
        wc.touching[c] = 1;
      }
    }
  }
}

}  // namespace talus
