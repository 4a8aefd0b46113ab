#include "scenario/build.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <array>
#include <numbers>
#include <unordered_map>

#include "core/error.hpp"
#include "core/memory.hpp"
#include "core/rng.hpp"
#include "geometry/triangle.hpp"
#include "io/stl.hpp"

namespace talus {
namespace {

Wall make_wall(const WallDef& d, std::uint16_t material) {
  Wall w;
  w.name = d.name;
  w.material = material;
  if (d.removable) w.remove_at_s = d.remove_at_s;
  if (d.type == "plane") {
    w.type = WallType::Plane;
    w.point = d.point_m;
    w.normal = normalized(d.normal);
  } else {
    w.type = WallType::Rectangle;
    w.point = d.origin_m;
    w.len1 = norm(d.edge1_m);
    w.len2 = norm(d.edge2_m);
    w.u1 = d.edge1_m * (1.0 / w.len1);
    w.u2 = d.edge2_m * (1.0 / w.len2);
    w.normal = cross(w.u1, w.u2);
  }
  return w;
}

// The cell of x in a grid of `cell` (the insertion grids below), clamped to ±1e15 (NaN to the
// low end) before the conversion, which is undefined beyond int64: a position of 1e300 or inf
// from an extreme region lands in an edge cell, not in undefined behaviour.
std::array<std::int64_t, 3> cell_coords(const Vec3& x, double cell) {
  auto c = [&](double v) {
    const double q = std::floor(v / cell);
    return static_cast<std::int64_t>(q < 1e15 ? (q > -1e15 ? q : -1e15) : 1e15);
  };
  return {c(x.x), c(x.y), c(x.z)};
}

// Hash grid of placed spheres for the no-overlap test at insertion. Lookups only: the result
// does not depend on the map's iteration order.
class PlacementGrid {
 public:
  explicit PlacementGrid(double cell) : cell_(cell) {}
  bool overlaps(const Particles& p, const Vec3& x, double r) const {
    const auto c = coords(x);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          auto it = map_.find(key(c[0] + dx, c[1] + dy, c[2] + dz));
          if (it == map_.end()) continue;
          for (std::uint32_t k : it->second) {
            const double s = r + p.radius[k];
            if (norm2(p.x[k] - x) < s * s) return true;
          }
        }
    return false;
  }
  void insert(const Vec3& x, std::uint32_t k) {
    const auto c = coords(x);
    map_[key(c[0], c[1], c[2])].push_back(k);
  }

