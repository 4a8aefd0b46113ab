#pragma once
// `mpirun -np N talus run SCENARIO`: one run over N ranks (engine/decomposition.hpp). Rank 0
// runs the loop, its observers and every file, as one process would, on a copy of the whole
// state (gathered when an observer reads it); it drives the other ranks, which only step
// their part of the run and take part in the gathering, by short commands.
#include <cstdint>
#include <memory>
#include <vector>

#include "core/comm.hpp"
#include "run/step_loop.hpp"

namespace talus {

class Simulation;
struct Decomposition;

/// Where one rank's wall time went besides its own passes.
struct RankTimes {
  double build_s = 0.0;  ///< in neighbour builds (their exchanges included)
  double wait_s = 0.0;   ///< at the steps' reductions and ghost exchanges
};

/// Rank 0's stepper: its own part of the decomposed run (`ranks`) and the commands to the rest.
class RanksStepper : public Stepper {
 public:
  RanksStepper(const Comm& comm, Simulation& ranks);
  void step(Simulation& whole, std::uint64_t n) override;
  std::uint64_t steps(const Simulation& whole) const override;
  void sync(Simulation& whole, bool full) override;
  void mirror(const Simulation& whole) override;
  /// The other ranks stop with this exit code; each rank's times, in rank order.
  std::vector<RankTimes> finish(int rc);
  const Decomposition& decomposition() const;

 private:
  Comm comm_;
  Simulation& ranks_;
  bool stale_ = true, full_ = false;  // whether `whole` is the state now, and all of it
  double origin_s_;
};

/// A rank other than 0: steps its part of `sim` (already decomposed) as rank 0 says, until it
/// says stop; returns the run's exit code.
int follow_rank0(const Comm& comm, Simulation& sim);

}  // namespace talus
