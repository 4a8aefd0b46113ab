#pragma once
// The contact pass, one thread's block of particles [i_begin, i_end): candidates → geometry →
// law → slots. Each particle i visits the pairs it owns (j > i) and then its wall candidates,
// in list order; i's share is summed on the spot (into f, t), and only what partner j needs,
// the force and j's torque, goes into the pair's slot for the gather (gather_pass.hpp). Each
// slot and each particle is written by one thread whatever the blocks.
//
// Two forms, the same bits (tests/engine/test_contact_pass.cpp compares them):
// - the reference, one contact at a time through the law's `evaluate` (run_scalar);
// - the fast form where the law has a block form and the CPU runs it vectorised: a thread
//   gathers its touching pairs, in list order, into blocks of 64 (contact/contact_block.hpp),
//   evaluates each block in one loop built from the same formulas, and adds the results to
//   each particle in list order; then its wall contacts likewise (run_blocks).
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
  double max_overlap_ratio;
  int single_material;  ///< every particle's material, if they share one, else −1
  bool blocks;          ///< the block form where the law has one and it pays
};

template <class Law>
class ContactPass {
 public:
  ContactPass(const ContactScene& sc, const Law& law, const typename Law::Pair* table)
      : sc_(sc), law_(law), table_(table), nmat_(sc.n_materials), dt_(sc.dt_s), limit_(sc.max_overlap_ratio) {}

  /// Forces on particles [i_begin, i_end) into f, t and the pair slots; true when an overlap
  /// exceeds the limit (the caller stops the run; the fault report finds the culprit).
  bool run(std::size_t i_begin, std::size_t i_end) {
    if constexpr (kHasBlockForm<Law>)
      if (sc_.blocks && block_kernel_pays() && law_.block_form_applies(table_, nmat_ * nmat_)) {
        run_block_pairs(i_begin, i_end);
        run_block_walls(i_begin, i_end);
        return too_deep_;
      }
    run_scalar(i_begin, i_end);
    return too_deep_;
  }

 private:
  // Overlap guard as a comparison (no division per contact).
  void check_overlap(double delta, double r_min) { too_deep_ = too_deep_ || delta > limit_ * r_min; }

  // The reference: particle by particle, its pairs and then its walls, each contact through
  // the law's evaluate and summed into fi, ti in list order.
  void run_scalar(std::size_t i_begin, std::size_t i_end) {
    Particles& p = sc_.particles;
    for (std::size_t i = i_begin; i < i_end; ++i) {
      Vec3 fi{};  // gravity is added by the gather (free spheres) or the body
      Vec3 ti{};
      pairs_of(i, fi, ti);
      walls_of(i, [&](std::size_t, std::uint32_t c, const Vec3& nrm, double delta, double a, const Vec3& v_wall,
                      std::size_t pair) __attribute__((always_inline)) {
        const double ri = p.radius[i];
        const Vec3 wi = p.w[i];
        const ContactGeometry geo{nrm, delta, ri, p.mass[i]};
        const ContactKinematics kin{wall_contact_velocity(p.v[i], wi, a, nrm, v_wall), wi};
        const ContactResult r = law_.evaluate(geo, kin, table_[pair], sc_.neighbors.wall_contacts.history[c], dt_);
        sc_.neighbors.wall_contacts.touching[c] = 1;
        fi += r.force;
        ti += r.torque - a * cross(nrm, r.force);
        check_overlap(delta, ri);
      });
      p.f[i] = fi;
      p.t[i] = ti;
    }
  }