 private:
  std::array<std::int64_t, 3> coords(const Vec3& x) const { return cell_coords(x, cell_); }
  static std::uint64_t key(std::int64_t a, std::int64_t b, std::int64_t c) {
    return (static_cast<std::uint64_t>(a & 0x1fffff) << 42) |
           (static_cast<std::uint64_t>(b & 0x1fffff) << 21) | static_cast<std::uint64_t>(c & 0x1fffff);
  }
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> map_;
};

// Mesh triangles binned by their bounding boxes, for the placement checks.
class TriangleGrid {
 public:
  TriangleGrid(const MeshSet& m, double cell) : m_(m), cell_(cell) {
    for (std::uint32_t t = 0; t < m.size(); ++t) {
      const Vec3 lo = cmin(cmin(m.a[t], m.b[t]), m.c[t]), hi = cmax(cmax(m.a[t], m.b[t]), m.c[t]);
      const auto l = coords(lo), h = coords(hi);
      if (static_cast<double>(h[0] - l[0] + 1) * static_cast<double>(h[1] - l[1] + 1) *
              static_cast<double>(h[2] - l[2] + 1) > 1e6) {
        big_.push_back(t);  // huge triangles are tested always
        continue;
      }
      for (auto z = l[2]; z <= h[2]; ++z)
        for (auto y = l[1]; y <= h[1]; ++y)
          for (auto x = l[0]; x <= h[0]; ++x) map_[key(x, y, z)].push_back(t);
    }
  }
  /// Depth of the deepest overlap of a sphere with a mesh triangle, and which mesh; 0 if none.
  double overlap(const Vec3& x, double r, std::size_t* mesh) const {
    double worst = 0;
    auto test = [&](std::uint32_t t) {
      const double d = norm(x - closest_point_triangle(x, m_.a[t], m_.b[t], m_.c[t]).point);
      if (d < r && r - d > worst) {
        worst = r - d;
        *mesh = m_.mesh_of[t];
      }
    };
    for (std::uint32_t t : big_) test(t);
    const auto l = coords(x - Vec3{r, r, r}), h = coords(x + Vec3{r, r, r});
    // A sphere far larger than the cells (or a position beyond them): every triangle, once,
    // rather than a walk over more cells than there are triangles.
    const double span = static_cast<double>(h[0] - l[0] + 1) * static_cast<double>(h[1] - l[1] + 1) *
                        static_cast<double>(h[2] - l[2] + 1);
    if (!(span <= static_cast<double>(map_.size()) + 64.0)) {
      for (std::uint32_t t = 0; t < m_.size(); ++t) test(t);
      return worst;
    }
    for (auto z = l[2]; z <= h[2]; ++z)
      for (auto y = l[1]; y <= h[1]; ++y)
        for (auto xx = l[0]; xx <= h[0]; ++xx) {
          auto it = map_.find(key(xx, y, z));
          if (it == map_.end()) continue;
          for (std::uint32_t t : it->second) test(t);
        }
    return worst;
  }

 private:
  std::array<std::int64_t, 3> coords(const Vec3& x) const { return cell_coords(x, cell_); }
  static std::uint64_t key(std::int64_t a, std::int64_t b, std::int64_t c) {
    return (static_cast<std::uint64_t>(a & 0x1fffff) << 42) | (static_cast<std::uint64_t>(b & 0x1fffff) << 21) |
           static_cast<std::uint64_t>(c & 0x1fffff);
  }
  const MeshSet& m_;
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> map_;
  std::vector<std::uint32_t> big_;
};

double sphere_mass(double r, double rho) { return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

const Wall* first_overlapping_wall(const std::vector<Wall>& walls, const Vec3& x, double r,
                                   double* depth) {
  for (const Wall& w : walls) {
    const double d = closest_point(w, x).distance;
    if (d < r) {
      *depth = r - d;
      return &w;
    }
  }
  return nullptr;
}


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

// Edge lengths of an insertion region, with an error when it is not inside the domain.
std::array<double, 3> region_lengths(const Scenario& s, const InsertDef& d, std::size_t ii,
                                     std::vector<std::string>& errors) {
  if (!inside_box(d.corner_m, s.domain_min_m, s.domain_max_m) ||
      !inside_box(d.corner_m + d.edges_m[0] + d.edges_m[1] + d.edges_m[2], s.domain_min_m, s.domain_max_m))
    errors.push_back(fmt::format("error: {}: insert[{}] region is not inside the domain", d.where, ii));
  return {norm(d.edges_m[0]), norm(d.edges_m[1]), norm(d.edges_m[2])};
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

void insert_clumps(const Scenario& s, const InsertDef& d, std::size_t ii, std::uint16_t material,
                   const BuiltRun& out, const std::vector<std::size_t>& classes,
                   const std::vector<Wall>& walls, const TriangleGrid& tri_grid, PlacementGrid& grid,
                   Particles& p, Bodies& bodies, Rng& rng, std::vector<std::string>& errors) {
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
    add_clump(t, c, p, bodies);
    for (std::size_t sp = first; sp < p.size(); ++sp) grid.insert(p.x[sp], static_cast<std::uint32_t>(sp));
    mass_done += cc.mass_kg;
    solid_done += t.volume_m3 * cc.scale * cc.scale * cc.scale;
    ++placed;
  }
}

}  // namespace

ClumpTemplate make_template(const ClumpDef& d) {
  if (d.shape == "ellipsoid") return generate_ellipsoid_clump(d.name, d.axis_ratios, d.sphere_count);
  std::vector<SphereShape> sp;
  if (d.shape == "multisphere") {
    sp = read_multisphere_file(d.file);
  } else {
    for (std::size_t q = 0; q + 3 < d.spheres.size(); q += 4)
      sp.push_back({{d.spheres[q], d.spheres[q + 1], d.spheres[q + 2]}, d.spheres[q + 3]});
  }
  return make_clump_template(d.name, std::move(sp));
}

// build_simulation(): the scenario's structs into runtime objects, step by step; each step
// collects every problem it finds and stops the build with all of them (InputError).
// Bytes a sphere needs in a run: its arrays, its share of the contact lists in a dense pile
// and of a checkpoint being written (measured on the base case with `talus check`, then twice
// that for the flow's denser contact lists; bench/JOURNAL.md).
constexpr double kBytesPerSphere = 2000.0;

class Builder {
 public:
  explicit Builder(const Scenario& scenario) : s(scenario) {
    out.resolved = s.resolved;
    out.inserts = s.inserts;
  }

