#pragma once
// Switches for benchmarks and tests, not part of the public API: each turns a fast form off
// (the same bits, another speed) or changes the skin mid-run. bench/flume_bench.cpp's twins and
// tests/determinism use them to compare a fast form with its reference in one run.
#include "engine/simulation.hpp"

namespace talus {

struct EngineHooks {
  /// Off: contacts one at a time even where the block pass would run (the scalar twin).
  static void set_block_contacts(Simulation& s, bool on) { s.block_contacts_ = on; }
  /// Off: every step through two thread teams (contact pass, gather) as with clumps, not one
  /// team for many steps (the split twin).
  static void set_team_steps(Simulation& s, bool on) { s.team_steps_ = on; }
  /// Off: the free spheres' kicks and drift one component at a time, not as 4-lane vectors.
  static void set_vector_kicks(Simulation& s, bool on) { s.vector_kicks_ = on; }
  /// The neighbour skin from the next rebuild on (the benchmark's skin alternation).
  static void set_next_skin_m(Simulation& s, double skin_m) { s.nl_.set_next_skin_m(skin_m); }
};

}  // namespace talus
