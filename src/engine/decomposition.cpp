// One run over many ranks (decomposition.hpp): the split at each neighbour build, the
// particles migrating to the rank of their cell, the ghosts, the ghosts' state every step, and
// the reductions that make one decision out of every rank's. The passes between builds are
// the one-process passes on each rank's arrays; ARCHITECTURE.md, "Ranks".
#include "engine/decomposition.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <numeric>
#include <stdexcept>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "engine/simulation.hpp"
#include "integrate/body_pass.hpp"
#include "io/archive.hpp"
#include "neighbor/bucket_sort.hpp"

namespace talus {

namespace {

// Bytes in, bytes out: trivially copyable values appended and read back in the same order.
template <class T>
void append(std::string& s, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
T read(const std::string& s, std::size_t at) {
  if (at + sizeof(T) > s.size()) throw std::logic_error("a rank's message is shorter than its contents");
  T v;
  std::memcpy(&v, s.data() + at, sizeof v);
  return v;
}
class Pack {
 public:
  template <class T>
  void put(const T& v) { append(s_, v); }
  std::string& bytes() { return s_; }

 private:
  std::string s_;
};

class Unpack {
 public:
  explicit Unpack(const std::string& s, std::size_t at = 0) : s_(s), at_(at) {}
  template <class T>
  T get() {
    const T v = read<T>(s_, at_);
    at_ += sizeof(T);
    return v;
  }
  bool done() const { return at_ >= s_.size(); }

 private:
  const std::string& s_;
  std::size_t at_ = 0;
};

// A sphere as it travels between ranks, followed by its springs (pairs under their lower-tag
// particle, then walls): its state and its place in the storage order.
struct SphereWire {
  Vec3 x, v, w, f, t, offset;
  double radius, mass, inv_mass, inertia, inv_inertia;
  std::uint64_t key;
  std::uint32_t tag;
  std::uint16_t material;
  std::uint16_t clump;  // as a ghost: 0 a free sphere, 1 a clump's first sphere here, 2 a later one
  std::uint32_t pair_springs, wall_springs;
};
struct SpringWire {
  std::uint32_t partner;
  TangentialHistory h;
  RollingHistory r;
};
// A clump, followed by its spheres in storage order.
struct BodyWire {
  Vec3 x, v, pi, inertia, inv_inertia, f, t;
  Quat q;
  double mass, inv_mass;
  std::uint32_t tag;
  std::uint16_t shape, pad;
  std::uint32_t spheres;
};

std::size_t sphere_bytes(const SphereWire& w) { return sizeof(SphereWire) + (w.pair_springs + w.wall_springs) * sizeof(SpringWire); }

std::int64_t slab_of(const NeighborList::CellGrid& g, const Vec3& x, int axis) { return g.coord(x, axis); }

// Each rank's speed since the last build (its share of the work over its busy time, the waits
// in collectives left out), smoothed over builds: one build's interval is a few steps, and a
// step's time is noisy.
void measure_speeds(Decomposition& dd) {
  const int nr = dd.comm.size();
  const double busy = dd.built_at_s < 0.0 ? 0.0 : omp_get_wtime() - dd.built_at_s - dd.wait_s - dd.outside_s;
  const double mine_speed = busy > 1e-4 && dd.assigned_work > 0.0 ? dd.assigned_work / busy : 0.0;
  std::string b(sizeof mine_speed, '\0');
  std::memcpy(b.data(), &mine_speed, sizeof mine_speed);
  const std::vector<std::string> all = dd.comm.allgather(b);
  std::vector<double> speed(static_cast<std::size_t>(nr));
  bool measured = true;
  for (int q = 0; q < nr; ++q) {
    std::memcpy(&speed[static_cast<std::size_t>(q)], all[static_cast<std::size_t>(q)].data(), sizeof(double));
    measured = measured && speed[static_cast<std::size_t>(q)] > 0.0;
  }
  if (measured) {
    if (dd.speed.size() != speed.size()) dd.speed = speed;
    else
      for (std::size_t q = 0; q < speed.size(); ++q) dd.speed[q] = 0.7 * dd.speed[q] + 0.3 * speed[q];
  }
}

// The split: slab boundaries such that each rank's share of the work is its share of the ranks'
// measured speeds (equal shares before any is measured); this rank's work and the imbalance.
void place_split(Decomposition& dd, const std::vector<std::uint64_t>& slab_work) {
  const int nr = dd.comm.size(), me = dd.comm.rank();
  const std::size_t nslab = slab_work.size();
  std::uint64_t total = 0;
  for (std::uint64_t w : slab_work) total += w;
  dd.split.assign(static_cast<std::size_t>(nr) + 1, static_cast<std::int64_t>(nslab));
  dd.split[0] = 0;
  std::uint64_t acc = 0;
  std::size_t sl = 0;
  double speed_sum = 0.0;
  for (int r = 0; r < nr; ++r) speed_sum += dd.speed.empty() ? 1.0 : dd.speed[static_cast<std::size_t>(r)];
  double share = 0.0;  // of the ranks before r, by their measured speeds
  for (int r = 1; r < nr; ++r) {
    share += (dd.speed.empty() ? 1.0 : dd.speed[static_cast<std::size_t>(r) - 1]) / speed_sum;
    const double target = static_cast<double>(total) * share;
    while (sl < nslab && static_cast<double>(acc + slab_work[sl]) <= target) acc += slab_work[sl++];
    dd.split[static_cast<std::size_t>(r)] = static_cast<std::int64_t>(sl);
  }
  double largest = 0.0;
  for (int r = 0; r < nr; ++r) {
    double w = 0.0;
    for (auto q = dd.split[static_cast<std::size_t>(r)]; q < dd.split[static_cast<std::size_t>(r) + 1]; ++q)
      w += static_cast<double>(slab_work[static_cast<std::size_t>(q)]);
    largest = std::max(largest, w);
    if (r == me) dd.assigned_work = w;
  }
  dd.imbalance = total ? largest / (static_cast<double>(total) / nr) : 1.0;
  dd.max_imbalance = std::max(dd.max_imbalance, dd.imbalance);
}

}  // namespace

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

bool Simulation::any_rank(bool v) const {
  if (!dd_) return v;
  const double t0 = omp_get_wtime();
  v = dd_->comm.any(v);
  dd_->wait_s += omp_get_wtime() - t0;
  return v;
}

void Simulation::throw_collective(const std::string& mine, std::uint64_t order) const {
  if (!dd_ || dd_->comm.serial()) throw PhysicsFault(mine);
  Pack out;
  out.put(order);
  out.bytes() += mine;
  std::uint64_t best = ~std::uint64_t{0};
  std::string message = "another rank stopped the run without a message";
  for (const std::string& m : dd_->comm.allgather(out.bytes())) {
    if (m.size() <= sizeof(std::uint64_t)) continue;  // a rank with nothing to say
    std::uint64_t o;
    std::memcpy(&o, m.data(), sizeof o);
    if (o < best || best == ~std::uint64_t{0}) best = o, message = m.substr(sizeof o);
  }
  throw PhysicsFault(message);
}

DriftReport Simulation::reduce_drift(DriftReport d, bool* bad) const {
  if (!dd_ || dd_->comm.serial()) return {d.max_displacement2_m2, d.left_domain, true};
  double v[3] = {d.max_displacement2_m2, d.left_domain ? 1.0 : 0.0, bad && *bad ? 1.0 : 0.0};
  const double t0 = omp_get_wtime();
  dd_->comm.max(v, bad ? 3 : 2);
  dd_->wait_s += omp_get_wtime() - t0;
  if (bad) *bad = v[2] != 0.0;
  return {v[0], v[1] != 0.0, true};
}

// Every rank holds the whole state, as one process would (built from the scenario, or loaded
// from a checkpoint); each keeps an equal share of the storage order (a clump by its first
// sphere), copies of every partner of its share's contact candidates as ghosts, and the
// candidates that concern its share, in their order, with their springs: the next steps are
// those of one process, without a rebuild, until one is due.
void Simulation::decompose(const Comm& comm) {
  if (dd_) throw std::logic_error("Simulation::decompose: this run is split already");
  dd_ = std::make_unique<Decomposition>();
  Decomposition& dd = *dd_;
  dd.comm = comm;
  const int nr = comm.size(), me = comm.rank();
  const std::size_t n = p_.size();
  auto share = [&](std::size_t k) { return static_cast<int>(k * static_cast<std::size_t>(nr) / std::max<std::size_t>(n, 1)); };
  std::vector<int> rank_of(n);
  for (std::size_t k = 0; k < n; ++k) rank_of[k] = share(k);
  for (std::size_t b = 0; b < b_.size(); ++b) {
    const int r = share(b_.sphere_index[b_.sphere_begin[b]]);
    for (std::uint32_t q = b_.sphere_begin[b]; q < b_.sphere_begin[b + 1]; ++q) rank_of[b_.sphere_index[q]] = r;
  }
  // Who holds whom: a rank needs both particles of every candidate with one of its own.
  const PairContacts& pc = nl_.pairs;
  std::vector<std::vector<char>> needs(static_cast<std::size_t>(nr), std::vector<char>(n, 0));
  for (std::size_t k = 0; k < n; ++k) needs[static_cast<std::size_t>(rank_of[k])][k] = 1;
  for (std::size_t c = 0; c < pc.size(); ++c) {
    const std::uint32_t i = pc.i[c], j = pc.j[c];
    needs[static_cast<std::size_t>(rank_of[i])][j] = 1;
    needs[static_cast<std::size_t>(rank_of[j])][i] = 1;
  }
  const std::vector<char>& mine = needs[static_cast<std::size_t>(me)];
  std::vector<std::uint32_t> local(n, kNoBody);  // global index → this rank's
  std::vector<std::uint32_t> keep;
  for (std::size_t k = 0; k < n; ++k)
    if (mine[k]) local[k] = static_cast<std::uint32_t>(keep.size()), keep.push_back(static_cast<std::uint32_t>(k));
  dd.send.assign(static_cast<std::size_t>(nr), {});
  dd.recv.assign(static_cast<std::size_t>(nr), {});
  dd.send_buf.assign(static_cast<std::size_t>(nr), {});
  dd.recv_buf.assign(static_cast<std::size_t>(nr), {});
  for (std::size_t k = 0; k < n; ++k) {
    if (rank_of[k] == me) {
      for (int q = 0; q < nr; ++q)
        if (q != me && needs[static_cast<std::size_t>(q)][k]) dd.send[static_cast<std::size_t>(q)].push_back(local[k]);
    } else if (mine[k]) {
      dd.recv[static_cast<std::size_t>(rank_of[k])].push_back(local[k]);
    }
  }
  // The lists: the candidates with a particle of this rank, in their order.
  PairContacts lp;
  const bool roll = pc.rolling.size() == pc.size();
  lp.i_begin.assign(keep.size() + 1, 0);
  for (std::size_t c = 0; c < pc.size(); ++c) {
    const std::uint32_t i = pc.i[c], j = pc.j[c];
    if (rank_of[i] != me && rank_of[j] != me) continue;
    lp.i.push_back(local[i]), lp.j.push_back(local[j]), lp.r_eff.push_back(pc.r_eff[c]), lp.m_eff.push_back(pc.m_eff[c]);
    lp.history.push_back(pc.history[c]);
    if (roll) lp.rolling.push_back(pc.rolling[c]);
    lp.force.push_back(pc.force[c]), lp.torque_j.push_back(pc.torque_j[c]), lp.touching.push_back(pc.touching[c]);
    ++lp.i_begin[local[i] + 1];
  }
  for (std::size_t k = 0; k < keep.size(); ++k) lp.i_begin[k + 1] += lp.i_begin[k];
  bucket_sort(lp.j, keep.size(), lp.j_begin, lp.j_pairs);
  const WallContacts& wc = nl_.wall_contacts;
  WallContacts lw;
  const bool wroll = wc.rolling.size() == wc.size();
  lw.begin.assign(keep.size() + 1, 0);
  lw.work_begin.assign(keep.size() + 1, 0);
  const auto nwall = static_cast<std::uint32_t>(walls_.size());
  for (std::size_t c = 0; c < wc.size(); ++c) {
    const std::uint32_t k = wc.particle[c];
    if (rank_of[k] != me) continue;
    lw.particle.push_back(local[k]), lw.wall.push_back(wc.wall[c]), lw.history.push_back(wc.history[c]);
    if (wroll) lw.rolling.push_back(wc.rolling[c]);
    lw.touching.push_back(wc.touching[c]);
    ++lw.begin[local[k] + 1];
    lw.work_begin[local[k] + 1] += wc.wall[c] < nwall ? 1u : WallContacts::kTriangleWork;
  }
  for (std::size_t k = 0; k < keep.size(); ++k)
    lw.begin[k + 1] += lw.begin[k], lw.work_begin[k + 1] += lw.work_begin[k];
  if (!nl_.pairs.i_begin.empty()) nl_.pairs = std::move(lp);
  if (!nl_.wall_contacts.begin.empty()) nl_.wall_contacts = std::move(lw);
  // The particles and bodies: this rank's own, its ghosts (no body), in the storage order.
  std::vector<char> drop(n, 1), drop_body(b_.size(), 1);
  for (std::size_t k = 0; k < n; ++k) drop[k] = !mine[k];
  for (std::size_t b = 0; b < b_.size(); ++b) drop_body[b] = rank_of[b_.sphere_index[b_.sphere_begin[b]]] != me;
  const std::vector<std::uint32_t> map = b_.remove_flagged(drop_body);
  std::size_t o = 0;
  for (std::size_t b = 0; b < map.size(); ++b)
    if (map[b] != kNoBody) body_f_[o] = body_f_[b], body_t_[o++] = body_t_[b];
  body_f_.resize(o), body_t_.resize(o);
  for (std::size_t k = 0; k < n; ++k) {
    if (!mine[k]) continue;
    if (rank_of[k] != me) p_.body[k] = kGhostSphere;
    else if (is_clump_sphere(p_.body[k])) p_.body[k] = map[p_.body[k]];
  }
  p_.remove_flagged(drop);
  // A rank keeps its share only: the whole state's capacity goes back.
  p_.for_each_array([](auto& a) { a.shrink_to_fit(); });
  dd.key.assign(keep.begin(), keep.end());  // the storage order is the key of the first build
  for (std::size_t k = 0; k < keep.size(); ++k) dd.owned += rank_of[keep[k]] == me;
  dd.ghosts = keep.size() - dd.owned;
  index_body_spheres();
  execution_.team_steps = false;  // the ghosts' state is exchanged between the drift and the contact pass
}

// The decomposed build, in its steps: (1) the springs saved, (2) particles outside the domain
// removed (every rank's losses in the one-process order), (3) the grid over every rank's
// particles, (4) the split by measured work, (5) each unit sent to the rank of its cell,
// (6) the keys of the new order, (7) the ghosts sent to the ranks within a cell of them,
// (8) the arrays in the storage order and the lists built on them.
void Simulation::rebuild_decomposed() {
  Decomposition& dd = *dd_;
  const Comm& comm = dd.comm;
  const int nr = comm.size(), me = comm.rank();
  const std::size_t n = p_.size();
  const bool keep_roll = nl_.keeps_rolling_springs();
  ++dd.builds;
  const double build_start_s = omp_get_wtime();
  dd.wait_total_s += dd.wait_s;
  measure_speeds(dd);

  // (1) The springs of touching contacts, under the current indices (a pair under its
  // lower-tag particle: the copy whose particle this rank owns is the one that travels).
  nl_.save_history(p_);
  const HistoryStore& sp = nl_.saved_pairs();
  const HistoryStore& sw = nl_.saved_walls();
  // (2) Removal: this rank's own particles outside the domain; the losses of every rank in the
  // one-process order (spheres by key, then clumps by the key of their first sphere).
  std::vector<char> gone(n, 0), body_gone(b_.size(), 0);
  bool blown_up = false;
  struct LossKey {
    std::uint64_t key;
    Loss loss;
  };
  std::vector<LossKey> sphere_losses, body_losses;
  for (std::size_t k = 0; k < n; ++k) {
    if (p_.body[k] == kGhostSphere || inside_box(p_.x[k], cfg_.domain_min_m, cfg_.domain_max_m)) continue;
    if (!is_finite(p_.x[k])) {
      blown_up = true;
      continue;
    }
    if (is_clump_sphere(p_.body[k])) {
      body_gone[p_.body[k]] = 1;
      continue;
    }
    gone[k] = 1;
    sphere_losses.push_back({dd.key[k], {time_s_, p_.tag[k], false, p_.mass[k], p_.x[k], p_.v[k]}});
  }
  if (any_rank(blown_up)) fault_nonfinite();  // blown up, not gone, as in one process
  for (std::size_t b = 0; b < b_.size(); ++b)
    if (body_gone[b]) {
      body_losses.push_back({dd.key[b_.sphere_index[b_.sphere_begin[b]]], {time_s_, b_.tag[b], true, b_.mass[b], b_.x[b], b_.v[b]}});
      for (std::uint32_t q = b_.sphere_begin[b]; q < b_.sphere_begin[b + 1]; ++q) gone[b_.sphere_index[q]] = 1;
    }
  {
    Pack out;
    out.put(static_cast<std::uint64_t>(sphere_losses.size()));
    for (const LossKey& l : sphere_losses) out.put(l);
    out.put(static_cast<std::uint64_t>(body_losses.size()));
    for (const LossKey& l : body_losses) out.put(l);
    const std::vector<std::string> all = comm.allgather(out.bytes());
    std::vector<LossKey> spheres, bodies;
    for (const std::string& m : all) {
      Unpack in(m);
      for (auto c = in.get<std::uint64_t>(); c-- > 0;) spheres.push_back(in.get<LossKey>());
      for (auto c = in.get<std::uint64_t>(); c-- > 0;) bodies.push_back(in.get<LossKey>());
    }
    auto by_key = [](const LossKey& a, const LossKey& b) { return a.key < b.key; };
    std::sort(spheres.begin(), spheres.end(), by_key);
    std::sort(bodies.begin(), bodies.end(), by_key);
    for (const auto* list : {&spheres, &bodies})
      for (const LossKey& l : *list) {
        lost_mass_kg_ += l.loss.mass_kg;
        ++lost_count_;
        losses_.push_back(l.loss);
      }
  }

  // (3) The grid over every rank's remaining particles, combined exactly.
  auto owned = [&](std::size_t k) { return p_.body[k] != kGhostSphere && !gone[k]; };
  NeighborList::GridInputs gi;
  for (std::size_t k = 0; k < n; ++k) {
    if (!owned(k)) continue;
    gi.lo = cmin(gi.lo, p_.x[k]);
    gi.hi = cmax(gi.hi, p_.x[k]);
    gi.rmax = std::max(gi.rmax, p_.radius[k]);
    ++gi.n;
    if (is_clump_sphere(p_.body[k])) gi.nbody = 1;
  }
  {
    double mins[3] = {gi.lo.x, gi.lo.y, gi.lo.z}, maxs[4] = {gi.hi.x, gi.hi.y, gi.hi.z, gi.rmax};
    comm.min(mins, 3);
    comm.max(maxs, 4);
    std::uint64_t counts[2] = {gi.n, gi.nbody};
    comm.sum(counts, 2);
    gi.lo = {mins[0], mins[1], mins[2]}, gi.hi = {maxs[0], maxs[1], maxs[2]}, gi.rmax = maxs[3];
    gi.n = counts[0], gi.nbody = counts[1] > 0 ? 1u : 0u;
  }
  if (gi.nbody == 0) {
    Particles own_only;  // the moments of this rank's own particles, whose positions alone matter
    own_only.x.reserve(n);
    for (std::size_t k = 0; k < n; ++k)
      if (owned(k)) own_only.x.push_back(p_.x[k]), own_only.body.push_back(kNoBody);
    NeighborList::grid_moments(own_only, gi);
    comm.sum(gi.moments.data(), static_cast<int>(gi.moments.size()));
  }
  const NeighborList::CellGrid g = nl_.grid_for(gi);

  // (4) Units (a free sphere, a clump whole) and their cells: a clump's is that of the mean of
  // its spheres, summed in storage order as one process sums them. The work of a unit: its
  // spheres plus their pair candidates at the last build.
  const PairContacts& pc = nl_.pairs;
  const bool have_lists = pc.i_begin.size() == n + 1;
  auto work_of = [&](std::size_t k) { return 1 + (have_lists ? pc.i_begin[k + 1] - pc.i_begin[k] : 0u); };
  struct OwnUnit {
    std::uint32_t first;  // a free sphere's index, or a body's
    bool body;
    std::uint32_t cell;
    std::uint64_t work;
  };
  std::vector<OwnUnit> own;
  own.reserve(n);
  for (std::size_t k = 0; k < n; ++k)
    if (owned(k) && !is_clump_sphere(p_.body[k]))
      own.push_back({static_cast<std::uint32_t>(k), false, g.index(p_.x[k]), work_of(k)});
  for (std::size_t b = 0; b < b_.size(); ++b) {
    if (body_gone[b]) continue;
    Vec3 sum{};
    std::uint64_t w = 0;
    for (std::uint32_t q = b_.sphere_begin[b]; q < b_.sphere_begin[b + 1]; ++q)
      sum += p_.x[b_.sphere_index[q]], w += work_of(b_.sphere_index[q]);
    const double cnt = static_cast<double>(b_.sphere_begin[b + 1] - b_.sphere_begin[b]);
    own.push_back({static_cast<std::uint32_t>(b), true, g.index(sum * (1.0 / cnt)), w});
  }
  // The split: slabs across the axis with the most cells, each rank an equal share of the
  // work. It only decides who computes what.
  dd.axis = static_cast<int>(std::max_element(g.dims.begin(), g.dims.end()) - g.dims.begin());
  dd.origin_m = g.lo[dd.axis], dd.cell_m = g.cell;
  const auto nslab = static_cast<std::size_t>(g.dims[static_cast<std::size_t>(dd.axis)]);
  int order_of_axis = 0;
  for (int o = 0; o < 3; ++o)
    if (g.axis[static_cast<std::size_t>(o)] == dd.axis) order_of_axis = o;
  auto cell_slab = [&](std::uint32_t cell) -> std::int64_t {
    // The cell index is (slow, mid, fast) over g.axis: the split axis' coordinate out of it.
    const std::int64_t f = cell % g.dim(2), m = (cell / g.dim(2)) % g.dim(1), sl = cell / (g.dim(2) * g.dim(1));
    return order_of_axis == 0 ? sl : order_of_axis == 1 ? m : f;
  };
  std::vector<std::uint64_t> slab_work(nslab, 0);
  for (const OwnUnit& u : own) slab_work[static_cast<std::size_t>(cell_slab(u.cell))] += u.work;
  comm.sum(slab_work.data(), static_cast<int>(nslab));
  place_split(dd, slab_work);
  auto owner_of_slab = [&](std::int64_t sl) {
    const int r = static_cast<int>(std::upper_bound(dd.split.begin(), dd.split.end(), sl) - dd.split.begin()) - 1;
    return std::clamp(r, 0, nr - 1);
  };

  // (5) Every unit to the rank of its cell's slab: a unit that stays is read from this rank's
  // arrays where it is; the others travel as flat records (SphereWire, BodyWire).
  std::vector<std::string>& out = dd.out;
  out.resize(static_cast<std::size_t>(nr));
  for (std::string& o : out) o.clear();
  auto put_sphere_at = [&](std::string& o, std::size_t k) {
    SphereWire w{p_.x[k],       p_.v[k],      p_.w[k],        p_.f[k],           p_.t[k],
                 p_.offset[k],  p_.radius[k], p_.mass[k],     p_.inv_mass[k],    p_.inertia[k],
                 p_.inv_inertia[k], dd.key[k], p_.tag[k],     p_.material[k],    0,
                 sp.end(static_cast<std::uint32_t>(k)) - sp.first(static_cast<std::uint32_t>(k)),
                 sw.end(static_cast<std::uint32_t>(k)) - sw.first(static_cast<std::uint32_t>(k))};
    append(o, w);
    for (std::uint32_t e = sp.first(static_cast<std::uint32_t>(k)); e < sp.end(static_cast<std::uint32_t>(k)); ++e)
      append(o, SpringWire{sp.partner(e), sp.tangential(e), sp.rolling(e)});
    for (std::uint32_t e = sw.first(static_cast<std::uint32_t>(k)); e < sw.end(static_cast<std::uint32_t>(k)); ++e)
      append(o, SpringWire{sw.partner(e), sw.tangential(e), sw.rolling(e)});
  };
  // A unit of the new order: this rank's own (`local`: a free sphere's index or a body's) or
  // a record in `in` (the sphere's, or the body's followed by its spheres').
  struct InUnit {
    std::uint32_t cell;
    bool body;
    std::uint64_t order;
    std::size_t at;
    bool local;
  };
  std::vector<InUnit> units;
  units.reserve(own.size());
  for (const OwnUnit& u : own) {
    const auto owner = static_cast<std::size_t>(owner_of_slab(cell_slab(u.cell)));
    if (static_cast<int>(owner) == me) {
      const std::uint64_t order = u.body ? dd.key[b_.sphere_index[b_.sphere_begin[u.first]]] : dd.key[u.first];
      units.push_back({u.cell, u.body, order, u.first, true});
      continue;
    }
    std::string& o = out[owner];
    if (!u.body) {
      append(o, std::uint32_t{0});
      put_sphere_at(o, u.first);
      continue;
    }
    const std::uint32_t b = u.first;
    append(o, std::uint32_t{1});
    append(o, BodyWire{b_.x[b], b_.v[b], b_.pi[b], b_.inertia[b], b_.inv_inertia[b], body_f_[b], body_t_[b], b_.q[b],
                       b_.mass[b], b_.inv_mass[b], b_.tag[b], b_.shape[b], 0,
                       b_.sphere_begin[b + 1] - b_.sphere_begin[b]});
    for (std::uint32_t q = b_.sphere_begin[b]; q < b_.sphere_begin[b + 1]; ++q) put_sphere_at(o, b_.sphere_index[q]);
  }
  comm.alltoall(out, dd.in, dd.in_begin);
  const std::string& in = dd.in;

  // (6) The new order: by cell; within a cell clumps first, by their first sphere's key, then
  // free spheres by key (one process's stable sorts: by body, then by cell). The new keys are
  // (cell, place in the cell). A clump's cell is that of the mean of its spheres, summed in
  // their order as the sender summed them.
  for (std::size_t at = 0; at < in.size();) {
    const auto kind = read<std::uint32_t>(in, at);
    at += sizeof(std::uint32_t);
    if (kind == 0) {
      const auto w = read<SphereWire>(in, at);
      units.push_back({g.index(w.x), false, w.key, at, false});
      at += sphere_bytes(w);
      continue;
    }
    const auto bw = read<BodyWire>(in, at);
    const std::size_t body_at = at;
    at += sizeof(BodyWire);
    Vec3 sum{};
    std::uint64_t first_key = 0;
    for (std::uint32_t q = 0; q < bw.spheres; ++q) {
      const auto w = read<SphereWire>(in, at);
      if (q == 0) first_key = w.key;
      sum += w.x;
      at += sphere_bytes(w);
    }
    units.push_back({g.index(sum * (1.0 / static_cast<double>(bw.spheres))), true, first_key, body_at, false});
  }
  std::sort(units.begin(), units.end(), [](const InUnit& a, const InUnit& b) {
    if (a.cell != b.cell) return a.cell < b.cell;
    if (a.body != b.body) return a.body;
    return a.order < b.order;
  });
  struct Mine {
    std::size_t at;        // this rank's index (local) or its record in `in`
    std::uint64_t key;     // the new one
    std::uint32_t body;    // its unit's body number among this rank's, or kNoBody
    std::int64_t slab;     // along the split axis, by its own position
    bool local;
  };
  struct BodySource {
    std::size_t at;  // this rank's body index (local) or its record in `in`
    bool local;
  };
  std::vector<Mine> mine;
  mine.reserve(n);
  std::vector<BodySource> body_at;  // this rank's bodies, in the new order
  {
    std::uint32_t in_cell = 0;
    for (std::size_t u = 0; u < units.size(); ++u) {
      if (u > 0 && units[u].cell != units[u - 1].cell) in_cell = 0;
      const bool local = units[u].local;
      auto place = [&](std::size_t at, std::uint32_t body) {  // returns the next record's place in `in`
        const auto key = (std::uint64_t{units[u].cell} << 32) | in_cell++;
        if (local) {
          mine.push_back({at, key, body, slab_of(g, p_.x[at], dd.axis), true});
          return at;
        }
        const auto w = read<SphereWire>(in, at);
        mine.push_back({at, key, body, slab_of(g, w.x, dd.axis), false});
        return at + sphere_bytes(w);
      };
      if (!units[u].body) {
        place(units[u].at, kNoBody);
        continue;
      }
      const auto body = static_cast<std::uint32_t>(body_at.size());
      body_at.push_back({units[u].at, local});
      if (local) {
        const auto b = static_cast<std::uint32_t>(units[u].at);
        for (std::uint32_t q = b_.sphere_begin[b]; q < b_.sphere_begin[b + 1]; ++q) place(b_.sphere_index[q], body);
        continue;
      }
      const auto bw = read<BodyWire>(in, units[u].at);
      std::size_t at = units[u].at + sizeof(BodyWire);
      for (std::uint32_t q = 0; q < bw.spheres; ++q) at = place(at, body);
    }
  }

  // (7) Ghosts: a sphere goes to every other rank whose own spheres lie within one cell of it
  // along the split axis (by their own positions: a clump's spheres may reach into the next
  // cell); a pair within reach of a build always lies within one cell.
  std::int64_t range[2] = {std::numeric_limits<std::int64_t>::max(), std::numeric_limits<std::int64_t>::min()};
  for (const Mine& m : mine) range[0] = std::min(range[0], m.slab), range[1] = std::max(range[1], m.slab);
  std::vector<std::int64_t> lo(static_cast<std::size_t>(nr)), hi(static_cast<std::size_t>(nr));
  {
    std::string r(sizeof range, '\0');
    std::memcpy(r.data(), range, sizeof range);
    const std::vector<std::string> all = comm.allgather(r);
    for (int q = 0; q < nr; ++q) {
      lo[static_cast<std::size_t>(q)] = read<std::int64_t>(all[static_cast<std::size_t>(q)], 0);
      hi[static_cast<std::size_t>(q)] = read<std::int64_t>(all[static_cast<std::size_t>(q)], sizeof(std::int64_t));
    }
  }
  for (std::string& o : out) o.clear();
  std::vector<std::vector<std::uint32_t>> send_mine(static_cast<std::size_t>(nr));  // index into `mine`
  for (std::size_t k = 0; k < mine.size(); ++k) {
    const std::int64_t c = mine[k].slab;
    for (int q = 0; q < nr; ++q) {
      const auto uq = static_cast<std::size_t>(q);
      if (q == me || lo[uq] > hi[uq] || c < lo[uq] - 1 || c > hi[uq] + 1) continue;
      const std::size_t start = out[uq].size();
      if (mine[k].local) put_sphere_at(out[uq], mine[k].at);
      else out[uq].append(in, mine[k].at, sphere_bytes(read<SphereWire>(in, mine[k].at)));
      std::memcpy(out[uq].data() + start + offsetof(SphereWire, key), &mine[k].key, sizeof(std::uint64_t));
      const std::uint16_t clump = mine[k].body == kNoBody ? 0 : k == 0 || mine[k - 1].body != mine[k].body ? 1 : 2;
      std::memcpy(out[uq].data() + start + offsetof(SphereWire, clump), &clump, sizeof clump);
      send_mine[uq].push_back(static_cast<std::uint32_t>(k));
    }
  }
  comm.alltoall(out, dd.ghost_in, dd.ghost_in_begin);
  const std::string& gin = dd.ghost_in;
  struct Ghost {
    std::uint64_t key;
    std::size_t at;
    int from;
  };
  std::vector<Ghost> ghosts;
  for (int q = 0; q < nr; ++q)
    for (std::size_t at = dd.ghost_in_begin[static_cast<std::size_t>(q)]; at < dd.ghost_in_begin[static_cast<std::size_t>(q) + 1];) {
      const auto w = read<SphereWire>(gin, at);
      ghosts.push_back({w.key, at, q});
      at += sphere_bytes(w);
    }
  std::stable_sort(ghosts.begin(), ghosts.end(), [](const Ghost& a, const Ghost& b) { return a.key < b.key; });

  // (8) This rank's arrays: its spheres and its ghosts merged by key, its bodies in the order
  // of their first sphere; the springs installed under the new indices (staged beside the
  // saved ones, which the units that stayed still read); the lists built.
  const std::size_t n_mine = mine.size(), n_ghost = ghosts.size(), nn = n_mine + n_ghost;
  Particles& np = dd.scratch;
  np.for_each_array([nn](auto& a) { a.resize(nn); });
  np.next_tag = p_.next_tag;
  std::vector<std::uint64_t>& nkey = dd.scratch_key;
  nkey.resize(nn);
  std::vector<std::uint32_t> mine_index(n_mine), ghost_index(n_ghost);
  // A ghost continues the previous ghost's clump when it is a later sphere of a clump and
  // follows that sphere in the order (a clump's spheres have consecutive keys, from one rank).
  std::vector<std::uint8_t>& joins = dd.ghost_joins;
  joins.assign(nn, 0);
  HistoryStore& hp = nl_.saved_pairs();
  HistoryStore& hw = nl_.saved_walls();
  std::uint32_t filled = 0;
  auto append_wire = [&](const std::string& buf, std::size_t at, std::uint64_t key, std::uint32_t body) {
    const std::uint32_t k = filled++;
    const auto s = read<SphereWire>(buf, at);
    np.x[k] = s.x, np.v[k] = s.v, np.w[k] = s.w, np.f[k] = s.f, np.t[k] = s.t, np.x_build[k] = s.x, np.offset[k] = s.offset;
    np.radius[k] = s.radius, np.mass[k] = s.mass, np.inv_mass[k] = s.inv_mass;
    np.inertia[k] = s.inertia, np.inv_inertia[k] = s.inv_inertia;
    np.material[k] = s.material, np.tag[k] = s.tag, np.carry[k] = k, np.body[k] = body;
    nkey[k] = key;
    std::size_t e = at + sizeof(SphereWire);
    for (std::uint32_t c = 0; c < s.pair_springs + s.wall_springs; ++c, e += sizeof(SpringWire)) {
      const auto sp_w = read<SpringWire>(buf, e);
      (c < s.pair_springs ? hp : hw).add(k, sp_w.partner, sp_w.h, keep_roll ? &sp_w.r : nullptr);
    }
    return k;
  };
  auto append_local = [&](std::size_t o, std::uint64_t key, std::uint32_t body) {
    const std::uint32_t k = filled++;
    np.x[k] = p_.x[o], np.v[k] = p_.v[o], np.w[k] = p_.w[o], np.f[k] = p_.f[o], np.t[k] = p_.t[o];
    np.x_build[k] = p_.x[o], np.offset[k] = p_.offset[o];
    np.radius[k] = p_.radius[o], np.mass[k] = p_.mass[o], np.inv_mass[k] = p_.inv_mass[o];
    np.inertia[k] = p_.inertia[o], np.inv_inertia[k] = p_.inv_inertia[o];
    np.material[k] = p_.material[o], np.tag[k] = p_.tag[o], np.carry[k] = k, np.body[k] = body;
    nkey[k] = key;
    const auto uo = static_cast<std::uint32_t>(o);
    for (std::uint32_t e = sp.first(uo); e < sp.end(uo); ++e) {
      const RollingHistory r = sp.rolling(e);
      hp.add(k, sp.partner(e), sp.tangential(e), keep_roll ? &r : nullptr);
    }
    for (std::uint32_t e = sw.first(uo); e < sw.end(uo); ++e) {
      const RollingHistory r = sw.rolling(e);
      hw.add(k, sw.partner(e), sw.tangential(e), keep_roll ? &r : nullptr);
    }
    return k;
  };
  Bodies nb;
  nb.next_tag = b_.next_tag;
  std::vector<Vec3> nbf, nbt;
  std::vector<std::uint32_t> body_local(body_at.size(), kNoBody);  // this rank's body number → local index
  for (std::size_t a = 0, b = 0; a < n_mine || b < n_ghost;) {
    const bool take_mine = b == n_ghost || (a < n_mine && mine[a].key < ghosts[b].key);
    if (!take_mine) {
      const std::uint32_t k = filled;
      joins[k] = k > 0 && np.body[k - 1] == kGhostSphere && nkey[k - 1] + 1 == ghosts[b].key &&
                 read<SphereWire>(gin, ghosts[b].at).clump == 2;
      ghost_index[b] = append_wire(gin, ghosts[b].at, ghosts[b].key, kGhostSphere);
      ++b;
      continue;
    }
    std::uint32_t body = kNoBody;
    if (mine[a].body != kNoBody) {
      std::uint32_t& local = body_local[mine[a].body];
      if (local == kNoBody) {
        local = static_cast<std::uint32_t>(nb.size());
        const BodySource src = body_at[mine[a].body];
        if (src.local) {
          const std::size_t o = src.at;
          nb.x.push_back(b_.x[o]), nb.v.push_back(b_.v[o]), nb.q.push_back(b_.q[o]), nb.pi.push_back(b_.pi[o]);
          nb.inertia.push_back(b_.inertia[o]), nb.inv_inertia.push_back(b_.inv_inertia[o]);
          nb.mass.push_back(b_.mass[o]), nb.inv_mass.push_back(b_.inv_mass[o]), nb.tag.push_back(b_.tag[o]);
          nb.shape.push_back(b_.shape[o]);
          nbf.push_back(body_f_[o]), nbt.push_back(body_t_[o]);
        } else {
          const auto r = read<BodyWire>(in, src.at);
          nb.x.push_back(r.x), nb.v.push_back(r.v), nb.q.push_back(r.q), nb.pi.push_back(r.pi);
          nb.inertia.push_back(r.inertia), nb.inv_inertia.push_back(r.inv_inertia);
          nb.mass.push_back(r.mass), nb.inv_mass.push_back(r.inv_mass), nb.tag.push_back(r.tag);
          nb.shape.push_back(r.shape);
          nbf.push_back(r.f), nbt.push_back(r.t);
        }
      }
      body = local;
    }
    mine_index[a] = mine[a].local ? append_local(mine[a].at, mine[a].key, body) : append_wire(in, mine[a].at, mine[a].key, body);
    ++a;
  }
  hp.finish(nn);
  hw.finish(nn);
  for (int q = 0; q < nr; ++q) {
    auto& sq = dd.send[static_cast<std::size_t>(q)];
    sq.clear();
    for (std::uint32_t k : send_mine[static_cast<std::size_t>(q)]) sq.push_back(mine_index[k]);
    dd.recv[static_cast<std::size_t>(q)].clear();
  }
  // Ghosts from one rank arrive in its key order, so their places here increase.
  for (int q = 0; q < nr; ++q)
    for (std::size_t b = 0; b < n_ghost; ++b)
      if (ghosts[b].from == q) dd.recv[static_cast<std::size_t>(q)].push_back(ghost_index[b]);
  std::swap(p_, np);
  b_ = std::move(nb);
  body_f_.swap(nbf);
  body_t_.swap(nbt);
  dd.key.swap(nkey);
  dd.owned = n_mine, dd.ghosts = n_ghost;
  {
    std::int64_t counts[2] = {static_cast<std::int64_t>(n_mine), static_cast<std::int64_t>(n_ghost)};
    comm.max(counts, 2);
    dd.max_owned = static_cast<std::uint64_t>(counts[0]), dd.max_ghosts = static_cast<std::uint64_t>(counts[1]);
  }

  // The lists on this rank's arrays. A fault on one rank (a mesh too fine) stops all with it.
  std::string fault;
  try {
    nl_.build_presorted(p_, walls_, meshes_, g, dd.ghost_joins);
  } catch (const std::exception& e) {
    fault = e.what();
  }
  if (any_rank(!fault.empty())) throw_collective(fault, 0);
  meshes_.mark_build();
  {
    std::int64_t m[2] = {std::numeric_limits<std::int64_t>::max(), std::numeric_limits<std::int64_t>::min()};
    for (std::size_t k = 0; k < p_.size(); ++k)
      if (p_.body[k] != kGhostSphere) m[0] = std::min<std::int64_t>(m[0], p_.material[k]), m[1] = std::max<std::int64_t>(m[1], p_.material[k]);
    comm.min(&m[0], 1);
    comm.max(&m[1], 1);
    single_material_ = gi.n > 0 && m[0] == m[1] ? static_cast<int>(m[0]) : -1;
  }
  index_body_spheres();
  dd.wait_s = dd.outside_s = 0.0;
  dd.built_at_s = omp_get_wtime();
  dd.build_total_s += dd.built_at_s - build_start_s;
}

void Simulation::exchange_ghosts() {
  Decomposition& dd = *dd_;
  const auto nr = static_cast<std::size_t>(dd.comm.size());
  for (std::size_t q = 0; q < nr; ++q) {
    std::vector<double>& out = dd.send_buf[q];
    out.resize(9 * dd.send[q].size());
    double* o = out.data();
    for (const std::uint32_t k : dd.send[q]) {
      const Vec3 x = p_.x[k], v = p_.v[k], w = p_.w[k];
      *o++ = x.x, *o++ = x.y, *o++ = x.z, *o++ = v.x, *o++ = v.y, *o++ = v.z, *o++ = w.x, *o++ = w.y, *o++ = w.z;
    }
    dd.recv_buf[q].resize(9 * dd.recv[q].size());
  }
  const double t0 = omp_get_wtime();
  dd.comm.exchange(dd.send_buf, dd.recv_buf);
  dd.wait_s += omp_get_wtime() - t0;
  for (std::size_t q = 0; q < nr; ++q) {
    const double* in = dd.recv_buf[q].data();
    for (const std::uint32_t k : dd.recv[q]) {
      p_.x[k] = {in[0], in[1], in[2]}, p_.v[k] = {in[3], in[4], in[5]}, p_.w[k] = {in[6], in[7], in[8]};
      in += 9;
    }
  }
}

}  // namespace talus

namespace talus {

namespace {
// One particle of a rank as the gathered state needs it.
struct ParticleRow {
  std::uint64_t key, body_key;  // body_key: its body's first sphere's key, or ~0 for a free sphere
  Vec3 x, v, w, f, t, x_build, offset;
  double radius, mass, inv_mass, inertia, inv_inertia;
  std::uint16_t material;
  std::uint32_t tag;
  std::uint32_t pairs, walls;  // its candidates, which follow it
};
struct PairRow {
  std::uint64_t j_key;
  double r_eff, m_eff;
  TangentialHistory h;
  RollingHistory r;
  Vec3 force, torque_j;
  std::uint8_t touching;
};
struct WallRow {
  std::uint32_t wall;
  TangentialHistory h;
  RollingHistory r;
  std::uint8_t touching;
};
struct BodyRow {
  std::uint64_t key;  // its first sphere's
  Vec3 x, v, pi, inertia, inv_inertia, f, t;
  Quat q;
  double mass, inv_mass;
  std::uint32_t tag;
  std::uint16_t shape;
};
}  // namespace

namespace {
// Empty, keeping the capacity: the gathered copy is remade at every observer's frame.
void clear_keeping(Particles& p) {
  p.for_each_array([](auto& a) { a.clear(); });
}
void clear_keeping(Bodies& b) {
  for (auto* v : {&b.x, &b.v, &b.pi, &b.inertia, &b.inv_inertia}) v->clear();
  b.q.clear(), b.mass.clear(), b.inv_mass.clear(), b.tag.clear(), b.shape.clear();
  b.sphere_begin.clear(), b.sphere_index.clear();
}
void clear_keeping(PairContacts& c) {
  for (auto* v : {&c.i, &c.j, &c.i_begin, &c.j_begin, &c.j_pairs}) v->clear();
  c.r_eff.clear(), c.m_eff.clear(), c.history.clear(), c.rolling.clear(), c.force.clear(), c.torque_j.clear();
  c.touching.clear();
}
void clear_keeping(WallContacts& c) {
  for (auto* v : {&c.particle, &c.wall, &c.begin, &c.work_begin}) v->clear();
  c.history.clear(), c.rolling.clear(), c.touching.clear();
}
}  // namespace

bool Simulation::assemble_gathered(bool touching_only, GatheredState& g) {
  Decomposition& dd = *dd_;
  const PairContacts& pc = nl_.pairs;
  const WallContacts& wc = nl_.wall_contacts;
  const bool roll = pc.rolling.size() == pc.size() && !pc.rolling.empty();
  const bool wroll = wc.rolling.size() == wc.size() && !wc.rolling.empty();
  const bool lists = pc.i_begin.size() == p_.size() + 1;
  std::string& out = dd.gather_out;
  out.clear();
  std::uint64_t n_own = 0;
  for (std::size_t k = 0; k < p_.size(); ++k) n_own += p_.body[k] != kGhostSphere;
  append(out, n_own);
  for (std::size_t k = 0; k < p_.size(); ++k) {
    if (p_.body[k] == kGhostSphere) continue;
    const std::uint32_t pb = lists ? pc.i_begin[k] : 0, pe = lists ? pc.i_begin[k + 1] : 0;
    const std::uint32_t wb = lists ? wc.begin[k] : 0, we = lists ? wc.begin[k + 1] : 0;
    std::uint32_t np = pe - pb, nw = we - wb;
    if (touching_only) {
      np = nw = 0;
      for (std::uint32_t c = pb; c < pe; ++c) np += pc.touching[c] != 0;
      for (std::uint32_t c = wb; c < we; ++c) nw += wc.touching[c] != 0;
    }
    const std::uint64_t body_key =
        is_clump_sphere(p_.body[k]) ? dd.key[b_.sphere_index[b_.sphere_begin[p_.body[k]]]] : ~std::uint64_t{0};
    append(out, ParticleRow{dd.key[k], body_key, p_.x[k], p_.v[k], p_.w[k], p_.f[k], p_.t[k], p_.x_build[k], p_.offset[k],
                            p_.radius[k], p_.mass[k], p_.inv_mass[k], p_.inertia[k], p_.inv_inertia[k], p_.material[k],
                            p_.tag[k], np, nw});
    for (std::uint32_t c = pb; c < pe; ++c)
      if (!touching_only || pc.touching[c])
        append(out, PairRow{dd.key[pc.j[c]], pc.r_eff[c], pc.m_eff[c], pc.history[c], roll ? pc.rolling[c] : RollingHistory{},
                            pc.force[c], pc.torque_j[c], pc.touching[c]});
    for (std::uint32_t c = wb; c < we; ++c)
      if (!touching_only || wc.touching[c])
        append(out, WallRow{wc.wall[c], wc.history[c], wroll ? wc.rolling[c] : RollingHistory{}, wc.touching[c]});
  }
  append(out, static_cast<std::uint64_t>(b_.size()));
  for (std::size_t b = 0; b < b_.size(); ++b)
    append(out, BodyRow{dd.key[b_.sphere_index[b_.sphere_begin[b]]], b_.x[b], b_.v[b], b_.pi[b], b_.inertia[b],
                        b_.inv_inertia[b], body_f_[b], body_t_[b], b_.q[b], b_.mass[b], b_.inv_mass[b], b_.tag[b], b_.shape[b]});
  append(out, static_cast<std::uint8_t>(lists));
  const std::string& all = dd.gather_in;
  dd.comm.gather(out, dd.gather_in, dd.gather_begin);
  if (dd.comm.rank() != 0) return false;

  // Rank 0: every particle in key order, the candidates' partners as indices of that order.
  struct Item {
    std::uint64_t key;
    std::size_t at;  // its row in `all`
  };
  std::vector<Item> items;
  std::vector<BodyRow> body_rows;
  bool all_lists = true;
  for (std::size_t q = 0; q + 1 < dd.gather_begin.size(); ++q) {
    std::size_t at = dd.gather_begin[q];
    const auto np = read<std::uint64_t>(all, at);
    at += sizeof(std::uint64_t);
    for (std::uint64_t k = 0; k < np; ++k) {
      const auto row = read<ParticleRow>(all, at);
      items.push_back({row.key, at});
      at += sizeof(ParticleRow) + row.pairs * sizeof(PairRow) + row.walls * sizeof(WallRow);
    }
    const auto nb = read<std::uint64_t>(all, at);
    at += sizeof(std::uint64_t);
    for (std::uint64_t b = 0; b < nb; ++b, at += sizeof(BodyRow)) body_rows.push_back(read<BodyRow>(all, at));
    all_lists = all_lists && read<std::uint8_t>(all, at) != 0;
  }
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.key < b.key; });
  std::sort(body_rows.begin(), body_rows.end(), [](const BodyRow& a, const BodyRow& b) { return a.key < b.key; });
  auto index_of = [&](std::uint64_t key) {
    const auto it = std::lower_bound(items.begin(), items.end(), key, [](const Item& a, std::uint64_t k) { return a.key < k; });
    if (it == items.end() || it->key != key) throw std::logic_error("gathered state: a candidate's partner is missing");
    return static_cast<std::uint32_t>(it - items.begin());
  };
  auto body_of = [&](std::uint64_t key) {
    const auto it = std::lower_bound(body_rows.begin(), body_rows.end(), key,
                                     [](const BodyRow& a, std::uint64_t k) { return a.key < k; });
    return static_cast<std::uint32_t>(it - body_rows.begin());
  };
  const std::size_t n = items.size();
  Particles& fp = g.p;
  Bodies& fb = g.b;
  PairContacts& fpc = g.pairs;
  WallContacts& fwc = g.walls;
  clear_keeping(fp), clear_keeping(fb), clear_keeping(fpc), clear_keeping(fwc);
  g.body_f.clear(), g.body_t.clear();
  fp.next_tag = p_.next_tag;
  fb.next_tag = b_.next_tag;
  fpc.i_begin.assign(n + 1, 0);
  fwc.begin.assign(n + 1, 0);
  fwc.work_begin.assign(n + 1, 0);
  const auto nwall = static_cast<std::uint32_t>(walls_.size());
  for (std::size_t k = 0; k < n; ++k) {
    Unpack in(all, items[k].at);  // the row and its candidates
    const auto row = in.get<ParticleRow>();
    fp.x.push_back(row.x), fp.v.push_back(row.v), fp.w.push_back(row.w), fp.f.push_back(row.f), fp.t.push_back(row.t);
    fp.x_build.push_back(row.x_build), fp.offset.push_back(row.offset);
    fp.radius.push_back(row.radius), fp.mass.push_back(row.mass), fp.inv_mass.push_back(row.inv_mass);
    fp.inertia.push_back(row.inertia), fp.inv_inertia.push_back(row.inv_inertia);
    fp.material.push_back(row.material), fp.tag.push_back(row.tag), fp.carry.push_back(static_cast<std::uint32_t>(k));
    fp.body.push_back(row.body_key == ~std::uint64_t{0} ? kNoBody : body_of(row.body_key));
    for (std::uint32_t c = 0; c < row.pairs; ++c) {
      const auto pr = in.get<PairRow>();
      fpc.i.push_back(static_cast<std::uint32_t>(k)), fpc.j.push_back(index_of(pr.j_key));
      fpc.r_eff.push_back(pr.r_eff), fpc.m_eff.push_back(pr.m_eff), fpc.history.push_back(pr.h);
      if (roll) fpc.rolling.push_back(pr.r);
      fpc.force.push_back(pr.force), fpc.torque_j.push_back(pr.torque_j), fpc.touching.push_back(pr.touching);
    }
    fpc.i_begin[k + 1] = fpc.i_begin[k] + row.pairs;
    for (std::uint32_t c = 0; c < row.walls; ++c) {
      const auto wr = in.get<WallRow>();
      fwc.particle.push_back(static_cast<std::uint32_t>(k)), fwc.wall.push_back(wr.wall), fwc.history.push_back(wr.h);
      if (wroll) fwc.rolling.push_back(wr.r);
      fwc.touching.push_back(wr.touching);
      fwc.work_begin[k + 1] += wr.wall < nwall ? 1u : WallContacts::kTriangleWork;
    }
    fwc.begin[k + 1] = fwc.begin[k] + row.walls;
    fwc.work_begin[k + 1] += fwc.work_begin[k];
  }
  if (nl_.keeps_rolling_springs() && !roll) fpc.rolling.assign(fpc.i.size(), {});
  bucket_sort(fpc.j, n, fpc.j_begin, fpc.j_pairs);
  for (const BodyRow& r : body_rows) {
    fb.x.push_back(r.x), fb.v.push_back(r.v), fb.q.push_back(r.q), fb.pi.push_back(r.pi);
    fb.inertia.push_back(r.inertia), fb.inv_inertia.push_back(r.inv_inertia), fb.mass.push_back(r.mass);
    fb.inv_mass.push_back(r.inv_mass), fb.tag.push_back(r.tag), fb.shape.push_back(r.shape);
    g.body_f.push_back(r.f), g.body_t.push_back(r.t);
  }
  if (!all_lists) clear_keeping(fpc), clear_keeping(fwc);
  return true;
}

