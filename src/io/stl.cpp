#include "io/stl.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "core/error.hpp"
#include "core/input_file.hpp"

namespace talus {
namespace {

class VertexMerger {
 public:
  explicit VertexMerger(TriangleMesh& m) : m_(m) {}
  std::uint32_t id(const Vec3& v) {
    const auto key = std::make_tuple(v.x, v.y, v.z);
    auto it = ids_.find(key);
    if (it != ids_.end()) return it->second;
    const auto k = static_cast<std::uint32_t>(m_.vertices.size());
    m_.vertices.push_back(v);
    ids_.emplace(key, k);
    return k;
  }

 private:
  TriangleMesh& m_;
  std::map<std::tuple<double, double, double>, std::uint32_t> ids_;
};

}  // namespace

TriangleMesh parse_stl(const std::string& s, const std::string& name) {
  if (s.empty()) throw InputError(fmt::format("error: {}: the STL file is empty", name));
  TriangleMesh m;
  VertexMerger merge(m);
  std::uint32_t count = 0;
  if (s.size() >= 84) std::memcpy(&count, s.data() + 80, 4);
  const bool binary = s.size() >= 84 && s.size() == 84 + 50ull * count;
  if (binary) {
    for (std::uint32_t t = 0; t < count; ++t) {
      const char* rec = s.data() + 84 + 50ull * t;
      std::array<std::uint32_t, 3> tri{};
      for (int v = 0; v < 3; ++v) {
        float f[3];
        std::memcpy(f, rec + 12 + 12 * v, 12);
        tri[v] = merge.id({f[0], f[1], f[2]});
      }
      m.triangles.push_back(tri);
    }
    return m;
  }
  if (s.compare(0, 5, "solid") != 0) {
    if (s.size() >= 84)
      throw InputError(fmt::format(
          "error: {}: not an STL file: it does not start with \"solid\" (ASCII) and its size, {} bytes, "
          "is not 84 + 50 × {} (binary, as its header says): truncated or another format",
          name, s.size(), count));
    throw InputError(fmt::format("error: {}: not an STL file ({} bytes)", name, s.size()));
  }
  std::istringstream in(s);
  std::string line;
  int ln = 0, in_facet = 0;
  std::array<std::uint32_t, 3> tri{};
  while (std::getline(in, line)) {
    ++ln;
    std::istringstream ls(line);
    std::string word;
    if (!(ls >> word)) continue;
    if (word == "vertex") {
      Vec3 v;
      if (!(ls >> v.x >> v.y >> v.z) || !is_finite(v))
        throw InputError(fmt::format("error: {}:{}: expected \"vertex x y z\" with three finite numbers, got \"{}\"",
                                     name, ln, line));
      if (in_facet >= 3)
        throw InputError(fmt::format("error: {}:{}: a facet has more than three vertices", name, ln));
      tri[in_facet++] = merge.id(v);
    } else if (word == "endfacet") {
      if (in_facet != 3)
        throw InputError(fmt::format("error: {}:{}: a facet ends with {} vertices, expected 3", name, ln, in_facet));
      m.triangles.push_back(tri);
      in_facet = 0;
    } else if (word != "solid" && word != "facet" && word != "outer" && word != "endloop" &&
               word != "endsolid") {
      throw InputError(fmt::format("error: {}:{}: unexpected \"{}\" in an ASCII STL file", name, ln, word));
    }
  }
  if (m.triangles.empty()) throw InputError(fmt::format("error: {}: the STL file has no triangles", name));
  return m;
}

TriangleMesh read_stl(const std::string& path, const std::string& cited) {
  static constexpr InputFileKind kStl{"an STL file", 2 * kGiB, "50 bytes a triangle in binary STL"};
  return parse_stl(read_input_file(path, kStl, cited), path);
}

std::string stl_binary(const TriangleMesh& m, const std::string& header) {
  std::string s(80, ' ');
  std::memcpy(s.data(), header.data(), std::min<std::size_t>(header.size(), 80));
  const auto n = static_cast<std::uint32_t>(m.triangles.size());
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : m.triangles) {
    const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
    const Vec3 nrm = normalized(cross(b - a, c - a));
    float f[12] = {static_cast<float>(nrm.x), static_cast<float>(nrm.y), static_cast<float>(nrm.z),
                   static_cast<float>(a.x), static_cast<float>(a.y), static_cast<float>(a.z),
                   static_cast<float>(b.x), static_cast<float>(b.y), static_cast<float>(b.z),
                   static_cast<float>(c.x), static_cast<float>(c.y), static_cast<float>(c.z)};
    s.append(reinterpret_cast<const char*>(f), 48);
    s.append(2, '\0');
  }
  return s;
}

std::string stl_ascii(const TriangleMesh& m, const std::string& solid) {
  std::string s = "solid " + solid + "\n";
  for (const auto& t : m.triangles) {
    const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
    const Vec3 n = normalized(cross(b - a, c - a));
    s += fmt::format("  facet normal {:.9g} {:.9g} {:.9g}\n    outer loop\n", n.x, n.y, n.z);
    for (const Vec3* v : {&a, &b, &c}) s += fmt::format("      vertex {:.17g} {:.17g} {:.17g}\n", v->x, v->y, v->z);
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid " + solid + "\n";
}

}  // namespace talus