  BuiltRun build() {
    material_table();
    boards();
    clump_classes();
    size_range();
    memory_guard();
    explicit_particles();
    random_insertion();
    return finish();
  }

 private:
  std::uint16_t mat_index(const std::string& n) const { return static_cast<std::uint16_t>(mt.find(n)); }
  void stop_on_errors() const {
    if (!errors.empty()) throw InputError(errors);
  }

  // Materials and pair coefficients; every pair of materials that can touch needs coefficients,
  // and particles' materials a density.
  void material_table() {
    for (const MaterialDef& m : s.materials)
      mt.add_material({m.name, m.youngs_modulus_pa, m.poisson_ratio, m.density_kgpm3.value_or(0.0)});
    for (const PairDef& pd : s.pairs)
      mt.set_pair(mat_index(pd.a), mat_index(pd.b), {pd.restitution, pd.friction, pd.rolling_friction});

    // Which materials particles use, and which partners they can meet.
    std::vector<char> particle_mat(mt.size(), 0), wall_mat(mt.size(), 0);
    for (const ParticleDef& d : s.particles) particle_mat[mat_index(d.material)] = 1;
    for (const InsertDef& d : out.inserts) particle_mat[mat_index(d.material)] = 1;
    for (const WallDef& w : s.walls) wall_mat[mat_index(w.material)] = 1;
    for (const MeshDef& m : s.meshes) wall_mat[mat_index(m.material)] = 1;
    if (s.flume) wall_mat[mat_index(s.flume_material)] = 1;
    for (std::uint16_t a = 0; a < mt.size(); ++a) {
      if (!particle_mat[a]) continue;
      if (!s.materials[a].density_kgpm3)
        errors.push_back(fmt::format("error: {}: materials.{}.density_kgpm3 is required: particles use this material",
                                     s.file, mt.material(a).name));
      for (std::uint16_t b = a; b < mt.size(); ++b)
        if ((particle_mat[b] || wall_mat[b]) && !mt.has_pair(a, b))
          errors.push_back(fmt::format("error: {}: no [[pairs]] entry for materials \"{}\" and \"{}\", which can "
                                       "touch; add one with restitution and friction",
                                       s.file, mt.material(a).name, mt.material(b).name));
    }
    stop_on_errors();
    mt.finalize();
  }

