#include "engine/simulation.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "integrate/rigid_body.hpp"
#include "neighbor/bucket_sort.hpp"
#include "integrate/verlet.hpp"

// The 4-lane vector type of place_spheres, inside this file only: no ABI to keep (GCC warns
// for every function that passes one, and again where the clones are resolved).
#pragma GCC diagnostic ignored "-Wpsabi"

namespace talus {

namespace {
// This thread's contiguous block [begin, end) of 0..n-1 such that every thread of the team gets
// a share of work_before(n) in proportion to its speed (equal shares without speeds);
// work_before(k) is the (monotone) work of items 0..k-1. Every thread computes every boundary
// from the same speeds, so the blocks tile 0..n-1.
template <class Work>
std::pair<std::size_t, std::size_t> balanced_block(std::size_t n, const Work& work_before,
                                                   const std::vector<double>* speed = nullptr) {
  const auto nt = static_cast<std::uint64_t>(omp_get_num_threads());
  const auto t = static_cast<std::uint64_t>(omp_get_thread_num());
  const std::uint64_t total = work_before(n);
  const bool weighted = speed && speed->size() >= nt && nt > 1;
  double all = 0.0;
  if (weighted)
    for (std::uint64_t u = 0; u < nt; ++u) all += (*speed)[u];
  auto start = [&](std::uint64_t part) {
    std::uint64_t target = total * part / nt;
    if (weighted) {
      double before = 0.0;
      for (std::uint64_t u = 0; u < part; ++u) before += (*speed)[u];
      target = static_cast<std::uint64_t>(static_cast<double>(total) * (before / all));
    }
    std::size_t lo = 0, hi = n;  // first k with work_before(k) >= target
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (work_before(mid) < target) lo = mid + 1;
      else hi = mid;
    }
    return lo;
  };
  return {t == 0 ? 0 : start(t), t + 1 == nt ? n : start(t + 1)};
}

// libgomp's barrier makes a system call (a futex wake) every time: 1.3 µs on these VMs even
// in a team of one, where nothing needs waiting for. (A barrier of flags spinning in their own
// cache lines took 0.2 µs against 1.5 µs in a loop of barriers alone, but was no faster within
// a step, where the wait is the threads' imbalance.)
inline void team_barrier() {
#pragma omp barrier
}

// Thread blocks sized by measured speed: the two vCPUs of the machines we run on are at times
// 1.4x apart, and a static split of the work makes every step wait for the slower one. Each
// thread's cost per unit of work in a pass is smoothed over steps (record_cost, inside the
// pass); before the pass the speeds are taken from it (relative to the fastest, at least a
// third), the same for every thread. Blocks never change results: a particle's sums have a
// fixed order whichever thread does them.
void update_speeds(const std::vector<double>& cost, std::vector<double>& speed) {
  double lo = 1e300;
  for (double c : cost) lo = std::min(lo, c);
  speed.assign(cost.size(), 1.0);
  if (!(lo > 0.0)) return;  // not measured yet: equal shares
  for (std::size_t u = 0; u < cost.size(); ++u) speed[u] = std::clamp(lo / cost[u], 1.0 / 3.0, 1.0);
}
void record_cost(std::vector<double>& cost, double seconds, std::uint64_t work) {
  const auto t = static_cast<std::size_t>(omp_get_thread_num());
  if (t >= cost.size() || work == 0 || omp_get_num_threads() < 2) return;
  const double sample = seconds / static_cast<double>(work);
  cost[t] = cost[t] > 0.0 ? 0.9 * cost[t] + 0.1 * sample : sample;
}

// Sets a body's spheres from its state: x = X + R r, v = V + ω × R r, ω; and what the
// neighbour check needs. One sphere's x, y and z are one vector (GCC's vector extensions: 4
// lanes, the fourth zero), each lane doing the scalar formula's operations in its order, so
// the results are the scalar ones bit for bit (no contraction into fused multiply-adds:
// -ffp-contract=off), in about half the instructions of the scalar form, which was the body
// pass's second largest part. The AVX2 clone does a lane set in one instruction; the baseline
// one in two SSE2 halves.
using Lanes4 = double __attribute__((vector_size(32)));
using Lanes4i = std::int64_t __attribute__((vector_size(32)));
[[gnu::always_inline]] inline Lanes4 load3(const double* p) { return Lanes4{p[0], p[1], p[2], 0.0}; }
[[gnu::always_inline]] inline void store3(double* p, const Lanes4& v) {
  p[0] = v[0];
  p[1] = v[1];
  p[2] = v[2];
}
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
void place_spheres(const Bodies& bd, std::size_t b, Particles& p, const Vec3& lo, const Vec3& hi,
                   double& disp2, bool& left) {
  const Mat3 R = rotation_matrix(bd.q[b]);
  // The columns of R: the scalar row-times-vector sums r_k0 a_x + r_k1 a_y + r_k2 a_z, lane k.
  const Lanes4 c0{R.r0.x, R.r1.x, R.r2.x, 0.0}, c1{R.r0.y, R.r1.y, R.r2.y, 0.0},
      c2{R.r0.z, R.r1.z, R.r2.z, 0.0};
  const Vec3 pi = bd.pi[b], ii = bd.inv_inertia[b];
  const double bx = pi.x * ii.x, by = pi.y * ii.y, bz = pi.z * ii.z;  // ω in the body frame
  const Lanes4 om = (c0 * bx + c1 * by) + c2 * bz;
  const Lanes4 om_yzx{om[1], om[2], om[0], 0.0}, om_zxy{om[2], om[0], om[1], 0.0};
  const Lanes4 X = load3(&bd.x[b].x), V = load3(&bd.v[b].x);
  const Lanes4 lo4{lo.x, lo.y, lo.z, 0.0}, hi4{hi.x, hi.y, hi.z, 0.0};
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  double* __restrict x = &p.x.data()->x;
  double* __restrict v = &p.v.data()->x;
  double* __restrict w = &p.w.data()->x;
  const double* __restrict off = &p.offset.data()->x;
  const double* __restrict xb = &p.x_build.data()->x;
  double d2 = 0.0;  // locals: through the references they would be stored every sphere
  Lanes4i inside{-1, -1, -1, -1};
  for (std::uint32_t q = bd.sphere_begin[b], e = bd.sphere_begin[b + 1]; q < e; ++q) {
    const std::size_t s = 3 * std::size_t{bd.sphere_index[q]};
    const Lanes4 a = load3(off + s);
    const Lanes4 r = (c0 * a[0] + c1 * a[1]) + c2 * a[2];
    const Lanes4 px = X + r;
    store3(x + s, px);
    const Lanes4 r_zxy = __builtin_shuffle(r, Lanes4i{2, 0, 1, 3});
    const Lanes4 r_yzx = __builtin_shuffle(r, Lanes4i{1, 2, 0, 3});
    store3(v + s, V + (om_yzx * r_zxy - om_zxy * r_yzx));
    store3(w + s, om);
    const Lanes4 d = px - load3(xb + s);
    const Lanes4 dd = d * d;
    d2 = std::max(d2, (dd[0] + dd[1]) + dd[2]);
    inside &= (px >= lo4) & (px <= hi4);  // NaN compares false: a blown-up sphere is outside
  }
  disp2 = std::max(disp2, d2);
  left = left || !(inside[0] && inside[1] && inside[2]);
}

// The gather's closing half kick, then the next step's opening half kick and drift, of the free
// spheres of [k_begin, k_end) (kick, kick_drift_one), gravity added to f: a sphere's x, y, z as
// one 4-lane vector, each lane the scalar formulas' operations in their order, so the same bits
// in about a third of the instructions (this loop was a fifth of a sphere step). The
// finiteness sum is lane-wise here: it only has to be non-finite when a component is.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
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

// Every body's free rotation over dt, as a worksharing loop of the calling thread team (or
// serially outside one): rotate_free_many on runs of 64 bodies, a few of its vector blocks.
void rotate_bodies(Bodies& bd, double dt) {
  constexpr std::size_t kRun = 64;
  const std::size_t nb = bd.size(), nrun = (nb + kRun - 1) / kRun;
#pragma omp for schedule(static)
  for (std::size_t r = 0; r < nrun; ++r) {
    const std::size_t b = r * kRun;
    rotate_free_many(&bd.q[b], &bd.pi[b], &bd.inv_inertia[b], std::min(kRun, nb - b), dt);
  }
}

// Half kick of one body: v += h F / M, π += h Rᵀ T.
inline void kick_body(Bodies& bd, std::size_t b, const Vec3& F, const Vec3& T, double h) {
  bd.v[b] += F * (h * bd.inv_mass[b]);
  bd.pi[b] += rotation_matrix(bd.q[b]).transpose_times(T) * h;
}

// What particles get as second partner of their pairs: the force (negated) and torque slots
// the contact kernel left, touching pairs only, added to the sums in f and t in CSR order (a
// fixed summation order). Only touching slots are read: the flags (one byte per candidate)
// stay in cache, the 48-byte slots of the ~90 % of candidates that do not touch would not,
// and skipping a zero changes no sum. One flat loop over the CSR entries of particles
// [lo, hi), not a loop per particle: a particle's entry count varies at random, and the end
// of each short loop was a mispredicted branch. Each particle's sequence of additions is the
// per-particle loop's, so the sums have the same bits.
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

// The work of particles 0..k-1 in the contact pass (owned pair and wall candidates, and one per
// particle) and in the gather (second-partner entries, one per particle): the thread blocks
// are contiguous ranges of equal work (balanced_block), not of equal particle count, since
// the owned half-list is much longer in the dense part of the pile.
struct ContactWork {
  const std::uint32_t* ib;
  const std::uint32_t* wall_work;
  explicit ContactWork(const NeighborList& nl) : ib(nl.pairs.i_begin.data()), wall_work(nl.wall_contacts.work_begin.data()) {}
  std::uint64_t operator()(std::size_t k) const { return std::uint64_t{ib[k]} + wall_work[k] + k; }
};
struct GatherWork {
  const std::uint32_t* jb;
  explicit GatherWork(const NeighborList& nl) : jb(nl.pairs.j_begin.data()) {}
  std::uint64_t operator()(std::size_t k) const { return std::uint64_t{jb[k]} + k; }
};

template <class Law>
std::vector<typename Law::Pair> pair_table(const MaterialTable& m) {
  std::vector<typename Law::Pair> t;
  const auto n = static_cast<std::uint16_t>(m.size());
  for (std::uint16_t a = 0; a < n; ++a)
    for (std::uint16_t b = 0; b < n; ++b) t.push_back(Law::make_pair(m.pair(a, b)));
  return t;
}
}  // namespace

