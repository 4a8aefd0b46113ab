#pragma once
// Random insertion into a region, one insertion at a time with its own random stream: spheres
// of one radius, of listed radii with fractions, or of a uniform range; clumps of size or mass
// classes, in a random orientation or as the template lies. Each particle is drawn until it is
// clear of the walls, the meshes and what is placed (placement.hpp), for at most max_attempts
// tries; a region too small is an input error with the volume the target needs. Private to
// scenario/: build.cpp runs it.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "scenario/build.hpp"
#include "scenario/placement.hpp"

namespace talus {

/// What insertion places into and tests against.
struct PlacementSite {
  const std::vector<Wall>& walls;
  const TriangleGrid& triangles;
  PlacementGrid& grid;
  Particles& p;
  Bodies& bodies;
  double density_kgpm3;  ///< the insertion's material
};

/// Edge lengths of insertion `ii`'s region, with an error when it is not inside the domain.
std::array<double, 3> region_lengths(const Scenario& s, const InsertDef& d, std::size_t ii,
                                     std::vector<std::string>& errors);

/// Spheres: false when the insertion's fractions are all zero (an error is appended).
bool insert_spheres(const Scenario& s, const InsertDef& d, std::size_t ii, std::uint16_t material, PlacementSite& site,
                    Rng& rng, std::vector<std::string>& errors);

/// Clumps of the insertion's classes (`classes` index BuiltRun::classes).
void insert_clumps(const Scenario& s, const InsertDef& d, std::size_t ii, std::uint16_t material, const BuiltRun& out,
                   const std::vector<std::size_t>& classes, PlacementSite& site, Rng& rng,
                   std::vector<std::string>& errors);

}  // namespace talus
