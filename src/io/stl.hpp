#pragma once
// STL surfaces, ASCII and binary. Reading merges vertices with identical coordinates so that
// triangles share edges (the mesh checks and the contact patch logic rely on it).
#include <string>

#include "geometry/mesh.hpp"

namespace talus {

/// Throws InputError naming the file and what is wrong (missing, empty, truncated, not STL,
/// a bad line of an ASCII file with its number).
TriangleMesh read_stl(const std::string& path, const std::string& cited = "");
TriangleMesh parse_stl(const std::string& bytes, const std::string& name);
std::string stl_binary(const TriangleMesh& m, const std::string& header);
std::string stl_ascii(const TriangleMesh& m, const std::string& solid_name);

}  // namespace talus
