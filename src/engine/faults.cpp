// Fault reports: what the run stops with when it becomes unphysical (an overlap beyond the
// limit, a non-finite force or state), found serially on the failure path only, and the
// names of walls and triangles for messages.
#include <fmt/format.h>

#include "core/error.hpp"
#include "engine/simulation.hpp"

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

}  // namespace talus
