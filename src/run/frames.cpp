#include "run/frames.hpp"

#include <fmt/format.h>

#include "io/atomic_file.hpp"
#include "run/camera.hpp"

namespace talus {

void FrameWriter::series(const char* name, const std::vector<PvdEntry>& entries) const {
  std::vector<PvdEntry> shifted = entries;
  for (PvdEntry& x : shifted) x.time_s -= origin_s_;
  write_file_atomic((out_ / name).string(), pvd_collection(shifted));
}

void FrameWriter::write(const Simulation& sim) {
  if (!enabled_ || last_step_ == sim.steps()) return;
  last_step_ = sim.steps();
  const std::string name = fmt::format("particles_{:06d}.vtp", particles_.size());
  write_file_atomic((out_ / name).string(), vtp_particles(sim.particles(), sim.bodies(), sim.contact_counts()));
  particles_.push_back({sim.time_s(), name});
  series("particles.pvd", particles_);
  const std::string wname = fmt::format("walls_{:06d}.vtp", walls_.size());
  write_file_atomic((out_ / wname).string(), vtp_walls(sim.walls(), sim.meshes()));
  walls_.push_back({sim.time_s(), wname});
  series("walls.pvd", walls_);
  if (forces_) {
    std::vector<ContactLine> lines;
    for (const FieldContact& c : field_contacts(sim, sim.contact_force_list()))
      lines.push_back({c.centre_i_m, c.point_m, c.wall ? c.point_m : c.centre_j_m, c.normal, c.force_n, c.wall});
    const std::string fname = fmt::format("forces_{:06d}.vtp", forces_series_.size());
    write_file_atomic((out_ / fname).string(), vtp_contact_lines(lines));
    forces_series_.push_back({sim.time_s(), fname});
    series("forces.pvd", forces_series_);
  }
  if (sim.bodies().size() == 0 && clumps_.empty()) return;
  const std::string cname = fmt::format("clumps_{:06d}.vtp", clumps_.size());
  write_file_atomic((out_ / cname).string(), vtp_clumps(sim.bodies()));
  clumps_.push_back({sim.time_s(), cname});
  series("clumps.pvd", clumps_);
}

}  // namespace talus