void Simulation::save_state_gathered(ArchiveOut& ar, bool touching_only) {
  Particles fp;
  Bodies fb;
  std::vector<Vec3> fbf, fbt;
  PairContacts fpc;
  WallContacts fwc;
  GatheredState g{fp, fb, fbf, fbt, fpc, fwc};
  if (!assemble_gathered(touching_only, g)) return;
  // The one-process state in place of this rank's for the writing, then this rank's again.
  std::unique_ptr<Decomposition> keep = std::move(dd_);
  auto swap_in = [&] {
    std::swap(p_, g.p), std::swap(b_, g.b), std::swap(body_f_, g.body_f), std::swap(body_t_, g.body_t);
    std::swap(nl_.pairs, g.pairs), std::swap(nl_.wall_contacts, g.walls);
  };
  swap_in();
  auto restore = [&] {
    swap_in();
    index_body_spheres();
    dd_ = std::move(keep);
  };
  try {
    index_body_spheres();
    transfer_state(ar);
  } catch (...) {
    restore();
    throw;
  }
  restore();
}

void Simulation::gather_observed_into(Simulation* whole) {
  if (!dd_) throw std::logic_error("Simulation::gather_observed_into: this run is not split");
  if (dd_->comm.rank() == 0 && !whole) throw std::logic_error("Simulation::gather_observed_into: rank 0 needs the whole Simulation");
  // Straight into the whole copy's arrays (emptied, their capacity kept for the next frame);
  // the other ranks only send.
  Particles np;
  Bodies nb;
  std::vector<Vec3> nf, nt;
  PairContacts npc;
  WallContacts nwc;
  GatheredState g = whole ? GatheredState{whole->p_, whole->b_, whole->body_f_, whole->body_t_, whole->nl_.pairs,
                                          whole->nl_.wall_contacts}
                          : GatheredState{np, nb, nf, nt, npc, nwc};
  if (!assemble_gathered(true, g)) return;
  // The clock and the walls', meshes' and faults' state as a checkpoint carries them.
  whole->nl_.copy_skins_from(nl_);
  whole->single_material_ = single_material_;
  ArchiveOut small;
  transfer_clock(small), transfer_surroundings(small);
  ArchiveIn in(small.data(), "the ranks' clock and surroundings");
  whole->transfer_clock(in), whole->transfer_surroundings(in);
  whole->index_body_spheres();
}

}  // namespace talus
