#include "scenario/insertion.hpp"

#include <fmt/format.h>

#include <cmath>

#include "particles/clump_template.hpp"

namespace talus {

// Edge lengths of an insertion region, with an error when it is not inside the domain.
std::array<double, 3> region_lengths(const Scenario& s, const InsertDef& d, std::size_t ii,
                                     std::vector<std::string>& errors) {
  if (!inside_box(d.corner_m, s.domain_min_m, s.domain_max_m) ||
      !inside_box(d.corner_m + d.edges_m[0] + d.edges_m[1] + d.edges_m[2], s.domain_min_m, s.domain_max_m))
    errors.push_back(fmt::format("error: {}: insert[{}] region is not inside the domain", d.where, ii));
  return {norm(d.edges_m[0]), norm(d.edges_m[1]), norm(d.edges_m[2])};
}

namespace {

// Class probabilities by number, as a cumulative table: mass fractions f_k become f_k / m_k.
// Empty (with an error) when every fraction is zero.
std::vector<double> class_cdf(const InsertDef& d, std::size_t ii, const std::vector<double>& class_mass_kg,
                              std::vector<std::string>& errors) {
  std::vector<double> cdf;
  double tot = 0;
  for (std::size_t k = 0; k < class_mass_kg.size(); ++k)
    cdf.push_back(tot += d.fractions[k] / (d.fractions_by_mass ? class_mass_kg[k] : 1.0));
  if (!(tot > 0)) {
    errors.push_back(fmt::format("error: {}: insert[{}].fractions must not all be zero", d.where, ii));
    return {};
  }
  for (double& c : cdf) c /= tot;
  return cdf;
}

// How large the region must be: at the solid fraction random insertion reached here, the
// target mass needs this volume (and for the flume's box, this depth).
std::string size_advice(const Scenario& s, const InsertDef& d, double mass_done, double vol) {
  if (!d.mass_kg || mass_done <= 0) return "";
  const double need = vol * *d.mass_kg / mass_done;
  std::string a = fmt::format(" At the packing reached, {:.4g} kg needs a region of about {:.3g} m³ (this one is {:.3g} m³)",
                              *d.mass_kg, need, vol);
  if (d.release_box && s.flume)
    a += fmt::format(", e.g. flume.box_depth_m = {:.2f} m (now {:.2f})", s.flume->box_depth_m * need / vol,
                     s.flume->box_depth_m);
  return a + ".";
}

}  // namespace

void insert_clumps(const Scenario& s, const InsertDef& d, std::size_t ii, std::uint16_t material, const BuiltRun& out,
                   const std::vector<std::size_t>& classes, PlacementSite& site, Rng& rng,
                   std::vector<std::string>& errors) {
  const std::vector<Wall>& walls = site.walls;
  const TriangleGrid& tri_grid = site.triangles;
  PlacementGrid& grid = site.grid;
  Particles& p = site.p;
  std::vector<double> masses;
  for (std::size_t k : classes) masses.push_back(out.classes[k].mass_kg);
  const std::vector<double> cdf = class_cdf(d, ii, masses, errors);
  if (cdf.empty()) return;
  const std::array<double, 3> lens = region_lengths(s, d, ii, errors);
  const double vol = lens[0] * lens[1] * lens[2];
  double mass_done = 0, solid_done = 0;
  std::int64_t placed = 0;
  std::vector<Vec3> xs;
  while (d.count ? placed < *d.count : mass_done < *d.mass_kg) {
    const double u = rng.uniform();
    std::size_t k = 0;
    while (k + 1 < cdf.size() && u >= cdf[k]) ++k;
    const BuiltRun::ClumpClass& cc = out.classes[classes[k]];
    const ClumpTemplate& t = out.templates[cc.template_index];
    // The centre is drawn in the region shrunk by the clump's bounding radius, so every
    // orientation fits.
    double reach = 0;
    for (const SphereShape& q : t.spheres) reach = std::max(reach, (norm(q.centre_m) + q.radius_m) * cc.scale);
    bool ok = false, fits = true;
    Vec3 x;
    Quat q;
    for (std::int64_t attempt = 0; attempt < d.max_attempts && !ok && fits; ++attempt) {
      x = d.corner_m;
      for (int a = 0; a < 3; ++a) {
        const double margin = reach / lens[a];
        if (margin >= 0.5) fits = false;
        x += d.edges_m[a] * rng.uniform(margin, 1.0 - margin);
      }
      if (!fits) break;
      if (d.random_orientation) {
        const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
        q = uniform_rotation(u1, u2, u3);
      }
      const Mat3 R = rotation_matrix(q);
      xs.clear();
      bool clear = true;
      for (const SphereShape& sp : t.spheres) {
        const Vec3 xsph = x + R * (sp.centre_m * cc.scale);
        const double r = sp.radius_m * cc.scale;
        double depth;
        std::size_t mh;
        if (first_overlapping_wall(walls, xsph, r, &depth) || tri_grid.overlap(xsph, r, &mh) > 0 ||
            grid.overlaps(p, xsph, r)) {
          clear = false;
          break;
        }
        xs.push_back(xsph);
      }
      ok = clear;
    }
    if (!ok) {
      errors.push_back(fmt::format(
          "error: {}: insert[{}]: could not place clump {} (size class {}, {:.4g} kg, bounding radius "
          "{:.4g} m) after max_attempts = {} tries; the region already holds {:.4g} kg at a solid "
          "fraction of {:.2f}. Enlarge the region or lower {}.{}",
          d.where, ii, placed + 1, k + 1, cc.mass_kg, reach, d.max_attempts, mass_done,
          solid_done / vol, d.count ? "count" : "mass_kg", size_advice(s, d, mass_done, vol)));
      return;
    }
    ClumpPlacement c;
    c.position_m = x;
    c.velocity_mps = d.velocity_mps;
    c.orientation = q;
    c.scale = cc.scale;
    c.mass_kg = cc.mass_kg;
    c.material = material;
    c.shape = static_cast<std::uint16_t>(classes[k]);
    const std::size_t first = p.size();
    add_clump(t, c, p, site.bodies);
    for (std::size_t sp = first; sp < p.size(); ++sp) grid.insert(p.x[sp], static_cast<std::uint32_t>(sp));
    mass_done += cc.mass_kg;
    solid_done += t.volume_m3 * cc.scale * cc.scale * cc.scale;
    ++placed;
  }
}

bool insert_spheres(const Scenario& s, const InsertDef& d, std::size_t ii, std::uint16_t m, PlacementSite& site, Rng& rng,
                    std::vector<std::string>& errors) {
  const std::vector<Wall>& walls = site.walls;
  const TriangleGrid& tri_grid = site.triangles;
  PlacementGrid& grid = site.grid;
  Particles& p = site.p;
  const double rho = site.density_kgpm3;
  std::vector<double> cdf;
  if (!d.radii_m.empty()) {
    std::vector<double> masses;
    for (double r : d.radii_m) masses.push_back(sphere_mass(r, rho));
    cdf = class_cdf(d, ii, masses, errors);
    if (cdf.empty()) return false;
  }
  const std::array<double, 3> lens = region_lengths(s, d, ii, errors);
  double mass_done = 0;
  std::int64_t placed = 0;
  const double vol = lens[0] * lens[1] * lens[2];
  while (d.count ? placed < *d.count : mass_done < *d.mass_kg) {
    double r;
    if (!d.radii_m.empty()) {
      const double u = rng.uniform();
      std::size_t k = 0;
      while (k + 1 < cdf.size() && u >= cdf[k]) ++k;
      r = d.radii_m[k];
    } else {
      r = rng.uniform(*d.radius_min_m, *d.radius_max_m);
    }
    bool ok = false;
    Vec3 x;
    for (std::int64_t attempt = 0; attempt < d.max_attempts && !ok; ++attempt) {
      x = d.corner_m;
      bool fits = true;
      for (int k = 0; k < 3; ++k) {
        const double margin = r / lens[k];
        if (margin >= 0.5) fits = false;
        x += d.edges_m[k] * rng.uniform(margin, 1.0 - margin);
      }
      if (!fits) break;
      double depth;
      if (first_overlapping_wall(walls, x, r, &depth)) continue;
      std::size_t mh;
      if (tri_grid.overlap(x, r, &mh) > 0) continue;
      if (grid.overlaps(p, x, r)) continue;
      ok = true;
    }
    if (!ok) {
      errors.push_back(fmt::format(
          "error: {}: insert[{}]: could not place particle {} (radius {:.4g} m) after max_attempts = {} "
          "tries; the region already holds {:.4g} kg at a solid fraction of {:.2f}. Enlarge the region "
          "or lower {}.{}",
          d.where, ii, placed + 1, r, d.max_attempts, mass_done,
          (mass_done / rho) / vol, d.count ? "count" : "mass_kg", size_advice(s, d, mass_done, vol)));
      break;
    }
    ParticleInit q{x, d.velocity_mps, {}, r, m, rho, false};
    grid.insert(x, p.add(q));
    mass_done += sphere_mass(r, rho);
    ++placed;
  }
  return true;
}

}  // namespace talus
