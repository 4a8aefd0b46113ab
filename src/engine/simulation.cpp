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
    const Vec3& x = p_.x[k];
    if (x.x < cfg_.domain_min_m.x || x.y < cfg_.domain_min_m.y || x.z < cfg_.domain_min_m.z ||
        x.x > cfg_.domain_max_m.x || x.y > cfg_.domain_max_m.y || x.z > cfg_.domain_max_m.z) {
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
  const Vec3* x = p_.x.data();
  const Vec3* v = p_.v.data();
  const Vec3* w = p_.w.data();
  const double* rad = p_.radius.data();
  const double* mass = p_.mass.data();
  const std::uint16_t* mat = p_.material.data();
  // Overlap guard as a comparison (no division per contact); the fault path finds the culprit.
  const double limit = cfg_.max_overlap_ratio;
  bool too_deep = false;

  const std::size_t np = nl_.pairs.size();
  const std::uint32_t* __restrict pi = nl_.pairs.i.data();
  const std::uint32_t* __restrict pj = nl_.pairs.j.data();
  const double* __restrict r_eff = nl_.pairs.r_eff.data();
  const double* __restrict m_eff = nl_.pairs.m_eff.data();
  const SlotRefs ps = SlotRefs::of(nl_.pairs);
  const std::size_t nw = nl_.wall_contacts.size();
  const std::uint32_t* __restrict wpart = nl_.wall_contacts.particle.data();
  const std::uint16_t* __restrict wwall = nl_.wall_contacts.wall.data();
  const SlotRefs ws = SlotRefs::of(nl_.wall_contacts);
  const Wall* walls = walls_.data();
  // One parallel region for both lists: the slots are independent, so no barrier in between.
  // Static blocks: dynamic or guided chunks measured slower on the 2-core VM (see
  // bench/README.md). Each slot is written by one thread whatever the schedule.
#pragma omp parallel reduction(|| : too_deep) if (np + nw >= kMinParallelItems)
  {
#pragma omp for schedule(static) nowait
  for (std::size_t c = 0; c < np; ++c) {
    const std::uint32_t i = pi[c], j = pj[c];
    const Vec3 d = x[i] - x[j];
    const double dist2 = norm2(d);
    const double ri = rad[i], rj = rad[j];
    const double rsum = ri + rj;
    if (dist2 >= rsum * rsum) {
      ps.miss(c);
      continue;
    }
    const double dist = std::sqrt(dist2);
    const Vec3 n = d * (1.0 / dist);
    const double delta = rsum - dist;
    const double ai = ri - 0.5 * delta, aj = rj - 0.5 * delta;
    const ContactGeometry g{n, delta, r_eff[c], m_eff[c]};
    const ContactKinematics k{v[i] - v[j] - cross(ai * w[i] + aj * w[j], n), w[i] - w[j]};
    const ContactResult r = law.evaluate(g, k, table[mat[i] * nmat + mat[j]], ps.history[c], dt);
    // Lever arms from each centre to the contact point: −a_i n and +a_j n.
    const Vec3 nxf = cross(n, r.force);
    ps.touching[c] = 1;
    ps.force[c] = r.force;
    ps.torque_i[c] = r.torque - ai * nxf;
    ps.torque_j[c] = -r.torque - aj * nxf;
    too_deep = too_deep || delta > limit * std::min(ri, rj);
  }

#pragma omp for schedule(static) nowait
  for (std::size_t c = 0; c < nw; ++c) {
    const std::uint32_t i = wpart[c];
    const Wall& wall = walls[wwall[c]];
    const double ri = rad[i];
    const WallPoint q = wall.active ? closest_point(wall, x[i]) : WallPoint{{}, ri};
    const double delta = ri - q.distance;
    if (delta <= 0.0) {
      ws.miss(c);
      continue;
    }
    const Vec3& n = q.normal;
    const double a = q.distance;  // lever arm to the contact point on the wall surface
    const ContactGeometry g{n, delta, ri, mass[i]};
    const ContactKinematics k{v[i] - cross(a * w[i], n) - wall.velocity_mps, w[i]};
    const ContactResult r =
        law.evaluate(g, k, table[mat[i] * nmat + wall.material], ws.history[c], dt);
    ws.touching[c] = 1;
    ws.force[c] = r.force;
    ws.torque_i[c] = r.torque - a * cross(n, r.force);
    too_deep = too_deep || delta > limit * ri;
  }
  }  // omp parallel
  return too_deep;
}

void Simulation::gather_forces(double kick_dt) {
  // Raw pointers: the compiler cannot prove the vectors' internals unchanged by the stores, and
  // would reload them in every inner iteration. Slots of non-touching candidates hold zero
  // force and torque, so the sums need no branch.
  const PairContacts& pc = nl_.pairs;
  const WallContacts& wc = nl_.wall_contacts;
  const std::uint32_t* __restrict ib = pc.i_begin.data();
  const std::uint32_t* __restrict jb = pc.j_begin.data();
  const std::uint32_t* __restrict jp = pc.j_pairs.data();
  const std::uint32_t* __restrict wb = wc.begin.data();
  const Vec3* __restrict pf = pc.force.data();
  const Vec3* __restrict pti = pc.torque_i.data();
  const Vec3* __restrict ptj = pc.torque_j.data();
  const Vec3* __restrict wf = wc.force.data();
  const Vec3* __restrict wt = wc.torque.data();
  const double* __restrict mass = p_.mass.data();
  const double* __restrict inv_mass = p_.inv_mass.data();
  const double* __restrict inv_inertia = p_.inv_inertia.data();
  Vec3* __restrict fo = p_.f.data();
  Vec3* __restrict to = p_.t.data();
  Vec3* __restrict v = p_.v.data();
  Vec3* __restrict w = p_.w.data();
  const std::size_t n = p_.size();
  const Vec3 g = cfg_.gravity_mps2;
  bool bad = false;
#pragma omp parallel for schedule(static) reduction(|| : bad) if (n >= kMinParallelItems)
  for (std::size_t k = 0; k < n; ++k) {
    Vec3 f = g * mass[k];
    Vec3 t{};
    for (std::uint32_t c = ib[k], e = ib[k + 1]; c < e; ++c) {
      f += pf[c];
      t += pti[c];
    }
    for (std::uint32_t q = jb[k], e = jb[k + 1]; q < e; ++q) {
      const std::uint32_t c = jp[q];
      f -= pf[c];
      t += ptj[c];
    }
    for (std::uint32_t c = wb[k], e = wb[k + 1]; c < e; ++c) {
      f += wf[c];
      t += wt[c];
    }
    fo[k] = f;
    to[k] = t;
    bad = bad || !(is_finite(f) && is_finite(t));
    if (kick_dt != 0.0) kick(v[k], w[k], f, t, inv_mass[k], inv_inertia[k], kick_dt);
  }
  if (bad) fault_nonfinite();
}

void Simulation::compute_forces(double kick_dt) {
  const bool too_deep = std::visit([&](const auto& s) { return contact_forces(s); }, law_);
  if (too_deep) fault_overlap();
  gather_forces(kick_dt);
  forces_valid_ = true;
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
    compute_forces(0.0);
  }
  for (std::uint64_t s = 0; s < nsteps; ++s) {
    const DriftReport d =
        kick_drift(p_, half, dt, cfg_.domain_min_m, cfg_.domain_max_m, kMinParallelItems);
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

    compute_forces(half);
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

double Simulation::potential_energy_j() const {
  double e = 0.0;
  for (std::size_t k = 0; k < p_.size(); ++k) e -= p_.mass[k] * dot(cfg_.gravity_mps2, p_.x[k]);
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
