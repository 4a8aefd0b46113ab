#include "run/protocol.hpp"

#include <algorithm>
#include <cmath>

#include "core/steps.hpp"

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
  if (t - release_time_s_ >= run_.max_time_s - 0.5 * dt_s_) {
    end_reason_ = EndReason::kMaxTime, ended_ = true;
    return Event::kEnded;
  }
  return Event::kNone;
}

}  // namespace talus