Simulation::Simulation(SimulationConfig cfg, MaterialTable materials, ContactModel model,
                       std::vector<Wall> walls, Particles particles, Bodies bodies, MeshSet meshes)
    : cfg_(cfg), materials_(std::move(materials)), walls_(std::move(walls)),
      p_(std::move(particles)), b_(std::move(bodies)), meshes_(std::move(meshes)), nl_(cfg.skin_m) {
  materials_.finalize();
  meshes_.init();
  for (const MeshWall& m : meshes_.meshes) {
    mesh_active_.push_back(m.active ? 1 : 0);
    mesh_material_.push_back(m.material);
  }
  body_f_.assign(b_.size(), {});
  body_t_.assign(b_.size(), {});
  index_body_spheres();
  for (std::size_t b = 0; b < b_.size(); ++b) {
    double d2 = 0;
    bool left = false;
    place_body_spheres(b, d2, left);
  }
  std::visit(
      [&](const auto& law) {
        using L = std::decay_t<decltype(law)>;
        law_ = LawState<L>{law, pair_table<L>(materials_)};
      },
      model);
}

void Simulation::place_body_spheres(std::size_t b, double& disp2, bool& left) {
  place_spheres(b_, b, p_, cfg_.domain_min_m, cfg_.domain_max_m, disp2, left);
}

void Simulation::index_body_spheres() {
  const std::uint32_t nb = static_cast<std::uint32_t>(b_.size());
  // Bodies in the order of their first sphere, which is spatial after the neighbour re-sort:
  // the body passes then walk the sphere arrays almost sequentially.
  if (nb > 1) {
    std::vector<std::uint32_t> first(nb, std::numeric_limits<std::uint32_t>::max());
    for (std::size_t k = p_.size(); k-- > 0;)
      if (p_.body[k] != kNoBody) first[p_.body[k]] = static_cast<std::uint32_t>(k);
    std::vector<std::uint32_t> start, perm;
    bucket_sort(first, p_.size() + 1, start, perm);  // first[] are distinct; kNoBody bodies cannot occur
    std::vector<std::uint32_t> new_index(nb);
    for (std::uint32_t k = 0; k < nb; ++k) new_index[perm[k]] = k;
    b_.permute(perm);
    std::vector<Vec3> f(nb), t(nb);
    for (std::uint32_t k = 0; k < nb; ++k) f[k] = body_f_[perm[k]], t[k] = body_t_[perm[k]];
    body_f_.swap(f);
    body_t_.swap(t);
    for (std::uint32_t& b : p_.body)
      if (b != kNoBody) b = new_index[b];
  }
  // Spheres of each body in increasing index order: a fixed summation order per body.
  std::vector<std::uint32_t> key(p_.size());
  clump_spheres_ = 0;
  for (std::size_t k = 0; k < p_.size(); ++k) {
    key[k] = p_.body[k] == kNoBody ? nb : p_.body[k];
    clump_spheres_ += p_.body[k] != kNoBody;
  }
  bucket_sort(key, nb + 1, b_.sphere_begin, b_.sphere_index);
  b_.sphere_begin.resize(nb + 1);
  b_.sphere_index.resize(b_.sphere_begin[nb]);
}

std::string Simulation::contact_model_name() const {
  return std::visit([](const auto& s) -> std::string { return s.law.name(); }, law_);
}

void Simulation::rebuild() {
  nl_.save_history(p_);
  // Particles outside the domain are removed here, and only here, and always counted. A clump
  // goes as a whole as soon as one of its spheres is out.
  std::vector<char> out(p_.size(), 0), body_out(b_.size(), 0);
  bool any = false, any_body = false;
  for (std::size_t k = 0; k < p_.size(); ++k) {
    if (inside_box(p_.x[k], cfg_.domain_min_m, cfg_.domain_max_m)) continue;
    if (!is_finite(p_.x[k])) fault_nonfinite();  // blown up, not gone: NaN is never inside
    any = true;
    if (p_.body[k] != kNoBody) {
      any_body = true;
      body_out[p_.body[k]] = 1;
      continue;
    }
    out[k] = 1;
    lost_mass_kg_ += p_.mass[k];
    ++lost_count_;
    losses_.push_back({time_s_, p_.tag[k], false, p_.mass[k], p_.x[k], p_.v[k]});
  }
  if (any_body) {
    for (std::size_t b = 0; b < b_.size(); ++b)
      if (body_out[b]) {
        lost_mass_kg_ += b_.mass[b];
        ++lost_count_;
        losses_.push_back({time_s_, b_.tag[b], true, b_.mass[b], b_.x[b], b_.v[b]});
      }
    for (std::size_t k = 0; k < p_.size(); ++k)
      if (p_.body[k] != kNoBody && body_out[p_.body[k]]) out[k] = 1;
    const std::vector<std::uint32_t> map = b_.remove_flagged(body_out);
    std::size_t o = 0;
    for (std::size_t b = 0; b < map.size(); ++b)
      if (map[b] != kNoBody) body_f_[o] = body_f_[b], body_t_[o++] = body_t_[b];
    body_f_.resize(o);
    body_t_.resize(o);
    for (std::size_t k = 0; k < p_.size(); ++k)
      if (p_.body[k] != kNoBody && !out[k]) p_.body[k] = map[p_.body[k]];
  }
  if (any) p_.remove_flagged(out);
  nl_.build(p_, walls_, meshes_);
  meshes_.mark_build();
  single_material_ = p_.size() ? p_.material[0] : -1;
  for (const std::uint16_t m : p_.material)
    if (m != single_material_) single_material_ = -1;
  if (!b_.size() && clump_spheres_ == 0) return;
  index_body_spheres();
}

