#pragma once
// One walk over the contacts the last contact pass found touching (its `touching` flags), in
// list order: the pairs, then the wall and mesh contacts. Everything read off the touching
// contacts outside the step uses it: the contact counts of the snapshots, the elastic energy,
// the deep-overlap record (engine/observables.cpp, engine/faults.cpp), the pairs of the
// snapshots' and camera's forces (engine/contact_forces.cpp). The contact pass itself sets the
// flags. The forces' wall contacts run the pass's own kernels instead, on copies: a particle's
// mesh contacts are one patch of all its triangle candidates, not one candidate at a time.
#include <cstddef>
#include <cstdint>

#include "neighbor/contact_list.hpp"

namespace talus {

/// on_pair(c, i, j) for each touching pair candidate c.
template <class OnPair>
void for_each_touching_pair(const PairContacts& pc, OnPair&& on_pair) {
  for (std::size_t c = 0; c < pc.size(); ++c)
    if (pc.touching[c]) on_pair(c, pc.i[c], pc.j[c]);
}

/// on_pair(c, i, j) for each touching pair candidate c; on_wall(c, i, wall_id) for each
/// touching wall candidate c (wall_id below the number of walls is a wall, else a triangle).
template <class OnPair, class OnWall>
void for_each_touching(const PairContacts& pc, const WallContacts& wc, OnPair&& on_pair, OnWall&& on_wall) {
  for_each_touching_pair(pc, on_pair);
  for (std::size_t c = 0; c < wc.size(); ++c)
    if (wc.touching[c]) on_wall(c, wc.particle[c], wc.wall[c]);
}

}  // namespace talus