  // Particle i's owned pairs, each summed into fi, ti in list order (the scalar path).
  [[gnu::always_inline]] void pairs_of(std::size_t i, Vec3& fi, Vec3& ti) {
    const Particles& p = sc_.particles;
    PairContacts& pc = sc_.neighbors.pairs;
    const Vec3* __restrict x = p.x.data();
    const Vec3* __restrict v = p.v.data();
    const Vec3* __restrict w = p.w.data();
    const double* __restrict rad = p.radius.data();
    const std::uint16_t* __restrict mat = p.material.data();
    const std::uint32_t* __restrict pj = pc.j.data();
    std::uint8_t* __restrict touch = pc.touching.data();
    TangentialHistory* __restrict hist = pc.history.data();
    const Vec3 xi = x[i], vi = v[i], wi = w[i];
    const double ri = rad[i];
    for (std::uint32_t c = pc.i_begin[i], e = pc.i_begin[i + 1]; c < e; ++c) {
      const std::uint32_t j = pj[c];
      const Vec3 d = xi - x[j];
      const double dist2 = norm2(d);
      const double rj = rad[j];
      const double rsum = ri + rj;
      if (dist2 >= rsum * rsum) {
        // The contact just ended; its force slots go unread (the gather checks the flag).
        if (touch[c]) {
          touch[c] = 0;
          hist[c] = {};
        }
        continue;
      }
      const SpherePairGeometry s = sphere_pair_geometry(d, dist2, ri, rj);
      const ContactGeometry geo{s.normal, s.overlap_m, pc.r_eff[c], pc.m_eff[c]};
      const ContactKinematics kin{pair_contact_velocity(vi - v[j], wi, w[j], s.arm_i_m, s.arm_j_m, s.normal),
                                  wi - w[j]};
      const ContactResult r = law_.evaluate(geo, kin, table_[mat[i] * nmat_ + mat[j]], hist[c], dt_);
      const LeverTorques lt = lever_torques(s.normal, r.force, r.torque, s.arm_i_m, s.arm_j_m);
      touch[c] = 1;
      pc.force[c] = r.force;
      pc.torque_j[c] = lt.on_j;
      fi += r.force;
      ti += lt.on_i;
      check_overlap(s.overlap_m, std::min(ri, rj));
    }
  }

  // Candidate c of particle i against a primitive wall: a touching contact is handed to
  // emit(i, c, normal, overlap, lever arm, wall velocity at the contact point, pair-table
  // index), which evaluates it on the spot or queues it.
  template <class Emit>
  [[gnu::always_inline]] void wall_entry(std::size_t i, std::uint32_t c, Emit&& emit) {
    const Particles& p = sc_.particles;
    WallContacts& wc = sc_.neighbors.wall_contacts;
    const double ri = p.radius[i];
    const Wall& wall = sc_.walls[wc.wall[c]];
    const WallPoint q = wall.active ? closest_point(wall, p.x[i]) : WallPoint{{}, ri};
    const double delta = ri - q.distance;
    if (delta <= 0.0) {
      if (wc.touching[c]) {
        wc.touching[c] = 0;
        wc.history[c] = {};
      }
      return;
    }
    // The lever arm is the distance to the contact point on the wall surface.
    emit(i, c, q.normal, delta, q.distance, wall.velocity_mps, p.material[i] * nmat_ + wall.material);
  }

  // Particle i's mesh triangle candidates [c, wend), which follow its primitive walls: one
  // contact per smooth surface patch (geometry/mesh_patch.hpp).
  template <class Emit>
  void mesh_entries(std::size_t i, std::uint32_t c, std::uint32_t wend, Emit&& emit) {
    const Particles& p = sc_.particles;
    WallContacts& wc = sc_.neighbors.wall_contacts;
    const MeshSet& ms = sc_.meshes;
    const std::uint32_t nwall = static_cast<std::uint32_t>(sc_.walls.size());
    const std::uint32_t* __restrict wwall = wc.wall.data();
    std::uint8_t* __restrict touch = wc.touching.data();
    TangentialHistory* __restrict hist = wc.history.data();
    const Vec3 xi = p.x[i];
    const double ri = p.radius[i];
    const std::uint32_t nt = wend - c;
    auto tri = [&](std::uint32_t k) __attribute__((always_inline)) { return wwall[c + k] - nwall; };
    PatchContacts patch;
    patch.select(xi, ri, nt, tri, ms, sc_.mesh_active);
    patch.inherit_history(nt, tri, ms, touch + c, hist + c);
    for (std::uint32_t k = 0; k < nt; ++k) {
      if (!patch.take[k]) {
        if (touch[c + k]) {
          touch[c + k] = 0;
          hist[c + k] = {};
        }
        continue;
      }
      const std::uint32_t t = tri(k);
      const double dist = std::sqrt(patch.d2[k]);
      const Vec3 point = patch.point[k].at();
      const Vec3 nrm = (xi - point) * (1.0 / dist);
      const double delta = ri - dist;
      const std::uint16_t m = ms.mesh_of[t];
      emit(i, c + k, nrm, delta, dist, ms.velocity_at(m, point), p.material[i] * nmat_ + sc_.mesh_material[m]);
    }
  }

