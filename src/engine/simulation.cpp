// The Simulation: its state, and step() as the order of the passes (ARCHITECTURE.md, "One
// time step, in order"). The passes: contact_pass.hpp, forces.cpp, team_steps.cpp,
// integrate/, neighbor/.
#include "engine/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "engine/contact_pass.hpp"
#include "engine/decomposition.hpp"
#include "integrate/body_pass.hpp"
#include "integrate/verlet.hpp"
#include "neighbor/bucket_sort.hpp"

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
    place_spheres(b_, b, p_, cfg_.domain_min_m, cfg_.domain_max_m, d2, left);
  }
  std::visit(
      [&](const auto& law) {
        using L = std::decay_t<decltype(law)>;
        law_ = LawState<L>{law, pair_table<L>(materials_)};
        nl_.keep_rolling_springs(L::Rolling::kHasHistory);
      },
      model);
}

void Simulation::index_body_spheres() {
  const std::uint32_t nb = static_cast<std::uint32_t>(b_.size());
  // Bodies in the order of their first sphere, which is spatial after the neighbour re-sort:
  // the body passes then walk the sphere arrays almost sequentially.
  if (nb > 1) {
    std::vector<std::uint32_t> first(nb, std::numeric_limits<std::uint32_t>::max());
    for (std::size_t k = p_.size(); k-- > 0;)
      if (is_clump_sphere(p_.body[k])) first[p_.body[k]] = static_cast<std::uint32_t>(k);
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
      if (is_clump_sphere(b)) b = new_index[b];
  }
  // Spheres of each body in increasing index order: a fixed summation order per body.
  std::vector<std::uint32_t> key(p_.size());
  clump_spheres_ = 0;
  for (std::size_t k = 0; k < p_.size(); ++k) {
    key[k] = is_clump_sphere(p_.body[k]) ? p_.body[k] : nb;  // free spheres and ghosts: no body
    clump_spheres_ += is_clump_sphere(p_.body[k]);
  }
  bucket_sort(key, nb + 1, b_.sphere_begin, b_.sphere_index);
  b_.sphere_begin.resize(nb + 1);
  b_.sphere_index.resize(b_.sphere_begin[nb]);
}

std::string Simulation::contact_model_name() const {
  return std::visit(
      [](const auto& s) -> std::string {
        using L = std::decay_t<decltype(s.law)>;
        return std::string(s.law.name()) + " (tangential " + L::Tangential::name() + ", rolling " + L::Rolling::name() +
               ")";
      },
      law_);
}

ContactScene Simulation::contact_scene() {
  return {p_,
          nl_,
          walls_,
          meshes_,
          mesh_active_.data(),
          mesh_material_.data(),
          materials_.size(),
          cfg_.dt_s,
          std::min(cfg_.max_overlap_ratio, DeepOverlaps::kDeepOverlapRatio),  // flag for record_deep_overlaps
          single_material_,
          execution_.block_contacts,
          execution_.block_contacts_unvectorised};
}

BodyStep Simulation::body_step(double kick_dt, bool drift_next) const {
  return {cfg_.gravity_mps2, kick_dt, 0.5 * cfg_.dt_s, cfg_.dt_s, drift_next, cfg_.domain_min_m, cfg_.domain_max_m};
}

void Simulation::remove_outside() {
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
}

void Simulation::rebuild() {
  if (dd_) return rebuild_decomposed();
  nl_.save_history(p_);
  remove_outside();
  nl_.build(p_, walls_, meshes_);
  meshes_.mark_build();
  single_material_ = p_.size() ? p_.material[0] : -1;
  for (const std::uint16_t m : p_.material)
    if (m != single_material_) single_material_ = -1;
  if (!b_.size() && clump_spheres_ == 0) return;
  index_body_spheres();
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

// One step, in order: (1) opening half kick and drift, (2) the clock and the wall and mesh
// schedules, (3) the neighbour check and rebuild, (4) the contact pass, (5) the gather and
// closing half kick of free spheres, (6) the body pass of clumps. Inside one call, 5 and 6 also
// do the next step's 1 (fused, the same arithmetic), and free spheres run 4, 5 and the next
// step's 1-2 for many steps in one thread team (team_steps.cpp).
void Simulation::step(std::uint64_t nsteps) {
  const double half = 0.5 * cfg_.dt_s;
  // Ranks: the time between two calls (rank 0's observers, the others' wait for its next
  // command) is not this rank's work, and stays out of its measured speed.
  struct StepClock {
    Decomposition* dd;
    explicit StepClock(Decomposition* d) : dd(d) {
      if (dd && dd->left_step_at_s >= 0.0) dd->outside_s += omp_get_wtime() - dd->left_step_at_s;
    }
    ~StepClock() {
      if (dd) dd->left_step_at_s = omp_get_wtime();
    }
  } clock(dd_.get());
  if (!forces_valid_) {  // the first forces, before any kick
    rebuild();
    compute_forces(0.0, false);
  }
  DriftReport d;
  bool drifted = false;  // the previous step's gather already did this step's kick and drift
  bool begun = false;    // step s's clock and schedules already ran, in a thread team's run
  bool rebuild_next = false;
  for (std::uint64_t s = 0; s < nsteps;) {
    if (!drifted) d = opening_kick_drift();                       // 1
    if (!begun) {                                                  // 2
      const bool schedule_changed = begin_step();
      rebuild_next = needs_rebuild(dd_ && !d.all_ranks ? reduce_drift(d) : d, schedule_changed);
    }
    if (rebuild_next) rebuild();                                   // 3
    else if (dd_) exchange_ghosts();                               //   (ranks: the ghosts' new state)
    if (execution_.team_steps && b_.size() == 0 && !dd_) {         // 4, 5, next 1-2: many steps
      const TeamRun r = run_team_steps(s, nsteps);
      if (r.fault == TeamRun::kOverlap) fault_overlap();
      if (r.fault == TeamRun::kNonFinite) fault_nonfinite();
      s = r.next;
      drifted = begun = true;
      rebuild_next = r.rebuild;
      continue;
    }
    drifted = s + 1 < nsteps;
    d = compute_forces(half, drifted);                             // 4, 5, 6 (and next 1)
    begun = false;
    ++s;
  }
}

DriftReport Simulation::opening_kick_drift() {
  const double dt = cfg_.dt_s, half = 0.5 * dt;
  DriftReport d = kick_drift(p_, half, dt, cfg_.domain_min_m, cfg_.domain_max_m, kMinParallelItems);
  if (b_.size())
    body_kick_drift(b_, p_, body_f_, body_t_, body_step(half, true), clump_spheres_ >= kMinParallelItems,
                    d.max_displacement2_m2, d.left_domain);
  return d;
}

}  // namespace talus
