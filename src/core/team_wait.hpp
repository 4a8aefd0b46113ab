#pragma once
// How long an OpenMP thread spins at a barrier before it sleeps (docs/performance.md, "Under
// load"). libgomp spins 300,000 rounds (about 3 ms) by default, a time slice: beside another
// process on the same cores the thread that waits burns the core its partner needs, at every
// barrier. Two fixed threads beside one busy process ran at 0.28 of one thread; with 1,000
// rounds (some 10 µs, longer than a barrier's wait on free cores, where the speed is the same)
// the waiting thread yields the core (bench/under_load.sh, bench/JOURNAL.md).

namespace talus {

/// The GOMP_SPINCOUNT talus' programs and its Python module run with, unless the user set it
/// or OMP_WAIT_POLICY.
inline constexpr const char* kTeamSpinCount = "1000";

/// libgomp reads GOMP_SPINCOUNT once, before main() (and the C library's start-up resets an
/// environment changed any earlier): so a program's main() calls this first. Unless the user
/// set GOMP_SPINCOUNT or OMP_WAIT_POLICY, it sets kTeamSpinCount and executes the program
/// again, the same arguments, the same process (no thread exists yet); without /proc it
/// returns and the run goes on with libgomp's default. Under a tool that does not follow exec
/// (valgrind without --trace-children=yes), set GOMP_SPINCOUNT to keep the tool on the run.
void restart_with_team_wait(char** argv);

}  // namespace talus
