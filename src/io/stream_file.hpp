#pragma once
// An output that grows as a run goes (the camera's CSVs): rows appended to NAME.tmp, the file
// renamed to NAME when complete, so that NAME is never a half-written file.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace talus {

class StreamFile {
 public:
  /// Opens PATH.tmp and writes the header; throws std::runtime_error if it cannot.
  StreamFile(const std::filesystem::path& path, const std::string& header);
  ~StreamFile();
  StreamFile(const StreamFile&) = delete;
  StreamFile& operator=(const StreamFile&) = delete;
  /// PATH.tmp again, as a checkpoint left it: cut back to `bytes` (what the checkpoint had; a
  /// killed run may have written more) and appended to from there. A PATH the interrupted run
  /// completed is taken back to PATH.tmp. Throws std::runtime_error if it cannot.
  StreamFile(const std::filesystem::path& path, std::uint64_t bytes);
  void write(const std::string& rows);
  /// Everything written so far on the disk (for a checkpoint); false if a write failed.
  bool sync();
  std::uint64_t bytes() const { return bytes_; }
  /// Flushes, syncs and renames; false (the .tmp kept) if a write failed or the file was closed.
  bool close();

 private:
  std::filesystem::path path_;
  std::FILE* f_ = nullptr;
  bool failed_ = false;
  std::uint64_t bytes_ = 0;
};

}  // namespace talus
