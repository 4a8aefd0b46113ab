#include "engine/simulation.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "integrate/verlet.hpp"

namespace talus {

namespace {
// This thread's contiguous block [begin, end) of 0..n-1 such that every thread of the team gets
// an equal share of work_before(n); work_before(k) is the (monotone) work of items 0..k-1.
template <class Work>
std::pair<std::size_t, std::size_t> balanced_block(std::size_t n, const Work& work_before) {
  const auto nt = static_cast<std::uint64_t>(omp_get_num_threads());
  const auto t = static_cast<std::uint64_t>(omp_get_thread_num());
  const std::uint64_t total = work_before(n);
  auto start = [&](std::uint64_t part) {
    const std::uint64_t target = total * part / nt;
    std::size_t lo = 0, hi = n;  // first k with work_before(k) >= target
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (work_before(mid) < target) lo = mid + 1;
      else hi = mid;
    }
    return lo;
  };
  return {start(t), t + 1 == nt ? n : start(t + 1)};
}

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
                       std::vector<Wall> walls, Particles particles)
    : cfg_(cfg), materials_(std::move(materials)), walls_(std::move(walls)),
      p_(std::move(particles)), nl_(cfg.skin_m) {
  materials_.finalize();
  std::visit(
      [&](const auto& law) {
        using L = std::decay_t<decltype(law)>;
        law_ = LawState<L>{law, pair_table<L>(materials_)};
      },
      model);
}

std::string Simulation::contact_model_name() const {
  return std::visit([](const auto& s) -> std::string { return s.law.name(); }, law_);
}

void Simulation::rebuild() {
  nl_.save_history(p_);
  // Particles outside the domain are removed here, and only here, and always counted.
  std::vector<char> out(p_.size(), 0);
  bool any = false;
  for (std::size_t k = 0; k < p_.size(); ++k) {
    if (!inside_box(p_.x[k], cfg_.domain_min_m, cfg_.domain_max_m)) {
      out[k] = 1;
      any = true;
      lost_mass_kg_ += p_.mass[k];
      ++lost_count_;
    }
  }
  if (any) p_.remove_flagged(out);
  nl_.build(p_, walls_);
}

