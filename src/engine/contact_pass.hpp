#pragma once
// The contact pass, one thread's block of particles [i_begin, i_end): candidates → geometry →
// law → slots. Each particle i visits the pairs it owns (j > i) and then its wall candidates,
// in list order; i's share is summed on the spot (into f, t), and only what partner j needs,
// the force and j's torque, goes into the pair's slot for the gather (forces.cpp). Each
// slot and each particle is written by one thread whatever the blocks.
//
// Two forms, the same bits (tests/engine/test_contact_pass.cpp compares them):
// - the reference, one contact at a time through the law's `evaluate` (run_scalar);
// - the fast form where the law has a block form and the CPU runs it vectorised: a thread
//   gathers its touching pairs, in list order, into blocks of 64 (contact/contact_block.hpp),
//   evaluates each block in one loop built from the same formulas, and adds the results to
//   each particle in list order; then its wall contacts likewise (run_block_pairs,
//   run_block_walls).
#include <algorithm>
#include <cmath>
#include <vector>

#include "contact/contact_block.hpp"
#include "contact/contact_law.hpp"
#include "contact/registry.hpp"
#include "geometry/mesh.hpp"
#include "geometry/mesh_patch.hpp"
#include "geometry/sphere_pair.hpp"
#include "geometry/wall.hpp"
#include "neighbor/neighbor_list.hpp"
#include "particles/particles.hpp"

namespace talus {

/// What a contact pass reads and writes: views into the Simulation's state.
struct ContactScene {
  Particles& particles;
  NeighborList& neighbors;
  const std::vector<Wall>& walls;
  const MeshSet& meshes;
  const std::uint8_t* mesh_active;
  const std::uint16_t* mesh_material;
  std::size_t n_materials;
  double dt_s;
  double deep_overlap_ratio;  ///< δ / r beyond which the pass flags the step (DeepOverlaps)
  int single_material;  ///< every particle's material, if they share one, else −1
  bool blocks;          ///< the block form where the law has one and it pays
  bool blocks_unvectorised = false;  ///< ... and also where it does not pay (tests)
};

// The arrays one pass reads and writes, as plain pointers taken once per call: a local of
// each pass function, handed to the always-inline helpers below, so that the compiler keeps
// them in registers (through the Simulation's vectors, every store to a flag byte would make
// it reload them: 1.06x the contact pass's time in bench/ab.sh on talus_bench).
template <class Law>
struct ContactArrays {
  const Vec3* __restrict x;
  const Vec3* __restrict v;
  const Vec3* __restrict w;
  const double* __restrict rad;
  const double* __restrict mass;
  const std::uint16_t* __restrict mat;
  Vec3* __restrict fo;
  Vec3* __restrict to;
  // pair candidates
  const std::uint32_t* __restrict ib;
  const std::uint32_t* __restrict pi;
  const std::uint32_t* __restrict pj;
  const double* __restrict r_eff;
  const double* __restrict m_eff;
  std::uint8_t* __restrict p_touch;
  TangentialHistory* __restrict p_hist;
  Vec3* __restrict p_force;
  Vec3* __restrict p_torque_j;
  // wall candidates
  const std::uint32_t* __restrict wb;
  const std::uint32_t* __restrict wwall;
  const std::uint32_t* __restrict w_part;
  std::uint8_t* __restrict w_touch;
  TangentialHistory* __restrict w_hist;
  // the rolling model's springs (null unless Law::Rolling::kHasHistory)
  RollingHistory* __restrict p_roll;
  RollingHistory* __restrict w_roll;
  const Wall* walls;
  std::uint32_t nwall;
  const MeshSet* meshes;
  const std::uint8_t* mesh_active;
  const std::uint16_t* mesh_mat;
  // constants
  const typename Law::Pair* table;
  std::size_t nmat;
  double dt, limit;

