#pragma once
// Stable counting sort of items by a small integer key: the one grouping primitive behind the
// cell order, the CSR of pairs by second particle and the history store. Stable, so the
// result never depends on anything but the input order.
#include <cstdint>
#include <vector>

namespace talus {

/// keys[k] < n_buckets. On return begin has n_buckets + 1 offsets and order lists the item
/// indices bucket by bucket, each bucket in increasing item order.
template <class Key>
void bucket_sort(const std::vector<Key>& keys, std::size_t n_buckets, std::vector<std::uint32_t>& begin,
                 std::vector<std::uint32_t>& order) {
  begin.assign(n_buckets + 1, 0);
  for (const Key k : keys) ++begin[static_cast<std::size_t>(k) + 1];
  for (std::size_t b = 0; b < n_buckets; ++b) begin[b + 1] += begin[b];
  order.resize(keys.size());
  std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
  for (std::size_t k = 0; k < keys.size(); ++k)
    order[fill[static_cast<std::size_t>(keys[k])]++] = static_cast<std::uint32_t>(k);
}

}  // namespace talus
