#include "run/step_loop.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>

#include "core/error.hpp"
#include "core/steps.hpp"
#include "io/atomic_file.hpp"
#include "run/camera.hpp"
#include "run/frames.hpp"
#include "run/protocol.hpp"

namespace talus {
namespace {

// SIGINT / SIGTERM: the first asks the run to stop at the end of the current slice of steps
// (a fraction of a second) with a checkpoint and a complete folder; a third quits at once.
std::atomic<int> g_signals{0};
extern "C" void on_signal(int) {
  const int n = g_signals.fetch_add(1) + 1;
  if (n == 2) {
    static const char m[] = "\ntalus: stopping after the current steps; signal once more to quit at once, without a summary\n";
    [[maybe_unused]] const ssize_t w = write(STDERR_FILENO, m, sizeof m - 1);
  }
  if (n >= 3) _exit(kExitInterrupted);
}

// The protocol's energy checks: a flume's release and the end at rest or at its time limit.
class ProtocolChecks : public StepObserver {
 public:
  explicit ProtocolChecks(RunProtocol& p) : p_(p) {}
  std::uint64_t next_step(std::uint64_t st) const override {
    const std::uint64_t check = p_.check_steps();
    return check == RunProtocol::kNever ? kNever : st + check - st % check;
  }
  StepEvent act(Simulation& sim, double /*wall_s*/) override {
    const RunProtocol::Event e = p_.check(sim);
    return e == RunProtocol::Event::kReleased ? StepEvent::kReleased
           : e == RunProtocol::Event::kEnded  ? StepEvent::kEnded
                                              : StepEvent::kNone;
  }
  void save(ArchiveOut& ar) override { p_.transfer(ar); }
  void load(ArchiveIn& ar) override { p_.transfer(ar); }

 private:
  RunProtocol& p_;
};

// Ctrl-C or SIGTERM: at the end of the slice, a checkpoint, then the stop (the loop then lets
// every observer write its last state: the interrupted folder's own frame comes after the
// checkpoint, so a resumed run does not count it).
class Interrupt : public StepObserver {
 public:
  explicit Interrupt(RunContext& c) : c_(c) {}
  std::uint64_t next_step(std::uint64_t) const override { return kNever; }
  bool due(std::uint64_t, double) const override { return g_signals.load() != 0; }
  bool wall_due(double) const override { return g_signals.load() != 0; }
  StepEvent act(Simulation& sim, double wall_s) override {
    c_.checkpoint(wall_s);
    c_.log.line(fmt::format("interrupted at step {} (t = {:.6g} s): checkpoint {} written; continue with "
                            "talus run --resume {}", sim.steps(), sim.time_s(), c_.last_checkpoint, c_.out.string()));
    return StepEvent::kInterrupted;
  }

 private:
  RunContext& c_;
};

// Checkpoints by simulated time and by wall clock ([checkpoint]).
class Checkpoints : public StepObserver {
 public:
  Checkpoints(RunContext& c, std::uint64_t every_steps, double every_wall_s) : c_(c), schedule_(every_steps, every_wall_s) {}
  std::uint64_t next_step(std::uint64_t st) const override { return schedule_.next_step(st); }
  bool due(std::uint64_t step, double wall_s) const override { return schedule_.due(step, wall_s); }
  bool wall_due(double wall_s) const override { return schedule_.wall_due(wall_s); }
  StepEvent act(Simulation& /*sim*/, double wall_s) override {
    c_.checkpoint(wall_s);
    schedule_.written(wall_s);
    return StepEvent::kNone;
  }

 private:
  RunContext& c_;
  CheckpointSchedule schedule_;
};

// The thread count for the cores other processes leave free (run/thread_governor.hpp).
class Threads : public StepObserver {
 public:
  Threads(ThreadGovernor& g, Log& log) : g_(g), log_(log) {}
  std::uint64_t next_step(std::uint64_t) const override { return kNever; }
  StepEvent act(Simulation&, double) override { return StepEvent::kNone; }
  void after_slice(const Simulation& sim, double /*wall_s*/) override {
    const int before = g_.threads();
    if (g_.after_slice(sim.time_s()) != before) omp_set_num_threads(g_.threads());
    for (const std::string& l : g_.take_log_lines()) log_.line(l);
  }