// Laws with a block form (evaluate_block); it is used where the CPU runs it vectorised.
template <class Law>
constexpr bool kBlockKernel = std::is_same_v<Law, HertzMindlin>;

template <class Law>
bool Simulation::contact_forces(const LawState<Law>& s) {
  const std::size_t n = p_.size();
  const ContactWork work(nl_);
  contact_cost_.resize(static_cast<std::size_t>(omp_get_max_threads()), 0.0);
  update_speeds(contact_cost_, contact_speed_);
  bool too_deep = false;
#pragma omp parallel reduction(|| : too_deep) if (n >= kMinParallelItems)
  {
    const double t_start = omp_get_wtime();
    const auto [i_begin, i_end] = balanced_block(n, work, &contact_speed_);
    too_deep = contact_pass(s, i_begin, i_end);
    record_cost(contact_cost_, omp_get_wtime() - t_start, work(i_end) - work(i_begin));
  }
  return too_deep;
}

template <class Law>
bool Simulation::contact_pass(const LawState<Law>& s, std::size_t i_begin, std::size_t i_end) {
  const Law& law = s.law;
  // Rolling resistance is not in the block form.
  bool use_blocks = kBlockKernel<Law> && block_contacts_ && block_kernel_pays();
  for (const auto& pp : s.pairs) use_blocks = use_blocks && !(pp.rolling_friction > 0.0);
  const auto* table = s.pairs.data();
  const std::size_t nmat = materials_.size();
  const double dt = cfg_.dt_s;
  const Vec3* __restrict x = p_.x.data();
  const Vec3* __restrict v = p_.v.data();
  const Vec3* __restrict w = p_.w.data();
  const double* __restrict rad = p_.radius.data();
  const double* __restrict mass = p_.mass.data();
  const std::uint16_t* __restrict mat = p_.material.data();
  Vec3* __restrict fo = p_.f.data();
  Vec3* __restrict to = p_.t.data();
  // Overlap guard as a comparison (no division per contact); the fault path finds the culprit.
  const double limit = cfg_.max_overlap_ratio;
  bool too_deep = false;

  PairContacts& pc = nl_.pairs;
  const std::uint32_t* __restrict ib = pc.i_begin.data();
  const std::uint32_t* __restrict pj = pc.j.data();
  const double* __restrict r_eff = pc.r_eff.data();
  const double* __restrict m_eff = pc.m_eff.data();
  std::uint8_t* __restrict p_touch = pc.touching.data();
  TangentialHistory* __restrict p_hist = pc.history.data();
  Vec3* __restrict p_force = pc.force.data();
  Vec3* __restrict p_torque_j = pc.torque_j.data();
  WallContacts& wc = nl_.wall_contacts;
  const std::uint32_t* __restrict wb = wc.begin.data();
  const std::uint32_t* __restrict wwall = wc.wall.data();
  std::uint8_t* __restrict w_touch = wc.touching.data();
  TangentialHistory* __restrict w_hist = wc.history.data();
  const Wall* walls = walls_.data();
  const auto nwall = static_cast<std::uint32_t>(walls_.size());
  const Vec3* __restrict ta = meshes_.a.data();
  const Vec3* __restrict tb = meshes_.b.data();
  const Vec3* __restrict tc = meshes_.c.data();
  const TriangleFrame* __restrict tf = meshes_.frame.data();
  const std::uint8_t* __restrict flat = meshes_.flat_interior.data();
  const std::uint16_t* __restrict mesh_of = meshes_.mesh_of.data();
  const std::uint8_t* mesh_active = mesh_active_.data();
  const std::uint16_t* mesh_mat = mesh_material_.data();

  // Particles [i_begin, i_end), this thread's block: each particle i over the pairs it owns
  // (j > i) and its wall contacts: i's share is summed on the spot (pairs, then walls, always in
  // list order), and only what partner j needs, the force and j's torque, goes into the pair's
  // slot for the gather. Each slot and each particle is written by one thread whatever the
  // blocks.
  // i's pairs (owned, j > i) and then its walls, each summed into fi, ti in list order.
  auto pairs_of = [&](std::size_t i, Vec3& fi, Vec3& ti) __attribute__((always_inline)) {
    const Vec3 xi = x[i], vi = v[i], wi = w[i];
    const double ri = rad[i];
    for (std::uint32_t c = ib[i], e = ib[i + 1]; c < e; ++c) {
      const std::uint32_t j = pj[c];
      const Vec3 d = xi - x[j];
      const double dist2 = norm2(d);
      const double rj = rad[j];
      const double rsum = ri + rj;
      if (dist2 >= rsum * rsum) {
        // The contact just ended; its force slots go unread (the gather checks the flag).
        if (p_touch[c]) {
          p_touch[c] = 0;
          p_hist[c] = {};
        }
        continue;
      }
      const double dist = std::sqrt(dist2);
      const Vec3 nrm = d * (1.0 / dist);
      const double delta = rsum - dist;
      const double ai = ri - 0.5 * delta, aj = rj - 0.5 * delta;
      const ContactGeometry geo{nrm, delta, r_eff[c], m_eff[c]};
      const ContactKinematics kin{vi - v[j] - cross(ai * wi + aj * w[j], nrm), wi - w[j]};
      const ContactResult r = law.evaluate(geo, kin, table[mat[i] * nmat + mat[j]], p_hist[c], dt);
      // Lever arms from each centre to the contact point: −a_i n and +a_j n.
      const Vec3 nxf = cross(nrm, r.force);
      p_touch[c] = 1;
      p_force[c] = r.force;
      p_torque_j[c] = -r.torque - aj * nxf;
      fi += r.force;
      ti += r.torque - ai * nxf;
      too_deep = too_deep || delta > limit * std::min(ri, rj);
    }
  };
  // Wall candidates: a touching contact is handed to emit(i, c, normal, overlap, lever arm,
  // wall velocity at the contact point, pair-table index), which evaluates it on the spot or
  // queues it. Candidate c of particle i against a primitive wall:
  auto wall_entry = [&](std::size_t i, std::uint32_t c, auto&& emit) __attribute__((always_inline)) {
    const double ri = rad[i];
    const Wall& wall = walls[wwall[c]];
    const WallPoint q = wall.active ? closest_point(wall, x[i]) : WallPoint{{}, ri};
    const double delta = ri - q.distance;
    if (delta <= 0.0) {
      if (w_touch[c]) {
        w_touch[c] = 0;
        w_hist[c] = {};
      }
      return;
    }
    // The lever arm is the distance to the contact point on the wall surface.
    emit(i, c, q.normal, delta, q.distance, wall.velocity_mps, mat[i] * nmat + wall.material);
  };
  // Particle i's mesh triangle candidates [c, wend), which follow its primitive walls.
  auto mesh_entries = [&](std::size_t i, std::uint32_t c, std::uint32_t wend, auto&& emit) {
    const Vec3 xi = x[i];
    const double ri = rad[i];
    // Mesh triangles [c, wend): one contact per smooth surface patch. Touching triangles
    // are taken deepest first; a later one is dropped when its closest point is one already
    // taken (two triangles sharing the edge or vertex the sphere touches), or when it is an
    // edge or vertex point lying in the plane of a taken triangle (the neighbours of the
    // triangle under the sphere on a flat patch, which would add a second, tilted force).
    const std::uint32_t nt = wend - c;
    // Scratch without initialisation (TriPoint's members have default initialisers, and
    // zeroing 64 of them per particle cost more than the contacts).
    struct RawPoint {
      double x, y, z;
      TriFeature feature;
    };
    RawPoint tp[NeighborList::kMaxTrianglesPerParticle];
    double d2[NeighborList::kMaxTrianglesPerParticle];
    std::uint8_t take[NeighborList::kMaxTrianglesPerParticle];
    std::uint8_t order[NeighborList::kMaxTrianglesPerParticle];
    std::uint32_t ntouch = 0;
    for (std::uint32_t k = 0; k < nt; ++k) {
      const std::uint32_t t = wwall[c + k] - nwall;
      take[k] = 0;
      if (!mesh_active[mesh_of[t]]) continue;
      TriPoint q;
      if (!closest_point_triangle_within(xi, ri, tf[t], ta[t], tb[t], tc[t], q, d2[k], flat[t])) continue;
      tp[k] = {q.point.x, q.point.y, q.point.z, q.feature};
      std::uint32_t pos = ntouch++;  // insertion sort by depth, ties by list order
      while (pos > 0 && d2[order[pos - 1]] > d2[k]) {
        order[pos] = order[pos - 1];
        --pos;
      }
      order[pos] = static_cast<std::uint8_t>(k);
    }
    const double eps = 1e-9 * ri, eps2 = eps * eps;
    for (std::uint32_t q = 0; q < ntouch; ++q) {
      const std::uint32_t k = order[q];
      bool keep = true;
      for (std::uint32_t u = 0; u < q && keep; ++u) {
        const std::uint32_t j = order[u];
        if (!take[j]) continue;
        const Vec3 pk{tp[k].x, tp[k].y, tp[k].z}, pq{tp[j].x, tp[j].y, tp[j].z};
        if (norm2(pk - pq) < eps2) keep = false;
        else if (tp[k].feature != TriFeature::Face) {
          const std::uint32_t tj = wwall[c + j] - nwall;
          if (std::fabs(dot(pk - ta[tj], tf[tj].normal)) < eps) keep = false;
        }
      }
      take[k] = keep;
    }
    // A contact that starts on this step inherits the history of one that ended on a
    // triangle of the same mesh (the closest point moved across an edge): the one whose
    // triangle faces most nearly the same way.
    for (std::uint32_t k = 0; k < nt; ++k) {
      if (!take[k] || w_touch[c + k]) continue;
      const std::uint32_t t = wwall[c + k] - nwall;
      std::uint32_t donor = nt;
      double best = -1.0;
      for (std::uint32_t j = 0; j < nt; ++j) {
        if (take[j] || !w_touch[c + j]) continue;
        const std::uint32_t tj = wwall[c + j] - nwall;
        if (mesh_of[tj] != mesh_of[t]) continue;
        const double al = std::fabs(dot(tf[tj].normal, tf[t].normal));
        if (al > best) best = al, donor = j;
      }
      if (donor == nt) continue;
      w_hist[c + k] = w_hist[c + donor];
      w_hist[c + donor] = {};
      w_touch[c + donor] = 0;
    }
    for (std::uint32_t k = 0; k < nt; ++k) {
      if (!take[k]) {
        if (w_touch[c + k]) {
          w_touch[c + k] = 0;
          w_hist[c + k] = {};
        }
        continue;
      }
      const std::uint32_t t = wwall[c + k] - nwall;
      const double dist = std::sqrt(d2[k]);
      const Vec3 point{tp[k].x, tp[k].y, tp[k].z};
      const Vec3 nrm = (xi - point) * (1.0 / dist);
      const double delta = ri - dist;
      const std::uint16_t m = mesh_of[t];
      emit(i, c + k, nrm, delta, dist, meshes_.velocity_at(m, point), mat[i] * nmat + mesh_mat[m]);
    }
  };
  // All of particle i's wall candidates, in list order (the scalar path; the block path walks
  // a thread's candidates in one flat loop).
  auto walls_of = [&](std::size_t i, auto&& emit) __attribute__((always_inline)) {
    const std::uint32_t wend = wb[i + 1];
    std::uint32_t c = wb[i];
    for (; c < wend && wwall[c] < nwall; ++c) wall_entry(i, c, emit);
    if (c < wend) mesh_entries(i, c, wend, emit);
  };
  // A wall contact evaluated on the spot, its force and torque summed into fi, ti.
  auto evaluate_wall = [&](Vec3& fi, Vec3& ti) {
    return [&](std::size_t i, std::uint32_t c, const Vec3& nrm, double delta, double a, const Vec3& v_wall,
               std::size_t pair) __attribute__((always_inline)) {
      const double ri = rad[i];
      const Vec3 wi = w[i];
      const ContactGeometry geo{nrm, delta, ri, mass[i]};
      const ContactKinematics kin{v[i] - cross(a * wi, nrm) - v_wall, wi};
      const ContactResult r = law.evaluate(geo, kin, table[pair], w_hist[c], dt);
      w_touch[c] = 1;
      fi += r.force;
      ti += r.torque - a * cross(nrm, r.force);
      too_deep = too_deep || delta > limit * ri;
    };
  };
  bool blocked = false;
  if constexpr (kBlockKernel<Law>) {
    if (use_blocks) {
      // The touching pairs of a run of particles gathered into blocks of 64 and evaluated as
      // one vectorised loop (evaluate_block: the scalar path's operations, the same bits);
      // each particle's pair sums build up in fo, to in list order, then its walls follow.
      ContactBlock blk;  // per thread, about 17 KB, uninitialised: only filled entries are read
      std::uint32_t blk_pair[ContactBlock::kSize], blk_owner[ContactBlock::kSize];
      std::uint32_t nb = 0;
      // Particles of one material (the usual case) share one pair's constants: set in every
      // lane once, not copied per contact.
      const bool one_pair = single_material_ >= 0;
      if (one_pair) {
        const auto& pp = table[static_cast<std::size_t>(single_material_) * (nmat + 1)];
        for (int q = 0; q < ContactBlock::kSize; ++q) {
          blk.e_eff[q] = pp.e_eff_pa, blk.g_eff[q] = pp.g_eff_pa, blk.damping[q] = pp.damping_factor;
          blk.friction[q] = pp.friction, blk.tdr[q] = pp.tangential_damping_ratio;
        }
      }
      auto flush = [&] {
        evaluate_block(law, blk, static_cast<int>(nb), dt);
        for (std::uint32_t q = 0; q < nb; ++q) {
          const std::uint32_t c = blk_pair[q], o = blk_owner[q];
          const Vec3 f{blk.fx[q], blk.fy[q], blk.fz[q]};
          p_touch[c] = 1;
          p_hist[c] = {blk.hx[q], blk.hy[q], blk.hz[q]};
          p_force[c] = f;
          p_torque_j[c] = {blk.tjx[q], blk.tjy[q], blk.tjz[q]};
          fo[o] += f;
          to[o] += Vec3{blk.tix[q], blk.tiy[q], blk.tiz[q]};
          too_deep = too_deep || blk.overlap[q] > limit * std::min(blk.ri[q], blk.rj[q]);
        }
        nb = 0;
      };
      for (std::size_t i = i_begin; i < i_end; ++i) {
        fo[i] = {};
        to[i] = {};
      }
      // One flat loop over the block's candidates, not one loop per particle: a particle's
      // candidate count varies at random (0 to 3 for a clump sphere), so the end of each
      // per-particle loop was a mispredicted branch, about one per particle; the owner comes
      // from the pair's own index. The same pairs in the same order: the same bits.
      const std::uint32_t* __restrict p_i = pc.i.data();
      for (std::uint32_t c = ib[i_begin], e = ib[i_end]; c < e; ++c) {
        const std::uint32_t i = p_i[c], j = pj[c];
        const double ri = rad[i], rj = rad[j];
        const Vec3 d = x[i] - x[j];
        const double rsum = ri + rj;
        if (norm2(d) >= rsum * rsum) {
          if (p_touch[c]) {
            p_touch[c] = 0;
            p_hist[c] = {};
          }
          continue;
        }
        const Vec3 wi = w[i], dv = v[i] - v[j], wj = w[j];
        const TangentialHistory h = p_hist[c];
        blk.dx[nb] = d.x, blk.dy[nb] = d.y, blk.dz[nb] = d.z;
        blk.ri[nb] = ri, blk.rj[nb] = rj, blk.r_eff[nb] = r_eff[c], blk.m_eff[nb] = m_eff[c];
        blk.vx[nb] = dv.x, blk.vy[nb] = dv.y, blk.vz[nb] = dv.z;
        blk.wix[nb] = wi.x, blk.wiy[nb] = wi.y, blk.wiz[nb] = wi.z;
        blk.wjx[nb] = wj.x, blk.wjy[nb] = wj.y, blk.wjz[nb] = wj.z;
        if (!one_pair) {
          const auto& pp = table[mat[i] * nmat + mat[j]];
          blk.e_eff[nb] = pp.e_eff_pa, blk.g_eff[nb] = pp.g_eff_pa, blk.damping[nb] = pp.damping_factor;
          blk.friction[nb] = pp.friction, blk.tdr[nb] = pp.tangential_damping_ratio;
        }
        blk.hx[nb] = h.x, blk.hy[nb] = h.y, blk.hz[nb] = h.z;
        blk_pair[nb] = c;
        blk_owner[nb++] = i;
        if (nb == ContactBlock::kSize) flush();
      }
      if (nb) flush();
      // Then the walls, in blocks of their own, added to each particle's sum in list order.
      WallBlock wblk;  // per thread, about 14 KB, uninitialised as blk
      auto flush_walls = [&] {
        evaluate_wall_block(law, wblk, static_cast<int>(nb), dt);
        for (std::uint32_t q = 0; q < nb; ++q) {
          const std::uint32_t c = blk_pair[q], o = blk_owner[q];
          w_hist[c] = {wblk.hx[q], wblk.hy[q], wblk.hz[q]};
          fo[o] += Vec3{wblk.fx[q], wblk.fy[q], wblk.fz[q]};
          to[o] += Vec3{wblk.tix[q], wblk.tiy[q], wblk.tiz[q]};
          too_deep = too_deep || wblk.overlap[q] > limit * wblk.ri[q];
        }
        nb = 0;
      };
      auto queue_wall = [&](std::size_t i, std::uint32_t c, const Vec3& nrm, double delta, double a,
                            const Vec3& v_wall, std::size_t pair) __attribute__((always_inline)) {
        const Vec3 vi = v[i], wi = w[i];
        const auto& pp = table[pair];
        const TangentialHistory h = w_hist[c];
        wblk.nx[nb] = nrm.x, wblk.ny[nb] = nrm.y, wblk.nz[nb] = nrm.z, wblk.overlap[nb] = delta, wblk.arm[nb] = a;
        wblk.ri[nb] = rad[i], wblk.mass[nb] = mass[i];
        wblk.vx[nb] = vi.x, wblk.vy[nb] = vi.y, wblk.vz[nb] = vi.z, wblk.wx[nb] = wi.x, wblk.wy[nb] = wi.y,
        wblk.wz[nb] = wi.z;
        wblk.vwx[nb] = v_wall.x, wblk.vwy[nb] = v_wall.y, wblk.vwz[nb] = v_wall.z;
        wblk.e_eff[nb] = pp.e_eff_pa, wblk.g_eff[nb] = pp.g_eff_pa, wblk.damping[nb] = pp.damping_factor;
        wblk.friction[nb] = pp.friction, wblk.tdr[nb] = pp.tangential_damping_ratio;
        wblk.hx[nb] = h.x, wblk.hy[nb] = h.y, wblk.hz[nb] = h.z;
        w_touch[c] = 1;
        blk_pair[nb] = c;
        blk_owner[nb++] = static_cast<std::uint32_t>(i);
        if (nb == WallBlock::kSize) flush_walls();
      };
      // Flat over the block's wall candidates, as the pairs (most particles have none, the rest
      // one to three walls); a particle's triangles as one range, after its primitive walls.
      const std::uint32_t* __restrict w_part = wc.particle.data();
      for (std::uint32_t c = wb[i_begin], e = wb[i_end]; c < e;) {
        const std::uint32_t i = w_part[c];
        if (wwall[c] < nwall) {
          wall_entry(i, c, queue_wall);
          ++c;
        } else {
          mesh_entries(i, c, wb[i + 1], queue_wall);
          c = wb[i + 1];
        }
      }
      if (nb) flush_walls();
      blocked = true;
    }
  }
  if (!blocked)
    for (std::size_t i = i_begin; i < i_end; ++i) {
      Vec3 fi{};  // gravity is added by the gather (free spheres) or the body
      Vec3 ti{};
      pairs_of(i, fi, ti);
      walls_of(i, evaluate_wall(fi, ti));
      fo[i] = fi;
      to[i] = ti;
    }
  return too_deep;
}

