#pragma once
// Scenario structs -> runtime objects: materials, walls, particles (explicit and randomly
// inserted), the time-step check. Input problems found here are InputErrors too.
#include <memory>
#include <string>
#include <vector>

#include "engine/simulation.hpp"
#include "particles/clump_template.hpp"
#include "scenario/scenario.hpp"
#include "scenario/timestep.hpp"

namespace talus {

struct BuiltRun {
  std::unique_ptr<Simulation> sim;
  TimestepReport timestep;
  std::vector<std::string> warnings;
  /// Clump templates (body frame, template units) and, per body shape index, the template
  /// and scale it was made from.
  std::vector<ClumpTemplate> templates;
  struct ClumpClass {
    std::size_t template_index;
    double scale, mass_kg;
  };
  std::vector<ClumpClass> classes;
  double box_foot_height_m = 0.0;  ///< the flume's H as built (0 without a flume)
  /// The scenario as run: Scenario::resolved with the defaults the build computed (the skin,
  /// the expected speed) filled in; what scenario.toml echoes and a checkpoint's hash is of.
  toml::table resolved;
  /// The insertions as built: Scenario::inserts with a flume's release box filled in.
  std::vector<InsertDef> inserts;
};

/// The clump template a scenario entry describes (generated, read from its file, or inline).
ClumpTemplate make_template(const ClumpDef& d);

/// Builds the run; the scenario is not changed (what the build computed is in the result).
BuiltRun build_simulation(const Scenario& s);

}  // namespace talus
