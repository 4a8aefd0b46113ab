// The force passes of a step in thread teams of their own (clumps, and every step with
// team_steps off): the contact pass (contact_pass.hpp), then the gather of free spheres
// (second-partner slots, gravity, closing kick and, fused, the next step's opening kick and
// drift), then the body pass of clumps (integrate/body_pass.hpp). Free spheres without clumps
// usually take team_steps.cpp instead: the same passes, the same bits.
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "core/parallel.hpp"
#include "core/thread_blocks.hpp"
#include "engine/contact_pass.hpp"
#include "engine/simulation.hpp"
#include "integrate/body_pass.hpp"
#include "integrate/verlet.hpp"

namespace talus {

DriftReport Simulation::compute_forces(double kick_dt, bool drift_next) {
  const bool too_deep = any_rank(std::visit([&](const auto& s) { return contact_forces(s); }, law_));
  if (too_deep && record_deep_overlaps()) fault_overlap();
  const DriftReport d = gather_forces(kick_dt, drift_next);
  forces_valid_ = true;
  return d;
}

template <class Law>
bool Simulation::contact_forces(const LawState<Law>& s) {
  const std::size_t n = p_.size();
  const ContactWork work(nl_.pairs, nl_.wall_contacts);
  contact_speeds_.update(static_cast<std::size_t>(omp_get_max_threads()));
  const ContactScene scene = contact_scene();
  bool too_deep = false;
  auto pass = [&](bool& deep) {
    const double t_start = omp_get_wtime();
    const auto [i_begin, i_end] = balanced_block(n, work, &contact_speeds_.speed);
    deep = contact_pass(scene, s.law, s.pairs.data(), i_begin, i_end);
    contact_speeds_.record(omp_get_wtime() - t_start, work(i_end) - work(i_begin));
  };
  // Below the threshold no region at all: even a team of one costs a futex wake at its end
  // (about 5 per step of a one-rock scene, most of its time: `strace -c` of two 500 mm drops).
  // Inside someone else's parallel region a region of our own is kept, so that the orphaned
  // barriers and loops in the passes bind to it and not to theirs.
  if (n >= kMinParallelItems || omp_in_parallel()) {
#pragma omp parallel reduction(|| : too_deep)
    pass(too_deep);
  } else {
    pass(too_deep);
  }
  return too_deep;
}

DriftReport Simulation::gather_forces(double kick_dt, bool drift_next) {
  // Adds what each sphere gets as second partner to the partial sums contact_forces left in f
  // and t, then kicks the free spheres. A clump's spheres are summed by their body's pass
  // (body_forces); with clumps only, that pass adds the second-partner slots too, and there is
  // nothing left to do here.
  const std::size_t n = p_.size();
  const bool free_spheres = clump_spheres_ < n;
  const GatherWork work(nl_.pairs);
  gather_speeds_.update(static_cast<std::size_t>(omp_get_max_threads()));
  double disp2 = 0.0, finite_check = 0.0;
  bool left = false;
  auto pass = [&](double& d2, bool& out, double& finite) {
    const double t_start = omp_get_wtime();
    const auto [k_begin, k_end] =
        free_spheres ? balanced_block(n, work, &gather_speeds_.speed) : std::pair<std::size_t, std::size_t>{0, 0};
    gather_pass(k_begin, k_end, kick_dt, drift_next, d2, out, finite);
    gather_speeds_.record(omp_get_wtime() - t_start, work(k_end) - work(k_begin));
  };
  if ((free_spheres && n >= kMinParallelItems) || omp_in_parallel()) {  // below it no region: see contact_forces
#pragma omp parallel reduction(|| : left) reduction(max : disp2) reduction(+ : finite_check)
    pass(disp2, left, finite_check);
  } else {
    pass(disp2, left, finite_check);
  }
  bool bad = !std::isfinite(finite_check);
  if (b_.size()) {
    const DriftReport db = body_forces(kick_dt, drift_next, bad, free_spheres);
    disp2 = std::max(disp2, db.max_displacement2_m2);
    left = left || db.left_domain;
  }
  if (dd_) {
    // Ranks: the fault check and the next step's neighbour check in one reduction (between the
    // two nothing moves a particle).
    const DriftReport all = reduce_drift({disp2, left}, &bad);
    if (bad) fault_nonfinite();
    return all;
  }
  if (bad) fault_nonfinite();
  return {disp2, left};
}

// The reference for the kicks is the scalar loop below (kick, kick_drift_one); the 4-lane
// form (kick_drift_spheres) gives its bits, which tests/determinism checks
// (ExecutionPolicy::vector_kicks).
// Aligned so that the layout of its second-partner loop does not depend on what the linker put
// before it: the loop is memory-bound and ran 1.2x slower in some layouts (perf samples of
// talus_bench's gather, two builds of the same source).
__attribute__((aligned(64)))
void Simulation::gather_pass(std::size_t k_begin, std::size_t k_end, double kick_dt, bool drift_next,
                             double& disp2, bool& left, double& finite_check) {
  const SecondPartnerSlots slots(nl_.pairs);
  const double* __restrict inv_mass = p_.inv_mass.data();
  const double* __restrict inv_inertia = p_.inv_inertia.data();
  const double* __restrict mass = p_.mass.data();
  const std::uint32_t* __restrict body = p_.body.data();
  const Vec3 g = cfg_.gravity_mps2;
  Vec3* __restrict fo = p_.f.data();
  Vec3* __restrict to = p_.t.data();
  Vec3* __restrict v = p_.v.data();
  Vec3* __restrict w = p_.w.data();
  Vec3* __restrict x = p_.x.data();
  const Vec3* __restrict xb = p_.x_build.data();
  const Vec3 lo = cfg_.domain_min_m, hi = cfg_.domain_max_m;
  const double dt = cfg_.dt_s;
  slots.add_range(k_begin, k_end, fo, to);
  if (kick_dt != 0.0 && drift_next && execution_.vector_kicks) {
    kick_drift_spheres(k_begin, k_end, body, mass, inv_mass, inv_inertia, fo, to, v, w, x, xb, g, kick_dt, dt, lo, hi,
                       disp2, left, finite_check);
    return;
  }
  // The scalar loop: the last step of a step() call (closing kick only), the first forces
  // (no kick), and the tests' reference. Locals: through the references they would be stored
  // every sphere.
  double d2 = disp2, check = finite_check;
  bool out = left;
  for (std::size_t k = k_begin; k < k_end; ++k) {
    if (body[k] != kNoBody) continue;
    Vec3 f = fo[k];
    Vec3 t = to[k];
    // Finiteness summed, not tested per sphere (six compares and branches each, 7 % of this
    // pass): a NaN or an infinity in any component makes the sum non-finite (inf − inf is
    // NaN); a false alarm would need forces near 1e308 N.
    check += (f.x + f.y + f.z) + (t.x + t.y + t.z);
    f += g * mass[k];
    fo[k] = f;
    to[k] = t;
    if (kick_dt == 0.0) continue;
    kick(v[k], w[k], f, t, inv_mass[k], inv_inertia[k], kick_dt);
    if (!drift_next) continue;
    // The next step's opening half kick and drift, fused here: one pass and one thread team
    // fewer per step.
    kick_drift_one(x[k], v[k], w[k], f, t, inv_mass[k], inv_inertia[k], xb[k], kick_dt, dt, lo, hi, d2, out);
  }
  disp2 = d2;
  left = out;
  finite_check = check;
}

DriftReport Simulation::body_forces(double kick_dt, bool drift_next, bool& bad, bool slots_added) {
  Vec3* __restrict fs = p_.f.data();
  Vec3* __restrict ts = p_.t.data();
  const SecondPartnerSlots slots(nl_.pairs);
  const GatherWork work(nl_.pairs);
  const std::size_t n = p_.size();
  const BodyStep step = body_step(kick_dt, drift_next);
  double disp2 = 0.0;
  bool left = false, nonfinite = false;
  // Work before body b: its first entry in the CSR of spheres (the spheres of bodies < b).
  const std::uint32_t* sphere_begin = b_.sphere_begin.data();
  auto body_work = [sphere_begin](std::size_t b) { return std::uint64_t{sphere_begin[b]}; };
  body_speeds_.update(static_cast<std::size_t>(omp_get_max_threads()));
  // One thread team: unless the gather did it, the spheres' second-partner slots (blocks of
  // equal work, as in the gather), then the bodies in blocks of equal spheres sized by each
  // thread's measured speed, as the contact pass's (a static split left the slower vCPU 1.3x
  // behind: perf samples per thread of the base case).
  auto pass = [&](double& d2, bool& out) {
    if (!slots_added) {
      const auto [k_begin, k_end] = balanced_block(n, work);
      slots.add_range(k_begin, k_end, fs, ts);  // now each sphere's total, kept for output
#pragma omp barrier
    }
    const double t_start = omp_get_wtime();
    const auto [b_begin, b_end] = balanced_block(b_.size(), body_work, &body_speeds_.speed);
    body_pass(b_, p_, body_f_, body_t_, step, b_begin, b_end, d2, out, nonfinite);
    body_speeds_.record(omp_get_wtime() - t_start, body_work(b_end) - body_work(b_begin));
  };
  if (clump_spheres_ >= kMinParallelItems || omp_in_parallel()) {  // below it no region: see contact_forces
#pragma omp parallel reduction(max : disp2) reduction(|| : left)
    pass(disp2, left);
  } else {
    pass(disp2, left);
  }
  // A non-finite sphere force makes its body's sum non-finite (inf − inf is NaN).
  bad = bad || nonfinite;
  return {disp2, left};
}

}  // namespace talus
