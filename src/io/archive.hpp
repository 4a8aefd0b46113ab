#pragma once
// A binary archive for checkpoints: one `transfer(ar, x)` per type lists its fields once and
// serves both directions (ArchiveOut writes, ArchiveIn reads), so what is saved and what is
// restored cannot drift apart. Values are raw bytes (the same bits back, which bitwise resume
// needs); a reader checks every length against what is left, so a damaged file is an error,
// never a huge allocation. The file around it (checkpoint_file below): a header with a magic
// word, the format version, the payload's length and a 64-bit checksum, written to a
// temporary name, synced and renamed.
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace talus {

/// A checkpoint that cannot be used: truncated, corrupt, or from another version or scenario.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ArchiveOut {
 public:
  static constexpr bool kReading = false;
  /// Raw bytes for a trivially copyable T; else the type's own transfer(ar, x), found by ADL.
  template <class T>
  void operator()(const T& v) {
    if constexpr (std::is_trivially_copyable_v<T>) bytes(&v, sizeof(T));
    else transfer(*this, const_cast<T&>(v));
  }
  template <class T>
  void operator()(const std::vector<T>& v) {
    (*this)(std::uint64_t{v.size()});
    if constexpr (std::is_trivially_copyable_v<T> && !std::is_same_v<T, bool>) {
      bytes(v.data(), v.size() * sizeof(T));
    } else {
      for (const T& x : v) (*this)(x);
    }
  }
  void operator()(const std::string& s) {
    (*this)(std::uint64_t{s.size()});
    bytes(s.data(), s.size());
  }
  const std::string& data() const { return buf_; }
  /// The bytes, moved out (the archive is empty after).
  std::string take() { return std::move(buf_); }

 private:
  void bytes(const void* p, std::size_t n) { buf_.append(static_cast<const char*>(p), n); }
  std::string buf_;
};

class ArchiveIn {
 public:
  static constexpr bool kReading = true;
  explicit ArchiveIn(const std::string& data, std::string what) : d_(data), what_(std::move(what)) {}
  template <class T>
  void operator()(T& v) {
    if constexpr (std::is_trivially_copyable_v<T>) bytes(&v, sizeof(T));
    else transfer(*this, v);
  }
  template <class T>
  void operator()(std::vector<T>& v) {
    const std::uint64_t n = count(std::is_trivially_copyable_v<T> ? sizeof(T) : 1);
    v.resize(n);
    if constexpr (std::is_trivially_copyable_v<T> && !std::is_same_v<T, bool>) {
      bytes(v.data(), n * sizeof(T));
    } else {
      for (T& x : v) (*this)(x);
    }
  }
  void operator()(std::string& s) {
    s.resize(count(1));
    bytes(s.data(), s.size());
  }
  /// A value that must equal `expected` (sizes of what the scenario rebuilt): else the error.
  template <class T>
  void expect(const T& expected, const char* what) {
    T v{};
    (*this)(v);
    if (v != expected) throw CheckpointError(what_ + ": " + what + " does not match the scenario's");
  }
  bool done() const { return pos_ == d_.size(); }

 private:
  std::uint64_t count(std::size_t elem_bytes) {
    std::uint64_t n = 0;
    (*this)(n);
    if (n > (d_.size() - pos_) / elem_bytes) throw CheckpointError(what_ + ": a length beyond the end of the file (damaged)");
    return n;
  }
  void bytes(void* p, std::size_t n) {
    if (n > d_.size() - pos_) throw CheckpointError(what_ + ": ends early (truncated)");
    if (n) std::memcpy(p, d_.data() + pos_, n);
    pos_ += n;
  }
  const std::string& d_;
  std::string what_;
  std::size_t pos_ = 0;
};

/// 64-bit checksum of a payload (FNV-1a over 8-byte words, then the tail bytes).
std::uint64_t checksum64(const std::string& data);

/// Writes header + payload to PATH.tmp, fsyncs it, renames it to PATH and fsyncs the folder:
/// PATH is either the old file or the complete new one. Throws std::runtime_error (the .tmp
/// removed) when it cannot.
void write_checkpoint_file(const std::string& path, const std::string& payload);
/// The payload of a checkpoint file, its header and checksum verified; CheckpointError says
/// what is wrong (missing, truncated, corrupt, not a checkpoint, another format).
std::string read_checkpoint_file(const std::string& path);

}  // namespace talus
