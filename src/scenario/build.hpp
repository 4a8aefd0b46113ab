#pragma once
// Scenario structs -> runtime objects: materials, walls, particles (explicit and randomly
// inserted), the time-step check. Input problems found here are InputErrors too.
#include <memory>
#include <string>
#include <vector>

#include "engine/simulation.hpp"
#include "scenario/scenario.hpp"
#include "scenario/timestep.hpp"

namespace talus {

struct BuiltRun {
  std::unique_ptr<Simulation> sim;
  TimestepReport timestep;
  std::vector<std::string> warnings;
};

/// Builds the run. Computed defaults (skin, expected speed) are written into s.resolved.
BuiltRun build_simulation(Scenario& s);

}  // namespace talus
