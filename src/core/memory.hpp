#pragma once
#include <sys/resource.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>

namespace talus {

/// Peak resident set size of this process so far, MiB.
inline double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

/// Memory this process can still take, bytes: MemAvailable (/proc/meminfo), less where a
/// cgroup limit (memory.max) or TALUS_MEMORY_LIMIT_BYTES leaves less; none when none is known.
inline std::optional<double> available_memory_bytes() {
  std::optional<double> avail;
  if (const char* cap = std::getenv("TALUS_MEMORY_LIMIT_BYTES"))
    if (const double c = std::atof(cap); c > 0) avail = c;
  std::ifstream mi("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (mi >> key >> kb >> unit)
    if (key == "MemAvailable:") {
      avail = std::min(avail.value_or(kb * 1024.0), kb * 1024.0);
      break;
    }
  std::ifstream max("/sys/fs/cgroup/memory.max"), cur("/sys/fs/cgroup/memory.current");
  double limit = 0, used = 0;
  if (max >> limit && cur >> used && limit > used) avail = std::min(avail.value_or(limit - used), limit - used);
  return avail;
}

}  // namespace talus
