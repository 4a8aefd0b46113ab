#pragma once
// Stable counting sort of items by a small integer key: the one grouping primitive behind the
// cell order, the CSR of pairs by second particle and the history store. Stable, so the
// result never depends on anything but the input order.
#include <omp.h>

#include <cstdint>
#include <vector>

#include "core/parallel.hpp"

namespace talus {

/// keys[k] < n_buckets. On return begin has n_buckets + 1 offsets and order lists the item
/// indices bucket by bucket, each bucket in increasing item order.
///
/// Large inputs are counted and scattered by the thread team, each thread a contiguous block
/// of items, its slots in each bucket after those of the lower blocks: the same order as one
/// thread's (a neighbour build's sorts were serial, the second thread idle through them).
template <class Key>
void bucket_sort(const std::vector<Key>& keys, std::size_t n_buckets, std::vector<std::uint32_t>& begin,
                 std::vector<std::uint32_t>& order) {
  const std::size_t n = keys.size();
  order.resize(n);
  const int threads = omp_in_parallel() ? 1 : omp_get_max_threads();
  // Per-thread counts cost threads × n_buckets: only where the buckets are not many more than
  // the items (a sparse cell grid sorts serially).
  if (threads > 1 && n >= 16 * kMinParallelItems && n_buckets <= 2 * n) {
    const auto nt = static_cast<std::size_t>(threads);
    std::vector<std::uint32_t> slot(nt * n_buckets, 0);  // thread t's next slot in bucket b: [t * n_buckets + b]
    begin.assign(n_buckets + 1, 0);
    int used = 0;
#pragma omp parallel num_threads(threads)
    {
      const auto t = static_cast<std::size_t>(omp_get_thread_num());
      const auto team = static_cast<std::size_t>(omp_get_num_threads());
#pragma omp single
      used = static_cast<int>(team);
      const std::size_t lo = n * t / team, hi = n * (t + 1) / team;
      std::uint32_t* mine = slot.data() + t * n_buckets;
      for (std::size_t k = lo; k < hi; ++k) ++mine[static_cast<std::size_t>(keys[k])];
#pragma omp barrier
#pragma omp single
      {
        std::uint32_t at = 0;
        for (std::size_t b = 0; b < n_buckets; ++b) {
          begin[b] = at;
          for (std::size_t u = 0; u < static_cast<std::size_t>(used); ++u) {
            const std::uint32_t c = slot[u * n_buckets + b];
            slot[u * n_buckets + b] = at;
            at += c;
          }
        }
        begin[n_buckets] = at;
      }  // the single's barrier
      for (std::size_t k = lo; k < hi; ++k) order[mine[static_cast<std::size_t>(keys[k])]++] = static_cast<std::uint32_t>(k);
    }
    return;
  }
  begin.assign(n_buckets + 1, 0);
  for (const Key k : keys) ++begin[static_cast<std::size_t>(k) + 1];
  for (std::size_t b = 0; b < n_buckets; ++b) begin[b + 1] += begin[b];
  std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
  for (std::size_t k = 0; k < n; ++k) order[fill[static_cast<std::size_t>(keys[k])]++] = static_cast<std::uint32_t>(k);
}

}  // namespace talus
