#pragma once
// The time-stepping engine: owns particles, walls, materials, the contact law and the contact
// lists, and advances them. step() in simulation.cpp reads as the order of the passes; each
// pass is a unit of its own: the contact pass (contact_pass.hpp), the gather and the body pass
// (forces.cpp, integrate/), many steps in one thread team (team_steps.cpp), the neighbour
// build (neighbor/), observables (observables.cpp) and fault reports (faults.cpp).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "contact/registry.hpp"
#include "core/thread_blocks.hpp"
#include "geometry/mesh.hpp"
#include "geometry/triangle.hpp"
#include "geometry/wall.hpp"
#include "integrate/verlet.hpp"
#include "neighbor/neighbor_list.hpp"
#include "particles/bodies.hpp"
#include "particles/particles.hpp"

namespace talus {

class ArchiveOut;  // io/archive.hpp
class ArchiveIn;
struct ContactScene;  // engine/contact_pass.hpp
struct Decomposition;  // engine/decomposition.hpp
struct GatheredState;  // engine/decomposition.hpp
class Comm;          // core/comm.hpp
struct BodyStep;      // integrate/body_pass.hpp

/// How the engine runs its passes. Every choice gives the same bits (ARCHITECTURE.md,
/// "Determinism"): the fast forms are the defaults, and benchmarks and tests turn one off to
/// compare it with its reference in the same run (bench/flume_bench.cpp's twins,
/// tests/determinism, tests/engine/test_contact_pass.cpp).
struct ExecutionPolicy {
  /// Touching contacts in blocks of 64 where the law has a block form and the CPU runs it
  /// vectorised; off: one at a time (the reference, the scalar twin).
  bool block_contacts = true;
  /// Blocks also where the CPU cannot vectorise them (slower than one at a time): lets the
  /// tests compare the block form's pass with the reference on any CPU.
  bool block_contacts_unvectorised = false;
  /// Free spheres: the contact pass, gather and next drift of many steps in one thread team;
  /// off: every step through two teams, as with clumps (the split twin).
  bool team_steps = true;
  /// Free spheres' kicks and drift as 4-lane vectors; off: one component at a time.
  bool vector_kicks = true;
};

struct SimulationConfig {
  double dt_s = 1e-5;
  Vec3 gravity_mps2{0.0, 0.0, -9.81};
  Vec3 domain_min_m{-1e3, -1e3, -1e3};
  Vec3 domain_max_m{1e3, 1e3, 1e3};
  double skin_m = 1e-3;
  /// δ / r of the smaller partner beyond which the run stops: an overlap deeper than the
  /// smaller radius has no meaning (the spheres' centres pass each other's surfaces). Deep
  /// overlaps short of it are counted and reported (DeepOverlaps), not fatal.
  double max_overlap_ratio = 1.0;
};

/// Overlaps deeper than kDeepOverlapRatio of the smaller radius: a warning, with where the
/// deepest was. The contact pass flags a step that has one (a comparison per contact); that
/// step's contacts are then scanned serially, so the record is the same for any thread count.
struct DeepOverlaps {
  static constexpr double kDeepOverlapRatio = 0.1, kVeryDeepOverlapRatio = 0.25;
  double largest_ratio = 0.0;  ///< δ / r of the smaller partner, the deepest seen
  double largest_time_s = 0.0;
  std::uint64_t largest_step = 0;
  std::string largest_where;
  std::string largest_cause;  ///< the likely cause of the deepest, and what to do
  std::uint64_t steps_over_01 = 0, steps_over_025 = 0;        ///< steps with one or more beyond
  std::uint64_t contacts_over_01 = 0, contacts_over_025 = 0;  ///< contacts beyond, summed over steps
};

/// One touching contact as the snapshots and the camera see it (Simulation::contact_force_list).
struct ContactForce {
  std::uint32_t i = 0;        ///< sphere index
  std::uint32_t partner = 0;  ///< sphere index j (wall false), or a surface: wall index, then nwall + mesh index
  bool wall = false;
  Vec3 point_m;  ///< the contact point
  Vec3 normal;   ///< unit, from the partner towards i
  Vec3 force_n;  ///< on i (the partner gets its opposite)
  double normal_n() const { return dot(force_n, normal); }
  Vec3 tangential_n() const { return force_n - normal_n() * normal; }
};

struct EnergyReport {
  double translational_j = 0.0, rotational_j = 0.0;
  double total() const { return translational_j + rotational_j; }
};

class Simulation {
 public:
  /// `bodies` are the rigid clumps whose spheres are in `particles` (Particles::body).
  Simulation(SimulationConfig cfg, MaterialTable materials, ContactModel model,
             std::vector<Wall> walls, Particles particles, Bodies bodies = {}, MeshSet meshes = {});
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  /// Splits this run over the ranks of `comm` (engine/decomposition.cpp): every rank calls it
  /// on the same Simulation (built from the same scenario), before the first step; from then on
  /// each rank keeps the particles of its part of the domain and copies of its neighbours'
  /// (ghosts), and every step() is collective. The state hash is the one-process run's, on any
  /// number of ranks. One rank: the same passes as without.
  void decompose(const Comm& comm);
  const Decomposition* decomposition() const { return dd_.get(); }

