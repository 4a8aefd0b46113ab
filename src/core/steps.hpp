#pragma once
// Seconds into whole time steps: the one rounding every schedule uses (snapshots, energy
// checks, the camera, checkpoints, a run's length, the laboratory tests), so two schedules
// of the same seconds meet on the same step.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace talus {

/// The nearest whole number of steps of dt_s in `seconds` (≥ 0): a duration or an offset.
inline std::uint64_t steps_in(double seconds, double dt_s) {
  return static_cast<std::uint64_t>(std::llround(seconds / dt_s));
}

/// The same, at least one: the period of something done every `seconds`.
inline std::uint64_t steps_of(double seconds, double dt_s) { return std::max<std::uint64_t>(1, steps_in(seconds, dt_s)); }

}  // namespace talus
