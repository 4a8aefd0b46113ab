#pragma once
// Tangential history of the touching contacts, kept across a neighbour rebuild. Entries are
// grouped by owner (the index, before the rebuild, of the pair's lower-tag particle, or of the
// particle of a wall contact) with a counting sort. Particles keep nearly their order through
// a re-sort, so looking up new pairs in order walks this store almost sequentially; a binary
// search by tag missed the cache at every probe.
#include <cstdint>
#include <vector>

#include "contact/contact_law.hpp"

namespace talus {

class HistoryStore {
 public:
  void add(std::uint32_t owner, std::uint32_t partner, const TangentialHistory& h) {
    staged_.push_back({owner, partner, h});
  }
  /// Groups what was added by owner; owners are below n_owners.
  void finish(std::size_t n_owners) {
    begin_.assign(n_owners + 1, 0);
    for (const Entry& e : staged_) ++begin_[e.owner + 1];
    for (std::size_t t = 0; t < n_owners; ++t) begin_[t + 1] += begin_[t];
    sorted_.resize(staged_.size());
    std::vector<std::uint32_t> fill(begin_.begin(), begin_.end() - 1);
    for (const Entry& e : staged_) sorted_[fill[e.owner]++] = e;
    staged_.clear();
  }
  const TangentialHistory* find(std::uint32_t owner, std::uint32_t partner) const {
    if (owner + 1 >= begin_.size()) return nullptr;
    for (std::uint32_t k = begin_[owner]; k < begin_[owner + 1]; ++k)
      if (sorted_[k].partner == partner) return &sorted_[k].h;
    return nullptr;
  }
  bool empty() const { return sorted_.empty(); }
  void clear() {
    staged_.clear();
    sorted_.clear();
    begin_.clear();
  }

 private:
  struct Entry {
    std::uint32_t owner, partner;
    TangentialHistory h;
  };
  std::vector<Entry> staged_, sorted_;
  std::vector<std::uint32_t> begin_;
};

}  // namespace talus