DriftReport Simulation::gather_forces(double kick_dt, bool drift_next) {
  // Adds what each sphere gets as second partner to the partial sums contact_forces left in f
  // and t, then kicks the free spheres. A clump's spheres are summed by their body's pass
  // (body_forces); with clumps only, that pass adds the second-partner slots too, and there is
  // nothing left to do here.
  const std::size_t n = p_.size();
  const bool free_spheres = clump_spheres_ < n;
  const GatherWork work(nl_);
  gather_cost_.resize(static_cast<std::size_t>(omp_get_max_threads()), 0.0);
  update_speeds(gather_cost_, gather_speed_);
  double disp2 = 0.0, finite_check = 0.0;
  bool left = false;
#pragma omp parallel reduction(|| : left) reduction(max : disp2) reduction(+ : finite_check) \
    if (free_spheres && n >= kMinParallelItems)
  {
    const double t_start = omp_get_wtime();
    const auto [k_begin, k_end] =
        free_spheres ? balanced_block(n, work, &gather_speed_) : std::pair<std::size_t, std::size_t>{0, 0};
    gather_pass(k_begin, k_end, kick_dt, drift_next, disp2, left, finite_check);
    record_cost(gather_cost_, omp_get_wtime() - t_start, work(k_end) - work(k_begin));
  }
  bool bad = !std::isfinite(finite_check);
  if (b_.size()) {
    const DriftReport db = body_forces(kick_dt, drift_next, bad, free_spheres);
    disp2 = std::max(disp2, db.max_displacement2_m2);
    left = left || db.left_domain;
  }
  if (bad) fault_nonfinite();
  return {disp2, left};
}

