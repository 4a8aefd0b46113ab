#pragma once
// talus public API: run a scenario file the way the `talus` command does, or load and build
// one to drive the engine directly (tests, benchmarks, embedding).
#include "run/runner.hpp"      // RunOptions, run_scenario
#include "engine/simulation.hpp"  // Simulation
#include "scenario/build.hpp"     // build_simulation
#include "scenario/scenario.hpp"  // load_scenario_file, load_scenario_string
