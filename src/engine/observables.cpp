// What a run reports and the tests check: energies, momenta, mass, contact counts and the
// state hash. None of these is on the time step's path.
#include <algorithm>
#include <cstring>
#include <numeric>

#include "core/hash.hpp"
#include "engine/decomposition.hpp"
#include "engine/simulation.hpp"
#include "neighbor/touching.hpp"

namespace talus {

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
        for_each_touching(
            nl_.pairs, nl_.wall_contacts,
            [&](std::size_t c, std::uint32_t i, std::uint32_t j) {
              const double delta = p_.radius[i] + p_.radius[j] - norm(p_.x[i] - p_.x[j]);
              if (delta <= 0) return;
              const ContactGeometry g{{}, delta, nl_.pairs.r_eff[c], 0.0};
              e += s.law.normal_energy(g, s.pairs[p_.material[i] * nmat + p_.material[j]]);
            },
            [&](std::size_t, std::uint32_t i, std::uint32_t id) {  // a duplicate triangle is not touching
              const auto d = wall_distance(i, id);
              if (!d || *d >= p_.radius[i]) return;
              const ContactGeometry g{{}, p_.radius[i] - *d, p_.radius[i], 0.0};
              e += s.law.normal_energy(g, s.pairs[p_.material[i] * nmat + wall_material(id)]);
            });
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
  for_each_touching(
      nl_.pairs, nl_.wall_contacts, [&](std::size_t, std::uint32_t i, std::uint32_t j) { ++c[i], ++c[j]; },
      [&](std::size_t, std::uint32_t i, std::uint32_t) { ++c[i]; });
  return c;
}

std::size_t Simulation::touching_contacts() const {
  std::size_t s = 0;
  for_each_touching(
      nl_.pairs, nl_.wall_contacts, [&](std::size_t, std::uint32_t, std::uint32_t) { ++s; },
      [&](std::size_t, std::uint32_t, std::uint32_t) { ++s; });
  return s;
}

std::uint64_t Simulation::state_hash() const {
  // Decomposed: every rank's own particles and bodies, gathered, then hashed as one process
  // would (in tag order, so the same on any number of ranks).
  struct SphereState {
    std::uint32_t tag;
    Vec3 x, v, w;
  };
  struct BodyState {
    std::uint32_t tag;
    Vec3 x, v;
    Quat q;
    Vec3 pi;
  };
  std::vector<SphereState> spheres;
  std::vector<BodyState> bodies;
  for (std::size_t k = 0; k < p_.size(); ++k)
    if (p_.body[k] != kGhostSphere) spheres.push_back({p_.tag[k], p_.x[k], p_.v[k], p_.w[k]});
  for (std::size_t b = 0; b < b_.size(); ++b) bodies.push_back({b_.tag[b], b_.x[b], b_.v[b], b_.q[b], b_.pi[b]});
  if (dd_ && !dd_->comm.serial()) {
    std::string mine;
    const std::uint64_t ns = spheres.size();
    mine.append(reinterpret_cast<const char*>(&ns), sizeof ns);
    if (!spheres.empty()) mine.append(reinterpret_cast<const char*>(spheres.data()), spheres.size() * sizeof(SphereState));
    if (!bodies.empty()) mine.append(reinterpret_cast<const char*>(bodies.data()), bodies.size() * sizeof(BodyState));
    spheres.clear(), bodies.clear();
    for (const std::string& m : dd_->comm.allgather(mine)) {
      std::uint64_t c = 0;
      std::memcpy(&c, m.data(), sizeof c);
      const std::size_t at = sizeof c + c * sizeof(SphereState);
      spheres.resize(spheres.size() + c);
      if (c) std::memcpy(spheres.data() + spheres.size() - c, m.data() + sizeof c, c * sizeof(SphereState));
      const std::size_t nb = (m.size() - at) / sizeof(BodyState);
      bodies.resize(bodies.size() + nb);
      if (nb) std::memcpy(bodies.data() + bodies.size() - nb, m.data() + at, nb * sizeof(BodyState));
    }
  }
  std::sort(spheres.begin(), spheres.end(), [](const auto& a, const auto& b) { return a.tag < b.tag; });
  std::sort(bodies.begin(), bodies.end(), [](const auto& a, const auto& b) { return a.tag < b.tag; });
  StateHash h;
  h.add(time_s_);
  for (const SphereState& s : spheres) {
    h.add(s.tag);
    h.add(s.x);
    h.add(s.v);
    h.add(s.w);
  }
  for (const BodyState& b : bodies) {
    h.add(b.tag);
    h.add(b.x);
    h.add(b.v);
    h.add(Vec3{b.q.x, b.q.y, b.q.z});
    h.add(b.q.w);
    h.add(b.pi);
  }
  return h.value();
}

}  // namespace talus