 private:
  ThreadGovernor& g_;
  Log& log_;
};

// The live progress line on a terminal, at most twice a second.
class Progress : public StepObserver {
 public:
  Progress(bool tty, const RunProtocol& protocol) : tty_(tty), protocol_(protocol) {}
  std::uint64_t next_step(std::uint64_t) const override { return kNever; }
  StepEvent act(Simulation&, double) override { return StepEvent::kNone; }
  void after_slice(const Simulation& sim, double wall_s) override {
    if (!tty_ || wall_s - last_s_ <= 0.5) return;
    last_s_ = wall_s;
    const double sps = static_cast<double>(sim.steps()) / wall_s;
    if (protocol_.flume())
      std::fprintf(stderr, "\r  %s t = %.4f s   %.0f steps/s   KE %.3e J   ", protocol_.released() ? "flowing" : "settling",
                   sim.time_s() - (protocol_.released() ? protocol_.release_time_s() : 0.0), sps,
                   sim.kinetic_energy().total());
    else
      std::fprintf(stderr, "\r  t = %.4f / %.4f s   %.0f steps/s   ETA %.0f s   KE %.3e J   ", sim.time_s(),
                   static_cast<double>(protocol_.total_steps()) * sim.config().dt_s, sps,
                   static_cast<double>(protocol_.total_steps() - sim.steps()) / std::max(sps, 1e-9),
                   sim.kinetic_energy().total());
  }

 private:
  bool tty_;
  const RunProtocol& protocol_;
  double last_s_ = 0.0;
};

class Stopwatch {
 public:
  double elapsed_s() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

