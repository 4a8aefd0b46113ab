#include "calibrate/shape_fit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <numeric>
#include <sstream>

#include "core/error.hpp"
#include "core/input_file.hpp"

namespace talus {

namespace {

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r\"");
  const auto e = s.find_last_not_of(" \t\r\"");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(trim(f));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

}  // namespace

std::vector<RockMeasurement> read_rocks_csv(const std::string& path) {
  static constexpr InputFileKind kRocks{"a CSV of measured rocks: a, b, c, mass", 64 * kMiB, "one short line a rock"};
  const std::string text = read_input_file(path, kRocks);
  TextStream in(text);
  std::vector<std::string> errors;
  std::vector<RockMeasurement> rocks;
  std::string line;
  int n = 0, ia = -1, ib = -1, ic = -1, im = -1;
  bool header = false;
  while (std::getline(in, line)) {
    ++n;
    if (line.size() > 10000) {
      errors.push_back(fmt::format("error: {}:{}: a line of {} characters; each rock is one short line", path, n, line.size()));
      break;
    }
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::vector<std::string> f = split(line);
    if (!header) {
      header = true;
      for (int k = 0; k < static_cast<int>(f.size()); ++k) {
        const std::string& h = f[static_cast<std::size_t>(k)];
        if (h == "a" || h == "a_mm") ia = k;
        if (h == "b" || h == "b_mm") ib = k;
        if (h == "c" || h == "c_mm") ic = k;
        if (h == "mass" || h == "mass_g") im = k;
      }
      for (auto [idx, name] : {std::pair{ia, "a"}, std::pair{ib, "b"}, std::pair{ic, "c"}})
        if (idx < 0)
          errors.push_back(fmt::format("error: {}:{}: no column '{}' in the header: give a, b, c (the three axes, mm) "
                                       "and optionally mass (g)", path, n, name));
      if (!errors.empty()) break;
      continue;
    }
    RockMeasurement r;
    r.line = n;
    double v[4] = {0, 0, 0, 0};
    bool ok = true;
    int q = 0;
    for (auto [idx, name] : {std::pair{ia, "a"}, std::pair{ib, "b"}, std::pair{ic, "c"}, std::pair{im, "mass"}}) {
      const int slot = q++;
      if (idx < 0) continue;
      const std::string cell = idx < static_cast<int>(f.size()) ? f[static_cast<std::size_t>(idx)] : "";
      char* end = nullptr;
      const double x = std::strtod(cell.c_str(), &end);
      if (cell.empty() || end != cell.c_str() + cell.size() || !std::isfinite(x) || !(x > 0.0) || x > 1e6) {
        errors.push_back(fmt::format("error: {}:{}: column '{}' = \"{}\": must be a positive number ({})", path, n, name, cell,
                                     std::string(name) == "mass" ? "g" : "mm"));
        ok = false;
        continue;
      }
      v[slot] = x;
    }
    if (!ok) continue;
    double ax[3] = {v[0] * 1e-3, v[1] * 1e-3, v[2] * 1e-3};
    std::sort(ax, ax + 3, std::greater<double>());
    r.a_m = ax[0], r.b_m = ax[1], r.c_m = ax[2];
    if (im >= 0) r.mass_kg = v[3] * 1e-3;
    rocks.push_back(r);
    if (rocks.size() > 1000000) {
      errors.push_back(fmt::format("error: {}: more than a million rocks", path));
      break;
    }
  }
  if (!header && errors.empty()) errors.push_back(fmt::format("error: {}: empty: a header (a,b,c[,mass]) and a line per rock", path));
  if (errors.empty() && rocks.empty()) errors.push_back(fmt::format("error: {}: a header but no rocks", path));
  if (!errors.empty()) {
    if (errors.size() > 20) {
      const std::size_t more = errors.size() - 20;
      errors.resize(20);
      errors.push_back(fmt::format("... and {} more", more));
    }
    throw InputError(errors);
  }
  return rocks;
}

ShapeFit fit_shape(const std::vector<RockMeasurement>& rocks, int classes) {
  ShapeFit f;
  f.rocks = rocks.size();
  const double n = static_cast<double>(rocks.size());
  for (const auto& r : rocks) f.b_over_a += r.b_m / r.a_m / n, f.c_over_a += r.c_m / r.a_m / n;
  for (const auto& r : rocks) {
    f.b_over_a_sd += std::pow(r.b_m / r.a_m - f.b_over_a, 2) / n;
    f.c_over_a_sd += std::pow(r.c_m / r.a_m - f.c_over_a, 2) / n;
  }
  f.b_over_a_sd = std::sqrt(f.b_over_a_sd), f.c_over_a_sd = std::sqrt(f.c_over_a_sd);
  const bool masses = std::all_of(rocks.begin(), rocks.end(), [](const auto& r) { return r.mass_kg.has_value(); });
  auto key = [&](std::size_t k) { return masses ? *rocks[k].mass_kg : rocks[k].b_m; };
  std::vector<std::size_t> order(rocks.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return key(x) < key(y); });
  const auto K = static_cast<std::size_t>(std::clamp<int>(classes, 1, static_cast<int>(rocks.size())));
  f.class_of.assign(rocks.size(), 0);
  double total = 0.0;
  for (std::size_t k = 0; k < rocks.size(); ++k) total += masses ? *rocks[k].mass_kg : 1.0;
  double mass_sum = 0.0, volume_sum = 0.0;
  for (std::size_t c = 0; c < K; ++c) {
    const std::size_t lo = c * rocks.size() / K, hi = (c + 1) * rocks.size() / K;
    double m = 0.0, size = 0.0;
    for (std::size_t q = lo; q < hi; ++q) {
      const RockMeasurement& r = rocks[order[q]];
      f.class_of[order[q]] = static_cast<int>(c);
      m += masses ? *r.mass_kg : 1.0;
      size += r.b_m;  // the intermediate axis, its full length (the scenario's class size, 2b)
    }
    const double cnt = static_cast<double>(hi - lo);
    if (masses) f.class_mass_kg.push_back(m / cnt);
    f.class_fraction.push_back(m / total);
    f.class_size_m.push_back(size / cnt);
  }
  if (masses) {
    for (const auto& r : rocks) {
      mass_sum += *r.mass_kg;
      volume_sum += std::numbers::pi / 6.0 * r.a_m * r.b_m * r.c_m;
    }
    f.density_kgpm3 = mass_sum / volume_sum;
  }
  return f;
}

}  // namespace talus