  // Walls, the flume's meshes and STL meshes placed as given; the flume's release box for the
  // insertions that name it.
  void boards() {
    for (const WallDef& d : s.walls) walls.push_back(make_wall(d, mat_index(d.material)));

    if (s.flume) {
      FlumeSpec f = *s.flume;
      f.material = mat_index(s.flume_material);
      flume = make_flume(f);
      for (MeshWall& w : flume->walls) meshes.meshes.push_back(std::move(w));
      flume->walls.clear();
    }
    for (const MeshDef& d : s.meshes) {
      MeshWall w;
      w.name = d.name;
      w.material = mat_index(d.material);
      try {
        w.mesh = read_stl(d.file);
      } catch (const InputError& e) {
        for (const auto& m : e.messages()) errors.push_back(fmt::format("{} (meshes[].file, {})", m, d.where));
        continue;
      }
      const auto problems = mesh_problems(w.mesh);
      for (const auto& pr : problems)
        errors.push_back(fmt::format("error: {}: {} ({}): {}", d.file, "the STL surface looks broken", d.where, pr));
      constexpr double deg = 3.14159265358979323846 / 180.0;
      for (Vec3& v : w.mesh.vertices) {
        v = v * d.scale;
        v = rotate_about(v, {1, 0, 0}, d.rotate_deg.x * deg);
        v = rotate_about(v, {0, 1, 0}, d.rotate_deg.y * deg);
        v = rotate_about(v, {0, 0, 1}, d.rotate_deg.z * deg);
        v += d.translate_m;
      }
      w.motion.velocity_mps = d.velocity_mps;
      if (!d.table_t_s.empty()) {
        w.motion.axis_point_m = d.axis_point_m;
        w.motion.axis_direction = normalized(d.axis);
        w.motion.time_s = d.table_t_s;
        for (double a : d.table_angle_deg) w.motion.angle_rad.push_back(a * deg);
      }
      if (d.remove_at_s) w.remove_at_s = *d.remove_at_s;
      meshes.meshes.push_back(std::move(w));
    }
    stop_on_errors();
    meshes.init();
    for (InsertDef& d : out.inserts)  // a flume's release box, as built
      if (d.release_box && flume) {
        d.corner_m = flume->box_corner_m;
        for (int k = 0; k < 3; ++k) d.edges_m[k] = flume->box_edges_m[k];
      }
    out.box_foot_height_m = flume ? flume->box_foot_height_m : 0.0;
  }

  // Clump templates and, per clump insertion, its classes: scale and mass of one clump of each.
  void clump_classes() {
    for (const ClumpDef& c : s.clumps) {
      try {
        out.templates.push_back(make_template(c));
      } catch (const InputError& e) {
        for (const auto& m : e.messages()) errors.push_back(fmt::format("{} (clumps.{}, {})", m, c.name, c.where));
        out.templates.emplace_back();
      }
    }
    stop_on_errors();
    auto template_of = [&](const std::string& name) {
      for (std::size_t k = 0; k < s.clumps.size(); ++k)
        if (s.clumps[k].name == name) return k;
      return std::size_t{0};
    };
    // Each clump insertion's classes: scale and mass of one clump of each.
    insert_classes.assign(out.inserts.size(), {});
    for (std::size_t ii = 0; ii < out.inserts.size(); ++ii) {
      const InsertDef& d = out.inserts[ii];
      if (d.clump.empty()) continue;
      const std::size_t ti = template_of(d.clump);
      const ClumpTemplate& t = out.templates[ti];
      const MassRule rule = s.clumps[ti].mass_by_union ? MassRule::Union : MassRule::Ellipsoid;
      const double rho = mt.material(mat_index(d.material)).density_kgpm3;
      const std::size_t nclass = d.class_sizes_m.empty() ? d.class_masses_kg.size() : d.class_sizes_m.size();
      for (std::size_t k = 0; k < nclass; ++k) {
        double scale;
        if (!d.class_sizes_m.empty()) {
          scale = d.class_sizes_m[k] / (2.0 * t.ellipsoid_semi_axes_m.y);
        } else {
          scale = std::cbrt(d.class_masses_kg[k] / clump_mass_kg(t, 1.0, rho, rule));
        }
        insert_classes[ii].push_back(out.classes.size());
        out.classes.push_back({ti, scale, clump_mass_kg(t, scale, rho, rule)});
      }
    }
  }