void Simulation::gather_pass(std::size_t k_begin, std::size_t k_end, double kick_dt, bool drift_next,
                             double& disp2, bool& left, double& finite_check) {
  const SecondPartnerSlots slots(nl_.pairs);
  const double* __restrict inv_mass = p_.inv_mass.data();
  const double* __restrict inv_inertia = p_.inv_inertia.data();
  const double* __restrict mass = p_.mass.data();
  const std::uint32_t* __restrict body = p_.body.data();
  const Vec3 g = cfg_.gravity_mps2;
  Vec3* __restrict fo = p_.f.data();
  Vec3* __restrict to = p_.t.data();
  Vec3* __restrict v = p_.v.data();
  Vec3* __restrict w = p_.w.data();
  Vec3* __restrict x = p_.x.data();
  const Vec3* __restrict xb = p_.x_build.data();
  const Vec3 lo = cfg_.domain_min_m, hi = cfg_.domain_max_m;
  const double dt = cfg_.dt_s;
  slots.add_range(k_begin, k_end, fo, to);
  if (kick_dt != 0.0 && drift_next && vector_kicks_) {
    kick_drift_spheres(k_begin, k_end, body, mass, inv_mass, inv_inertia, fo, to, v, w, x, xb, g, kick_dt, dt, lo, hi,
                       disp2, left, finite_check);
    return;
  }
  // The scalar loop: the last step of a step() call (closing kick only), the first forces
  // (no kick), and the tests' reference. Locals: through the references they would be stored
  // every sphere.
  double d2 = disp2, check = finite_check;
  bool out = left;
  for (std::size_t k = k_begin; k < k_end; ++k) {
    if (body[k] != kNoBody) continue;
    Vec3 f = fo[k];
    Vec3 t = to[k];
    // Finiteness summed, not tested per sphere (six compares and branches each, 7 % of this
    // pass): a NaN or an infinity in any component makes the sum non-finite (inf − inf is
    // NaN); a false alarm would need forces near 1e308 N.
    check += (f.x + f.y + f.z) + (t.x + t.y + t.z);
    f += g * mass[k];
    fo[k] = f;
    to[k] = t;
    if (kick_dt == 0.0) continue;
    kick(v[k], w[k], f, t, inv_mass[k], inv_inertia[k], kick_dt);
    if (!drift_next) continue;
    // The next step's opening half kick and drift, fused here: one pass and one thread team
    // fewer per step.
    kick_drift_one(x[k], v[k], w[k], f, t, inv_mass[k], inv_inertia[k], xb[k], kick_dt, dt, lo, hi, d2, out);
  }
  disp2 = d2;
  left = out;
  finite_check = check;
}

