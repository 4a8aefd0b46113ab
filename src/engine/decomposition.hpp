#pragma once
// One run over many ranks (MPI domain decomposition): what a rank keeps between two neighbour
// builds. The passes of decomposition.cpp are Simulation's own (the distributed rebuild, the
// ghost exchange, the reductions); ARCHITECTURE.md, "Ranks", explains why the bits are the
// same on any number of ranks:
//
// - The run has one storage order, the order one process would give its particles: at every
//   build the particles sort by cell of a grid every rank computes alike (its inputs combine
//   exactly: min, max, integer sums), ties in the order of the last build. A particle's `key`
//   is its place in that order; every cell belongs to one rank, which gives the keys of its
//   particles, so a rank's particles are a part of that order, with its ghosts among them.
// - Every sum is over a particle's contacts in that order (the threads' rule,
//   ARCHITECTURE.md, "Determinism"), so the rank that owns a particle adds what one process
//   would, in the same order; a pair between two ranks is evaluated by both, with the same
//   inputs, and its springs advance alike on both.
// - Ownership, the split and the ghosts only decide who computes what: the split is free to
//   follow measured work.
#include <cstdint>
#include <string>
#include <vector>

#include "core/comm.hpp"
#include "neighbor/contact_list.hpp"
#include "particles/bodies.hpp"
#include "particles/particles.hpp"

namespace talus {

/// Where the one-process arrays gathered from every rank go (Simulation::assemble_gathered):
/// a checkpoint's own copies, or the observers' whole Simulation's arrays.
struct GatheredState {
  Particles& p;
  Bodies& b;
  std::vector<Vec3>&body_f, &body_t;
  PairContacts& pairs;
  WallContacts& walls;
};

struct Decomposition {
  Comm comm;
  /// Per particle of this rank (owned and ghosts), its place in the run's storage order.
  std::vector<std::uint64_t> key;
  /// The split: rank r owns the cells whose coordinate along `axis` is in [split[r], split[r+1]).
  int axis = 0;
  std::vector<std::int64_t> split;
  double origin_m = 0.0, cell_m = 0.0;  ///< the split's cells: cell c starts at origin_m + c · cell_m along axis
  /// Per rank: this rank's spheres that rank holds as ghosts, and the ghosts it sent here, as
  /// indices of this rank's arrays in the order of the messages (kept from build to build).
  std::vector<std::vector<std::uint32_t>> send, recv;
  std::vector<std::vector<double>> send_buf, recv_buf;
  // A build's messages and the arrays it fills, kept from build to build for their capacity.
  std::vector<std::string> out;
  std::string in, ghost_in;
  std::vector<std::size_t> in_begin, ghost_in_begin;
  Particles scratch;
  std::vector<std::uint64_t> scratch_key;
  std::vector<std::uint8_t> ghost_joins;  ///< per particle: a ghost continuing the previous ghost's clump
  // The observers' gathering, kept from frame to frame for its capacity.
  std::string gather_out, gather_in;
  std::vector<std::size_t> gather_begin;
  std::size_t owned = 0, ghosts = 0;
  // The measured speed of each rank (work per second of its own passes, waits left out), which
  // places the next split: a rank that is slower per unit of work (walls, meshes, another
  // machine, another process on its core) gets less.
  double wait_s = 0.0;          ///< in collectives and the ghost exchange since the last build
  double built_at_s = -1.0;     ///< wall clock at the end of the last build
  double outside_s = 0.0;       ///< outside Simulation::step since the last build (rank 0's observers, the commands)
  double left_step_at_s = -1.0; ///< wall clock when the last Simulation::step call returned
  double assigned_work = 0.0;   ///< this rank's share of the work at the last split
  std::vector<double> speed;    ///< per rank, work per busy second (empty: not measured yet)
  // What the run log and the summary report.
  std::uint64_t builds = 0;
  double imbalance = 1.0;      ///< the largest rank's measured work over the mean, at the last split
  double max_imbalance = 1.0;  ///< the largest of those
  std::uint64_t max_ghosts = 0, max_owned = 0;  ///< over the ranks, at the last build
  double build_total_s = 0.0;  ///< this rank's wall time in builds (their waits included)
  double wait_total_s = 0.0;   ///< this rank's waits at the steps' reductions and ghost exchanges
};

}  // namespace talus
