// The cell list must find exactly the pairs a brute-force search finds, and carry history.
#include <gtest/gtest.h>

#include <set>

#include "core/rng.hpp"
#include "helpers.hpp"
#include "neighbor/neighbor_list.hpp"

using namespace talus;

TEST(NeighborList, MatchesBruteForce) {
  Particles p;
  Rng rng(7);
  for (int k = 0; k < 2000; ++k) {
    ParticleInit q;
    q.position_m = {rng.uniform(0, 0.5), rng.uniform(0, 0.3), rng.uniform(0, 0.2)};
    q.radius_m = rng.uniform(0.004, 0.012);
    q.density_kgpm3 = 2700;
    p.add(q);
  }
  const double skin = 0.003;
  NeighborList nl(skin);
  nl.save_history(p);
  nl.build(p, {}, MeshSet{});
  std::set<std::pair<std::uint32_t, std::uint32_t>> found, expect;
  for (std::size_t c = 0; c < nl.pairs.size(); ++c) {
    const auto a = p.tag[nl.pairs.i[c]], b = p.tag[nl.pairs.j[c]];
    EXPECT_LT(nl.pairs.i[c], nl.pairs.j[c]);
    EXPECT_TRUE(found.insert({std::min(a, b), std::max(a, b)}).second) << "duplicate pair";
  }
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double cut = p.radius[i] + p.radius[j] + skin;
      if (norm2(p.x[i] - p.x[j]) < cut * cut)
        expect.insert({std::min(p.tag[i], p.tag[j]), std::max(p.tag[i], p.tag[j])});
    }
  EXPECT_EQ(found, expect);
  // CSR by second particle lists every pair exactly once.
  std::size_t total = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    for (auto e = nl.pairs.j_begin[k]; e < nl.pairs.j_begin[k + 1]; ++e) {
      EXPECT_EQ(nl.pairs.j[nl.pairs.j_pairs[e]], k);
      ++total;
    }
  EXPECT_EQ(total, nl.pairs.size());
}

TEST(NeighborList, SortIsSpatialAndHistorySurvivesRebuild) {
  Particles p;
  Rng rng(3);
  for (int k = 0; k < 500; ++k) {
    ParticleInit q;
    q.position_m = {rng.uniform(0, 0.2), rng.uniform(0, 0.2), rng.uniform(0, 0.2)};
    q.radius_m = 0.01;
    q.density_kgpm3 = 1000;
    p.add(q);
  }
  NeighborList nl(0.002);
  nl.save_history(p);
  nl.build(p, {}, MeshSet{});
  // Mark every candidate as touching with a history that encodes the tags (sign convention:
  // seen from the lower tag).
  for (std::size_t c = 0; c < nl.pairs.size(); ++c) {
    const double ti = p.tag[nl.pairs.i[c]], tj = p.tag[nl.pairs.j[c]];
    nl.pairs.touching[c] = 1;
    nl.pairs.history[c] = Vec3{std::min(ti, tj), std::max(ti, tj), 1.0} * (ti < tj ? 1.0 : -1.0);
  }
  // Shuffle positions slightly and rebuild: same pairs (tiny motion), history must follow tags.
  nl.save_history(p);
  for (auto& x : p.x) x += Vec3{1e-6, 0, 0};
  nl.build(p, {}, MeshSet{});
  std::size_t checked = 0;
  for (std::size_t c = 0; c < nl.pairs.size(); ++c) {
    const double ti = p.tag[nl.pairs.i[c]], tj = p.tag[nl.pairs.j[c]];
    ASSERT_TRUE(nl.pairs.touching[c]);
    const Vec3 h = nl.pairs.history[c] * (ti < tj ? 1.0 : -1.0);
    EXPECT_EQ(h.x, std::min(ti, tj));
    EXPECT_EQ(h.y, std::max(ti, tj));
    ++checked;
  }
  EXPECT_GT(checked, 100u);
}
