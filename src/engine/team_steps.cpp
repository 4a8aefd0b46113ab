// Free spheres (no clumps) step in one thread team for many steps: each thread runs the
// contact pass and then the gather for its own blocks, with a barrier between them and one
// after the gather, where every thread reads the others' displacement, overlap and finiteness
// results (one cache line per thread) and takes the same decision: go on, or leave the team
// for a rebuild, a fault (thrown outside the team), the end of the call, or every kTeamSteps
// steps to re-size the blocks from the threads' measured speed. The same passes as
// forces.cpp's two teams per step, the same bits (tests/determinism, TeamSteps*); this is the
// fast form, that the reference.
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "core/parallel.hpp"
#include "core/thread_blocks.hpp"
#include "engine/contact_pass.hpp"
#include "engine/simulation.hpp"

namespace talus {

Simulation::TeamRun Simulation::run_team_steps(std::uint64_t first, std::uint64_t nsteps) {
  return std::visit([&](const auto& st) { return team_steps(st, first, nsteps); }, law_);
}

template <class Law>
Simulation::TeamRun Simulation::team_steps(const LawState<Law>& st, std::uint64_t first, std::uint64_t nsteps) {
  const std::size_t n = p_.size();
  const auto nt_max = static_cast<std::size_t>(omp_get_max_threads());
  contact_speeds_.update(nt_max);
  gather_speeds_.update(nt_max);
  const ContactScene scene = contact_scene();
  // What each thread hands the others at the two barriers of a step, a cache line each.
  struct alignas(64) Lane {
    double disp2, finite_check, contact_s, gather_s, contact_work, gather_work;
    bool too_deep, left;
  };
  std::vector<Lane> lanes(nt_max);
  const double half = 0.5 * cfg_.dt_s;
  const ContactWork cwork(nl_.pairs, nl_.wall_contacts);
  const GatherWork gwork(nl_.pairs);
  bool schedule_changed = false;
  TeamRun run{};
  std::uint64_t done = 0;
#pragma omp parallel if (n >= kMinParallelItems)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    const auto [cb, ce] = balanced_block(n, cwork, &contact_speeds_.speed);
    const auto [gb, ge] = balanced_block(n, gwork, &gather_speeds_.speed);
    Lane& me = lanes[t];
    me.contact_work = static_cast<double>(cwork(ce) - cwork(cb));
    me.gather_work = static_cast<double>(gwork(ge) - gwork(gb));
    double contact_s = 0.0, gather_s = 0.0;
    for (std::uint64_t s = first;; ++s) {
      const double t0 = omp_get_wtime();
      me.too_deep = contact_pass(scene, st.law, st.pairs.data(), cb, ce);
      const double t1 = omp_get_wtime();
      contact_s += t1 - t0;
      if (nt > 1) team_barrier();
      bool deep = false;
      for (std::size_t u = 0; u < nt; ++u) deep = deep || lanes[u].too_deep;
      if (deep) {  // rare: thread 0 records the step's deep overlaps while the others wait
        if (t == 0) run.fault = record_deep_overlaps() ? TeamRun::kOverlap : TeamRun::kNone;
        if (nt > 1) team_barrier();
        if (run.fault == TeamRun::kOverlap) {
          if (t == 0) run.next = s, run.rebuild = false;
          break;
        }
      }
      const bool drift_next = s + 1 < nsteps;
      double d2 = 0.0, check = 0.0;
      bool left = false;
      gather_pass(gb, ge, half, drift_next, d2, left, check);
      me.disp2 = d2, me.left = left, me.finite_check = check;
      gather_s += omp_get_wtime() - t1;
      // The next step's clock and wall schedules, while the other threads gather: nothing in
      // the gather reads them, and the next contact pass comes after the barrier.
      if (t == 0 && drift_next) schedule_changed = begin_step();
      if (nt > 1) team_barrier();
      DriftReport d;
      check = 0.0;
      for (std::size_t u = 0; u < nt; ++u) {
        d.max_displacement2_m2 = std::max(d.max_displacement2_m2, lanes[u].disp2);
        d.left_domain = d.left_domain || lanes[u].left;
        check += lanes[u].finite_check;
      }
      const std::uint64_t steps_done = s + 1 - first;
      if (!std::isfinite(check)) {
        if (t == 0) run = {s, false, TeamRun::kNonFinite}, done = steps_done;
        break;
      }
      const bool rebuild = drift_next && needs_rebuild(d, schedule_changed);
      if (!drift_next || rebuild || steps_done >= kTeamSteps) {
        if (t == 0) run = {s + 1, rebuild, TeamRun::kNone}, done = steps_done;
        break;
      }
    }
    me.contact_s = contact_s, me.gather_s = gather_s;
  }
  forces_valid_ = true;
  // A non-finite step stops the run as step s, as in the split path: thread 0 had already
  // moved the clock to s + 1 (the schedules it ran no longer matter).
  if (run.fault == TeamRun::kNonFinite && run.next + 1 < nsteps) {
    --steps_;
    time_s_ = static_cast<double>(steps_) * cfg_.dt_s;
  }
  // Each thread's cost per unit of work over the run, smoothed over runs (half the last value,
  // half this run's) as ThreadSpeeds::record smooths it over steps in the split path.
  if (lanes.size() > 1 && done > 0 && n >= kMinParallelItems) {
    const auto steps = static_cast<double>(done);
    for (std::size_t u = 0; u < lanes.size(); ++u) {
      if (lanes[u].contact_work) contact_speeds_.smooth_run(u, lanes[u].contact_s / (steps * lanes[u].contact_work));
      if (lanes[u].gather_work) gather_speeds_.smooth_run(u, lanes[u].gather_s / (steps * lanes[u].gather_work));
    }
  }
  return run;
}

}  // namespace talus
