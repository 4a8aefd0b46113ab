#include "run/protocol.hpp"

#include <algorithm>
#include <cmath>

#include "core/steps.hpp"
#include "run/report.hpp"

namespace talus {

RunProtocol::RunProtocol(const Scenario& sc)
    : run_(sc.run), dt_s_(sc.dt_s), flume_(sc.run.flume), released_(!sc.run.flume) {
  if (flume_)
    check_steps_ = steps_of(run_.check_interval_s, dt_s_);
  else
    total_steps_ = steps_in(sc.end_time_s, dt_s_);
}

void RunProtocol::start(Simulation& sim) const {
  if (flume_) sim.set_schedule_origin(std::numeric_limits<double>::infinity());
}

double RunProtocol::ke_per_particle_j(const Simulation& sim) {
  return sim.kinetic_energy().translational_j / static_cast<double>(std::max<std::size_t>(1, sim.particle_count()));
}

RunProtocol::Event RunProtocol::check(Simulation& sim) {
  if (!flume_) return Event::kNone;
  const double e = ke_per_particle_j(sim), t = sim.time_s();
  if (!released_) {
    if (e < run_.settle_ke_per_particle_j || t >= run_.settle_max_s) {
      settle_end_ = e < run_.settle_ke_per_particle_j ? "settled" : "settle_max_s";
      released_ = true;
      release_time_s_ = t;
      sim.set_schedule_origin(t);
      return Event::kReleased;
    }
    return Event::kNone;
  }
  if (e < run_.rest_ke_per_particle_j) {
    if (rest_since_s_ < 0) rest_since_s_ = t;
  } else {
    rest_since_s_ = -1.0;
  }
  if (rest_since_s_ >= 0 && t - rest_since_s_ >= run_.rest_duration_s - 0.5 * dt_s_) {
    end_reason_ = EndReason::kAtRest, ended_ = true;
    return Event::kEnded;
  }
  if (deposit_cfg_ && t - last_.t >= kDepositEveryS - 0.5 * dt_s_) {
    const DepositResult d = deposit_now(sim, *deposit_cfg_);
    DepositMark now;
    now.t = t;
    now.has_runout = d.runout_m.has_value(), now.runout = d.runout_m.value_or(0.0);
    now.has_centroid = d.floor_centroid_m.has_value(), now.centroid = d.floor_centroid_m.value_or(0.0);
    now.mass = d.deposit_mass_kg;
    now.heights = d.mean_height_m;
    const bool same = last_.t >= 0.0 && deposit_unchanged(now, sim.total_mass_kg());
    if (!same) deposit_still_since_s_ = t;
    last_ = std::move(now);
    if (same && t - deposit_still_since_s_ >= run_.rest_duration_s - 0.5 * dt_s_) {
      end_reason_ = EndReason::kAtRest, ended_ = true, ended_by_deposit_ = true;
      return Event::kEnded;
    }
  }
  if (t - release_time_s_ >= run_.max_time_s - 0.5 * dt_s_) {
    end_reason_ = EndReason::kMaxTime, ended_ = true;
    return Event::kEnded;
  }
  return Event::kNone;
}

// Unchanged: the same measures defined, each within the tolerance (the mass within a thousandth
// of the whole), every profile bin's mean height too. Nothing deposited yet is no deposit at
// rest: the flow may not have reached the floor.
bool RunProtocol::deposit_unchanged(const DepositMark& now, double total_mass_kg) const {
  const double tol = run_.rest_deposit_tolerance_m;
  if (!now.has_runout || now.has_runout != last_.has_runout || now.has_centroid != last_.has_centroid) return false;
  if (std::fabs(now.runout - last_.runout) > tol || std::fabs(now.centroid - last_.centroid) > tol) return false;
  if (std::fabs(now.mass - last_.mass) > 1e-3 * total_mass_kg) return false;
  if (now.heights.size() != last_.heights.size()) return false;
  for (std::size_t k = 0; k < now.heights.size(); ++k)
    if (!(std::fabs(now.heights[k] - last_.heights[k]) <= tol)) return false;
  return true;
}

}  // namespace talus
