// The Simulation's state for checkpoints: one transfer_state() lists every member that the
// next step reads, for saving and for loading alike (io/archive.hpp). What is derived from the
// scenario (materials, the law and its pair table, wall and mesh geometry) is rebuilt from it
// and only checked; what the steps change is saved as raw bytes, so a resumed run continues
// with the same bits. Thread speeds (ThreadSpeeds) are left out on purpose: they only place
// the thread blocks, which no result depends on.
#include <stdexcept>
#include <string>

#include "engine/simulation.hpp"
#include "io/archive.hpp"

namespace talus {
namespace {

template <class Ar>
void transfer(Ar& ar, Particles& p) {
  ar(p.x), ar(p.v), ar(p.w), ar(p.f), ar(p.t), ar(p.x_build);
  ar(p.radius), ar(p.mass), ar(p.inv_mass), ar(p.inertia), ar(p.inv_inertia);
  ar(p.material), ar(p.tag), ar(p.body), ar(p.offset), ar(p.carry), ar(p.next_tag);
  const std::size_t n = p.x.size();
  for (std::size_t len : {p.v.size(), p.w.size(), p.f.size(), p.t.size(), p.radius.size(), p.mass.size(),
                          p.inv_mass.size(), p.inertia.size(), p.inv_inertia.size(), p.material.size(),
                          p.tag.size(), p.body.size(), p.offset.size()})
    if (len != n) throw CheckpointError("checkpoint: particle arrays of unequal length (damaged)");
}

template <class Ar>
void transfer(Ar& ar, Bodies& b) {
  ar(b.x), ar(b.v), ar(b.q), ar(b.pi), ar(b.inertia), ar(b.inv_inertia), ar(b.mass), ar(b.inv_mass);
  ar(b.tag), ar(b.shape), ar(b.sphere_begin), ar(b.sphere_index), ar(b.next_tag);
}

template <class Ar>
void transfer(Ar& ar, DeepOverlaps& d) {
  ar(d.largest_ratio), ar(d.largest_time_s), ar(d.largest_step), ar(d.largest_where), ar(d.largest_cause);
  ar(d.steps_over_01), ar(d.steps_over_025), ar(d.contacts_over_01), ar(d.contacts_over_025);
}

// Sizes fixed by the scenario: written when saving, compared when loading.
template <class Ar>
void same_size(Ar& ar, std::uint64_t n, const char* what) {
  if constexpr (Ar::kReading) ar.expect(n, what);
  else ar(n);
}

}  // namespace

template <class Ar>
void Simulation::transfer_state(Ar& ar) {
  same_size(ar, materials_.size(), "the number of materials");
  same_size(ar, walls_.size(), "the number of walls");
  same_size(ar, meshes_.meshes.size(), "the number of meshes");
  same_size(ar, meshes_.size(), "the number of mesh triangles");
  same_size(ar, static_cast<std::uint64_t>(law_.index()), "the contact law");
  transfer_clock(ar);
  transfer(ar, p_);
  transfer(ar, b_);
  ar(body_f_), ar(body_t_), ar(clump_spheres_), ar(single_material_);
  if (body_f_.size() != b_.size() || body_t_.size() != b_.size() || b_.sphere_begin.size() != b_.size() + 1)
    throw CheckpointError("checkpoint: body arrays of unequal length (damaged)");
  nl_.transfer(ar);
  transfer_surroundings(ar);
}

template <class Ar>
void Simulation::transfer_clock(Ar& ar) {
  ar(time_s_), ar(schedule_origin_s_), ar(steps_), ar(forces_valid_);
}

template <class Ar>
void Simulation::transfer_surroundings(Ar& ar) {
  // Walls and meshes: the schedules' effects (removed or not, where the moving ones are).
  for (Wall& w : walls_) ar(w.active);
  for (MeshWall& m : meshes_.meshes) ar(m.active);
  ar(mesh_active_);
  ar(meshes_.a), ar(meshes_.b), ar(meshes_.c), ar(meshes_.frame);
  ar(meshes_.velocity), ar(meshes_.omega), ar(meshes_.pivot), ar(meshes_.angle);
  ar(meshes_.build_offset), ar(meshes_.build_angle);
  if (mesh_active_.size() != meshes_.meshes.size() || meshes_.a.size() != meshes_.frame.size() ||
      meshes_.angle.size() != meshes_.meshes.size())
    throw CheckpointError("checkpoint: mesh arrays that do not fit the scenario's meshes (damaged)");
  transfer(ar, deep_);
  ar(lost_mass_kg_), ar(lost_count_), ar(losses_);
}

void Simulation::save_state(ArchiveOut& ar) const {
  if (dd_) return const_cast<Simulation*>(this)->save_state_gathered(ar, false);
  const_cast<Simulation*>(this)->transfer_state(ar);
}

void Simulation::save_observed_state(ArchiveOut& ar) const {
  if (dd_) return const_cast<Simulation*>(this)->save_state_gathered(ar, true);
  const_cast<Simulation*>(this)->transfer_state(ar);
}

void Simulation::load_state(ArchiveIn& ar) {
  if (dd_) throw std::logic_error("Simulation::load_state: load into one process's Simulation, then decompose()");
  transfer_state(ar);
}

template void Simulation::transfer_state(ArchiveOut&);
template void Simulation::transfer_clock(ArchiveOut&);
template void Simulation::transfer_clock(ArchiveIn&);
template void Simulation::transfer_surroundings(ArchiveOut&);
template void Simulation::transfer_surroundings(ArchiveIn&);

}  // namespace talus
