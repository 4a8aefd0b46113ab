#include "io/particle_csv.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "core/input_file.hpp"

namespace talus {
namespace {
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r' && c != ' ' && c != '\t') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}
}  // namespace

std::vector<ParticleRow> read_particle_csv(const std::string& path, const std::string& cited) {
  static constexpr InputFileKind kCsv{"a particle CSV file", 4 * kGiB, "about 100 bytes a particle"};
  const std::string text = read_input_file(path, kCsv, cited);
  TextStream in(text);
  return parse_particle_csv(in, path);
}

std::vector<ParticleRow> parse_particle_csv(std::istream& in, const std::string& path) {
  std::string line;
  std::vector<std::string> errors;
  std::map<std::string, std::size_t> col;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line[0] != '#') break;
  }
  const auto header = split(line);
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* req : {"x", "y", "z", "radius", "material"})
    if (!col.count(req))
      throw InputError(fmt::format("error: {}:{}: header lacks column '{}' (needs x,y,z,radius,"
                                   "material; optional vx,vy,vz,wx,wy,wz)", path, lineno, req));
  std::vector<ParticleRow> out;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    const auto f = split(line);
    if (f.size() != header.size()) {
      errors.push_back(fmt::format("error: {}:{}: {} fields, header has {}", path, lineno, f.size(), header.size()));
      continue;
    }
    auto num = [&](const char* name, double def) {
      auto it = col.find(name);
      if (it == col.end()) return def;
      const std::string& s = f[it->second];
      double v = 0;
      auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (ec != std::errc() || p != s.data() + s.size()) {
        errors.push_back(fmt::format("error: {}:{}: column '{}' = '{}' is not a number", path, lineno, name, s));
        return def;
      }
      if (!std::isfinite(v)) {  // an infinite spin ran to the end with a null energy
        errors.push_back(fmt::format("error: {}:{}: column '{}' = '{}' must be finite", path, lineno, name, s));
        return def;
      }
      return v;
    };
    ParticleRow p;
    p.where = fmt::format("{}:{}", path, lineno);
    p.position_m = {num("x", 0), num("y", 0), num("z", 0)};
    p.velocity_mps = {num("vx", 0), num("vy", 0), num("vz", 0)};
    p.angular_velocity_radps = {num("wx", 0), num("wy", 0), num("wz", 0)};
    p.radius_m = num("radius", 0);
    p.material = f[col["material"]];
    if (!(p.radius_m > 0))
      errors.push_back(fmt::format("error: {}:{}: radius = {} — must be > 0 m", path, lineno, p.radius_m));
    out.push_back(p);
  }
  if (!errors.empty()) throw InputError(errors);
  return out;
}

}  // namespace talus