  /// Advance n steps. Throws PhysicsFault when the state becomes unphysical.
  void step(std::uint64_t n = 1);

  double time_s() const { return time_s_; }
  /// Wall and mesh schedules (removal times, motions) run on t − origin: +inf holds them (the
  /// gate stays shut while a flume settles), the release time starts them. Default 0.
  void set_schedule_origin(double t_s) { schedule_origin_s_ = t_s; }
  double schedule_origin() const { return schedule_origin_s_; }
  std::uint64_t steps() const { return steps_; }
  const SimulationConfig& config() const { return cfg_; }
  const Particles& particles() const { return p_; }
  Particles& particles() { return p_; }
  const Bodies& bodies() const { return b_; }
  /// Free spheres plus clumps: what a user counts as particles.
  std::size_t particle_count() const { return p_.size() - clump_spheres_ + b_.size(); }
  const std::vector<Wall>& walls() const { return walls_; }
  const MeshSet& meshes() const { return meshes_; }
  const MaterialTable& materials() const { return materials_; }
  const NeighborList& neighbors() const { return nl_; }

  EnergyReport kinetic_energy() const;
  Vec3 linear_momentum() const;
  /// Elastic energy held in the normal springs of touching contacts (tangential springs are
  /// not counted), J. With KE it is conserved in an elastic frictionless system.
  double contact_elastic_energy_j() const;
  double total_mass_kg() const;
  double lost_mass_kg() const { return lost_mass_kg_; }
  std::uint64_t lost_count() const { return lost_count_; }
  /// Every particle removed for leaving the domain, in the order they went.
  using Loss = ParticleLoss;
  const std::vector<Loss>& losses() const { return losses_; }
  /// Angular momentum of everything about the origin, kg m²/s (spheres' spin included).
  Vec3 angular_momentum() const;
  /// Touching contacts per particle (particle and wall partners), by current index.
  std::vector<std::uint32_t> contact_counts() const;
  std::size_t touching_contacts() const;
  /// Every touching contact's force (pairs in list order, then wall and mesh contacts), the
  /// law evaluated on the state as it stands: positions, velocities and the springs now, the
  /// springs not advanced (dt = 0), on copies (nothing in the run changes). It is the force
  /// the next step would start from, not the last step's (the same to one step's change).
  std::vector<ContactForce> contact_force_list() const;
  /// Hash of time and every particle's position, velocity and spin in tag order (decomposed:
  /// collective, over every rank's particles).
  std::uint64_t state_hash() const;
  std::string contact_model_name() const;
  const DeepOverlaps& deep_overlaps() const { return deep_; }
  /// Bytes held by particle storage and contact lists (including history).
  /// The complete state between two step() calls (engine/state_io.cpp), for checkpoints:
  /// loaded into a Simulation built from the same scenario, every later step gives the same
  /// bits as the run that saved it (for any thread count). Throws CheckpointError when the
  /// saved state does not fit this Simulation (another scenario). Decomposed, save_state is
  /// collective and rank 0 gets the state one process would hold (the other ranks' `ar` stays
  /// empty): load it on one process, then decompose() over any number of ranks.
  void save_state(ArchiveOut& ar) const;
  void load_state(ArchiveIn& ar);
  /// save_state with only the touching contacts: what the observers read (particles, bodies,
  /// contact forces), not what a resumed run needs. Decomposed, the gathering is that much
  /// smaller (most candidates do not touch).
  void save_observed_state(ArchiveOut& ar) const;
  /// Decomposed (collective): `whole` on rank 0 (a one-process Simulation of the same scenario)
  /// becomes what save_observed_state then load_state would make it, without the archive in
  /// between (an observer's frame, hundreds of times a run); null on the other ranks.
  void gather_observed_into(Simulation* whole);
  /// The execution's switches (the same bits whichever is chosen); may change between steps.
  ExecutionPolicy& execution() { return execution_; }
  const ExecutionPolicy& execution() const { return execution_; }
  /// The neighbour skin from the next rebuild on (the benchmark's skin alternation).
  void set_next_skin_m(double skin_m) { nl_.set_next_skin_m(skin_m); }
  std::size_t memory_bytes() const {
    return p_.memory_bytes() + b_.memory_bytes() + nl_.pairs.memory_bytes() +
           nl_.wall_contacts.memory_bytes();
  }