DriftReport Simulation::body_forces(double kick_dt, bool drift_next, bool& bad, bool slots_added) {
  const std::size_t nb = b_.size();
  const Vec3 g = cfg_.gravity_mps2;
  const double half = 0.5 * cfg_.dt_s, dt = cfg_.dt_s;
  const Vec3* __restrict x = p_.x.data();
  Vec3* __restrict fs = p_.f.data();
  Vec3* __restrict ts = p_.t.data();
  const SecondPartnerSlots slots(nl_.pairs);
  double disp2 = 0.0;
  bool left = false, nonfinite = false;
  const std::uint32_t* __restrict jb = nl_.pairs.j_begin.data();
  const std::size_t n = p_.size();
  // One thread team: unless the gather did it, the spheres' second-partner slots (blocks of
  // equal work, as in the gather), then the bodies in runs (static schedule).
#pragma omp parallel reduction(|| : nonfinite) if (clump_spheres_ >= kMinParallelItems)
  {
    if (!slots_added) {
      const auto [k_begin, k_end] = balanced_block(n, [&](std::size_t k) { return std::uint64_t{jb[k]} + k; });
      slots.add_range(k_begin, k_end, fs, ts);  // now each sphere's total, kept for output
#pragma omp barrier
    }
    // Runs of 64 bodies, each through three short loops while its bodies are in cache: forces
    // and kicks, the free rotations (vectorised, the same bits as one body at a time), the
    // placement of the spheres (a short loop body lets the CPU overlap one body's work with
    // the next body's). Drifted: new positions. Not drifted (the end of a step() call): the
    // spheres take the body's full-step velocity, like free spheres; positions are unchanged.
    constexpr std::size_t kRun = 64;
    const std::size_t nrun = (nb + kRun - 1) / kRun;
#pragma omp for schedule(static) reduction(max : disp2) reduction(|| : left)
    for (std::size_t r = 0; r < nrun; ++r) {
      const std::size_t b0 = r * kRun, b1 = std::min(nb, b0 + kRun);
      for (std::size_t b = b0; b < b1; ++b) {
        const Vec3 X = b_.x[b];
        Vec3 F = g * b_.mass[b], T{};
        for (std::uint32_t q = b_.sphere_begin[b], e = b_.sphere_begin[b + 1]; q < e; ++q) {
          const std::uint32_t s = b_.sphere_index[q];
          const Vec3 f = fs[s];
          F += f;
          T += ts[s] + cross(x[s] - X, f);
        }
        body_f_[b] = F;
        body_t_[b] = T;
        if (!(is_finite(F) && is_finite(T))) {
          nonfinite = true;
          continue;
        }
        if (kick_dt == 0.0) continue;
        // The torque in the body frame once for both kicks (q does not change between them).
        const Vec3 Tb = rotation_matrix(b_.q[b]).transpose_times(T);
        const double im = b_.inv_mass[b];
        b_.v[b] += F * (kick_dt * im);
        b_.pi[b] += Tb * kick_dt;
        if (!drift_next) continue;
        b_.v[b] += F * (half * im);
        b_.pi[b] += Tb * half;
        b_.x[b] += b_.v[b] * dt;
      }
      if (kick_dt == 0.0) continue;
      if (drift_next) rotate_free_many(&b_.q[b0], &b_.pi[b0], &b_.inv_inertia[b0], b1 - b0, dt);
      for (std::size_t b = b0; b < b1; ++b)
        place_spheres(b_, b, p_, cfg_.domain_min_m, cfg_.domain_max_m, disp2, left);
    }
  }
  // A non-finite sphere force makes its body's sum non-finite (inf − inf is NaN).
  bad = bad || nonfinite;
  return {disp2, left};
}

DriftReport Simulation::body_kick_drift(double half_dt) {
  const std::size_t nb = b_.size();
  const double dt = cfg_.dt_s;
  double disp2 = 0.0;
  bool left = false;
#pragma omp parallel if (clump_spheres_ >= kMinParallelItems)
  {
#pragma omp for schedule(static)
    for (std::size_t b = 0; b < nb; ++b) {
      kick_body(b_, b, body_f_[b], body_t_[b], half_dt);
      b_.x[b] += b_.v[b] * dt;
    }
    rotate_bodies(b_, dt);
#pragma omp for schedule(static) reduction(max : disp2) reduction(|| : left)
    for (std::size_t b = 0; b < nb; ++b)
      place_spheres(b_, b, p_, cfg_.domain_min_m, cfg_.domain_max_m, disp2, left);
  }
  return {disp2, left};
}

DriftReport Simulation::compute_forces(double kick_dt, bool drift_next) {
  const bool too_deep = std::visit([&](const auto& s) { return contact_forces(s); }, law_);
  if (too_deep) fault_overlap();
  const DriftReport d = gather_forces(kick_dt, drift_next);
  forces_valid_ = true;
  return d;
}

std::optional<double> Simulation::wall_distance(std::uint32_t i, std::uint32_t id) const {
  const auto nwall = static_cast<std::uint32_t>(walls_.size());
  if (id < nwall) {
    if (!walls_[id].active) return std::nullopt;
    return closest_point(walls_[id], p_.x[i]).distance;
  }
  const std::uint32_t t = id - nwall;
  if (!mesh_active_[meshes_.mesh_of[t]]) return std::nullopt;
  return norm(p_.x[i] - closest_point_triangle(p_.x[i], meshes_.a[t], meshes_.b[t], meshes_.c[t]).point);
}

std::string Simulation::wall_name(std::uint32_t id) const {
  const auto nwall = static_cast<std::uint32_t>(walls_.size());
  if (id < nwall) return walls_[id].name;
  const std::uint32_t t = id - nwall;
  return fmt::format("{}' triangle '{}", meshes_.meshes[meshes_.mesh_of[t]].name, t - meshes_.first[meshes_.mesh_of[t]]);
}