template <class Law>
bool Simulation::contact_forces(const LawState<Law>& s) {
  const Law& law = s.law;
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
  const std::uint16_t* __restrict wwall = wc.wall.data();
  std::uint8_t* __restrict w_touch = wc.touching.data();
  TangentialHistory* __restrict w_hist = wc.history.data();
  const Wall* walls = walls_.data();
  const Vec3 g = cfg_.gravity_mps2;
  const std::size_t n = p_.size();

  // One pass per particle i over the pairs it owns (j > i) and its wall contacts: i's share is
  // summed on the spot (gravity first, then pairs, then walls, always in list order), and only
  // what partner j needs, the force and j's torque, goes into the pair's slot for the gather.
  // Each slot and each particle is written by one thread whatever the schedule.
  // Threads get contiguous blocks of equal work (owned candidates + 1 per particle), not of
  // equal particle count: the owned half-list is much longer in the dense part of the pile.
  auto work_before = [&](std::size_t k) { return std::uint64_t{ib[k]} + wb[k] + k; };
#pragma omp parallel reduction(|| : too_deep) if (n >= kMinParallelItems)
  {
  const auto [i_begin, i_end] = balanced_block(n, work_before);
  for (std::size_t i = i_begin; i < i_end; ++i) {
    const Vec3 xi = x[i], vi = v[i], wi = w[i];
    const double ri = rad[i];
    Vec3 fi = g * mass[i];
    Vec3 ti{};
    for (std::uint32_t c = ib[i], e = ib[i + 1]; c < e; ++c) {
      const std::uint32_t j = pj[c];
      const Vec3 d = xi - x[j];
      const double dist2 = norm2(d);
      const double rj = rad[j];
      const double rsum = ri + rj;
      if (dist2 >= rsum * rsum) {
        if (p_touch[c]) {  // the contact just ended
          p_touch[c] = 0;
          p_hist[c] = {};
          p_force[c] = {};
          p_torque_j[c] = {};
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
    for (std::uint32_t c = wb[i], e = wb[i + 1]; c < e; ++c) {
      const Wall& wall = walls[wwall[c]];
      const WallPoint q = wall.active ? closest_point(wall, xi) : WallPoint{{}, ri};
      const double delta = ri - q.distance;
      if (delta <= 0.0) {
        if (w_touch[c]) {
          w_touch[c] = 0;
          w_hist[c] = {};
        }
        continue;
      }
      const Vec3& nrm = q.normal;
      const double a = q.distance;  // lever arm to the contact point on the wall surface
      const ContactGeometry geo{nrm, delta, ri, mass[i]};
      const ContactKinematics kin{vi - cross(a * wi, nrm) - wall.velocity_mps, wi};
      const ContactResult r =
          law.evaluate(geo, kin, table[mat[i] * nmat + wall.material], w_hist[c], dt);
      w_touch[c] = 1;
      fi += r.force;
      ti += r.torque - a * cross(nrm, r.force);
      too_deep = too_deep || delta > limit * ri;
    }
    fo[i] = fi;
    to[i] = ti;
  }
  }  // omp parallel
  return too_deep;
}

DriftReport Simulation::gather_forces(double kick_dt, bool drift_next) {
  // Adds the contacts each particle is second partner of (CSR, fixed order) to the partial sums
  // contact_forces left in f and t, then kicks. Slots of non-touching pairs hold zero force and
  // torque, so the sums need no branch.
  const PairContacts& pc = nl_.pairs;
  const std::uint32_t* __restrict jb = pc.j_begin.data();
  const std::uint32_t* __restrict jp = pc.j_pairs.data();
  const Vec3* __restrict pf = pc.force.data();
  const Vec3* __restrict ptj = pc.torque_j.data();
  const double* __restrict inv_mass = p_.inv_mass.data();
  const double* __restrict inv_inertia = p_.inv_inertia.data();
  Vec3* __restrict fo = p_.f.data();
  Vec3* __restrict to = p_.t.data();
  Vec3* __restrict v = p_.v.data();
  Vec3* __restrict w = p_.w.data();
  Vec3* __restrict x = p_.x.data();
  const Vec3* __restrict xb = p_.x_build.data();
  const Vec3 lo = cfg_.domain_min_m, hi = cfg_.domain_max_m;
  const double dt = cfg_.dt_s;
  const std::size_t n = p_.size();
  bool bad = false;
  double disp2 = 0.0;
  bool left = false;
  auto work_before = [&](std::size_t k) { return std::uint64_t{jb[k]} + k; };
#pragma omp parallel reduction(|| : bad, left) reduction(max : disp2) if (n >= kMinParallelItems)
  {
  const auto [k_begin, k_end] = balanced_block(n, work_before);
  for (std::size_t k = k_begin; k < k_end; ++k) {
    Vec3 f = fo[k];
    Vec3 t = to[k];
    for (std::uint32_t q = jb[k], e = jb[k + 1]; q < e; ++q) {
      const std::uint32_t c = jp[q];
      f -= pf[c];
      t += ptj[c];
    }
    fo[k] = f;
    to[k] = t;
    bad = bad || !(is_finite(f) && is_finite(t));
    if (kick_dt == 0.0) continue;
    kick(v[k], w[k], f, t, inv_mass[k], inv_inertia[k], kick_dt);
    if (!drift_next) continue;
    // The next step's opening half kick and drift, fused here: one pass and one thread team
    // fewer per step.
    kick_drift_one(x[k], v[k], w[k], f, t, inv_mass[k], inv_inertia[k], xb[k], kick_dt, dt, lo, hi,
                   disp2, left);
  }
  }  // omp parallel
  if (bad) fault_nonfinite();
  return {disp2, left};
}

DriftReport Simulation::compute_forces(double kick_dt, bool drift_next) {
  const bool too_deep = std::visit([&](const auto& s) { return contact_forces(s); }, law_);
  if (too_deep) fault_overlap();
  const DriftReport d = gather_forces(kick_dt, drift_next);
  forces_valid_ = true;
  return d;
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
    const Wall& w = walls_[wc.wall[c]];
    if (!w.active) continue;
    const double r = (p_.radius[i] - closest_point(w, p_.x[i]).distance) / p_.radius[i];
    if (r > best) {
      best = r;
      where = fmt::format("particle {} and wall '{}' at ({:.4f}, {:.4f}, {:.4f}) m", p_.tag[i],
                          w.name, p_.x[i].x, p_.x[i].y, p_.x[i].z);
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

void Simulation::step(std::uint64_t nsteps) {
  const double dt = cfg_.dt_s;
  const double half = 0.5 * dt;
  if (!forces_valid_) {
    rebuild();
    compute_forces(0.0, false);
  }
  DriftReport d;
  bool drifted = false;  // the previous step's gather already did this step's kick and drift
  for (std::uint64_t s = 0; s < nsteps; ++s) {
    if (!drifted) d = kick_drift(p_, half, dt, cfg_.domain_min_m, cfg_.domain_max_m, kMinParallelItems);
    ++steps_;
    time_s_ = static_cast<double>(steps_) * dt;  // no accumulated round-off in the clock

    bool walls_changed = false;
    for (Wall& w : walls_)
      if (w.active && time_s_ >= w.remove_at_s) {
        w.active = false;
        walls_changed = true;
      }
    if (walls_changed || d.left_domain || 4.0 * d.max_displacement2_m2 > nl_.skin_m() * nl_.skin_m())
      rebuild();

    drifted = s + 1 < nsteps;
    d = compute_forces(half, drifted);
  }
}

EnergyReport Simulation::kinetic_energy() const {
  EnergyReport e;
  for (std::size_t k = 0; k < p_.size(); ++k) {
    e.translational_j += 0.5 * p_.mass[k] * norm2(p_.v[k]);
    e.rotational_j += 0.5 * p_.inertia[k] * norm2(p_.w[k]);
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
          const Wall& w = walls_[wc.wall[c]];
          if (!w.active) continue;
          const double delta = p_.radius[i] - closest_point(w, p_.x[i]).distance;
          if (delta <= 0) continue;
          const ContactGeometry g{{}, delta, p_.radius[i], 0.0};
          e += s.law.normal_energy(g, s.pairs[p_.material[i] * nmat + w.material]);
        }
        return e;
      },
      law_);
}

Vec3 Simulation::linear_momentum() const {
  Vec3 m{};
  for (std::size_t k = 0; k < p_.size(); ++k) m += p_.v[k] * p_.mass[k];
  return m;
}

double Simulation::total_mass_kg() const {
  return std::accumulate(p_.mass.begin(), p_.mass.end(), 0.0);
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
  return h.value();
}

}  // namespace talus
