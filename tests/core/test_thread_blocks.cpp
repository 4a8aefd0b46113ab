// Thread blocks (core/thread_blocks.hpp): for any team size and any measured speeds, the
// threads' blocks tile 0..n-1 exactly (no item done twice or skipped, which would change
// results), and the work is shared in proportion to the speeds.
#include <gtest/gtest.h>
#include <omp.h>

#include <vector>

#include "core/thread_blocks.hpp"

using namespace talus;

TEST(ThreadBlocks, BlocksTileTheItemsInProportionToSpeed) {
  const std::size_t n = 10007;
  std::vector<std::uint64_t> prefix(n + 1, 0);  // uneven work: item k costs 1 + k % 13
  for (std::size_t k = 0; k < n; ++k) prefix[k + 1] = prefix[k] + 1 + k % 13;
  auto work = [&](std::size_t k) { return prefix[k]; };
  for (int threads : {1, 2, 3, 5}) {
    ThreadSpeeds sp;
    sp.update(static_cast<std::size_t>(threads));  // unmeasured: equal shares
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1) {  // thread 0 measured twice as slow as the others
        for (int t = 0; t < threads; ++t) sp.cost[static_cast<std::size_t>(t)] = t == 0 ? 2.0 : 1.0;
        sp.update(static_cast<std::size_t>(threads));
      }
      std::vector<std::pair<std::size_t, std::size_t>> blocks(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads)
      blocks[static_cast<std::size_t>(omp_get_thread_num())] = balanced_block(n, work, &sp.speed);
      ASSERT_EQ(blocks.front().first, 0u);
      ASSERT_EQ(blocks.back().second, n);
      for (std::size_t t = 1; t < blocks.size(); ++t) ASSERT_EQ(blocks[t].first, blocks[t - 1].second);
      if (threads > 1) {
        const double w0 = static_cast<double>(work(blocks[0].second) - work(blocks[0].first));
        const double w1 = static_cast<double>(work(blocks[1].second) - work(blocks[1].first));
        EXPECT_NEAR(w0 / w1, pass == 0 ? 1.0 : 0.5, 0.01) << threads << " threads";
      }
    }
  }
}

TEST(ThreadBlocks, SpeedsStayWithinAThirdOfTheFastest) {
  ThreadSpeeds sp;
  sp.cost = {1.0, 10.0, 2.0};
  sp.update(3);
  EXPECT_DOUBLE_EQ(sp.speed[0], 1.0);
  EXPECT_DOUBLE_EQ(sp.speed[1], 1.0 / 3.0);  // clamped: a thread is never starved
  EXPECT_DOUBLE_EQ(sp.speed[2], 0.5);
}