std::uint16_t Simulation::wall_material(std::uint32_t id) const {
  const auto nwall = static_cast<std::uint32_t>(walls_.size());
  return id < nwall ? walls_[id].material : mesh_material_[meshes_.mesh_of[id - nwall]];
}

void Simulation::fault_overlap() const {
  // Find the worst contact serially for the message (only on the failure path).
  std::string where;
  double best = -1.0;
  const PairContacts& pc = nl_.pairs;
  for (std::size_t c = 0; c < pc.size(); ++c) {
    const std::uint32_t i = pc.i[c], j = pc.j[c];
    const double delta = p_.radius[i] + p_.radius[j] - norm(p_.x[i] - p_.x[j]);
    const double r = delta / std::min(p_.radius[i], p_.radius[j]);
    if (r > best) {
      best = r;
      where = fmt::format("particles {} and {} at ({:.4f}, {:.4f}, {:.4f}) m", p_.tag[i], p_.tag[j],
                          p_.x[i].x, p_.x[i].y, p_.x[i].z);
    }
  }
  const WallContacts& wc = nl_.wall_contacts;
  for (std::size_t c = 0; c < wc.size(); ++c) {
    const std::uint32_t i = wc.particle[c];
    const auto d = wall_distance(i, wc.wall[c]);
    if (!d) continue;
    const double r = (p_.radius[i] - *d) / p_.radius[i];
    if (r > best) {
      best = r;
      where = fmt::format("particle {} and wall '{}' at ({:.4f}, {:.4f}, {:.4f}) m", p_.tag[i],
                          wall_name(wc.wall[c]), p_.x[i].x, p_.x[i].y, p_.x[i].z);
    }
  }
  throw PhysicsFault(fmt::format(
      "step {} (t = {:.6g} s): overlap {:.3g} of the smaller radius between {} exceeds the limit "
      "{:.3g} (limits.max_overlap_ratio). The time step is too large for the impact speed or the "
      "material is too soft: reduce time.dt_s (now {:.3g} s), or raise youngs_modulus_pa.",
      steps_, time_s_, best, where, cfg_.max_overlap_ratio, cfg_.dt_s));
}

void Simulation::fault_nonfinite() const {
  for (std::size_t k = 0; k < p_.size(); ++k) {
    if (!(is_finite(p_.f[k]) && is_finite(p_.t[k]) && is_finite(p_.x[k]) && is_finite(p_.v[k])))
      throw PhysicsFault(fmt::format(
          "step {} (t = {:.6g} s): particle {} has a non-finite force or state (last position "
          "({:.4g}, {:.4g}, {:.4g}) m). The run blew up: reduce time.dt_s (now {:.3g} s) and check "
          "the material constants.",
          steps_, time_s_, p_.tag[k], p_.x[k].x, p_.x[k].y, p_.x[k].z, cfg_.dt_s));
  }
  throw PhysicsFault(fmt::format("step {}: non-finite force", steps_));
}

bool Simulation::begin_step() {
  ++steps_;
  time_s_ = static_cast<double>(steps_) * cfg_.dt_s;  // no accumulated round-off in the clock
  bool walls_changed = false;
  const double ts = time_s_ - schedule_origin_s_;  // schedule time (−inf while held)
  for (Wall& w : walls_)
    if (w.active && ts >= w.remove_at_s) {
      w.active = false;
      walls_changed = true;
    }
  double mesh_disp = 0.0;
  if (!meshes_.meshes.empty()) {
    for (std::size_t m = 0; m < meshes_.meshes.size(); ++m)
      if (mesh_active_[m] && ts >= meshes_.meshes[m].remove_at_s) {
        mesh_active_[m] = 0;
        meshes_.meshes[m].active = false;
        walls_changed = true;
      }
    if (meshes_.update(ts)) mesh_disp = meshes_.max_displacement_since_build();
  }
  // A particle and a mesh may each move half the skin before a pair can be missed.
  return walls_changed || mesh_disp > 0.5 * nl_.skin_m();
}

bool Simulation::needs_rebuild(const DriftReport& d, bool schedule_changed) const {
  return schedule_changed || d.left_domain || 4.0 * d.max_displacement2_m2 > nl_.skin_m() * nl_.skin_m();
}

template <class Law>
Simulation::TeamRun Simulation::team_steps(const LawState<Law>& st, std::uint64_t first, std::uint64_t nsteps) {
  const std::size_t n = p_.size();
  const auto nt_max = static_cast<std::size_t>(omp_get_max_threads());
  contact_cost_.resize(nt_max, 0.0);
  gather_cost_.resize(nt_max, 0.0);
  update_speeds(contact_cost_, contact_speed_);
  update_speeds(gather_cost_, gather_speed_);
  // What each thread hands the others at the two barriers of a step, a cache line each.
  struct alignas(64) Lane {
    double disp2, finite_check, contact_s, gather_s, contact_work, gather_work;
    bool too_deep, left;
  };
  std::vector<Lane> lanes(nt_max);
  const double half = 0.5 * cfg_.dt_s;
  const ContactWork cwork(nl_);
  const GatherWork gwork(nl_);
  bool schedule_changed = false;
  TeamRun run{};
  std::uint64_t done = 0;
#pragma omp parallel if (n >= kMinParallelItems)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    const auto [cb, ce] = balanced_block(n, cwork, &contact_speed_);
    const auto [gb, ge] = balanced_block(n, gwork, &gather_speed_);
    Lane& me = lanes[t];
    me.contact_work = static_cast<double>(cwork(ce) - cwork(cb));
    me.gather_work = static_cast<double>(gwork(ge) - gwork(gb));
    double contact_s = 0.0, gather_s = 0.0;
    for (std::uint64_t s = first;; ++s) {
      const double t0 = omp_get_wtime();
      me.too_deep = contact_pass(st, cb, ce);
      const double t1 = omp_get_wtime();
      contact_s += t1 - t0;
      if (nt > 1) team_barrier();
      bool deep = false;
      for (std::size_t u = 0; u < nt; ++u) deep = deep || lanes[u].too_deep;
      if (deep) {
        if (t == 0) run = {s, false, TeamRun::kOverlap};
        break;
      }
      const bool drift_next = s + 1 < nsteps;
      double d2 = 0.0, check = 0.0;
      bool left = false;
      gather_pass(gb, ge, half, drift_next, d2, left, check);
      me.disp2 = d2, me.left = left, me.finite_check = check;
      gather_s += omp_get_wtime() - t1;
      // The next step's clock and wall schedules, while the other threads gather: nothing in
      // the gather reads them, and the next contact pass comes after the barrier.
      if (t == 0 && drift_next) schedule_changed = begin_step();
      if (nt > 1) team_barrier();
      DriftReport d;
      check = 0.0;
      for (std::size_t u = 0; u < nt; ++u) {
        d.max_displacement2_m2 = std::max(d.max_displacement2_m2, lanes[u].disp2);
        d.left_domain = d.left_domain || lanes[u].left;
        check += lanes[u].finite_check;
      }
      const std::uint64_t steps_done = s + 1 - first;
      if (!std::isfinite(check)) {
        if (t == 0) run = {s, false, TeamRun::kNonFinite}, done = steps_done;
        break;
      }
      const bool rebuild = drift_next && needs_rebuild(d, schedule_changed);
      if (!drift_next || rebuild || steps_done >= kTeamSteps) {
        if (t == 0) run = {s + 1, rebuild, TeamRun::kNone}, done = steps_done;
        break;
      }
    }
    me.contact_s = contact_s, me.gather_s = gather_s;
  }
  forces_valid_ = true;
  // A non-finite step stops the run as step s, as in the split path: thread 0 had already
  // moved the clock to s + 1 (the schedules it ran no longer matter).
  if (run.fault == TeamRun::kNonFinite && run.next + 1 < nsteps) {
    --steps_;
    time_s_ = static_cast<double>(steps_) * cfg_.dt_s;
  }
  // Each thread's cost per unit of work over the run, smoothed over runs (half the last value,
  // half this run's) as record_cost smooths it over steps in the split path.
  if (lanes.size() > 1 && done > 0 && n >= kMinParallelItems) {
    const auto steps = static_cast<double>(done);
    for (std::size_t u = 0; u < lanes.size(); ++u) {
      auto smooth = [](double& cost, double sample) { cost = cost > 0.0 ? 0.5 * cost + 0.5 * sample : sample; };
      if (lanes[u].contact_work) smooth(contact_cost_[u], lanes[u].contact_s / (steps * lanes[u].contact_work));
      if (lanes[u].gather_work) smooth(gather_cost_[u], lanes[u].gather_s / (steps * lanes[u].gather_work));
    }
  }
  return run;
}

