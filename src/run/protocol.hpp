#pragma once
// How a run proceeds and ends. fixed: until time.end_time_s. flume (the paper's experiment):
// settle with every wall and mesh schedule held (the gate shut) until the translational
// kinetic energy per particle is below run.settle_ke_per_particle_j or run.settle_max_s has
// come, release (schedule time 0: the gate opens), then run until that energy has stayed below
// run.rest_ke_per_particle_j for run.rest_duration_s, or run.max_time_s after the release.
// With run.rest_rule = "deposit" also when the deposit has not changed for run.rest_duration_s
// (the deposit's measures every kDepositEveryS, each within run.rest_deposit_tolerance_m).
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "analysis/deposit.hpp"
#include "engine/simulation.hpp"
#include "run/run_folder.hpp"
#include "scenario/scenario.hpp"

namespace talus {

class RunProtocol {
 public:
  static constexpr std::uint64_t kNever = std::numeric_limits<std::uint64_t>::max();

  static constexpr double kDepositEveryS = 0.05;

  explicit RunProtocol(const Scenario& sc);
  /// run.rest_rule = "deposit": how the deposit is measured (report.hpp, deposit_config_of).
  void watch_deposit(const DepositConfig& dc) { deposit_cfg_ = dc; }
  /// The run ended because its deposit stopped changing (rest_rule = "deposit").
  bool ended_by_deposit() const { return ended_by_deposit_; }
  /// Before the first step: a flume's schedules are held until the release.
  void start(Simulation& sim) const;
  /// Steps of the whole run (kNever in flume mode: it ends at rest or max_time_s).
  std::uint64_t total_steps() const { return total_steps_; }
  /// Steps between energy checks (kNever in fixed mode).
  std::uint64_t check_steps() const { return check_steps_; }

  enum class Event { kNone, kReleased, kEnded };
  /// At a check step: the release or the end, if either has come (end_reason() then says why).
  Event check(Simulation& sim);

  bool flume() const { return flume_; }
  bool released() const { return released_; }
  double release_time_s() const { return release_time_s_; }
  /// Why settling ended: "settled" or "settle_max_s".
  const std::string& settle_end() const { return settle_end_; }
  /// kAtRest or kMaxTime once check() returned kEnded.
  EndReason end_reason() const { return end_reason_; }
  /// Translational only: a sphere spinning in place about the contact normal (twist is not
  /// resisted) is at rest for the deposit; so is the LIGGGHTS peer's criterion.
  static double ke_per_particle_j(const Simulation& sim);
  /// Where the protocol stands, for a checkpoint (run/checkpoint.hpp).
  template <class Ar>
  void transfer(Ar& ar) {
    // The reason by its name, as checkpoints have always held it.
    std::string reason = ended_ ? std::string(name(end_reason_)) : std::string();
    ar(released_), ar(release_time_s_), ar(rest_since_s_), ar(settle_end_), ar(reason);
    if (run_.rest_by_deposit) {  // only then: checkpoints of the energy rule keep their format
      ar(last_.t), ar(last_.has_runout), ar(last_.has_centroid), ar(last_.runout), ar(last_.centroid), ar(last_.mass);
      ar(last_.heights), ar(deposit_still_since_s_), ar(ended_by_deposit_);
    }
    ended_ = !reason.empty();
    end_reason_ = end_reason_named(reason).value_or(EndReason::kAtRest);
  }

 private:
  Scenario::Run run_;
  double dt_s_;
  bool flume_;
  std::uint64_t total_steps_ = kNever, check_steps_ = kNever;
  bool released_;
  double release_time_s_ = 0.0, rest_since_s_ = -1.0;
  std::string settle_end_;
  bool ended_ = false;
  EndReason end_reason_ = EndReason::kAtRest;
  // The deposit rule: the last measure and since when the deposit has been unchanged.
  struct DepositMark {
    double t = -1.0;
    bool has_runout = false, has_centroid = false;
    double runout = 0.0, centroid = 0.0, mass = 0.0;
    std::vector<double> heights;  ///< mean height per profile bin
  };
  bool deposit_unchanged(const DepositMark& now, double total_mass_kg) const;
  std::optional<DepositConfig> deposit_cfg_;
  DepositMark last_;
  double deposit_still_since_s_ = -1.0;
  bool ended_by_deposit_ = false;
};

}  // namespace talus
