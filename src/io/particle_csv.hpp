#pragma once
#include <istream>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace talus {

/// One particle as a CSV row gives it; `where` is "file:line" for messages.
struct ParticleRow {
  Vec3 position_m, velocity_mps, angular_velocity_radps;
  double radius_m = 0;
  std::string material, where;
};

/// Reads particles from CSV: a header line naming the columns
/// x,y,z,vx,vy,vz,wx,wy,wz,radius,material (any order; v and w columns optional).
/// Throws InputError naming file, line and column on bad rows.
/// `cited`: where the file is named (file:line: key), for the messages of read_input_file.
std::vector<ParticleRow> read_particle_csv(const std::string& path, const std::string& cited = "");
/// The same from a stream (`path` names it in messages).
std::vector<ParticleRow> parse_particle_csv(std::istream& in, const std::string& path);

}  // namespace talus
