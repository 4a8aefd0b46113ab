#pragma once
// FNV-1a over raw bytes: a state hash that changes if any bit of any double changes, used by
// the determinism tests and printed by benchmarks.
#include <cstdint>
#include <cstring>

namespace talus {

class StateHash {
 public:
  void add_bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h_ ^= p[i];
      h_ *= 0x100000001b3ULL;
    }
  }
  template <class T>
  void add(const T& v) { add_bytes(&v, sizeof(T)); }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

}  // namespace talus