  ContactArrays(const ContactScene& sc, const typename Law::Pair* pair_table) {
    Particles& p = sc.particles;
    PairContacts& pc = sc.neighbors.pairs;
    WallContacts& wc = sc.neighbors.wall_contacts;
    x = p.x.data(), v = p.v.data(), w = p.w.data(), rad = p.radius.data(), mass = p.mass.data();
    mat = p.material.data(), fo = p.f.data(), to = p.t.data();
    ib = pc.i_begin.data(), pi = pc.i.data(), pj = pc.j.data(), r_eff = pc.r_eff.data(), m_eff = pc.m_eff.data();
    p_touch = pc.touching.data(), p_hist = pc.history.data(), p_force = pc.force.data(), p_torque_j = pc.torque_j.data();
    wb = wc.begin.data(), wwall = wc.wall.data(), w_part = wc.particle.data(), w_touch = wc.touching.data();
    w_hist = wc.history.data();
    p_roll = Law::Rolling::kHasHistory ? pc.rolling.data() : nullptr;
    w_roll = Law::Rolling::kHasHistory ? wc.rolling.data() : nullptr;
    walls = sc.walls.data(), nwall = static_cast<std::uint32_t>(sc.walls.size()), meshes = &sc.meshes;
    mesh_active = sc.mesh_active, mesh_mat = sc.mesh_material;
    table = pair_table, nmat = sc.n_materials, dt = sc.dt_s, limit = sc.deep_overlap_ratio;
  }
};

// A contact that ended: its flag and springs cleared.
template <class Law>
[[gnu::always_inline]] inline void end_wall_contact(const ContactArrays<Law>& a, std::uint32_t c) {
  a.w_touch[c] = 0;
  a.w_hist[c] = {};
  if constexpr (Law::Rolling::kHasHistory) a.w_roll[c] = {};
}
template <class Law>
[[gnu::always_inline]] inline void end_pair_contact(const ContactArrays<Law>& a, std::uint32_t c) {
  a.p_touch[c] = 0;
  a.p_hist[c] = {};
  if constexpr (Law::Rolling::kHasHistory) a.p_roll[c] = {};
}

// The law's evaluate with candidate c's springs: the rolling one where the model has one.
template <class Law>
[[gnu::always_inline]] inline ContactResult evaluate_with_springs(const Law& law, const ContactGeometry& g,
                                                                  const ContactKinematics& k,
                                                                  const typename Law::Pair& pair,
                                                                  TangentialHistory& h, RollingHistory* roll,
                                                                  double dt) {
  if constexpr (Law::Rolling::kHasHistory) return law.evaluate(g, k, pair, h, *roll, dt);
  else return law.evaluate(g, k, pair, h, dt);
}

// Candidate c of particle i against a primitive wall: a touching contact is handed to
// emit(i, c, normal, overlap, lever arm, wall velocity at the contact point, pair-table index),
// which evaluates it on the spot or queues it.
template <class Law, class Emit>
[[gnu::always_inline]] inline void wall_entry(const ContactArrays<Law>& a, std::size_t i, std::uint32_t c, Emit&& emit) {
  const double ri = a.rad[i];
  const Wall& wall = a.walls[a.wwall[c]];
  const WallPoint q = wall.active ? closest_point(wall, a.x[i]) : WallPoint{{}, ri};
  const double delta = ri - q.distance;
  if (delta <= 0.0) {
    if (a.w_touch[c]) end_wall_contact(a, c);
    return;
  }
  emit(i, c, q.normal, delta, wall_lever_arm<typename Law::Tangential>(ri, delta, q.distance), wall.velocity_mps,
       a.mat[i] * a.nmat + wall.material);
}

// Particle i's mesh triangle candidates [c, wend), which follow its primitive walls: one
// contact per smooth surface patch (geometry/mesh_patch.hpp).
template <class Law, class Emit>
[[gnu::always_inline]] inline void mesh_entries(const ContactArrays<Law>& a, std::size_t i, std::uint32_t c,
                                                std::uint32_t wend, Emit&& emit) {
  const MeshSet& ms = *a.meshes;
  const Vec3 xi = a.x[i];
  const double ri = a.rad[i];
  const std::uint32_t nt = wend - c;
  auto tri = [&](std::uint32_t k) __attribute__((always_inline)) { return a.wwall[c + k] - a.nwall; };
  PatchContacts patch;
  patch.select(xi, ri, nt, tri, ms, a.mesh_active);
  patch.inherit_history(nt, tri, ms, a.w_touch + c, a.w_hist + c,
                        Law::Rolling::kHasHistory ? a.w_roll + c : nullptr);
  for (std::uint32_t k = 0; k < nt; ++k) {
    if (!patch.take[k]) {
      if (a.w_touch[c + k]) end_wall_contact(a, c + k);
      continue;
    }
    const std::uint32_t t = tri(k);
    const double dist = std::sqrt(patch.d2[k]);
    const Vec3 point = patch.point[k].at();
    const Vec3 nrm = (xi - point) * (1.0 / dist);
    const double delta = ri - dist;
    const std::uint16_t m = ms.mesh_of[t];
    emit(i, c + k, nrm, delta, wall_lever_arm<typename Law::Tangential>(ri, delta, dist), ms.velocity_at(m, point),
         a.mat[i] * a.nmat + a.mesh_mat[m]);
  }
}

template <class Law>
class ContactPass {
 public:
  ContactPass(const ContactScene& sc, const Law& law, const typename Law::Pair* table)
      : sc_(sc), law_(law), table_(table) {}

