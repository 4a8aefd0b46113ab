#pragma once
// talus' public API. Everything a program embedding talus (a test, a benchmark, a study
// driver, future Python bindings) needs, in five verbs:
//
//   load     Scenario load_scenario_file(path, overrides) / load_scenario_string(text, name, ...)
//            TOML into validated plain structs; InputError lists every problem (file:line, key,
//            what is allowed). scenario/scenario.hpp
//   build    BuiltRun build_simulation(Scenario&)
//            the structs into a Simulation (BuiltRun::sim) with its time-step report, clump
//            templates and classes. scenario/build.hpp
//   step     Simulation::step(n)
//            n time steps; PhysicsFault when the state becomes unphysical (with the step, the
//            particle and what to change). engine/simulation.hpp
//   observe  Simulation::particles(), bodies(), walls(), meshes(), time_s(), steps(),
//            kinetic_energy(), linear_momentum(), angular_momentum(), total_mass_kg(),
//            losses(), contact_counts(), state_hash(), ... (const, off the step's path)
//   run      int run_scenario(RunOptions) / check_scenario(RunOptions)
//            what `talus run` and `talus check` do: frames, log, summary.json, exit codes.
//            run/runner.hpp
//
// Minimal use:
//   talus::Scenario s = talus::load_scenario_file("flume.toml");
//   talus::BuiltRun b = talus::build_simulation(s);
//   b.sim->step(1000);
//   double ke = b.sim->kinetic_energy().total();
#include "engine/simulation.hpp"  // Simulation: step, observe
#include "run/runner.hpp"         // RunOptions, run_scenario, check_scenario
#include "scenario/build.hpp"     // build_simulation, BuiltRun
#include "scenario/load.hpp"      // load_scenario_file, load_scenario_string
