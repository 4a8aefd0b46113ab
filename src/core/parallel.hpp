#pragma once
#include <cstddef>

namespace talus {

/// Loops shorter than this run on one thread: starting a team costs more than the work (about
/// 3 µs per parallel region on the 2-core VMs), and oversubscribed machines (ctest -j) suffer
/// from spinning threads. Results do not depend on it: every write has one owner and every
/// sum a fixed order.
inline constexpr std::size_t kMinParallelItems = 512;

}  // namespace talus