  // The smallest and largest sphere radius (for the skin and the placement grids).
  void size_range() {
    for (const BuiltRun::ClumpClass& c : out.classes)
      for (const SphereShape& q : out.templates[c.template_index].spheres) {
        rmin = std::min(rmin, q.radius_m * c.scale);
        rmax = std::max(rmax, q.radius_m * c.scale);
      }
    for (const ParticleDef& d : s.particles) {
      rmin = std::min(rmin, d.radius_m);
      rmax = std::max(rmax, d.radius_m);
    }
    for (const InsertDef& d : out.inserts) {
      for (double r : d.radii_m) rmin = std::min(rmin, r), rmax = std::max(rmax, r);
      if (d.radius_min_m) rmin = std::min(rmin, *d.radius_min_m), rmax = std::max(rmax, *d.radius_max_m);
    }
    grid.emplace(std::max(2.0 * rmax, 1e-6));
    tri_grid.emplace(meshes, std::max(2.0 * rmax, 0.02));
  }

  // Particles listed one by one: inside the domain, clear of walls, meshes and each other.
  void explicit_particles() {
    for (const ParticleDef& d : s.particles) {
      const std::uint16_t m = mat_index(d.material);
      double depth = 0;
      if (!inside_box(d.position_m, s.domain_min_m, s.domain_max_m)) {
        errors.push_back(fmt::format("error: {}: particle at ({:g}, {:g}, {:g}) m lies outside the domain "
                                     "(domain.min_m, domain.max_m)", d.where, d.position_m.x, d.position_m.y, d.position_m.z));
        continue;
      }
      if (const Wall* w = first_overlapping_wall(walls, d.position_m, d.radius_m, &depth)) {
        errors.push_back(fmt::format("error: {}: particle at ({:g}, {:g}, {:g}) m with radius_m = {:g} overlaps "
                                     "wall '{}' by {:.3g} m; move it clear of the wall",
                                     d.where, d.position_m.x, d.position_m.y, d.position_m.z, d.radius_m, w->name, depth));
        continue;
      }
      std::size_t mesh_hit = 0;
      if (const double o = tri_grid->overlap(d.position_m, d.radius_m, &mesh_hit); o > 0) {
        errors.push_back(fmt::format("error: {}: particle at ({:g}, {:g}, {:g}) m with radius_m = {:g} overlaps "
                                     "mesh '{}' by {:.3g} m; move it clear of the mesh",
                                     d.where, d.position_m.x, d.position_m.y, d.position_m.z, d.radius_m,
                                     meshes.meshes[mesh_hit].name, o));
        continue;
      }
      if (grid->overlaps(p, d.position_m, d.radius_m)) {
        errors.push_back(fmt::format("error: {}: particle at ({:g}, {:g}, {:g}) m overlaps an earlier particle",
                                     d.where, d.position_m.x, d.position_m.y, d.position_m.z));
        continue;
      }
      ParticleInit q{d.position_m, d.velocity_mps, d.angular_velocity_radps, d.radius_m, m,
                     mt.material(m).density_kgpm3, d.rotation_locked};
      grid->insert(d.position_m, p.add(q));
    }
    stop_on_errors();
  }