  /// Forces on particles [i_begin, i_end) into f, t and the pair slots; true when an overlap
  /// exceeds deep_overlap_ratio (the caller records the step's deep overlaps, serially).
  bool run(std::size_t i_begin, std::size_t i_end) {
    if constexpr (HasBlockForm<Law>)
      if (sc_.blocks && (sc_.blocks_unvectorised || block_kernel_pays())) {
        const bool rolling = Law::rolls(table_, sc_.n_materials * sc_.n_materials);
        const bool pairs_too_deep = run_block_pairs(i_begin, i_end, rolling);  // zeroes f, t first: before the walls
        const bool walls_too_deep = run_block_walls(i_begin, i_end, rolling);
        return pairs_too_deep || walls_too_deep;
      }
    return run_scalar(i_begin, i_end);
  }

 private:
  // The reference: particle by particle, its pairs and then its walls, each contact through
  // the law's evaluate and summed into fi, ti in list order.
  bool run_scalar(std::size_t i_begin, std::size_t i_end) {
    const ContactArrays<Law> a(sc_, table_);
    const Law& law = law_;
    bool too_deep = false;  // a deep overlap (DeepOverlaps): a comparison, no division per contact
    for (std::size_t i = i_begin; i < i_end; ++i) {
      Vec3 fi{};  // gravity is added by the gather (free spheres) or the body
      Vec3 ti{};
      too_deep = pairs_of(a, i, fi, ti) || too_deep;
      auto evaluate_wall = [&](std::size_t, std::uint32_t c, const Vec3& nrm, double delta, double arm,
                               const Vec3& v_wall, std::size_t pair) __attribute__((always_inline)) {
        const double ri = a.rad[i];
        const Vec3 wi = a.w[i];
        ContactGeometry geo{nrm, delta, ri, a.mass[i]};
        if constexpr (Law::Rolling::kUsesInertia) geo.roll_inertia_kgm2 = rolling_inertia_wall(a.mass[i], ri);
        const ContactKinematics kin{wall_contact_velocity(a.v[i], wi, arm, nrm, v_wall),
                                    wall_rolling_omega<Law>(wi, arm, ri - delta)};
        const ContactResult r = evaluate_with_springs(law, geo, kin, a.table[pair], a.w_hist[c],
                                                      Law::Rolling::kHasHistory ? a.w_roll + c : nullptr, a.dt);
        a.w_touch[c] = 1;
        fi += r.force;
        ti += lever_torques(nrm, r.force, r.torque, arm, 0.0).on_i;
        too_deep = too_deep || delta > a.limit * ri;
      };
      const std::uint32_t wend = a.wb[i + 1];
      std::uint32_t c = a.wb[i];
      for (; c < wend && a.wwall[c] < a.nwall; ++c) wall_entry(a, i, c, evaluate_wall);
      if (c < wend) mesh_entries(a, i, c, wend, evaluate_wall);
      a.fo[i] = fi;
      a.to[i] = ti;
    }
    return too_deep;
  }