  // All of particle i's wall candidates, in list order (the scalar path).
  template <class Emit>
  [[gnu::always_inline]] void walls_of(std::size_t i, Emit&& emit) {
    const WallContacts& wc = sc_.neighbors.wall_contacts;
    const std::uint32_t nwall = static_cast<std::uint32_t>(sc_.walls.size());
    const std::uint32_t wend = wc.begin[i + 1];
    std::uint32_t c = wc.begin[i];
    for (; c < wend && wc.wall[c] < nwall; ++c) wall_entry(i, c, emit);
    if (c < wend) mesh_entries(i, c, wend, emit);
  }

  // The fast form, pairs: the touching pairs of the block's particles into blocks of 64, in
  // list order, in one flat loop over the thread's candidates (a particle's candidate count
  // varies at random, 0 to 3 for a clump sphere, and the end of each per-particle loop was a
  // mispredicted branch); the owner comes from the pair's own index.
  void run_block_pairs(std::size_t i_begin, std::size_t i_end) {
    Particles& p = sc_.particles;
    PairContacts& pc = sc_.neighbors.pairs;
    const Vec3* __restrict x = p.x.data();
    const Vec3* __restrict v = p.v.data();
    const Vec3* __restrict w = p.w.data();
    const double* __restrict rad = p.radius.data();
    const std::uint16_t* __restrict mat = p.material.data();
    Vec3* __restrict fo = p.f.data();
    Vec3* __restrict to = p.t.data();
    const std::uint32_t* __restrict p_i = pc.i.data();
    const std::uint32_t* __restrict pj = pc.j.data();
    const double* __restrict r_eff = pc.r_eff.data();
    const double* __restrict m_eff = pc.m_eff.data();
    std::uint8_t* __restrict touch = pc.touching.data();
    TangentialHistory* __restrict hist = pc.history.data();
    Vec3* __restrict p_force = pc.force.data();
    Vec3* __restrict p_torque_j = pc.torque_j.data();
    ContactBlock<Law> blk;  // per thread, about 17 KB, uninitialised: only filled entries are read
    std::uint32_t blk_pair[kBlockSize], blk_owner[kBlockSize];
    std::uint32_t nb = 0;
    // Particles of one material (the usual case) share one pair's constants: set in every
    // lane once, not copied per contact.
    const bool one_pair = sc_.single_material >= 0;
    if (one_pair) {
      const auto& pp = table_[static_cast<std::size_t>(sc_.single_material) * (nmat_ + 1)];
      for (int q = 0; q < kBlockSize; ++q) blk.pair.set(q, pp);
    }
    auto flush = [&] {
      evaluate_block(law_, blk, static_cast<int>(nb), dt_);
      for (std::uint32_t q = 0; q < nb; ++q) {
        const std::uint32_t c = blk_pair[q], o = blk_owner[q];
        const Vec3 f{blk.fx[q], blk.fy[q], blk.fz[q]};
        touch[c] = 1;
        hist[c] = {blk.hx[q], blk.hy[q], blk.hz[q]};
        p_force[c] = f;
        p_torque_j[c] = {blk.tjx[q], blk.tjy[q], blk.tjz[q]};
        fo[o] += f;
        to[o] += Vec3{blk.tix[q], blk.tiy[q], blk.tiz[q]};
        check_overlap(blk.overlap[q], std::min(blk.ri[q], blk.rj[q]));
      }
      nb = 0;
    };
    for (std::size_t i = i_begin; i < i_end; ++i) {
      fo[i] = {};
      to[i] = {};
    }
    for (std::uint32_t c = pc.i_begin[i_begin], e = pc.i_begin[i_end]; c < e; ++c) {
      const std::uint32_t i = p_i[c], j = pj[c];
      const double ri = rad[i], rj = rad[j];
      const Vec3 d = x[i] - x[j];
      const double rsum = ri + rj;
      if (norm2(d) >= rsum * rsum) {
        if (touch[c]) {
          touch[c] = 0;
          hist[c] = {};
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
      if (!one_pair) blk.pair.set(static_cast<int>(nb), table_[mat[i] * nmat_ + mat[j]]);
      blk.hx[nb] = h.x, blk.hy[nb] = h.y, blk.hz[nb] = h.z;
      blk_pair[nb] = c;
      blk_owner[nb++] = i;
      if (nb == kBlockSize) flush();
    }
    if (nb) flush();
  }

  // The fast form, walls: the touching wall contacts of the block's particles (planes,
  // rectangles, the triangles the patch rule keeps) into blocks of their own, added to each
  // particle's sum in list order, after its pairs. Flat over the thread's wall candidates
  // (most particles have none, the rest one to three); a particle's triangles as one range.
  void run_block_walls(std::size_t i_begin, std::size_t i_end) {
    Particles& p = sc_.particles;
    WallContacts& wc = sc_.neighbors.wall_contacts;
    const Vec3* __restrict v = p.v.data();
    const Vec3* __restrict w = p.w.data();
    const double* __restrict rad = p.radius.data();
    const double* __restrict mass = p.mass.data();
    Vec3* __restrict fo = p.f.data();
    Vec3* __restrict to = p.t.data();
    const std::uint32_t* __restrict wb = wc.begin.data();
    const std::uint32_t* __restrict wwall = wc.wall.data();
    const std::uint32_t* __restrict w_part = wc.particle.data();
    std::uint8_t* __restrict w_touch = wc.touching.data();
    TangentialHistory* __restrict w_hist = wc.history.data();
    const auto nwall = static_cast<std::uint32_t>(sc_.walls.size());
    WallBlock<Law> wblk;  // per thread, about 14 KB, uninitialised as the pair block
    std::uint32_t blk_pair[kBlockSize], blk_owner[kBlockSize];
    std::uint32_t nb = 0;
    auto flush_walls = [&] {
      evaluate_wall_block(law_, wblk, static_cast<int>(nb), dt_);
      for (std::uint32_t q = 0; q < nb; ++q) {
        const std::uint32_t c = blk_pair[q], o = blk_owner[q];
        w_hist[c] = {wblk.hx[q], wblk.hy[q], wblk.hz[q]};
        fo[o] += Vec3{wblk.fx[q], wblk.fy[q], wblk.fz[q]};
        to[o] += Vec3{wblk.tix[q], wblk.tiy[q], wblk.tiz[q]};
        check_overlap(wblk.overlap[q], wblk.ri[q]);
      }
      nb = 0;
    };
    auto queue_wall = [&](std::size_t i, std::uint32_t c, const Vec3& nrm, double delta, double a, const Vec3& v_wall,
                          std::size_t pair) __attribute__((always_inline)) {
      const Vec3 vi = v[i], wi = w[i];
      const TangentialHistory h = w_hist[c];
      wblk.nx[nb] = nrm.x, wblk.ny[nb] = nrm.y, wblk.nz[nb] = nrm.z, wblk.overlap[nb] = delta, wblk.arm[nb] = a;
      wblk.ri[nb] = rad[i], wblk.mass[nb] = mass[i];
      wblk.vx[nb] = vi.x, wblk.vy[nb] = vi.y, wblk.vz[nb] = vi.z, wblk.wx[nb] = wi.x, wblk.wy[nb] = wi.y,
      wblk.wz[nb] = wi.z;
      wblk.vwx[nb] = v_wall.x, wblk.vwy[nb] = v_wall.y, wblk.vwz[nb] = v_wall.z;
      wblk.pair.set(static_cast<int>(nb), table_[pair]);
      wblk.hx[nb] = h.x, wblk.hy[nb] = h.y, wblk.hz[nb] = h.z;
      w_touch[c] = 1;
      blk_pair[nb] = c;
      blk_owner[nb++] = static_cast<std::uint32_t>(i);
      if (nb == kBlockSize) flush_walls();
    };
    for (std::uint32_t c = wb[i_begin], e = wb[i_end]; c < e;) {
      const std::uint32_t i = w_part[c];
      if (wwall[c] < nwall) {
        wall_entry(i, c, queue_wall);
        ++c;
      } else {
        mesh_entries(i, c, wb[i + 1], queue_wall);
        c = wb[i + 1];
      }
    }
    if (nb) flush_walls();
  }

  const ContactScene& sc_;
  const Law& law_;
  const typename Law::Pair* table_;
  const std::size_t nmat_;
  const double dt_, limit_;
  bool too_deep_ = false;
};

/// contact_pass for one thread's block; true when an overlap beyond the limit was seen.
template <class Law>
bool contact_pass(const ContactScene& sc, const Law& law, const typename Law::Pair* table, std::size_t i_begin,
                  std::size_t i_end) {
  return ContactPass<Law>(sc, law, table).run(i_begin, i_end);
}

}  // namespace talus