  // Before anything is allocated: the spheres every insertion can create at most (its count,
  // or its mass over the lightest particle's; never more than fill its region at close
  // packing) at kBytesPerSphere, against the memory this machine has left. A scenario that
  // cannot fit is refused with the figures, not killed by the OS halfway through.
  void memory_guard() {
    double spheres = static_cast<double>(s.particles.size());
    std::vector<std::string> lines;
    for (std::size_t ii = 0; ii < out.inserts.size(); ++ii) {
      const InsertDef& d = out.inserts[ii];
      const double rho = mt.material(mat_index(d.material)).density_kgpm3;
      double lightest = std::numeric_limits<double>::infinity(), each = 1;  // kg, spheres per particle
      if (!d.clump.empty()) {
        for (std::size_t k : insert_classes[ii]) {
          lightest = std::min(lightest, out.classes[k].mass_kg);
          each = std::max(each, static_cast<double>(out.templates[out.classes[k].template_index].spheres.size()));
        }
      } else if (!d.radii_m.empty()) {
        for (double r : d.radii_m) lightest = std::min(lightest, sphere_mass(r, rho));
      } else if (d.radius_min_m) {
        lightest = sphere_mass(*d.radius_min_m, rho);
      }
      const double inf = std::numeric_limits<double>::infinity();
      double n = d.count ? static_cast<double>(*d.count) : !d.mass_kg ? 0.0 : lightest > 0 ? *d.mass_kg / lightest : inf;
      std::vector<std::string> ignored;
      const std::array<double, 3> lens = region_lengths(s, d, ii, ignored);
      if (ignored.empty() && lightest > 0 && rho > 0)
        n = std::min(n, 0.74 * lens[0] * lens[1] * lens[2] / (lightest / rho) + 1.0);
      if (!(n >= 0)) n = std::numeric_limits<double>::infinity();  // a class of no mass: without end
      spheres += n * each;
      lines.push_back(fmt::format("insert[{}]: up to {:.3g} particles of {} sphere{}", ii, n, each, each == 1 ? "" : "s"));
    }
    const std::optional<double> avail = available_memory_bytes();
    const double need = spheres * kBytesPerSphere;
    if (!avail || need <= 0.9 * *avail) return;
    std::string detail;
    for (const std::string& l : lines) detail += "; " + l;
    throw InputError(fmt::format(
        "error: {}: the scenario asks for up to {:.3g} spheres, about {:.3g} GB at {:.0f} bytes each with their "
        "contact lists, and this machine has {:.3g} GB available{}: give fewer (count), less mass (mass_kg), "
        "larger particles (class_sizes_m, radius_min_m) or a smaller region",
        s.file, spheres, need / 1e9, kBytesPerSphere, *avail / 1e9, detail));
  }

  // Random insertion, insertion by insertion, each with its own seed: spheres here, clump
  // classes in insert_clumps.
  void random_insertion() {
    for (std::size_t ii = 0; ii < out.inserts.size(); ++ii) {
      const InsertDef& d = out.inserts[ii];
      const std::uint16_t m = mat_index(d.material);
      const double rho = mt.material(m).density_kgpm3;
      Rng rng(d.seed);
      if (!d.clump.empty()) {
        insert_clumps(s, d, ii, m, out, insert_classes[ii], walls, *tri_grid, *grid, p, bodies, rng, errors);
        continue;
      }
      std::vector<double> cdf;
      if (!d.radii_m.empty()) {
        std::vector<double> masses;
        for (double r : d.radii_m) masses.push_back(sphere_mass(r, rho));
        cdf = class_cdf(d, ii, masses, errors);
        if (cdf.empty()) break;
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
          if (tri_grid->overlap(x, r, &mh) > 0) continue;
          if (grid->overlaps(p, x, r)) continue;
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
        grid->insert(x, p.add(q));
        mass_done += sphere_mass(r, rho);
        ++placed;
      }
    }
    stop_on_errors();
  }

