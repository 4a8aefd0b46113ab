#pragma once
// Tangential history of the touching contacts, kept across a neighbour rebuild. Entries are
// grouped by owner (the index, before the rebuild, of the pair's lower-tag particle, or of the
// particle of a wall contact) with a counting sort. Particles keep nearly their order through
// a re-sort, so looking up new pairs in order walks this store almost sequentially; a binary
// search by tag missed the cache at every probe.
#include <cstdint>
#include <vector>

#include "contact/contact_law.hpp"
#include "neighbor/bucket_sort.hpp"

namespace talus {

class HistoryStore {
 public:
  void add(std::uint32_t owner, std::uint32_t partner, const TangentialHistory& h) {
    staged_.push_back({partner, h});
    owners_.push_back(owner);
  }
  /// Groups what was added by owner; owners are below n_owners.
  void finish(std::size_t n_owners) {
    bucket_sort(owners_, n_owners, begin_, order_);
    sorted_.resize(staged_.size());
    for (std::size_t k = 0; k < order_.size(); ++k) sorted_[k] = staged_[order_[k]];
    staged_.clear();
    owners_.clear();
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
    owners_.clear();
    sorted_.clear();
    begin_.clear();
  }

 private:
  struct Entry {
    std::uint32_t partner;
    TangentialHistory h;
  };
  std::vector<Entry> staged_, sorted_;
  std::vector<std::uint32_t> owners_, begin_, order_;
};

}  // namespace talus
