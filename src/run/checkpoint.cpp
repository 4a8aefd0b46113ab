#include "run/checkpoint.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace talus {

namespace fs = std::filesystem;

std::string checkpoint_file_name(std::uint64_t step) { return fmt::format("checkpoint_{:012d}.tcp", step); }

bool is_checkpoint_file_name(const std::string& n) {
  return n.size() == 27 && n.compare(0, 11, "checkpoint_") == 0 && n.compare(23, 4, ".tcp") == 0 &&
         std::all_of(n.begin() + 11, n.begin() + 23, [](char c) { return c >= '0' && c <= '9'; });
}

std::vector<fs::path> list_checkpoints(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
    if (is_checkpoint_file_name(e.path().filename().string())) out.push_back(e.path());
  std::sort(out.begin(), out.end(), [](const fs::path& a, const fs::path& b) { return a.filename() > b.filename(); });
  return out;
}

void prune_checkpoints(const fs::path& dir, int keep) {
  const std::vector<fs::path> all = list_checkpoints(dir);
  std::error_code ec;
  for (std::size_t k = static_cast<std::size_t>(std::max(keep, 1)); k < all.size(); ++k) fs::remove(all[k], ec);
}

std::optional<LoadedCheckpoint> newest_checkpoint(const fs::path& dir, std::vector<std::string>& skipped) {
  for (const fs::path& f : list_checkpoints(dir)) {
    try {
      LoadedCheckpoint c;
      c.file = f;
      c.payload = read_checkpoint_file(f.string());
      ArchiveIn ar(c.payload, f.string());
      ar(c.meta);
      c.skipped = skipped;
      return c;
    } catch (const std::exception& e) {  // damaged or foreign: the previous one may be intact
      skipped.push_back(e.what());
    }
  }
  return std::nullopt;
}

}  // namespace talus