  // Computed defaults (the skin, the expected speed), the time-step check, the Simulation.
  BuiltRun finish() {
    // Computed defaults, recorded so the echoed scenario says what ran.
    // Half the smallest radius for spheres, a quarter with clumps: a clump's spheres overlap, so
    // a skin shell around one holds many partners that never touch (with half, nine in ten
    // candidates of the 80 kg pile did not touch), and the candidate pass over them costs more
    // than the extra rebuilds of the thinner skin (bench/JOURNAL.md, `--alternate-skin`).
    bool overlapping = false;
    for (const BuiltRun::ClumpClass& c : out.classes)
      overlapping = overlapping || out.templates[c.template_index].spheres.size() > 1;
    const double skin_factor = overlapping ? 0.25 : 0.5;
    const double skin = s.skin_m.value_or(std::isfinite(rmin) ? skin_factor * rmin : 1e-3);
    if (!s.skin_m) out.resolved["neighbor"].as_table()->insert_or_assign("skin_m", skin);
    double speed = 0;
    std::string speed_source = "time.expected_max_speed_mps";
    if (s.expected_max_speed_mps) {
      speed = *s.expected_max_speed_mps;
    } else {
      // The fastest a particle can hit: its start speed plus a fall from the highest particle
      // to the bottom of the domain (nothing lies lower), sqrt(v0² + 2 |g| h).
      double v0 = 0;
      for (const Vec3& v : p.v) v0 = std::max(v0, norm(v));
      const double g = norm(s.gravity_mps2);
      double h = 0;
      if (g > 0 && p.size() > 0) {
        const Vec3 up = s.gravity_mps2 * (-1.0 / g);
        double top = -std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k < p.size(); ++k) top = std::max(top, dot(p.x[k], up));
        const Vec3& lo = s.domain_min_m;
        const Vec3& hi = s.domain_max_m;
        const double bottom = std::min(lo.x * up.x, hi.x * up.x) + std::min(lo.y * up.y, hi.y * up.y) +
                              std::min(lo.z * up.z, hi.z * up.z);
        h = std::max(top - bottom, 0.0);
      }
      speed = std::max(std::sqrt(v0 * v0 + 2 * g * h), 1e-3);
      speed_source = fmt::format("a fall of {:.3g} m from the highest particle to the bottom of the domain, from "
                                 "{:.3g} m/s; time.expected_max_speed_mps sets it",
                                 h, v0);
      out.resolved["time"].as_table()->insert_or_assign("expected_max_speed_mps", speed);
    }

    out.timestep = check_timestep(s.dt_s, speed, p, mt, speed_source);
    if (out.timestep.refuse)
      throw InputError(fmt::format(
          "error: {}: time.dt_s = {:.3g} s is too large: the Rayleigh step of the smallest particle "
          "(radius {:.4g} m) is {:.3g} s and the Hertz contact time at {:.3g} m/s ({}) is {:.3g} s; the "
          "largest safe dt is {:.3g} s (recommended <= {:.3g} s)",
          s.where("time.dt_s"), s.dt_s, out.timestep.radius_m, out.timestep.rayleigh_s,
          speed, speed_source, out.timestep.hertz_s, out.timestep.largest_accepted_dt_s, out.timestep.recommended_dt_s));
    for (const auto& w : out.timestep.warnings) out.warnings.push_back(fmt::format("warning: {}: {}", s.where("time.dt_s"), w));

    SimulationConfig cfg;
    cfg.dt_s = s.dt_s;
    cfg.gravity_mps2 = s.gravity_mps2;
    cfg.domain_min_m = s.domain_min_m;
    cfg.domain_max_m = s.domain_max_m;
    cfg.skin_m = skin;
    cfg.max_overlap_ratio = s.max_overlap_ratio;
    ContactModel model;
    contact_model_by_name(s.contact_model, s.tangential, model);  // the schema allows only the registry's names
    std::visit(
        [&](auto& law) {
          if constexpr (requires { law.stiffness_length_m; }) law.stiffness_length_m = s.linear_stiffness_length_m;
        },
        model);
    out.sim = std::make_unique<Simulation>(cfg, std::move(mt), model, std::move(walls), std::move(p),
                                           std::move(bodies), std::move(meshes));
    return std::move(out);
  }

  const Scenario& s;
  std::vector<std::string> errors;
  MaterialTable mt;
  std::vector<Wall> walls;
  MeshSet meshes;
  std::optional<Flume> flume;
  BuiltRun out;
  std::vector<std::vector<std::size_t>> insert_classes;
  double rmin = std::numeric_limits<double>::infinity(), rmax = 0;
  std::optional<PlacementGrid> grid;
  std::optional<TriangleGrid> tri_grid;
  Particles p;
  Bodies bodies;
};

BuiltRun build_simulation(const Scenario& s) { return Builder(s).build(); }

}  // namespace talus
