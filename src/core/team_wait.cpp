#include "core/team_wait.hpp"

#include <unistd.h>

#include <cstdlib>

namespace talus {

void restart_with_team_wait(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr) return;
  if (setenv("GOMP_SPINCOUNT", kTeamSpinCount, 1) != 0) return;
  execv("/proc/self/exe", argv);
  unsetenv("GOMP_SPINCOUNT");  // not restarted (no /proc): libgomp's default, and nothing claims otherwise
}

}  // namespace talus