void Simulation::step(std::uint64_t nsteps) {
  const double dt = cfg_.dt_s;
  const double half = 0.5 * dt;
  if (!forces_valid_) {
    rebuild();
    compute_forces(0.0, false);
  }
  DriftReport d;
  bool drifted = false;  // the previous step's gather already did this step's kick and drift
  bool begun = false;    // step s's clock and schedules already ran, in a thread team's run
  bool rebuild_next = false;
  for (std::uint64_t s = 0; s < nsteps;) {
    if (!drifted) {
      d = kick_drift(p_, half, dt, cfg_.domain_min_m, cfg_.domain_max_m, kMinParallelItems);
      if (b_.size()) {
        const DriftReport db = body_kick_drift(half);
        d.max_displacement2_m2 = std::max(d.max_displacement2_m2, db.max_displacement2_m2);
        d.left_domain = d.left_domain || db.left_domain;
      }
    }
    if (!begun) rebuild_next = needs_rebuild(d, begin_step());
    if (rebuild_next) rebuild();
    if (team_steps_ && b_.size() == 0) {
      // Free spheres: steps in one thread team until a rebuild, a fault or the end.
      const TeamRun r = std::visit([&](const auto& st) { return team_steps(st, s, nsteps); }, law_);
      if (r.fault == TeamRun::kOverlap) fault_overlap();
      if (r.fault == TeamRun::kNonFinite) fault_nonfinite();
      s = r.next;
      drifted = begun = true;
      rebuild_next = r.rebuild;
      continue;
    }
    drifted = s + 1 < nsteps;
    d = compute_forces(half, drifted);
    begun = false;
    ++s;
  }
}

EnergyReport Simulation::kinetic_energy() const {
  EnergyReport e;
  for (std::size_t k = 0; k < p_.size(); ++k) {
    if (p_.body[k] != kNoBody) continue;
    e.translational_j += 0.5 * p_.mass[k] * norm2(p_.v[k]);
    e.rotational_j += 0.5 * p_.inertia[k] * norm2(p_.w[k]);
  }
  for (std::size_t b = 0; b < b_.size(); ++b) {
    e.translational_j += 0.5 * b_.mass[b] * norm2(b_.v[b]);
    const Vec3 pi = b_.pi[b], ii = b_.inv_inertia[b];
    e.rotational_j += 0.5 * (pi.x * pi.x * ii.x + pi.y * pi.y * ii.y + pi.z * pi.z * ii.z);
  }
  return e;
}

double Simulation::contact_elastic_energy_j() const {
  return std::visit(
      [&](const auto& s) {
        const std::size_t nmat = materials_.size();
        double e = 0.0;
        const PairContacts& pc = nl_.pairs;
        for (std::size_t c = 0; c < pc.size(); ++c) {
          const std::uint32_t i = pc.i[c], j = pc.j[c];
          const double ri = p_.radius[i], rj = p_.radius[j];
          const double delta = ri + rj - norm(p_.x[i] - p_.x[j]);
          if (delta <= 0) continue;
          const ContactGeometry g{{}, delta, ri * rj / (ri + rj), 0.0};
          e += s.law.normal_energy(g, s.pairs[p_.material[i] * nmat + p_.material[j]]);
        }
        const WallContacts& wc = nl_.wall_contacts;
        for (std::size_t c = 0; c < wc.size(); ++c) {
          const std::uint32_t i = wc.particle[c];
          if (!wc.touching[c]) continue;  // a mesh triangle dropped as a duplicate is not touching
          const auto d = wall_distance(i, wc.wall[c]);
          if (!d || *d >= p_.radius[i]) continue;
          const ContactGeometry g{{}, p_.radius[i] - *d, p_.radius[i], 0.0};
          e += s.law.normal_energy(g, s.pairs[p_.material[i] * nmat + wall_material(wc.wall[c])]);
        }
        return e;
      },
      law_);
}

Vec3 Simulation::linear_momentum() const {
  Vec3 m{};
  for (std::size_t k = 0; k < p_.size(); ++k)
    if (p_.body[k] == kNoBody) m += p_.v[k] * p_.mass[k];
  for (std::size_t b = 0; b < b_.size(); ++b) m += b_.v[b] * b_.mass[b];
  return m;
}

Vec3 Simulation::angular_momentum() const {
  Vec3 l{};
  for (std::size_t k = 0; k < p_.size(); ++k)
    if (p_.body[k] == kNoBody) l += cross(p_.x[k], p_.v[k] * p_.mass[k]) + p_.w[k] * p_.inertia[k];
  for (std::size_t b = 0; b < b_.size(); ++b)
    l += cross(b_.x[b], b_.v[b] * b_.mass[b]) + rotate(b_.q[b], b_.pi[b]);
  return l;
}

double Simulation::total_mass_kg() const {
  double m = 0;
  for (std::size_t k = 0; k < p_.size(); ++k)
    if (p_.body[k] == kNoBody) m += p_.mass[k];
  return std::accumulate(b_.mass.begin(), b_.mass.end(), m);
}

std::vector<std::uint32_t> Simulation::contact_counts() const {
  std::vector<std::uint32_t> c(p_.size(), 0);
  const PairContacts& pc = nl_.pairs;
  for (std::size_t k = 0; k < pc.size(); ++k)
    if (pc.touching[k]) {
      ++c[pc.i[k]];
      ++c[pc.j[k]];
    }
  const WallContacts& wc = nl_.wall_contacts;
  for (std::size_t k = 0; k < wc.size(); ++k)
    if (wc.touching[k]) ++c[wc.particle[k]];
  return c;
}

std::size_t Simulation::touching_contacts() const {
  std::size_t s = 0;
  for (auto t : nl_.pairs.touching) s += t;
  for (auto t : nl_.wall_contacts.touching) s += t;
  return s;
}

std::uint64_t Simulation::state_hash() const {
  std::vector<std::uint32_t> order(p_.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return p_.tag[a] < p_.tag[b]; });
  StateHash h;
  h.add(time_s_);
  for (auto k : order) {
    h.add(p_.tag[k]);
    h.add(p_.x[k]);
    h.add(p_.v[k]);
    h.add(p_.w[k]);
  }
  std::vector<std::uint32_t> border(b_.size());
  std::iota(border.begin(), border.end(), 0u);
  std::sort(border.begin(), border.end(), [&](auto a, auto b) { return b_.tag[a] < b_.tag[b]; });
  for (auto b : border) {
    h.add(b_.tag[b]);
    h.add(b_.x[b]);
    h.add(b_.v[b]);
    h.add(Vec3{b_.q[b].x, b_.q[b].y, b_.q[b].z});
    h.add(b_.q[b].w);
    h.add(b_.pi[b]);
  }
  return h.value();
}

}  // namespace talus
