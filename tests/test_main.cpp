// Test runner with floating-point traps: an invalid operation, a division by zero or an
// overflow anywhere in the physics stops the test with SIGFPE instead of propagating NaN.
// (Traps are per thread; the small test systems run below kMinParallelItems, on this one.)
#include <fenv.h>
#include <gtest/gtest.h>
#include "core/team_wait.hpp"

int main(int argc, char** argv) {
  talus::restart_with_team_wait(argv);  // as talus runs (core/team_wait.hpp)
  feenableexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