  // Particle i's owned pairs, each summed into fi, ti in list order (the scalar path).
  [[gnu::always_inline]] bool pairs_of(const ContactArrays<Law>& a, std::size_t i, Vec3& fi, Vec3& ti) const {
    const Vec3 xi = a.x[i], vi = a.v[i], wi = a.w[i];
    const double ri = a.rad[i];
    bool too_deep = false;
    for (std::uint32_t c = a.ib[i], e = a.ib[i + 1]; c < e; ++c) {
      const std::uint32_t j = a.pj[c];
      const Vec3 d = xi - a.x[j];
      const double dist2 = norm2(d);
      const double rj = a.rad[j];
      const double rsum = ri + rj;
      if (dist2 >= rsum * rsum) {
        // The contact just ended; its force slots go unread (the gather checks the flag).
        if (a.p_touch[c]) end_pair_contact(a, c);
        continue;
      }
      const SpherePairGeometry s = sphere_pair_geometry(d, dist2, ri, rj);
      ContactGeometry geo{s.normal, s.overlap_m, a.r_eff[c], a.m_eff[c]};
      if constexpr (Law::Rolling::kUsesInertia) geo.roll_inertia_kgm2 = rolling_inertia_pair(a.mass[i], ri, a.mass[j], rj);
      const ContactKinematics kin{pair_contact_velocity(vi - a.v[j], wi, a.w[j], s.arm_i_m, s.arm_j_m, s.normal),
                                  wi - a.w[j]};
      const ContactResult r = evaluate_with_springs(law_, geo, kin, a.table[a.mat[i] * a.nmat + a.mat[j]], a.p_hist[c],
                                                    Law::Rolling::kHasHistory ? a.p_roll + c : nullptr, a.dt);
      const LeverTorques lt = lever_torques(s.normal, r.force, r.torque, s.arm_i_m, s.arm_j_m);
      a.p_touch[c] = 1;
      a.p_force[c] = r.force;
      a.p_torque_j[c] = lt.on_j;
      fi += r.force;
      ti += lt.on_i;
      too_deep = too_deep || s.overlap_m > a.limit * std::min(ri, rj);
    }
    return too_deep;
  }

