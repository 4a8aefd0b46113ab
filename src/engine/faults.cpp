// Fault reports: what the run stops with when it becomes unphysical (an overlap beyond the
// limit, a non-finite force or state), found serially on the failure path only, and the
// names of walls and triangles for messages.
#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <tuple>

#include "contact/hertz_theory.hpp"
#include "core/error.hpp"
#include "engine/decomposition.hpp"
#include "engine/simulation.hpp"
#include "neighbor/touching.hpp"

namespace talus {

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


bool Simulation::record_deep_overlaps() {
  // Serial, on flagged steps only: the deepest contact with what it needs for the advice.
  struct Deepest {
    double ratio = -1.0;
    // The speed of the impact this overlap would be the end of (its approach speed now plus
    // the energy its spring holds), and the Hertz contact time at that speed.
    double impact_mps = 0.0, contact_time_s = 0.0;
    std::string where, moving_wall;
    // Where it comes in one process's scan (pairs by their first particle's key, then walls):
    // of equal overlaps on several ranks the first.
    std::uint64_t order_kind = 0, order_key = 0, order_partner = 0;
  } best;
  auto impact = [&](double m_eff, double r_eff, double e_eff, double overlap, double vn) {
    const double v_spring = hertz_impact_speed_mps(m_eff, r_eff, e_eff, overlap), v_now = std::max(vn, 0.0);
    best.impact_mps = std::sqrt(v_spring * v_spring + v_now * v_now);
    best.contact_time_s = best.impact_mps > 0.0 ? hertz_contact_time_s(m_eff, r_eff, e_eff, best.impact_mps) : 0.0;
  };
  std::uint64_t over01 = 0, over025 = 0;
  auto note = [&](double ratio, auto&& describe) {
    over01 += ratio > DeepOverlaps::kDeepOverlapRatio;
    over025 += ratio > DeepOverlaps::kVeryDeepOverlapRatio;
    if (ratio > best.ratio) best.ratio = ratio, describe();
  };
  // Only the contacts this step's pass found touching (most candidates do not touch).
  const PairContacts& pc = nl_.pairs;
  auto on_pair = [&](std::size_t c, std::uint32_t i, std::uint32_t j) {
    if (dd_ && p_.body[i] == kGhostSphere) return;  // the rank of its first particle counts it
    const Vec3 d = p_.x[i] - p_.x[j];
    const double dist = norm(d);
    const double ratio = (p_.radius[i] + p_.radius[j] - dist) / std::min(p_.radius[i], p_.radius[j]);
    if (ratio <= 0.0) return;
    note(ratio, [&] {
      const double vn = dist > 0.0 ? -dot(p_.v[i] - p_.v[j], d) / dist : 0.0;
      impact(pc.m_eff[c], pc.r_eff[c], materials_.pair(p_.material[i], p_.material[j]).e_eff_pa,
             p_.radius[i] + p_.radius[j] - dist, vn);
      best.moving_wall.clear();
      best.where = fmt::format("particles {} and {} at ({:.4f}, {:.4f}, {:.4f}) m", p_.tag[i], p_.tag[j], p_.x[i].x,
                               p_.x[i].y, p_.x[i].z);
      if (dd_) best.order_kind = 0, best.order_key = dd_->key[i], best.order_partner = dd_->key[j];
    });
  };
  auto on_wall = [&](std::size_t, std::uint32_t i, std::uint32_t id) {
    const auto dist = wall_distance(i, id);
    if (!dist) return;
    const double ratio = (p_.radius[i] - *dist) / p_.radius[i];
    if (ratio <= 0.0) return;
    note(ratio, [&] {
      const Vec3 v_wall = id < walls_.size() ? walls_[id].velocity_mps : Vec3{};
      // The wall's normal is not at hand here: the whole relative speed, an upper bound.
      impact(p_.mass[i], p_.radius[i], materials_.pair(p_.material[i], wall_material(id)).e_eff_pa,
             p_.radius[i] - *dist, norm(p_.v[i] - v_wall));
      best.moving_wall = norm(v_wall) > 0.0 || id >= walls_.size() ? wall_name(id) : std::string();
      best.where = fmt::format("particle {} and wall '{}' at ({:.4f}, {:.4f}, {:.4f}) m", p_.tag[i], wall_name(id),
                               p_.x[i].x, p_.x[i].y, p_.x[i].z);
      if (dd_) best.order_kind = 1, best.order_key = dd_->key[i], best.order_partner = id;
    });
  };
  for_each_touching(pc, nl_.wall_contacts, on_pair, on_wall);
  if (dd_ && !dd_->comm.serial()) {
    // Every rank's deepest and counts: the deepest of all (the first in one process's scan of
    // equal ones), the counts summed.
    std::string mine;
    auto put = [&](const auto& v) { mine.append(reinterpret_cast<const char*>(&v), sizeof v); };
    put(best.ratio), put(best.impact_mps), put(best.contact_time_s), put(best.order_kind), put(best.order_key);
    put(best.order_partner), put(over01), put(over025);
    put(best.where.size()), put(best.moving_wall.size());
    mine += best.where + best.moving_wall;
    over01 = over025 = 0;
    bool first = true;
    for (const std::string& m : dd_->comm.allgather(mine)) {
      std::size_t at = 0;
      auto get = [&](auto& v) { std::memcpy(&v, m.data() + at, sizeof v), at += sizeof v; };
      Deepest d;
      std::uint64_t o1 = 0, o25 = 0;
      std::size_t nw = 0, nm = 0;
      get(d.ratio), get(d.impact_mps), get(d.contact_time_s), get(d.order_kind), get(d.order_key);
      get(d.order_partner), get(o1), get(o25), get(nw), get(nm);
      d.where = m.substr(at, nw), d.moving_wall = m.substr(at + nw, nm);
      over01 += o1, over025 += o25;
      const auto order = [](const Deepest& x) { return std::tuple(x.order_kind, x.order_key, x.order_partner); };
      if (first || d.ratio > best.ratio || (d.ratio == best.ratio && d.ratio >= 0.0 && order(d) < order(best))) best = d;
      first = false;
    }
  }
  if (over01 > 0) ++deep_.steps_over_01;
  if (over025 > 0) ++deep_.steps_over_025;
  deep_.contacts_over_01 += over01, deep_.contacts_over_025 += over025;
  // The advice follows the likely cause: particles placed overlapping, a step too large for
  // the impact (dt beyond a tenth of its Hertz contact time, so the step overshoots), or else
  // an impact or load too hard for the material, which Hertz theory itself gives.
  auto advice = [&] {
    if (steps_ == 0)  // the first forces, before any motion
      return std::string("the particles were placed overlapping: check the insertion or the particle list");
    if (best.contact_time_s > 0.0 && cfg_.dt_s > 0.1 * best.contact_time_s)
      return fmt::format("the time step is too large for this impact: at {:.3g} m/s the Hertz contact lasts {:.3g} s, "
                         "so reduce time.dt_s (now {:.3g} s) below {:.3g} s",
                         best.impact_mps, best.contact_time_s, cfg_.dt_s, 0.1 * best.contact_time_s);
    return fmt::format("the material is too soft for this impact: Hertz theory gives this overlap to an impact at "
                       "{:.3g} m/s (or the same load at rest){}, whatever the time step (its contact lasts {:.3g} s, "
                       "{:.0f} steps); raise youngs_modulus_pa where it matters, or check where the speed comes from",
                       best.impact_mps,
                       best.moving_wall.empty() ? "" : fmt::format(" against the moving wall '{}'", best.moving_wall),
                       best.contact_time_s, best.contact_time_s / cfg_.dt_s);
  };
  if (best.ratio > deep_.largest_ratio) {
    deep_.largest_ratio = best.ratio, deep_.largest_time_s = time_s_, deep_.largest_step = steps_;
    deep_.largest_where = best.where;
    deep_.largest_cause = advice();
  }
  if (!(best.ratio > cfg_.max_overlap_ratio)) return false;
  overlap_fault_ = fmt::format(
      "step {} (t = {:.6g} s): overlap {:.3g} of the smaller radius between {} exceeds the limit {:.3g} "
      "(limits.max_overlap_ratio): {}.",
      steps_, time_s_, best.ratio, best.where, cfg_.max_overlap_ratio, deep_.largest_cause);
  return true;
}

void Simulation::fault_overlap() const { throw PhysicsFault(overlap_fault_); }

void Simulation::fault_nonfinite() const {
  for (std::size_t k = 0; k < p_.size(); ++k) {
    if (dd_ && p_.body[k] == kGhostSphere) continue;  // its owner reports it
    if (!(is_finite(p_.f[k]) && is_finite(p_.t[k]) && is_finite(p_.x[k]) && is_finite(p_.v[k]))) {
      const std::string why = fmt::format(
          "step {} (t = {:.6g} s): particle {} has a non-finite force or state (last position "
          "({:.4g}, {:.4g}, {:.4g}) m). The run blew up: reduce time.dt_s (now {:.3g} s) and check "
          "the material constants.",
          steps_, time_s_, p_.tag[k], p_.x[k].x, p_.x[k].y, p_.x[k].z, cfg_.dt_s);
      if (dd_) throw_collective(why, dd_->key[k]);
      throw PhysicsFault(why);
    }
  }
  const std::string why = fmt::format("step {}: non-finite force", steps_);
  if (dd_) throw_collective(why, ~std::uint64_t{0} - 1);
  throw PhysicsFault(why);
}

}  // namespace talus
