#pragma once
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

namespace talus {

/// Reads particles from CSV: a header line naming the columns
/// x,y,z,vx,vy,vz,wx,wy,wz,radius,material (any order; v and w columns optional).
/// Throws InputError naming file, line and column on bad rows.
std::vector<ParticleDef> read_particle_csv(const std::string& path);

}  // namespace talus