  // The fast form, pairs: the touching pairs of the block's particles into blocks of 64, in
  // list order, in one flat loop over the thread's candidates (a particle's candidate count
  // varies at random, 0 to 3 for a clump sphere, and the end of each per-particle loop was a
  // mispredicted branch); the owner comes from the pair's own index.
  bool run_block_pairs(std::size_t i_begin, std::size_t i_end, bool rolling) {
    const ContactArrays<Law> a(sc_, table_);
    const Vec3* __restrict x = a.x;
    const Vec3* __restrict v = a.v;
    const Vec3* __restrict w = a.w;
    const double* __restrict rad = a.rad;
    const std::uint16_t* __restrict mat = a.mat;
    Vec3* __restrict fo = a.fo;
    Vec3* __restrict to = a.to;
    const std::uint32_t* __restrict p_i = a.pi;
    const std::uint32_t* __restrict pj = a.pj;
    const double* __restrict r_eff = a.r_eff;
    const double* __restrict m_eff = a.m_eff;
    const double* __restrict mass = a.mass;
    std::uint8_t* __restrict touch = a.p_touch;
    TangentialHistory* __restrict hist = a.p_hist;
    Vec3* __restrict p_force = a.p_force;
    Vec3* __restrict p_torque_j = a.p_torque_j;
    RollingHistory* __restrict p_roll = a.p_roll;
    const auto* table = a.table;
    const std::size_t nmat = a.nmat;
    const double dt = a.dt, limit = a.limit;
    bool too_deep = false;
    ContactBlock<Law> blk;  // per thread, about 17 KB, uninitialised: only filled entries are read
    std::uint32_t blk_pair[kBlockSize], blk_owner[kBlockSize];
    std::uint32_t nb = 0;
    // Particles of one material (the usual case) share one pair's constants: set in every
    // lane once, not copied per contact.
    const bool one_pair = sc_.single_material >= 0;
    if (one_pair) {
      const auto& pp = table[static_cast<std::size_t>(sc_.single_material) * (nmat + 1)];
      for (int q = 0; q < kBlockSize; ++q) blk.pair.set(q, pp);
    }
    auto flush = [&] {
      evaluate_block(law_, blk, static_cast<int>(nb), dt, rolling);
      for (std::uint32_t q = 0; q < nb; ++q) {
        const std::uint32_t c = blk_pair[q], o = blk_owner[q];
        const Vec3 f{blk.fx[q], blk.fy[q], blk.fz[q]};
        touch[c] = 1;
        hist[c] = {blk.hx[q], blk.hy[q], blk.hz[q]};
        if constexpr (Law::Rolling::kHasHistory) p_roll[c] = {blk.rhx[q], blk.rhy[q], blk.rhz[q]};
        p_force[c] = f;
        p_torque_j[c] = {blk.tjx[q], blk.tjy[q], blk.tjz[q]};
        fo[o] += f;
        to[o] += Vec3{blk.tix[q], blk.tiy[q], blk.tiz[q]};
        too_deep = too_deep || blk.overlap[q] > limit * std::min(blk.ri[q], blk.rj[q]);
      }
      nb = 0;
    };
    for (std::size_t i = i_begin; i < i_end; ++i) {
      fo[i] = {};
      to[i] = {};
    }
    for (std::uint32_t c = a.ib[i_begin], e = a.ib[i_end]; c < e; ++c) {
      const std::uint32_t i = p_i[c], j = pj[c];
      const double ri = rad[i], rj = rad[j];
      const Vec3 d = x[i] - x[j];
      const double rsum = ri + rj;
      if (norm2(d) >= rsum * rsum) {
        if (touch[c]) {  // end_pair_contact through this loop's own pointers
          touch[c] = 0;
          hist[c] = {};
          if constexpr (Law::Rolling::kHasHistory) p_roll[c] = {};
        }
        continue;
      }
      const Vec3 wi = w[i], dv = v[i] - v[j], wj = w[j];
      const TangentialHistory h = hist[c];
      blk.dx[nb] = d.x, blk.dy[nb] = d.y, blk.dz[nb] = d.z;
      blk.ri[nb] = ri, blk.rj[nb] = rj, blk.r_eff[nb] = r_eff[c], blk.m_eff[nb] = m_eff[c];
      blk.vx[nb] = dv.x, blk.vy[nb] = dv.y, blk.vz[nb] = dv.z;
      blk.wix[nb] = wi.x, blk.wiy[nb] = wi.y, blk.wiz[nb] = wi.z;
      blk.wjx[nb] = wj.x, blk.wjy[nb] = wj.y, blk.wjz[nb] = wj.z;
      if (!one_pair) blk.pair.set(static_cast<int>(nb), table[mat[i] * nmat + mat[j]]);
      blk.hx[nb] = h.x, blk.hy[nb] = h.y, blk.hz[nb] = h.z;
      if constexpr (Law::Rolling::kHasHistory) {
        const RollingHistory rh = p_roll[c];
        blk.rhx[nb] = rh.x, blk.rhy[nb] = rh.y, blk.rhz[nb] = rh.z;
      }
      if constexpr (Law::Rolling::kUsesInertia) blk.inertia[nb] = rolling_inertia_pair(mass[i], ri, mass[j], rj);
      blk_pair[nb] = c;
      blk_owner[nb++] = i;
      if (nb == kBlockSize) flush();
    }
    if (nb) flush();
    return too_deep;
  }