 private:
  template <class Law>
  struct LawState {
    Law law;
    std::vector<typename Law::Pair> pairs;  // n_materials², row-major
  };
  template <class V>
  struct LawStates;
  template <class... L>
  struct LawStates<std::variant<L...>> {
    using type = std::variant<LawState<L>...>;
  };
  using LawVariant = typename LawStates<ContactModel>::type;

  void rebuild();
  // A decomposed run's passes (engine/decomposition.cpp).
  void rebuild_decomposed();
  void exchange_ghosts();
  /// Every rank's own particles, bodies and contact candidates gathered into the one-process
  /// state on rank 0, written there by transfer_state.
  void save_state_gathered(ArchiveOut& ar, bool touching_only);
  /// The gathering itself (collective): on rank 0 `out` becomes the one-process arrays (their
  /// capacity kept from call to call); false on the other ranks.
  bool assemble_gathered(bool touching_only, GatheredState& out);
  /// The neighbour check's inputs over every rank (and, given `bad`, whether any rank's forces
  /// are not finite, in the same reduction).
  DriftReport reduce_drift(DriftReport d, bool* bad = nullptr) const;
  /// Every rank's first message (by the run's storage order), thrown on every rank as a
  /// PhysicsFault: one rank's fault stops them all with its message.
  [[noreturn]] void throw_collective(const std::string& mine, std::uint64_t order) const;
  bool any_rank(bool v) const;
  template <class Ar>
  void transfer_state(Ar& ar);
  // transfer_state's parts besides the arrays: the clock; the walls', meshes' and faults' state.
  template <class Ar>
  void transfer_clock(Ar& ar);
  template <class Ar>
  void transfer_surroundings(Ar& ar);
  /// Step 1 on its own (the first step of a call): every free sphere and body.
  DriftReport opening_kick_drift();
  /// The clock and the wall and mesh schedules of the next step; true when they change the
  /// contact geometry enough to need a neighbour rebuild.
  bool begin_step();
  bool needs_rebuild(const DriftReport& d, bool schedule_changed) const;
  /// How a run of steps in one thread team (team_steps) ended: `next` is the first step not
  /// done (its clock and schedules already ran), `rebuild` whether it needs a rebuild first.
  struct TeamRun {
    enum Fault { kNone, kOverlap, kNonFinite };
    std::uint64_t next = 0;
    bool rebuild = false;
    Fault fault = kNone;
  };
  /// Steps first.. of step()'s nsteps for free spheres (no clumps) in one thread team, each
  /// step's contact pass and gather separated by barriers instead of two fork/joins; until a
  /// rebuild is due, a fault, the end, or kTeamSteps steps (then the blocks are re-sized).
  TeamRun run_team_steps(std::uint64_t first, std::uint64_t nsteps);
  template <class Law>
  TeamRun team_steps(const LawState<Law>& st, std::uint64_t first, std::uint64_t nsteps);
  static constexpr std::uint64_t kTeamSteps = 200;
  /// Forces into f, t; then, if kick_dt != 0, the closing half kick in the same pass, and if
  /// drift_next, the next step's opening kick and drift too (returning what kick_drift would).
  DriftReport compute_forces(double kick_dt, bool drift_next);
  /// The contact pass's view of the state (contact_pass.hpp).
  ContactScene contact_scene();
  /// The contact pass in a thread team of its own; true: a deep overlap to record.
  template <class Law>
  bool contact_forces(const LawState<Law>& s);
  /// The gather (second-partner slots, gravity, kicks) of free spheres in a thread team of its
  /// own, then the body pass of the clumps (forces.cpp).
  DriftReport gather_forces(double kick_dt, bool drift_next);
  /// gather_forces' work for the free spheres of [k_begin, k_end), one thread's block;
  /// accumulates the largest squared displacement, whether a sphere left the domain, and the
  /// sum of force and torque components (non-finite when one is).
  void gather_pass(std::size_t k_begin, std::size_t k_end, double kick_dt, bool drift_next, double& disp2,
                   bool& left, double& finite_check);
  /// Gathers clump spheres' forces (already done where slots_added) and runs the body pass
  /// (integrate/body_pass.hpp); sets `bad` on a non-finite force.
  DriftReport body_forces(double kick_dt, bool drift_next, bool& bad, bool slots_added);
  BodyStep body_step(double kick_dt, bool drift_next) const;
  /// Particles outside the domain removed and counted (a clump as a whole), at a rebuild.
  void remove_outside();
  void index_body_spheres();
  /// Scans this step's contacts into deep_ (the pass flagged one beyond
  /// kDeepOverlapRatio); true when one is beyond max_overlap_ratio and the run must stop.
  bool record_deep_overlaps();
  /// Stops the run over the overlap record_deep_overlaps found beyond the limit.
  [[noreturn]] void fault_overlap() const;
  /// Centre-to-surface distance of particle i to wall-contact id (a wall or a mesh triangle);
  /// none when that wall is inactive.
  std::optional<double> wall_distance(std::uint32_t i, std::uint32_t id) const;
  std::uint16_t wall_material(std::uint32_t id) const;
  /// The wall-contact id's name for messages: a wall's, or a mesh's and the triangle's index.
  std::string wall_name(std::uint32_t id) const;
  [[noreturn]] void fault_nonfinite() const;

  SimulationConfig cfg_;
  DeepOverlaps deep_;
  std::string overlap_fault_;  // record_deep_overlaps' message for fault_overlap
  MaterialTable materials_;
  LawVariant law_;
  std::vector<Wall> walls_;
  Particles p_;
  Bodies b_;
  MeshSet meshes_;
  std::vector<std::uint8_t> mesh_active_;
  std::vector<std::uint16_t> mesh_material_;
  int single_material_ = -1;  // every particle's material, if they share one (set at rebuilds)
  // Per thread: the contact pass's and the gather's measured speeds, for their blocks.
  ThreadSpeeds contact_speeds_, gather_speeds_, body_speeds_;
  std::vector<Vec3> body_f_, body_t_;  // per body, world frame, for the unfused kick
  std::size_t clump_spheres_ = 0;
  NeighborList nl_;
  double time_s_ = 0.0;
  double schedule_origin_s_ = 0.0;
  std::uint64_t steps_ = 0;
  bool forces_valid_ = false;
  ExecutionPolicy execution_;
  double lost_mass_kg_ = 0.0;
  std::uint64_t lost_count_ = 0;
  std::vector<Loss> losses_;
  std::unique_ptr<Decomposition> dd_;  // null: one process
};

}  // namespace talus
