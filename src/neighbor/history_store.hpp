#pragma once
// The springs of the touching contacts (tangential, and the rolling model's where it has one),
// kept across a neighbour rebuild. Entries are grouped by owner (the index, before the
// rebuild, of the pair's lower-tag particle, or of the particle of a wall contact) with a
// counting sort. Particles keep nearly their order through a re-sort, so looking up new pairs
// in order walks this store almost sequentially; a binary search by tag missed the cache at
// every probe.
#include <cstdint>
#include <vector>

#include "contact/contact_law.hpp"
#include "neighbor/bucket_sort.hpp"

namespace talus {

class HistoryStore {
 public:
  static constexpr std::uint32_t kNone = ~std::uint32_t{0};

  /// `rolling` is null when the contact lists keep no rolling springs (then none is added).
  void add(std::uint32_t owner, std::uint32_t partner, const TangentialHistory& h, const RollingHistory* rolling) {
    staged_.push_back({partner, h});
    owners_.push_back(owner);
    if (rolling) staged_rolling_.push_back(*rolling);
  }
  /// Groups what was added by owner; owners are below n_owners.
  void finish(std::size_t n_owners) {
    bucket_sort(owners_, n_owners, begin_, order_);
    sorted_.resize(staged_.size());
    for (std::size_t k = 0; k < order_.size(); ++k) sorted_[k] = staged_[order_[k]];
    sorted_rolling_.resize(staged_rolling_.size());
    for (std::size_t k = 0; k < sorted_rolling_.size(); ++k) sorted_rolling_[k] = staged_rolling_[order_[k]];
    staged_.clear();
    staged_rolling_.clear();
    owners_.clear();
  }
  /// The entry of (owner, partner), or kNone.
  std::uint32_t find(std::uint32_t owner, std::uint32_t partner) const {
    if (owner + 1 >= begin_.size()) return kNone;
    for (std::uint32_t k = begin_[owner]; k < begin_[owner + 1]; ++k)
      if (sorted_[k].partner == partner) return k;
    return kNone;
  }
  /// The entries of `owner` (after finish) are [first(owner), end(owner)).
  std::uint32_t first(std::uint32_t owner) const { return owner + 1 < begin_.size() ? begin_[owner] : 0; }
  std::uint32_t end(std::uint32_t owner) const { return owner + 1 < begin_.size() ? begin_[owner + 1] : 0; }
  std::uint32_t partner(std::uint32_t k) const { return sorted_[k].partner; }
  const TangentialHistory& tangential(std::uint32_t k) const { return sorted_[k].h; }
  /// Entry k's rolling spring; zero when none was kept (the rolling model was off before).
  RollingHistory rolling(std::uint32_t k) const { return k < sorted_rolling_.size() ? sorted_rolling_[k] : RollingHistory{}; }
  bool empty() const { return sorted_.empty(); }
  void clear() {
    staged_.clear();
    owners_.clear();
    sorted_.clear();
    begin_.clear();
    staged_rolling_.clear();
    sorted_rolling_.clear();
  }

 private:
  struct Entry {
    std::uint32_t partner;
    TangentialHistory h;
  };
  std::vector<Entry> staged_, sorted_;
  std::vector<RollingHistory> staged_rolling_, sorted_rolling_;  // beside the entries, when kept
  std::vector<std::uint32_t> owners_, begin_, order_;
};

}  // namespace talus