  // The fast form, walls: the touching wall contacts of the block's particles (planes,
  // rectangles, the triangles the patch rule keeps) into blocks of their own, added to each
  // particle's sum in list order, after its pairs. Flat over the thread's wall candidates
  // (most particles have none, the rest one to three); a particle's triangles as one range.
  bool run_block_walls(std::size_t i_begin, std::size_t i_end, bool rolling) {
    const ContactArrays<Law> a(sc_, table_);
    const Vec3* __restrict v = a.v;
    const Vec3* __restrict w = a.w;
    const double* __restrict rad = a.rad;
    const double* __restrict mass = a.mass;
    Vec3* __restrict fo = a.fo;
    Vec3* __restrict to = a.to;
    std::uint8_t* __restrict w_touch = a.w_touch;
    TangentialHistory* __restrict w_hist = a.w_hist;
    RollingHistory* __restrict w_roll = a.w_roll;
    const auto* table = a.table;
    const double dt = a.dt, limit = a.limit;
    bool too_deep = false;
    WallBlock<Law> wblk;  // per thread, about 14 KB, uninitialised as the pair block
    std::uint32_t blk_pair[kBlockSize], blk_owner[kBlockSize];
    std::uint32_t nb = 0;
    auto flush_walls = [&] {
      evaluate_wall_block(law_, wblk, static_cast<int>(nb), dt, rolling);
      for (std::uint32_t q = 0; q < nb; ++q) {
        const std::uint32_t c = blk_pair[q], o = blk_owner[q];
        w_hist[c] = {wblk.hx[q], wblk.hy[q], wblk.hz[q]};
        if constexpr (Law::Rolling::kHasHistory) w_roll[c] = {wblk.rhx[q], wblk.rhy[q], wblk.rhz[q]};
        fo[o] += Vec3{wblk.fx[q], wblk.fy[q], wblk.fz[q]};
        to[o] += Vec3{wblk.tix[q], wblk.tiy[q], wblk.tiz[q]};
        too_deep = too_deep || wblk.overlap[q] > limit * wblk.ri[q];
      }
      nb = 0;
    };
    auto queue_wall = [&](std::size_t i, std::uint32_t c, const Vec3& nrm, double delta, double arm,
                          const Vec3& v_wall, std::size_t pair) __attribute__((always_inline)) {
      const Vec3 vi = v[i], wi = w[i];
      const TangentialHistory h = w_hist[c];
      wblk.nx[nb] = nrm.x, wblk.ny[nb] = nrm.y, wblk.nz[nb] = nrm.z, wblk.overlap[nb] = delta, wblk.arm[nb] = arm;
      wblk.ri[nb] = rad[i], wblk.mass[nb] = mass[i];
      wblk.vx[nb] = vi.x, wblk.vy[nb] = vi.y, wblk.vz[nb] = vi.z, wblk.wx[nb] = wi.x, wblk.wy[nb] = wi.y,
      wblk.wz[nb] = wi.z;
      wblk.vwx[nb] = v_wall.x, wblk.vwy[nb] = v_wall.y, wblk.vwz[nb] = v_wall.z;
      wblk.pair.set(static_cast<int>(nb), table[pair]);
      wblk.hx[nb] = h.x, wblk.hy[nb] = h.y, wblk.hz[nb] = h.z;
      if constexpr (Law::Rolling::kHasHistory) {
        const RollingHistory rh = w_roll[c];
        wblk.rhx[nb] = rh.x, wblk.rhy[nb] = rh.y, wblk.rhz[nb] = rh.z;
      }
      w_touch[c] = 1;
      blk_pair[nb] = c;
      blk_owner[nb++] = static_cast<std::uint32_t>(i);
      if (nb == kBlockSize) flush_walls();
    };
    for (std::uint32_t c = a.wb[i_begin], e = a.wb[i_end]; c < e;) {
      const std::uint32_t i = a.w_part[c];
      if (a.wwall[c] < a.nwall) {
        wall_entry(a, i, c, queue_wall);
        ++c;
      } else {
        mesh_entries(a, i, c, a.wb[i + 1], queue_wall);
        c = a.wb[i + 1];
      }
    }
    if (nb) flush_walls();
    return too_deep;
  }

  const ContactScene& sc_;
  const Law& law_;
  const typename Law::Pair* table_;
};

/// contact_pass for one thread's block; true when a deep overlap (DeepOverlaps) was seen.
template <class Law>
bool contact_pass(const ContactScene& sc, const Law& law, const typename Law::Pair* table, std::size_t i_begin,
                  std::size_t i_end) {
  return ContactPass<Law>(sc, law, table).run(i_begin, i_end);
}

}  // namespace talus
