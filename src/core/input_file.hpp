#pragma once
// The one way talus opens a file a user named (a scenario, its base, a particle CSV, an STL,
// a multisphere template, a study or calibration file, a measured profile, a rock CSV, a
// checkpoint or a run folder's file): only a regular file of bounded size, so that /dev/zero,
// a FIFO, a folder or a 20 GB sparse file is a cited input error at once, never a reader that
// waits or fills memory for ever.
#include <cstdint>
#include <istream>
#include <streambuf>
#include <string>

namespace talus {

/// What a reader says of the file it opens, for the limit and the message.
struct InputFileKind {
  const char* what;         ///< "particle CSV file": said in every message
  std::uint64_t max_bytes;  ///< a larger file is refused
  const char* hint = "";    ///< what such a file usually holds, said when it is too large
};

inline constexpr std::uint64_t kMiB = std::uint64_t{1} << 20;
inline constexpr std::uint64_t kGiB = std::uint64_t{1} << 30;

/// The whole file at `path`. Throws InputError, with `cited` (where the file is named, e.g.
/// "scenario.toml:12: particles.csv"; empty for a file named on the command line) and the path,
/// when it does not exist, cannot be read, is not a regular file (a device, FIFO, socket or
/// folder: refused before it is opened), is larger than kind.max_bytes, or its name is too
/// long for the file system. Never blocks on the file's kind.
std::string read_input_file(const std::string& path, const InputFileKind& kind, const std::string& cited = "");

/// At most the first `n` bytes of the file, with the same checks: for a reader that looks at a
/// header before it decides how much to read.
std::string read_input_file_head(const std::string& path, const InputFileKind& kind, std::size_t n,
                                 const std::string& cited = "");

/// Why `path` cannot be read as `kind`, or empty: the checks of read_input_file without
/// reading (for a caller that hands the name to another library).
std::string input_file_problem(const std::string& path, const InputFileKind& kind, const std::string& cited = "");

/// An istream over text held elsewhere (no copy): for the readers that parse line by line.
class TextStream : public std::istream {
 public:
  explicit TextStream(const std::string& text) : std::istream(&buf_), buf_(text) {}

 private:
  struct Buf : std::streambuf {
    explicit Buf(const std::string& s) {
      char* b = const_cast<char*>(s.data());  // read only: the get area is never written
      setg(b, b, b + s.size());
    }
  } buf_;
};

}  // namespace talus