 private:
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

// Steps up to `next` in slices of about kSliceS of wall time (signals, wall-clock checkpoints
// and the progress line are served between slices; where a slice ends changes no bit).
void step_slices(Simulation& sim, Stepper& stepper, std::uint64_t next, std::uint64_t& slice,
                 const std::vector<StepObserver*>& obs, const Stopwatch& clock) {
  constexpr double kSliceS = 0.25;
  while (stepper.steps(sim) < next) {
    const double t0 = clock.elapsed_s();
    const std::uint64_t n = std::min<std::uint64_t>(next - stepper.steps(sim), slice);
    stepper.step(sim, n);
    const double now = clock.elapsed_s(), took = now - t0;
    if (n == slice)
      slice = std::clamp<std::uint64_t>(took > 0 ? static_cast<std::uint64_t>(static_cast<double>(slice) * kSliceS / took) : 2 * slice,
                                        std::max<std::uint64_t>(1, slice / 2), std::max<std::uint64_t>(2, slice * 2));
    for (StepObserver* o : obs) o->after_slice(sim, now);
    if (std::any_of(obs.begin(), obs.end(), [&](const StepObserver* o) { return o->wall_due(now); })) break;
  }
}

}  // namespace

void Stepper::step(Simulation& sim, std::uint64_t n) { sim.step(n); }
std::uint64_t Stepper::steps(const Simulation& sim) const { return sim.steps(); }

void RunContext::checkpoint(double wall_s) {
  const auto t0 = std::chrono::steady_clock::now();
  CheckpointMeta m = meta;
  m.step = sim.steps(), m.time_s = sim.time_s(), m.wall_s = wall_before_s + wall_s;
  ArchiveOut ar;
  ar(m);
  sim.save_state(ar);
  protocol.transfer(ar);
  frames.save(ar);
  camera.save(ar);
  ar(log.text());
  const std::string name = checkpoint_file_name(sim.steps());
  write_checkpoint_file((out / name).string(), ar.data());  // throws, the older ones intact
  prune_checkpoints(out, sc.checkpoint.keep);
  ++checkpoints;
  last_checkpoint = name;
  checkpoint_bytes = static_cast<double>(ar.data().size());
  checkpoint_write_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void RunContext::load(const std::string& payload, const std::string& file) {
  ArchiveIn ar(payload, file);
  CheckpointMeta m;
  ar(m);
  sim.load_state(ar);
  protocol.transfer(ar);
  frames.load(ar);
  camera.load(ar);
  std::string text;
  ar(text);
  log.restore(std::move(text));
  if (!ar.done()) throw CheckpointError(file + ": data after the end (damaged)");
  wall_before_s = m.wall_s;
}

void RunContext::flush_log(double wall_s, bool now) {
  if (!now && wall_s - last_log_flush_s < 5.0) return;
  last_log_flush_s = wall_s;
  write_file_atomic((out / "run.log").string(), log.text());
}

int step_to_end(RunContext& c, bool tty, RunEnd& end, bool resumed, ThreadGovernor& governor, Stepper& stepper) {
  Simulation& sim = c.sim;
  const std::uint64_t total = c.protocol.total_steps();
  ProtocolChecks protocol(c.protocol);
  Interrupt interrupt(c);
  Checkpoints checkpoints(c, c.sc.checkpoint.every_s > 0 ? steps_of(c.sc.checkpoint.every_s, c.sc.dt_s) : 0,
                          c.sc.checkpoint.every_wall_s);
  Progress progress(tty, c.protocol);
  Threads threads(governor, c.log);
  // The order they act in at a step: what the run itself does (the camera's frame, the
  // snapshot, the protocol's check), then an interrupt and a due checkpoint, so that a
  // checkpoint is the state after everything the uninterrupted run did at that step; after a
  // slice, the progress line before the thread count.
  const std::vector<StepObserver*> obs{&c.camera, &c.frames, &protocol, &interrupt, &checkpoints, &progress, &threads};
  int rc = 0;
  g_signals.store(0);
  auto old_int = std::signal(SIGINT, on_signal);
  auto old_term = std::signal(SIGTERM, on_signal);
  const Stopwatch clock;
  std::uint64_t slice = 20;  // steps per call, adapted to about a quarter of a second
  try {
    if (!resumed) {
      c.protocol.start(sim);
      stepper.mirror(sim);
      stepper.step(sim, 0);  // initial forces, so frame 0 shows contact counts
      stepper.sync(sim, false);
      c.frames.write(sim);
    }
    c.flush_log(0.0, true);
    bool stopped = false;
    while (!stopped && stepper.steps(sim) < total) {
      std::uint64_t next = total;
      for (const StepObserver* o : obs) next = std::min(next, o->next_step(stepper.steps(sim)));
      step_slices(sim, stepper, next, slice, obs, clock);
      const double now = clock.elapsed_s();
      const std::uint64_t at = stepper.steps(sim);
      if (std::any_of(obs.begin(), obs.end(), [&](const StepObserver* o) { return o->due(at, now); }))
        stepper.sync(sim, interrupt.due(at, now) || checkpoints.due(at, now));
      for (StepObserver* o : obs) {
        if (!o->due(at, now)) continue;
        const StepEvent e = o->act(sim, now);
        stepper.mirror(sim);
        if (e == StepEvent::kReleased) {
          for (StepObserver* p : obs) p->on_release(sim, c.protocol.release_time_s());
          c.log.line(fmt::format("release at t = {:.4g} s ({}: {:.3g} J per particle)", c.protocol.release_time_s(),
                                 c.protocol.settle_end(), RunProtocol::ke_per_particle_j(sim)));
        } else if (e == StepEvent::kEnded || e == StepEvent::kInterrupted) {
          end.end_reason = e == StepEvent::kEnded ? c.protocol.end_reason() : EndReason::kInterrupted;
          if (e == StepEvent::kInterrupted) rc = kExitInterrupted;
          for (StepObserver* p : obs) p->on_stop(sim);
          stopped = true;
          break;
        }
      }
      if (!stopped) c.flush_log(clock.elapsed_s());
    }
  } catch (const PhysicsFault& f) {
    if (tty) std::fprintf(stderr, "\n");
    c.log.line(std::string("error: physics fault: ") + f.what());
    end.end_reason = EndReason::kPhysicsFault;
    rc = kExitPhysicsFault;
  } catch (const std::exception& e) {  // out of memory, a file that cannot be written: said, and summarised
    if (tty) std::fprintf(stderr, "\n");
    c.log.line(std::string("error: the run stopped: ") + e.what());
    end.end_reason = EndReason::kError;
    rc = kExitRuntimeError;
  }
  try {
    stepper.sync(sim, true);  // the state the results (and an error's checkpoint) are written from
  } catch (const std::exception& e) {
    c.log.line(std::string("error: the ranks' state could not be gathered: ") + e.what());
    if (rc == 0) rc = kExitRuntimeError;
  }
  if (tty) std::fprintf(stderr, "\n");
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  end.wall_s = c.wall_before_s + clock.elapsed_s();
  end.threads_min = governor.min_threads_used(), end.thread_changes = governor.changes();
  if (governor.changes())
    c.log.line(fmt::format("threads: {} changes with the load, between {} and {}", governor.changes(),
                           governor.min_threads_used(), governor.max_threads()));
  omp_set_num_threads(governor.max_threads());
  return rc;
}

}  // namespace talus
